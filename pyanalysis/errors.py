"""The errors that pyanalysis raises on purpose, and the input checks shared by the package.

One hierarchy, exported at the top of the package::

    PyanalysisError                 exit status 1
    +-- ParameterError              2   a value outside the range where it is defined
    |   +-- StageFailed             2   a PDE grid too coarse for its state
    +-- CorruptData                 2   a file that does not hold what it should
    |   +-- TableError              2   a function object's table that is not one
    +-- FolderBusy                  2   a folder that another campaign holds
    +-- SetupError                  1   the project or its case template is not where it is looked for
    +-- RunFailed                   1   a run that could not be made or ended badly
    |   +-- FoamNotBuilt            1   the solver is not built
    |   +-- ExecutionFailed         1   a process or job that did not end with a status
    |   +-- CaseFailed              1   a step of a case's Allrun failed
    |   +-- WriteFailed             1   a file that could not be written (a full disk)
    +-- Interrupted               130   a run stopped on request

The command line prints any of them as one line on stderr and exits with the
class's :attr:`~PyanalysisError.exit_status`, never with a traceback.  Each
pickles with its arguments, so that an error raised in a worker process
reaches the driver as itself.

Every public function that takes a physical or numerical parameter checks it
through the ``check_*`` helpers here, so that a bad value always raises the
same :class:`ParameterError`, which names the parameter and the range it must
lie in.  A results table or caseParameters that a user names as input and
that cannot be read is a ParameterError too: the path is the value that is
wrong.
"""

from __future__ import annotations

import logging
import math
from numbers import Integral, Real
from pathlib import Path
from typing import Any, ClassVar, TypeVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "PyanalysisError",
    "ParameterError",
    "StageFailed",
    "CorruptData",
    "TableError",
    "FolderBusy",
    "SetupError",
    "RunFailed",
    "FoamNotBuilt",
    "ExecutionFailed",
    "CaseFailed",
    "WriteFailed",
    "Interrupted",
    "check_finite",
    "check_positive",
    "check_nonnegative",
    "check_integer",
    "check_in_range",
    "check_choice",
]

#: A word of a choice (a Literal's)
Word = TypeVar("Word", bound=str)

logger = logging.getLogger(__name__)


class PyanalysisError(Exception):
    """The base of every error that pyanalysis raises on purpose.

    Attributes
    ----------
    exit_status : int
        The command line's exit status for it.
    """

    exit_status: ClassVar[int] = 1

    def __reduce__(self) -> tuple[Any, ...]:
        # The arguments of the subclass's own __init__ (``self.args`` holds
        # only the message), so that a worker's error unpickles in the driver.
        return (type(self), getattr(self, "_init_args", self.args), self.__dict__)


class ParameterError(PyanalysisError, ValueError):
    """A parameter lies outside the range in which the model is defined.

    Parameters
    ----------
    name : str
        Name of the parameter as the user spells it (``"gamma"``, ``"R"``, ...).
    value : object
        The offending value.
    allowed : str
        Human-readable description of the allowed range, e.g. ``"R > 0"``.
    reason : str, optional
        Why the range is what it is, appended to the message.
    """

    exit_status = 2

    def __init__(self, name: str, value: Any, allowed: str, reason: str = "") -> None:
        self._init_args: tuple[Any, ...] = (name, value, allowed, reason)
        self.name = name
        self.value = value
        self.allowed = allowed
        self.reason = reason
        message = f"{name} = {value!r} is out of range; allowed: {allowed}"
        if reason:
            message += f" ({reason})"
        super().__init__(message)


class StageFailed(ParameterError):
    """A PDE step's stage equations did not converge: the grid is too coarse for the state."""

    def __init__(self, nz: int, steps: int, t: float, reason: str) -> None:
        super().__init__("grid", f"{nz} cells, {steps} steps a period",
                         "more steps a period or more cells (a larger fineness)",
                         f"{reason} at t = {t:.6g}")
        self._init_args = (nz, steps, t, reason)
        self.nz, self.steps = nz, steps


class CorruptData(PyanalysisError, ValueError):
    """A file that does not hold what it should: a field, a mesh or a table a run wrote."""

    exit_status = 2


class TableError(CorruptData):
    """A function-object table that is not a table of numbers (named, with its line)."""


class FolderBusy(PyanalysisError):
    """Another process holds the folder: its campaign is running there.

    Parameters
    ----------
    folder : str
        The folder, as given.
    holder : str
        Who holds it (a process id).
    name : str
        The parameter that names the folder (``out``, ``scene``).
    what : str
        What the holder runs there.
    """

    exit_status = 2

    def __init__(self, folder: str, holder: str, name: str = "out",
                 what: str = "a campaign") -> None:
        self._init_args = (folder, holder, name, what)
        self.folder, self.holder = folder, holder
        super().__init__(f"{name} = {folder!r} is in use by process {holder}, which is running "
                         f"{what} in it: wait for its end, or stop it")


class SetupError(PyanalysisError):
    """The project checkout or the case template is not where it is looked for.

    The message names the path that was tried and the environment variable
    that sets it (``VB_PROJECT_DIR``, ``VB_TEMPLATE_DIR``).
    """


class RunFailed(PyanalysisError, RuntimeError):
    """A run that could not be made, started or finished."""


class FoamNotBuilt(RunFailed):
    """The solver or the fetched OpenFOAM tree is missing: run ``./Allwmake``."""


