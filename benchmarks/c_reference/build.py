"""Compile ``reference.c`` with the machine's C compiler and load it through ctypes.

The shared library goes to a cache folder outside the repository, named by a hash of the
source, the compiler's identity and the flags, so an edit or another compiler builds anew
and an unchanged one is loaded again: ``$DIFFOBS_C_REFERENCE_CACHE``, else
``$XDG_CACHE_HOME/diffobs/c_reference`` (``~/.cache/...``), else a fresh temporary folder
when neither can be written.
"""

from __future__ import annotations

import ctypes
import hashlib
import os
import platform
import shutil
import subprocess
import tempfile
from functools import cache
from pathlib import Path

import numpy as np

SOURCE = Path(__file__).resolve().with_name("reference.c")
COMPILER = "cc"
# The flags the benchmarks' targets are stated against; -lm, -pthread go after the source.
CFLAGS = ("-O3", "-march=native", "-shared", "-fPIC")
LIBS = ("-lm", "-pthread")

N_STATE = 9  # x, y, θ, v, ω, v_I, ω_I, θ̂, r_v (q_x, q_y, q_θ, 1 for finite-difference)
N_COLUMNS = 31  # a log row: the first 31 of diffobs.core.COLUMNS (not the 3D view's pose)

# dobs_params.ctrl_kind and dobs_params.obs_kind, as reference.c defines them.
POSITION_FEEDBACK, OUTPUT_FEEDBACK, STATE_FEEDBACK = 0, 1, 2
IMMERSION_INVARIANCE, FINITE_DIFFERENCE = 0, 1


class CompilerNotFound(RuntimeError):
    """No C compiler named :data:`COMPILER` on ``PATH``."""


class BuildFailed(RuntimeError):
    """The compiler refused ``reference.c``; the message holds its output."""


class Params(ctypes.Structure):
    """``dobs_params`` of reference.c: one run's parameters, by name (SI units; switches and
    kinds are int32, 0 = off)."""

    _fields_ = [
        *((name, ctypes.c_double) for name in ("mass", "inertia", "wheel_r", "half_axle")),
        *(
            (name, ctypes.c_double)
            for name in ("fv1", "fv2", "alpha1", "fw1", "fw2", "alpha2", "a1", "a3", "lambda5")
        ),
        ("coulomb", ctypes.c_int32),
        ("scaling", ctypes.c_int32),
        *(
            (name, ctypes.c_double)
            for name in ("ofv1", "ofv2", "oalpha1", "ofw1", "ofw2", "oalpha2")
        ),
        ("ctrl_kind", ctypes.c_int32),
        ("fric_comp", ctypes.c_int32),
        *(
            (name, ctypes.c_double)
            for name in (
                "kx",
                "kc",
                "x_d",
                "y_d",
                "theta_d",
                "p_v",
                "d_v",
                "p_w",
                "d_w",
                "k_i",
                "exc_a",
                "exc_w",
                "exc_phi",
            )
        ),  # fmt: skip
        ("obs_kind", ctypes.c_int32),
        ("w_c", ctypes.c_double),
    ]


_DOUBLES = ctypes.POINTER(ctypes.c_double)


class Job(ctypes.Structure):
    """``dobs_job`` of reference.c: one trajectory of ``dobs_run_many`` (``out`` NULL: its rows
    go to the running thread's reusable buffer)."""

    _fields_ = [
        ("params", ctypes.POINTER(Params)),
        ("state", _DOUBLES),
        ("noise", _DOUBLES),
        ("steps_per_draw", ctypes.c_int64),
        ("n_ticks", ctypes.c_int64),
        ("steps_per_tick", ctypes.c_int64),
        ("last_step", ctypes.c_int64),
        ("dt_ns", ctypes.c_int64),
        ("out", _DOUBLES),
        ("done", ctypes.c_int64),
    ]


