"""Make a vibrated-bed case from the template, and run it.

A case is a copy of ``cases/template`` whose ``caseParameters`` holds the
scene; every other dictionary includes that file.  Parameters are set through
PyFoam's dictionary parser, after checking each against the range in which the
model and the mesh are defined, so a bad value fails before anything is
written.  A case runs through its own ``Allrun`` (the contract for running
it), which leaves a ``log.<tool>`` for every step.
"""

from __future__ import annotations

import logging
import re
import shutil
import subprocess
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

from PyFoam.Basics.DataStructures import BoolProxy
from PyFoam.RunDictionary.ParsedParameterFile import ParsedParameterFile

from pyanalysis.errors import (
    ParameterError,
    check_choice,
    check_finite,
    check_in_range,
    check_integer,
    check_positive,
)
from pyanalysis.foam.environment import TEMPLATE_DIR, environ_with_foam, require_solver

__all__ = [
    "SIDE_WALLS",
    "BOXES",
    "CONVECTION_SCHEMES",
    "FACE_DENSITY_SCHEMES",
    "FORMULATIONS",
    "TIME_SCHEMES",
    "CaseFailed",
    "fatal_message",
    "check_parameters",
    "read_parameters",
    "make_case",
    "allrun_command",
    "run_failure",
    "run_case",
]

logger = logging.getLogger(__name__)

SIDE_WALLS = ("noSlip", "slip", "cyclic")
BOXES = ("twoD", "threeD")
#: Schemes for div(phi,U) and for the transonic face density div(phid,p):
#: the files of the template's system/convection and system/faceDensity.
CONVECTION_SCHEMES = ("upwind", "linearUpwind", "linear")
FACE_DENSITY_SCHEMES = ("limitedLinear", "upwind", "linear")
#: Pressure equations: the template's system/formulation files.
FORMULATIONS = ("transonic", "subsonic")
#: Time schemes (ddtSchemes default): the template's system/timeScheme files.
TIME_SCHEMES = ("Euler", "backward", "CrankNicolson")


def _nonnegative(name: str, value: Any) -> float:
    x = check_finite(name, value)
    if x < 0:
        raise ParameterError(name, value, f"0 <= {name} < inf")
    return x


def _switch(name: str, value: Any) -> bool:
    # PyFoam reads an OpenFOAM switch back as a BoolProxy.
    if isinstance(value, (bool, BoolProxy)):
        return bool(value)
    raise ParameterError(name, value, "true or false")


# The range of every entry of caseParameters; the template gives its meaning.
_CHECKS: dict[str, Callable[[str, Any], Any]] = {
    "Gamma": _nonnegative,
    "R": check_positive,
    "T": check_positive,
    "b": _nonnegative,
    "chi": _nonnegative,
    "rho0": check_positive,
    "plateContact": _switch,
    "L": check_positive,
    "H": check_positive,
    "nx": lambda name, value: check_integer(name, value, 1),
    "nz": lambda name, value: check_integer(name, value, 1),
    "sideWalls": lambda name, value: check_choice(name, value, SIDE_WALLS),
    "box": lambda name, value: check_choice(name, value, BOXES),
    "W": check_positive,
    "ny": lambda name, value: check_integer(name, value, 1),
    "periods": check_positive,
    "averageFrom": _nonnegative,
    "writeEvery": check_positive,
    "samplesPerPeriod": check_positive,
    "maxCo": check_positive,
    "maxAcousticCo": check_positive,
    "convectionScheme": lambda name, value: check_choice(name, value, CONVECTION_SCHEMES),
    "faceDensityScheme": lambda name, value: check_choice(name, value, FACE_DENSITY_SCHEMES),
    "formulation": lambda name, value: check_choice(name, value, FORMULATIONS),
    "timeScheme": lambda name, value: check_choice(name, value, TIME_SCHEMES),
    "crankNicolsonCoeff": lambda name, value: check_in_range(name, value, 0.0, 1.0,
                                                             low_inclusive=True,
                                                             high_inclusive=True),
    "nOuterCorrectors": lambda name, value: check_integer(name, value, 1),
    "nCorrectors": lambda name, value: check_integer(name, value, 1),
    # No looser than the first corrector's relative tolerance
    "solverTolerance": lambda name, value: check_in_range(name, value, 0.0, 0.01,
                                                          high_inclusive=True),
    "g": check_positive,
    "omega": check_positive,
}


def check_parameters(params: Mapping[str, Any]) -> dict[str, Any]:
    """Check a complete or partial set of case parameters.

    Parameters
    ----------
    params : mapping
        Entries of ``caseParameters`` by name.

    Returns
    -------
    dict
        The parameters, each converted to its type.

    Raises
    ------
    ParameterError
        For an unknown name, a value out of its range, or a combination that
        the model does not allow (``b rho0 >= 1``, ``averageFrom >= periods``).
    """
    checked: dict[str, Any] = {}
    for name, value in params.items():
        if name not in _CHECKS:
            raise ParameterError(name, value, "one of " + ", ".join(_CHECKS),
                                 "not a case parameter")
        checked[name] = _CHECKS[name](name, value)

    b, rho0 = checked.get("b"), checked.get("rho0")
    if b is not None and rho0 is not None and b * rho0 >= 1:
        raise ParameterError("b", b, f"b < 1/rho0 = {1 / rho0:.6g}",
                             "the pressure T rho/(1 - b rho) diverges at b rho = 1")
    periods, start = checked.get("periods"), checked.get("averageFrom")
    if periods is not None and start is not None and start >= periods:
        raise ParameterError("averageFrom", start, f"0 <= averageFrom < periods = {periods}")
    return checked


