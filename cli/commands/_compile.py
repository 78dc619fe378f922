"""Load the compiled simulation before a command's work, saying so when it takes a while."""

from __future__ import annotations

import threading

import click

NOTICE = (
    "diffobs: compiling the simulation kernel (once after an install or an update; "
    "later runs reuse it)"
)
NOTICE_AFTER_S = 1.5  # loading numba's cache takes a fraction of this; compiling, far more


def warm_up(spec, monte_carlo: bool = False, announce: bool = True, estimate: bool = False) -> None:
    """:func:`diffobs.core.warm_up` of ``spec`` (``warm_up_estimate`` for an estimate); if it
    has not returned after NOTICE_AFTER_S (numba is compiling, not loading its cache) and
    ``announce``, print NOTICE once."""
    from diffobs.core import warm_up, warm_up_estimate

    timer = threading.Timer(NOTICE_AFTER_S, click.echo, args=(NOTICE,), kwargs={"err": True})
    if announce:
        timer.start()
    try:
        if estimate:
            warm_up_estimate(spec)
        else:
            warm_up(spec, monte_carlo)
    finally:
        timer.cancel()
