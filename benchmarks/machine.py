"""Where a bench run's numbers came from: the processor, its cores and load when the run
started, the compiler of the C reference, and the versions of Python and the numeric
libraries."""

from __future__ import annotations

import os
import platform
import shutil
import subprocess
from pathlib import Path


def cpu_model() -> str:
    """The processor's model name as Linux lists it, else what :mod:`platform` says."""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def compiler_version() -> str:
    """The first line of ``cc --version``, or ``none`` without a C compiler."""
    cc = shutil.which("cc")
    if cc is None:
        return "none"
    out = subprocess.run([cc, "--version"], capture_output=True, text=True).stdout
    return out.splitlines()[0] if out else cc


def machine() -> dict:
    """The machine and software of this process, and the 1-minute load average now."""
    import numba
    import numpy

    return {
        "cpu": cpu_model(),
        "cores": os.cpu_count(),
        "load_average_1min": os.getloadavg()[0] if hasattr(os, "getloadavg") else None,
        "platform": platform.platform(),
        "cc": compiler_version(),
        "python": platform.python_version(),
        "numpy": numpy.__version__,
        "numba": numba.__version__,
    }


def lines(m: dict) -> list[str]:
    """``machine()`` as the table's closing lines."""
    from .c_reference.build import CFLAGS

    flags = " ".join(f for f in CFLAGS if f.startswith(("-O", "-m")))
    load = "unknown" if m["load_average_1min"] is None else f"{m['load_average_1min']:.2f}"
    return [
        f"machine: {m['cpu']}, {m['cores']} cores, load {load} at start; {m['platform']}",
        f"software: Python {m['python']}, numpy {m['numpy']}, numba {m['numba']};"
        f" C reference built by {m['cc']} with {flags}",
    ]