def compiler() -> str:
    """The path of the C compiler; :class:`CompilerNotFound` if there is none."""
    path = shutil.which(COMPILER)
    if path is None:
        raise CompilerNotFound(
            f"no C compiler: {COMPILER!r} is not on PATH; the C reference needs one "
            "(install gcc or clang, e.g. `apt-get install gcc`)"
        )
    return path


def _cpu() -> str:
    """The processor -march=native compiles for: its model and feature flags where Linux
    lists them, else the machine name."""
    try:
        lines = Path("/proc/cpuinfo").read_text().splitlines()
    except OSError:
        return platform.machine()
    wanted = ("model name", "flags", "Features", "CPU part")
    found = {line.split(":", 1)[0].strip(): line for line in lines if line.startswith(wanted)}
    return "\n".join([platform.machine(), *sorted(found.values())])


def _identity(cc: str) -> str:
    """What names the build: the source, the compiler's version text, the flags and the
    processor (a shared cache folder may be seen from another machine)."""
    version = subprocess.run([cc, "--version"], capture_output=True, text=True).stdout
    text = "\0".join([SOURCE.read_text(), cc, version, *CFLAGS, *LIBS, _cpu()])
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def _cache_root() -> Path:
    explicit = os.environ.get("DIFFOBS_C_REFERENCE_CACHE")
    if explicit:
        return Path(explicit)
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "diffobs" / "c_reference"


def library_path() -> Path:
    """The compiled library, built now if the cache does not hold this source's build."""
    cc = compiler()
    name = f"reference-{_identity(cc)}.so"
    root = _cache_root()
    try:
        root.mkdir(parents=True, exist_ok=True)
        tempfile.NamedTemporaryFile(dir=root, prefix=".probe-").close()  # writable?
    except OSError:
        root = Path(tempfile.mkdtemp(prefix="diffobs-c-reference-"))
    target = root / name
    if target.exists():
        return target
    # Build beside the target and rename, so a concurrent build never loads a partial file.
    fd, partial = tempfile.mkstemp(dir=root, prefix=f".{name}.", suffix=".part")
    os.close(fd)
    command = [cc, *CFLAGS, "-o", partial, str(SOURCE), *LIBS]
    done = subprocess.run(command, capture_output=True, text=True)
    if done.returncode != 0:
        os.unlink(partial)
        raise BuildFailed(f"{' '.join(command)} failed:\n{done.stdout}{done.stderr}")
    os.replace(partial, target)
    return target


def _array(flags: str = "C_CONTIGUOUS") -> type:
    return np.ctypeslib.ndpointer(dtype=np.float64, flags=flags)


@cache
def library() -> ctypes.CDLL:
    """reference.c loaded, its functions typed; the layout of :class:`Params` and :class:`Job`
    checked against the compiler's. ctypes releases the GIL during each call."""
    lib = ctypes.CDLL(str(library_path()))
    i64 = ctypes.c_int64
    lib.dobs_run_ticks.restype = i64
    lib.dobs_run_ticks.argtypes = [
        ctypes.POINTER(Params),
        _array("C_CONTIGUOUS,WRITEABLE"),  # s
        i64,  # k0
        i64,  # n_ticks
        i64,  # steps_per_tick
        i64,  # last_step
        i64,  # dt_ns
        _array(),  # noise
        i64,  # steps_per_draw
        i64,  # j0
        _array("C_CONTIGUOUS,WRITEABLE"),  # out
    ]
    lib.dobs_run_many.restype = ctypes.c_int
    lib.dobs_run_many.argtypes = [ctypes.POINTER(Job), i64, ctypes.c_int, i64]
    for name, struct in (("dobs_sizeof_params", Params), ("dobs_sizeof_job", Job)):
        function = getattr(lib, name)
        function.restype, function.argtypes = i64, []
        if function() != ctypes.sizeof(struct):
            raise BuildFailed(
                f"{struct.__name__} is {ctypes.sizeof(struct)} bytes here but {function()} in "
                "reference.c: the two definitions differ"
            )
    return lib
