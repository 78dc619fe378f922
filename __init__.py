"""The repository's root, imported as ``diffobs`` only by Python started in the folder above a
clone named ``diffobs``: this file hands the import on to the installed diffobs.

Python looks in the current folder before site-packages and before setuptools' hook for an
editable install, so there ``import diffobs`` finds the clone first. This file makes the clone a
regular package whose import loads the installed one in its place (the editable install's
api/, or site-packages'), so ``diffobs.load`` and the rest are the API, as from any other
folder. With no diffobs installed, the import fails with an ImportError that names the folder
(docs/design.md §Layout).
"""

import importlib.machinery
import importlib.util
import os
import sys


def _installed_spec(clone: str):
    """The spec of the installed ``diffobs``, looked for without the clone's folder: the path
    walk over sys.path without the folder that holds the clone, then the other finders."""
    above = os.path.realpath(os.path.dirname(clone))
    path = [p for p in sys.path if os.path.realpath(p or os.curdir) != above]
    for finder in sys.meta_path:
        if finder is importlib.machinery.PathFinder:
            spec = finder.find_spec("diffobs", path)
        elif hasattr(finder, "find_spec"):
            spec = finder.find_spec("diffobs", None)
        else:
            continue
        if spec is None or spec.loader is None:  # not found, or only a namespace portion
            continue
        if spec.origin and os.path.realpath(spec.origin) == os.path.realpath(__file__):
            continue
        return spec
    return None


def _hand_on() -> None:
    clone = os.path.dirname(os.path.abspath(__file__))  # as named here, a symlink or not
    spec = _installed_spec(clone)
    if spec is None:
        raise ImportError(
            f"`import diffobs` found {clone}, the folder of a diffobs clone in the current "
            "folder, and no installed diffobs: install it (`make test` in the clone builds "
            f".venv, or `pip install -e {clone}`) and use that environment's Python",
            name="diffobs",
        )
    module = importlib.util.module_from_spec(spec)
    sys.modules["diffobs"] = module  # the import returns what sys.modules holds at the end
    spec.loader.exec_module(module)


if __name__ == "diffobs":  # not when a tool imports the folder by its own name (pytest: "main")
    _hand_on()