def _parameter_file(case: Path) -> ParsedParameterFile:
    return ParsedParameterFile(str(case / "caseParameters"), noHeader=True, preserveComments=False)


def read_parameters(case: str | Path) -> dict[str, Any]:
    """The entries of a case's ``caseParameters``, as Python values."""
    content = _parameter_file(Path(case)).content
    return {name: content[name] for name in content}


def make_case(dest: str | Path, template: str | Path = TEMPLATE_DIR,
              **params: Any) -> Path:
    """Copy the template to ``dest`` and set the given parameters.

    Parameters
    ----------
    dest : path
        The new case folder; it must not exist yet.
    template : path
        The case to copy, ``cases/template`` by default.
    **params
        Entries of ``caseParameters`` to change, e.g. ``Gamma=0.9, nx=32``.

    Returns
    -------
    Path
        The case folder.

    Raises
    ------
    ParameterError
        Before anything is written, if a parameter or their combination is out
        of range (the template's values fill in what is not given).
    FileExistsError
        If ``dest`` exists.
    """
    dest, template = Path(dest), Path(template)
    merged = read_parameters(template) | dict(params)
    check_parameters(merged)
    if dest.exists():
        raise FileExistsError(f"case {dest} exists already")

    shutil.copytree(template, dest, ignore=shutil.ignore_patterns(
        "test", "log.*", "postProcessing", "processor*", "polyMesh", "[1-9]*", "0"))
    parameters = _parameter_file(dest)
    for name, value in params.items():
        parameters[name] = value
    parameters.writeFile()
    # PyFoam rewrites the file without its comments: point to where they are.
    text = (dest / "caseParameters").read_text()
    text = re.sub(r"^// File generated by PyFoam.*$",
                  f"// Made by pyanalysis from {template}: its caseParameters\n"
                  "// explains every entry.", text, count=1, flags=re.M)
    (dest / "caseParameters").write_text(text)
    logger.info("made case %s (%s)", dest, ", ".join(f"{k}={v}" for k, v in params.items()))
    return dest


class CaseFailed(RuntimeError):
    """A step of a case's Allrun failed; ``reason`` is OpenFOAM's fatal message.

    Attributes
    ----------
    case : Path
        The case folder.
    log : Path or None
        The log of the failed step.
    reason : str
        The fatal error as OpenFOAM printed it, or Allrun's message.
    """

    def __init__(self, case: Path, log: Path | None, reason: str) -> None:
        self.case, self.log, self.reason = case, log, reason
        where = f" (see {log})" if log else ""
        super().__init__(f"case {case} failed{where}: {reason}")


def fatal_message(log: Path) -> str | None:
    """The text of the first 'FOAM FATAL' block of a log, on one line."""
    text = log.read_text(errors="replace")
    match = re.search(r"--> FOAM FATAL (?:IO )?ERROR:?\s*(.*?)(?:\n\s*From |\nFOAM (?:aborting|exiting))",
                      text, flags=re.S)
    if match is None:
        return None
    return " ".join(match.group(1).split())


def allrun_command(processes: int = 1, test: bool = False) -> list[str]:
    """The command line that runs a case through its ``Allrun``, from the case folder."""
    processes = check_integer("processes", processes, 1)
    return ["./Allrun", "-np", str(processes)] + (["-test"] if test else [])


def run_failure(case: Path, run_dir: Path, returncode: int, stderr: str) -> CaseFailed | None:
    """What went wrong in an ``Allrun`` that has ended, or None if nothing did.

    Parameters
    ----------
    case : Path
        The case folder.
    run_dir : Path
        The folder whose ``log.*`` files the run wrote (``case`` or ``case/test``).
    returncode : int
        Allrun's exit status.
    stderr : str
        Allrun's standard error, whose last line is its message.

    Returns
    -------
    CaseFailed or None
        The first OpenFOAM fatal error found in the logs (newest log first),
        else Allrun's message when its status is not 0.
    """
    logs = sorted(run_dir.glob("log.*"), key=lambda p: p.stat().st_mtime)
    for log in reversed(logs):
        reason = fatal_message(log)
        if reason is not None:
            return CaseFailed(case, log, reason)
    if returncode != 0:
        message = (stderr.strip().splitlines() or [f"exit status {returncode}"])[-1]
        return CaseFailed(case, logs[-1] if logs else None, message)
    return None


def run_case(case: str | Path, processes: int = 1, test: bool = False) -> Path:
    """Run a case through its ``Allrun``.

    Parameters
    ----------
    case : path
        The case folder.
    processes : int
        MPI ranks; 1 runs serially.
    test : bool
        Pass ``-test``: a short, coarse run in ``case/test``.

    Returns
    -------
    Path
        The folder that holds the results (``case`` or ``case/test``).

    Raises
    ------
    CaseFailed
        With the solver's fatal message, if a step fails.
    """
    require_solver()
    case = Path(case).resolve()
    result = subprocess.run(allrun_command(processes, test), cwd=case, env=environ_with_foam(),
                            capture_output=True, text=True)
    run_dir = case / "test" if test else case
    failure = run_failure(case, run_dir, result.returncode, result.stderr)
    if failure is not None:
        raise failure
    logger.info("ran %s on %d process(es)", run_dir, processes)
    return run_dir
