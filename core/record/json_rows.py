"""Many JSON messages of one shape from a block of numbers, in one pass of orjson.

A channel's messages differ only in their numbers, so a block of n messages is one
``(n, k)`` float64 array and one template with k ``%s`` slots. orjson writes the whole array
at once (``[[a,b],[c,d]]``); the text is cut into rows and fields and each row fills the
template, rather than formatting every number of every message in Python
(docs/performance.md).

orjson writes every float as the shortest decimal that reads back to the same float64, the
digits ``repr`` gives; only the exponent is spelled ``1e-6`` where ``repr`` writes ``1e-06``
(both are JSON for the same number). NaN and infinity would become ``null``: the kernel never
logs them (a non-finite row ends the run as diverged), and :func:`encode_rows` refuses them.
"""

from __future__ import annotations

import numpy as np
import orjson

_NUMPY = orjson.OPT_SERIALIZE_NUMPY


def template(fields: list[str] | tuple[str, ...]) -> bytes:
    """``{"a":%s,"b":%s}`` for the fields ``a``, ``b``: a flat object of numbers."""
    return ("{" + ",".join(f'"{name}":%s' for name in fields) + "}").encode()


def number_rows(values: np.ndarray) -> list[list[bytes]]:
    """The JSON text of every number of the 2-D array ``values``, row by row."""
    values = np.ascontiguousarray(values, dtype=np.float64)
    if values.ndim != 2:
        raise ValueError(f"expected a 2-D array, got shape {values.shape}")
    if len(values) == 0:
        return []
    if not np.isfinite(values).all():
        raise ValueError("JSON has no NaN or infinity; the rows must be finite")
    if values.shape[1] == 0:
        return [[] for _ in range(len(values))]
    text = orjson.dumps(values, option=_NUMPY)
    return [row.split(b",") for row in text[2:-2].split(b"],[")]


def encode_rows(pattern: bytes, values: np.ndarray) -> list[bytes]:
    """One message per row of ``values``: ``pattern`` (a ``%s`` per column), filled."""
    return [pattern % tuple(row) for row in number_rows(values)]