class ExecutionFailed(RunFailed):
    """A run that was not started, or that ended without Allrun's exit status.

    A batch queue that refuses a job, or stops it (its time limit, its
    memory limit, a cancel, a failed node), raises this with the
    scheduler's word for it in ``reason``.
    """

    def __init__(self, reason: str) -> None:
        self.reason = reason
        super().__init__(reason)


class CaseFailed(RunFailed):
    """A step of a case's Allrun failed; ``reason`` says how, in one line.

    Attributes
    ----------
    case : Path
        The case folder.
    log : Path or None
        The log of the failed step.
    reason : str
        The fatal error as OpenFOAM printed it, Allrun's message, or what is
        missing.
    kind : str
        One of :data:`pyanalysis.foam.runner.FAILURE_KINDS`.
    """

    def __init__(self, case: Path, log: Path | None, reason: str,
                 kind: str = "fatal error") -> None:
        self._init_args = (case, log, reason, kind)
        self.case, self.log, self.reason, self.kind = case, log, reason, kind
        where = f" (see {log})" if log else ""
        super().__init__(f"case {case} failed{where}: {reason}")


class WriteFailed(RunFailed):
    """A file that could not be written: a full disk, a quota, a folder made read-only.

    Whatever was written before stays (files are replaced whole, never
    truncated); once there is space, running the command again continues.

    Parameters
    ----------
    path : str
        The file.
    reason : str
        What the system said (its strerror and errno).
    """

    def __init__(self, path: str, reason: str) -> None:
        self._init_args = (path, reason)
        self.path, self.reason = path, reason
        super().__init__(f"could not write {path}: {reason}; what was written before is kept, "
                         "free space (or make the folder writable) and run again to continue")

    @classmethod
    def from_os_error(cls, path: str | Path, exc: OSError) -> WriteFailed:
        """The error for ``exc``, raised while writing ``path``."""
        return cls(str(path), f"{exc.strerror or exc} (errno {exc.errno})")


class Interrupted(PyanalysisError):
    """A run was stopped on request (SIGINT, SIGTERM or a stop event); its processes are stopped too."""

    exit_status = 130


def _as_float(name: str, value: Any, allowed: str) -> float:
    # bool is an Integral; a flag passed as a number is always a mistake here.
    if isinstance(value, bool) or not isinstance(value, Real):
        raise ParameterError(name, value, allowed, "not a real number")
    return float(value)


def check_finite(name: str, value: Any) -> float:
    """Return ``value`` as a float after checking that it is a finite real number.

    Raises
    ------
    ParameterError
        If ``value`` is not a real number, or is NaN or infinite.
    """
    x = _as_float(name, value, "a finite real number")
    if not math.isfinite(x):
        raise ParameterError(name, value, "a finite real number")
    return x


def check_positive(name: str, value: Any) -> float:
    """Return ``value`` as a float after checking ``0 < value < inf``."""
    x = _as_float(name, value, f"0 < {name} < inf")
    if not (math.isfinite(x) and x > 0.0):
        raise ParameterError(name, value, f"0 < {name} < inf")
    return x


def check_nonnegative(name: str, value: ArrayLike) -> NDArray[np.float64]:
    """Return ``value`` as a float array after checking every entry is finite and >= 0.

    Used for wavenumber arrays; a scalar comes back as a 0-d array.
    """
    # Text that reads as a number ('0.2') is a mix-up of arguments, not a value
    if np.asarray(value).dtype.kind not in "iuf":
        raise ParameterError(name, value, f"real {name} >= 0", "not numeric")
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ParameterError(name, value, f"real {name} >= 0", "not numeric") from None
    bad = ~(np.isfinite(arr) & (arr >= 0.0))
    if np.any(bad):
        first = arr[bad].flat[0]
        raise ParameterError(name, float(first), f"0 <= {name} < inf")
    return arr


def check_integer(name: str, value: Any, minimum: int = 1) -> int:
    """Return ``value`` as an int after checking it is an integer ``>= minimum``.

    Floats are refused even when integral (``2.0``), since a mode number given
    as a float usually signals a mix-up of arguments.
    """
    allowed = f"integer {name} >= {minimum}"
    if isinstance(value, bool) or not isinstance(value, Integral):
        raise ParameterError(name, value, allowed, "not an integer")
    if int(value) < minimum:
        raise ParameterError(name, value, allowed)
    return int(value)


def check_in_range(
    name: str,
    value: Any,
    low: float,
    high: float,
    *,
    low_inclusive: bool = False,
    high_inclusive: bool = False,
    reason: str = "",
) -> float:
    """Return ``value`` as a float after checking that it lies between ``low`` and ``high``.

    Parameters
    ----------
    name, value
        Parameter name and value.
    low, high : float
        Bounds; either may be infinite.
    low_inclusive, high_inclusive : bool
        Whether the bounds themselves are allowed.
    reason : str
        Explanation attached to the error.
    """
    lo_sym = "<=" if low_inclusive else "<"
    hi_sym = "<=" if high_inclusive else "<"
    allowed = f"{low:.10g} {lo_sym} {name} {hi_sym} {high:.10g}"
    x = _as_float(name, value, allowed)
    ok_low = x >= low if low_inclusive else x > low
    ok_high = x <= high if high_inclusive else x < high
    if math.isnan(x) or not (ok_low and ok_high):
        raise ParameterError(name, value, allowed, reason)
    return x


def check_choice(name: str, value: Any, choices: tuple[Word, ...]) -> Word:
    """Return ``value`` as the one of ``choices`` it equals (typed as they are)."""
    if value not in choices:
        raise ParameterError(name, value, "one of " + ", ".join(choices))
    return choices[choices.index(value)]
