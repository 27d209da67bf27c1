"""Where the project, its case template and its OpenFOAM environment are.

The OpenFOAM variables come from the project's one environment file,
``etc/bashrc``; it is sourced once in a bash shell and its environment kept,
so that every tool that this package runs sees what a user's shell would.

Two places, each with an environment variable that overrides it:

``VB_PROJECT_DIR``
    The project checkout, where ``./Allwmake`` built the solver and where
    ``etc/bashrc`` is (``. etc/bashrc`` exports it).  By default the checkout
    that holds this package, when it is run from one (an editable install, or
    ``PYTHONPATH``).  A package installed with ``pip install .`` needs it to
    run a case: making and reading cases do not.
``VB_TEMPLATE_DIR``
    The case that every case is made from.  By default the template shipped
    in the package (``pyanalysis/foam/template``, in a checkout a link to
    ``cases/template``).
"""

from __future__ import annotations

import functools
import logging
import os
import shutil
import subprocess
from pathlib import Path

from pyanalysis.errors import FoamNotBuilt, SetupError

__all__ = [
    "PROJECT_DIR",
    "TEMPLATE_DIR",
    "require_project",
    "require_template",
    "SOLVER",
    "foam_environment",
    "solver_available",
    "require_solver",
    "environ_with_foam",
]

logger = logging.getLogger(__name__)

#: The project checkout: ``$VB_PROJECT_DIR``, or the checkout that holds this package
PROJECT_DIR = Path(os.environ.get("VB_PROJECT_DIR") or Path(__file__).resolve().parents[2]).resolve()
#: The case template: ``$VB_TEMPLATE_DIR``, or the package's own (cases/template in a checkout)
TEMPLATE_DIR = Path(os.environ.get("VB_TEMPLATE_DIR") or Path(__file__).parent / "template").resolve()
SOLVER = "vibratedBedFoam"


def require_project() -> Path:
    """The project checkout, with its ``etc/bashrc``.

    Raises
    ------
    SetupError
        If :data:`PROJECT_DIR` has no ``etc/bashrc``, naming the path and
        ``VB_PROJECT_DIR``.
    """
    bashrc = PROJECT_DIR / "etc" / "bashrc"
    if not bashrc.is_file():
        where = ("from VB_PROJECT_DIR" if os.environ.get("VB_PROJECT_DIR")
                 else "the folder above the installed package; VB_PROJECT_DIR is not set")
        raise SetupError(
            f"no project checkout at {PROJECT_DIR} ({where}): {bashrc} is missing. "
            "Running a case needs the checkout where ./Allwmake built the solver: "
            "set VB_PROJECT_DIR to it, or source its etc/bashrc"
        )
    return PROJECT_DIR


def require_template(template: str | Path = TEMPLATE_DIR) -> Path:
    """``template`` as a Path, checked to be a case folder with its ``caseParameters``.

    Raises
    ------
    SetupError
        If it is not, naming the path and ``VB_TEMPLATE_DIR``.
    """
    path = Path(template)
    if not (path / "caseParameters").is_file():
        if path == TEMPLATE_DIR:
            where = ("from VB_TEMPLATE_DIR" if os.environ.get("VB_TEMPLATE_DIR")
                     else "the package's own; VB_TEMPLATE_DIR is not set")
        else:
            where = "as given"
        raise SetupError(
            f"no case template at {path} ({where}): {path / 'caseParameters'} is missing. "
            "Set VB_TEMPLATE_DIR to a case folder such as the checkout's cases/template"
        )
    return path


@functools.cache
def foam_environment() -> dict[str, str]:
    """The process environment after ``. etc/bashrc``.

    Raises
    ------
    SetupError
        If there is no project checkout (:func:`require_project`).
    """
    bashrc = require_project() / "etc" / "bashrc"
    out = subprocess.run(
        ["bash", "-c", f'. "{bashrc}" && env -0'],
        check=True, capture_output=True, text=True,
    ).stdout
    env = dict(item.split("=", 1) for item in out.split("\0") if "=" in item)
    logger.debug("OpenFOAM environment from %s", bashrc)
    return env


def solver_available() -> bool:
    """True when ``./Allwmake`` has built the solver (False without a project checkout)."""
    try:
        path = foam_environment()["PATH"]
    except SetupError:
        return False
    return shutil.which(SOLVER, path=path) is not None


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
