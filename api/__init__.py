"""diffobs: the Python API, for notebooks and scripts (docs/python.md).

    import diffobs
    run = diffobs.simulate("paper_open_loop.yaml", "duration=2")   # in memory, no file
    run = diffobs.load("runs/paper-open-loop.mcap")                # a file diffobs run wrote
    run.channel("/observer/error")["v_bar"]                        # a numpy array
    sweep = diffobs.load_experiment("runs/noise-sweep")            # an experiment's index
    fit = diffobs.identify("runs/robot.mcap", "robot.yaml")        # the robot's model
    tuned = diffobs.tune("runs/robot.mcap", "robot.yaml")          # its estimator, no truth

This file makes ``diffobs`` a regular package (pyproject.toml maps ``api/`` to it), so an
installed diffobs is found before a ``diffobs/`` folder in the current directory, such as a
clone, which a namespace package would merge with it; the clone's own root ``__init__.py``
hands an import that finds it on to this one (docs/design.md §Layout). Its names are
imported on first use (PEP 562): ``diffobs --help`` and ``import diffobs.core`` run this
file first, and pay nothing for it.
"""

from __future__ import annotations

import importlib

_EXPORTS = {
    "Run": "_run",
    "load": "_load",
    "simulate": "_simulate",
    "Fit": "_identify",
    "identify": "_identify",
    "Tuned": "_tune",
    "tune": "_tune",
    "ExperimentIndex": "_index",
    "load_experiment": "_index",
    "DiffobsError": "core",
    "InputFileError": "core",
    "SpecError": "core",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str):
    if name == "__version__":
        from importlib.metadata import version

        return version("diffobs")
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(f"{__name__}.{module}"), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
