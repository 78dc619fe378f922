"""Code numba cached is loaded without numba's compiler registries (core/sim/numba_jit.py:
``_load_compiled``), and computes what the same code computes in a process that compiled it.

The suite's own process has compiled (or fully loaded) the kernels, so numba's registries are
loaded here; a fresh interpreter that only loads them from the cache is the other side.
"""

from __future__ import annotations

import json
import subprocess
import sys

import diffobs
import numpy as np
import pytest

OVERRIDES = ("duration=3", "observer.a1=7.5")
EKF = (*OVERRIDES, "observer={kind: ekf}")

# Simulates in a fresh interpreter, saves every channel, and says which of numba's compiler
# registries (and scipy, which one of them imports for BLAS) the process imported.
_CHILD = """
import json, sys
import numpy as np
import pytest
import diffobs
run = diffobs.simulate("paper_open_loop.yaml", *sys.argv[2:])
np.savez(sys.argv[1], **{f"{t}|{k}": v for t in run.topics for k, v in run.channel(t).items()})
probe = ("numba.np.arraymath", "numba.np.linalg", "numba.typed.typeddict", "scipy.linalg")
print(json.dumps({name: name in sys.modules for name in probe}))
"""


def _in_fresh_process(tmp_path, overrides) -> tuple[dict, dict]:
    out = tmp_path / "channels.npz"
    for _ in range(2):  # the first may compile and write the cache; the second loads it
        done = subprocess.run(
            [sys.executable, "-c", _CHILD, str(out), *overrides],
            capture_output=True,
            text=True,
            check=True,
        )
    with np.load(out) as saved:
        channels = {key: saved[key] for key in saved.files}
    return channels, json.loads(done.stdout)


def _same_as_here(channels: dict, overrides) -> None:
    run = diffobs.simulate("paper_open_loop.yaml", *overrides)
    here = {f"{t}|{k}": v for t in run.topics for k, v in run.channel(t).items()}
    assert sorted(here) == sorted(channels)
    for key, values in here.items():
        assert np.array_equal(values, channels[key]), key  # bit for bit


def test_a_run_from_the_cache_loads_none_of_numbas_registries(tmp_path):
    channels, imported = _in_fresh_process(tmp_path, OVERRIDES)
    assert imported == {
        "numba.np.arraymath": False,
        "numba.np.linalg": False,
        "numba.typed.typeddict": False,
        "scipy.linalg": False,
    }
    assert len(channels["/observer/error|t"]) == 3001
    _same_as_here(channels, OVERRIDES)


@pytest.mark.filterwarnings("ignore:.*not used by the ekf observer")
def test_a_filter_from_the_cache_computes_what_a_compiled_one_does(tmp_path):
    channels, imported = _in_fresh_process(tmp_path, EKF)
    assert not imported["numba.np.arraymath"]
    _same_as_here(channels, EKF)
