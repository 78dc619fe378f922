"""Which index a page links back to (docs/design.md §Index pages).

A page (a run's, a comparison, a trade-off study's, an identification's) links the
``index.html`` of its own folder when that folder has one, or else the one of the folder
above it; an index links the one of the folder above it. ``diffobs report DIR`` writes the
pages and the indexes in one go, so it names the indexes it is about to write (``coming``)
and the pages it renders link them before they exist. Imported by every page's renderer:
nothing heavy here.
"""

from __future__ import annotations

import os
from collections.abc import Collection
from pathlib import Path

INDEX = "index.html"


def back_link(page: Path, coming: Collection[Path] = ()) -> dict[str, str] | None:
    """``{"href": …, "label": …}`` of the index ``page`` links back to, None without one.

    ``coming`` are the index files the running command will write (absolute or not, as
    ``page`` is given: they are compared resolved)."""
    page = Path(page)
    soon = {Path(p).resolve() for p in coming}
    folder = page.parent
    candidates = [folder.parent] if page.name == INDEX else [folder, folder.parent]
    for where in candidates:
        index = where / INDEX
        if index.resolve() != page.resolve() and (index.is_file() or index.resolve() in soon):
            href = os.path.relpath(index, folder).replace(os.sep, "/")
            return {"href": href, "label": where.resolve().name or str(where)}
    return None
