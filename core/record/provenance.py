"""Where a run came from: versions, git commit, command line, created time."""

from __future__ import annotations

import os
import platform
import subprocess
import sys
from datetime import UTC, datetime
from importlib import metadata
from pathlib import Path


def created_ns() -> int:
    """Creation time in ns since the epoch, honouring SOURCE_DATE_EPOCH (reproducible builds)."""
    epoch = os.environ.get("SOURCE_DATE_EPOCH", "").strip()
    if epoch.isdigit():
        return int(epoch) * 1_000_000_000
    return int(datetime.now(UTC).timestamp() * 1e9)


def iso_time(ns: int) -> str:
    return datetime.fromtimestamp(ns / 1e9, UTC).strftime("%Y-%m-%dT%H:%M:%SZ")


def version(package: str) -> str:
    try:
        return metadata.version(package)
    except metadata.PackageNotFoundError:
        return "unknown"


def git_commit() -> str:
    """The commit of the diffobs source tree when it is a git checkout (editable install)."""
    here = Path(__file__).resolve().parent
    if not any((parent / ".git").exists() for parent in (here, *here.parents)):
        return "unknown"
    try:
        out = subprocess.run(
            ["git", "-C", str(here), "describe", "--always", "--dirty", "--abbrev=40"],
            capture_output=True,
            text=True,
            timeout=5,
            check=True,
        )
    except (OSError, subprocess.SubprocessError):
        return "unknown"
    return out.stdout.strip() or "unknown"


def provenance(command: list[str] | None = None, created: int | None = None) -> dict[str, str]:
    """The ``diffobs.provenance`` metadata record (all values strings, as MCAP requires)."""
    created = created_ns() if created is None else created
    return {
        "diffobs_version": version("diffobs"),
        "git_commit": git_commit(),
        "python": platform.python_version(),
        "numpy": version("numpy"),
        "numba": version("numba"),
        "mcap": version("mcap"),
        "platform": f"{platform.system()} {platform.machine()}",
        "command": " ".join(command if command is not None else sys.argv),
        "created": iso_time(created),
        "created_ns": str(created),
    }
