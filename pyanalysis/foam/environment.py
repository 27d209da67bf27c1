"""Where the project, its case template and its OpenFOAM environment are.

The OpenFOAM variables come from the project's one environment file,
``etc/bashrc``; it is sourced once in a bash shell and its environment kept,
so that every tool that this package runs sees what a user's shell would.
"""

from __future__ import annotations

import functools
import logging
import os
import shutil
import subprocess
from pathlib import Path

from pyanalysis.errors import FoamNotBuilt

__all__ = [
    "PROJECT_DIR",
    "TEMPLATE_DIR",
    "SOLVER",
    "foam_environment",
    "solver_available",
    "require_solver",
    "environ_with_foam",
]

logger = logging.getLogger(__name__)

PROJECT_DIR = Path(__file__).resolve().parents[2]
TEMPLATE_DIR = PROJECT_DIR / "cases" / "template"
SOLVER = "vibratedBedFoam"




@functools.cache
def foam_environment() -> dict[str, str]:
    """The process environment after ``. etc/bashrc``."""
    bashrc = PROJECT_DIR / "etc" / "bashrc"
    out = subprocess.run(
        ["bash", "-c", f'. "{bashrc}" && env -0'],
        check=True, capture_output=True, text=True,
    ).stdout
    env = dict(item.split("=", 1) for item in out.split("\0") if "=" in item)
    logger.debug("OpenFOAM environment from %s", bashrc)
    return env


def solver_available() -> bool:
    """True when ``./Allwmake`` has built the solver."""
    return shutil.which(SOLVER, path=foam_environment()["PATH"]) is not None


def require_solver() -> None:
    """Raise :class:`FoamNotBuilt` unless the solver and its run scripts exist."""
    env = foam_environment()
    run_functions = Path(env["VB_FOAM_SOURCE"]) / "bin" / "tools" / "RunFunctions"
    if not solver_available() or not run_functions.is_file():
        raise FoamNotBuilt(
            f"{SOLVER} is not built (or {run_functions} is missing): run ./Allwmake"
        )


def environ_with_foam() -> dict[str, str]:
    """A copy of :func:`foam_environment` for a subprocess, safe to modify."""
    return dict(os.environ) | foam_environment()
