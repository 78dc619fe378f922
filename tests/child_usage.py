"""Run a command and measure its own CPU time and peak memory, whatever else the test process
ran before: a fresh interpreter runs it as its only child and reports that child's usage."""

from __future__ import annotations

import json
import subprocess
import sys

_WRAPPER = """
import json, resource, subprocess, sys
done = subprocess.run(sys.argv[1:], capture_output=True, text=True)
usage = resource.getrusage(resource.RUSAGE_CHILDREN)
print(json.dumps({"code": done.returncode, "stdout": done.stdout, "stderr": done.stderr,
                  "cpu_s": usage.ru_utime + usage.ru_stime, "max_rss_kb": usage.ru_maxrss}))
"""


def run_measured(command: list[str], timeout: float = 120) -> dict:
    """``{"code", "stdout", "stderr", "cpu_s", "max_rss_kb"}`` of ``command`` alone."""
    done = subprocess.run(
        [sys.executable, "-c", _WRAPPER, *command], capture_output=True, text=True, timeout=timeout
    )
    return json.loads(done.stdout)
