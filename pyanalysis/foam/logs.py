"""The ``log.<tool>`` files that a case's Allrun leaves, one per step.

What a log tells: whether its step finished (OpenFOAM's tools end a log with
``End``), the solver's progress and times, and a fatal error's message.  A
step that was cut short is set aside as ``log.<tool>.interrupted-<n>``, so
that Allrun, which skips a step whose log exists, runs it again.
"""

from __future__ import annotations

import logging
import math
import re
from pathlib import Path

from pyanalysis.foam.environment import SOLVER

__all__ = [
    "LOG_PREFIX",
    "SOLVER_LOG",
    "INTERRUPTED",
    "fatal_message",
    "log_finished",
    "latest_solver_time",
    "solver_times",
    "set_aside",
    "set_aside_unfinished_logs",
]

logger = logging.getLogger(__name__)

LOG_PREFIX = "log."
SOLVER_LOG = LOG_PREFIX + SOLVER
#: The infix of a log set aside, before its number.
INTERRUPTED = ".interrupted-"

_TIME_LINE = re.compile(rb"^Time = (\S+)", re.M)
_TIMES_LINE = re.compile(r"^ExecutionTime = (\S+) s\s+ClockTime = (\S+) s", re.M)


def _tail(log: Path, size: int) -> bytes:
    with log.open("rb") as f:
        f.seek(max(0, log.stat().st_size - size))
        return f.read()


def fatal_message(log: Path) -> str | None:
    """The text of the first 'FOAM FATAL' block of a log, on one line."""
    text = log.read_text(errors="replace")
    match = re.search(r"--> FOAM FATAL (?:IO )?ERROR:?\s*(.*?)(?:\n\s*From |\nFOAM (?:aborting|exiting))",
                      text, flags=re.S)
    if match is None:
        return None
    return " ".join(match.group(1).split())


def log_finished(log: Path) -> bool:
    """Whether a step's log ends as OpenFOAM's tools end a finished one, with ``End``."""
    return log.is_file() and b"\nEnd" in _tail(log, 200)


def latest_solver_time(log: Path) -> float:
    """The last ``Time = t`` of a solver log, 0 before the first step."""
    try:
        found = _TIME_LINE.findall(_tail(log, 20000))
    except FileNotFoundError:
        return 0.0
    return float(found[-1]) if found else 0.0


def solver_times(run_dir: Path) -> tuple[float, float]:
    """The solver's (ExecutionTime, ClockTime) in seconds, summed over every start.

    A resumed run leaves its earlier starts' logs set aside; each start's
    clock begins at 0.  NaN when no log records a step.
    """
    logs = [run_dir / SOLVER_LOG, *run_dir.glob(SOLVER_LOG + INTERRUPTED + "*")]
    found = [times[-1] for log in logs if log.is_file()
             if (times := _TIMES_LINE.findall(log.read_text(errors="replace")))]
    if not found:
        return math.nan, math.nan
    return sum(float(cpu) for cpu, _ in found), sum(float(clock) for _, clock in found)


def set_aside(log: Path) -> None:
    """Rename a log to ``<log>.interrupted-<n>``, so that Allrun runs its step again."""
    n = 1 + len(list(log.parent.glob(log.name + INTERRUPTED + "*")))
    log.rename(log.with_name(f"{log.name}{INTERRUPTED}{n}"))
    logger.info("%s: %s set aside; the step runs again", log.parent.name, log.name)


def set_aside_unfinished_logs(case: Path) -> None:
    """Set aside the logs of steps cut short."""
    for log in case.glob(LOG_PREFIX + "*"):
        if INTERRUPTED not in log.name and not log_finished(log):
            set_aside(log)
