"""Where a result comes from: the date, the machine, the code and the solver build."""

from __future__ import annotations

import datetime
import functools
import hashlib
import logging
import os
import platform
import shutil
import subprocess
from pathlib import Path

from pyanalysis.foam.environment import PROJECT_DIR, SOLVER, foam_environment

__all__ = ["DIRTY", "revision", "machine", "solver_build", "provenance"]

logger = logging.getLogger(__name__)

#: Appended to the commit when tracked files differ from it.
DIRTY = "+dirty"


def _git(*args: str) -> str:
    return subprocess.run(["git", *args], cwd=PROJECT_DIR, capture_output=True,
                          text=True).stdout.strip()


def revision() -> str:
    """The project's git commit (12 digits), with :data:`DIRTY` when tracked files changed."""
    commit = _git("rev-parse", "--short=12", "HEAD") or "unknown"
    return commit + (DIRTY if _git("status", "--porcelain", "--untracked-files=no") else "")


@functools.cache
def machine() -> str:
    """The cores and CPU model of this machine."""
    cpu = platform.processor() or "unknown CPU"
    try:
        with open("/proc/cpuinfo") as f:
            cpu = next(line.split(":", 1)[1].strip() for line in f if line.startswith("model name"))
    except (OSError, StopIteration):
        pass
    return f"{os.cpu_count()} cores, {cpu}"


def solver_build() -> dict[str, str]:
    """The solver executable's path and SHA-1, which identify the build."""
    path = shutil.which(SOLVER, path=foam_environment()["PATH"])
    if path is None:
        return {"path": "", "sha1": ""}
    return {"path": path, "sha1": hashlib.sha1(Path(path).read_bytes()).hexdigest()}


def provenance() -> dict[str, str]:
    """Date, machine and commit, for the header of a table."""
    return {"date": datetime.date.today().isoformat(), "machine": machine(),
            "commit": revision()}
