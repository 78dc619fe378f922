"""pandas, an optional extra (``pip install diffobs[pandas]``): imported when a DataFrame is
asked for, so that diffobs itself never needs it."""

from __future__ import annotations

from types import ModuleType


def import_pandas(what: str) -> ModuleType:
    """The pandas module; without it, an ImportError naming ``what`` and how to install it."""
    try:
        import pandas
    except ModuleNotFoundError as exc:
        if exc.name != "pandas":  # pandas is there but broken: its own error says why
            raise
        raise ImportError(
            f"{what} needs pandas, an optional extra of diffobs: pip install diffobs[pandas]"
        ) from None
    return pandas
