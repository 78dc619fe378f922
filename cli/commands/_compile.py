"""Load the compiled code before a command's work, saying once, beforehand, what numba has to
compile: numba's own cache decides (a function it cannot load from the cache is compiled),
not a clock, so a cached run never says it."""

from __future__ import annotations

from ._progress import say

NOTICE = (
    "diffobs: compiling {what} (about {about}; once after an install or an update, later "
    "runs reuse it)"
)


def notice(compiling: list[tuple]) -> str:
    """The one line said before the ``(what, about_s, work)`` warm-ups ``compiling`` compile:
    what (each once: an observer's variants of other shapes share most of its code), and
    their rough time in all."""
    about_s = {w: about for w, about, _ in compiling}
    what = list(about_s)
    listed = what[0] if len(what) == 1 else ", ".join(what[:-1]) + " and " + what[-1]
    seconds = sum(about_s.values())
    about = f"{seconds:.0f} s" if seconds < 90 else f"{seconds / 60:.0f} min"
    return NOTICE.format(what=listed, about=about)


IDENTIFY_S = 20.0  # the model with its sensitivities, compiled once (rough)


def warm_up_identify(announce: bool = True) -> None:
    """Load the identification's compiled model; if it must compile and ``announce``, say
    :func:`notice` first."""
    from diffobs.core import warm_up_all, warm_up_identify

    tell = (lambda compiling: say(notice(compiling))) if announce else None
    warm_up_all([("the identification's model", IDENTIFY_S, warm_up_identify)], tell)


def warm_up(
    specs,
    monte_carlo: bool = False,
    announce: bool = True,
    estimate: bool = False,
    smooth: bool = False,
):
    """Load the compiled code of the runs of ``specs`` (one spec, or several: a command of
    several observers) and, with ``monte_carlo``, its statistics, or with ``estimate`` an
    estimate's (``smooth``: and its smoother's); if any of it must compile and ``announce``,
    say :func:`notice` once first."""
    from functools import partial

    from diffobs.core import warm_up_all, warm_up_estimate, warm_ups

    specs = list(specs) if isinstance(specs, list | tuple) else [specs]
    tell = (lambda compiling: say(notice(compiling))) if announce else None
    work = partial(warm_up_estimate, smooth=smooth) if estimate else None
    warm_up_all(warm_ups(specs, monte_carlo, work), tell)
