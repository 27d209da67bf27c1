"""Run a case through its ``Allrun``: the one place that starts the solver.

:func:`run_case` checks the case's parameters, starts its Allrun through an
:class:`~pyanalysis.foam.executors.Executor` (a local process group by
default), reports the solver's progress, stops it at a timeout or when asked
to, and turns a failure into :class:`CaseFailed` with OpenFOAM's fatal
message (or the batch queue's word for why it stopped the job).  With
``resume`` it first follows a run that a killed driver left going, if the
executor can (a batch job), or else brings a case that was cut short back to
its last whole write, and Allrun continues from there (the template's
controlDict starts from the latest time).  A run that ends without its last
write (Allrun skips a step whose log exists) is a failure, not a result.

The case keeps the wall time of every start of its Allrun in
``.allrun.json`` (from its start to its end, a batch job's time in the queue
left out), so that a resumed case reports all of it.
"""

from __future__ import annotations

import json
import logging
import math
import subprocess
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from pyanalysis import jsonout
from pyanalysis.errors import CaseFailed, ExecutionFailed, Interrupted, check_integer, check_positive
from pyanalysis.foam.case import check_case_path, read_parameters
from pyanalysis.foam.environment import environ_with_foam, require_solver
from pyanalysis.foam.executors import Execution, Executor, LocalExecutor
from pyanalysis.foam.fields import drop_incomplete_write, list_times, time_value
from pyanalysis.foam.logs import (
    LOG_PREFIX,
    SOLVER_LOG,
    fatal_message,
    latest_solver_time,
    log_finished,
    set_aside,
    set_aside_unfinished_logs,
)

__all__ = [
    "FAILURE_KINDS",
    "Run",
    "allrun_command",
    "run_failure",
    "reached_last_write",
    "allrun_wall_time",
    "resume_case",
    "run_case",
    "clean_case",
]

logger = logging.getLogger(__name__)

#: How a run can fail: OpenFOAM's fatal error, Allrun's exit status without
#: one, no last write, the timeout, the batch queue refusing or stopping it.
FAILURE_KINDS = ("fatal error", "exit status", "incomplete", "timeout", "scheduler")

_STDERR = ".allrun.stderr"
_ATTEMPTS = ".allrun.json"
# Steps after the solver's, run again with it when its output was lost;
# decomposePar's stays, or Allrun would decompose the initial fields again.
_AFTER_SOLVER = (SOLVER_LOG, LOG_PREFIX + "reconstructPar")






@dataclass(frozen=True)
class Run:
    """A finished run.

    Attributes
    ----------
    run_dir : Path
        The folder that holds the results (the case, or its ``test`` folder).
    wall_s : float
        Wall time of the case's Allrun, summed over every start.
    """

    run_dir: Path
    wall_s: float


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
    logs = sorted(run_dir.glob(LOG_PREFIX + "*"), key=lambda p: p.stat().st_mtime)
    for log in reversed(logs):
        reason = fatal_message(log)
        if reason is not None:
            return CaseFailed(case, log, reason)
    if returncode != 0:
        message = (stderr.strip().splitlines() or [f"exit status {returncode}"])[-1]
        return CaseFailed(case, logs[-1] if logs else None, message, "exit status")
    return None


def _missing_last_write(run_dir: Path) -> str | None:
    """Why ``run_dir`` lacks its last write, or None if it has it."""
    params = read_parameters(run_dir)
    last = params.last_write_time
    written = [time_value(run_dir, t) for t in list_times(run_dir)]
    # A fixed time step lands within a step of the write time.
    if any(abs(t - last) <= params.max_step for t in written):
        return None
    latest = f"{written[-1]:.6g}" if written else "none"
    return f"the run's last write, t = {last:.6g}, is missing (latest: {latest})"


def reached_last_write(case: str | Path) -> bool:
    """Whether a case's solver finished and its last write is there."""
    case = Path(case)
    return log_finished(case / SOLVER_LOG) and _missing_last_write(case) is None


def _attempts(case: Path) -> list[list[Any]]:
    """The case's starts as [start, end] times, end None while it runs."""
    path = case / _ATTEMPTS
    if not path.is_file():
        return []
    try:
        attempts = json.loads(path.read_text())["attempts"]
        if not all(isinstance(a, list) and len(a) == 2 and isinstance(a[0], (int, float))
                   and isinstance(a[1], (int, float, type(None))) for a in attempts):
            raise TypeError("not a list of [start, end] times")
    except (ValueError, KeyError, TypeError, UnicodeDecodeError) as exc:
        # Only the wall time is lost; the run itself is in the case's files
        jsonout.set_aside(path, repr(exc))
        return []
    return list(attempts)


def allrun_wall_time(case: str | Path) -> float:
    """Wall time of a case's Allrun, summed over its starts that have ended."""
    return math.fsum(end - start for start, end in _attempts(Path(case)) if end is not None)


def _close_open_attempt(case: Path) -> None:
    """End the record of a start that a killed driver left open, at its last output."""
    attempts = _attempts(case)
    if attempts and attempts[-1][1] is None:
        last_output = max((f.stat().st_mtime for f in case.glob(LOG_PREFIX + "*")),
                          default=attempts[-1][0])
        attempts[-1][1] = max(attempts[-1][0], last_output)
        jsonout.write(case / _ATTEMPTS, {"attempts": attempts})


def resume_case(case: str | Path, executor: Executor | None = None) -> None:
    """Bring a case that was cut short back to its last whole write.

    Stops a run that a killed driver left going, removes a half-written
    latest time, and sets aside the logs of the steps that did not finish
    (and the solver's, if its output since the last whole write was lost),
    so that Allrun runs those steps again from the latest time.
    """
    case = Path(case)
    (executor or LocalExecutor()).stop_leftover(case)
    _close_open_attempt(case)
    solver_log = case / SOLVER_LOG
    if solver_log.is_file() and not log_finished(solver_log):
        drop_incomplete_write(case)
    set_aside_unfinished_logs(case)
    if log_finished(solver_log) and _missing_last_write(case) is not None:
        for name in _AFTER_SOLVER:
            if (case / name).is_file():
                set_aside(case / name)


def run_case(case: str | Path, processes: int = 1, test: bool = False, *,
             resume: bool = False, timeout: float | None = None,
             cpu_limit: float | None = None, executor: Executor | None = None,
             progress: Callable[[float], None] | None = None,
             stop: threading.Event | None = None, poll: float = 0.5) -> Run:
    """Run a case through its ``Allrun``.

    Parameters
    ----------
    case : path
        The case folder.
    processes : int
        MPI ranks; 1 runs serially.
    test : bool
        Pass ``-test``: a short, coarse run in ``case/test``.
    resume : bool
        First adopt the run that a killed driver left going, if the executor
        can follow it (:meth:`~pyanalysis.foam.executors.Executor.adopt`),
        else bring a case that was cut short back to its last whole write
        (:func:`resume_case`); without it, Allrun still skips the steps whose
        logs exist.
    timeout : float, optional
        Seconds after which the run is stopped and counts as failed.
    cpu_limit : float, optional
        CPU seconds of the run's processes after which it is stopped and
        counts as failed: a bound on the work done, which a busy machine
        does not bring closer (where the executor can see the CPU time: a
        local run, not a Slurm job).
    executor : Executor, optional
        Where the run goes; a :class:`~pyanalysis.foam.executors.LocalExecutor` by default.
    progress : callable, optional
        Called with the solver time reached, every ``poll`` seconds.
    stop : threading.Event, optional
        When set, the run is stopped and :class:`Interrupted` raised.
    poll : float
        Seconds between looks at the run.

    Returns
    -------
    Run

    Raises
    ------
    ParameterError
        Before anything runs, if the case's caseParameters are incomplete or
        out of range, if its path has white space, or if the executor
        cannot run ``processes`` ranks (more than the cores here; options
        that sbatch refuses).
    CaseFailed
        With the solver's fatal message, if a step fails; with the batch
        queue's reason (kind ``"scheduler"``) if it refused or stopped the job.
    Interrupted
        If ``stop`` was set.
    """
    require_solver()
    case = check_case_path(Path(case).resolve())
    read_parameters(case)
    executor = executor or LocalExecutor()
    processes = check_integer("processes", processes, 1)
    executor.check(processes)
    if timeout is not None:
        timeout = check_positive("timeout", timeout)
    if cpu_limit is not None:
        cpu_limit = check_positive("cpu_limit", cpu_limit)
    run_dir = case / "test" if test else case

    execution = executor.adopt(case) if resume else None
    attempts = _attempts(case)
    if execution is not None:
        logger.info("%s: following the run that an earlier driver started", case.name)
        # The killed driver's record of this start stays open until its end.
        if not attempts or attempts[-1][1] is not None:
            attempts.append([time.time(), None])
    else:
        if resume:
            resume_case(case, executor)
            attempts = _attempts(case)
        attempts.append([time.time(), None])
    jsonout.write(case / _ATTEMPTS, {"attempts": attempts})
    try:
        if execution is None:
            execution = executor.start(case, allrun_command(processes, test), case / _STDERR,
                                       processes)
        code = _follow(case, run_dir, execution, (timeout, cpu_limit), progress, stop, poll)
    except ExecutionFailed as exc:
        reached = latest_solver_time(run_dir / SOLVER_LOG)
        where = f", at solver time {reached:.6g}" if reached > 0 else ""
        log = run_dir / SOLVER_LOG
        raise CaseFailed(case, log if log.is_file() else None, exc.reason + where,
                         "scheduler") from None
    finally:
        span = execution.span if execution is not None else None
        attempts[-1] = list(span) if span is not None else [attempts[-1][0], time.time()]
        jsonout.write(case / _ATTEMPTS, {"attempts": attempts})
    failure = run_failure(case, run_dir, code, (case / _STDERR).read_text(errors="replace"))
    if failure is not None:
        raise failure
    missing = _missing_last_write(run_dir)
    if missing is not None:
        raise CaseFailed(case, run_dir / SOLVER_LOG, missing, "incomplete")
    wall = allrun_wall_time(case)
    logger.info("ran %s on %d process(es) in %.1f s", run_dir, processes, wall)
    return Run(run_dir, wall)


def _follow(case: Path, run_dir: Path, execution: Execution,
            limits: tuple[float | None, float | None],
            progress: Callable[[float], None] | None, stop: threading.Event | None,
            poll: float) -> int:
    """Allrun's exit status, once ``execution`` has ended; cancel it on ``stop`` or past
    ``limits`` (wall seconds, CPU seconds)."""
    try:
        return _wait(case, run_dir, execution, limits, progress, stop, poll)
    except (Interrupted, KeyboardInterrupt):
        # Asked to stop (``stop``, or a signal's handler in this thread): the run
        # is in a session of its own, which the terminal's Ctrl-C does not reach.
        execution.cancel()
        raise


def _wait(case: Path, run_dir: Path, execution: Execution,
          limits: tuple[float | None, float | None],
          progress: Callable[[float], None] | None, stop: threading.Event | None,
          poll: float) -> int:
    """:func:`_follow`'s loop: the exit status; Interrupted on ``stop``."""
    timeout, cpu_limit = limits
    started = time.monotonic()
    while (code := execution.wait(poll)) is None:
        if stop is not None and stop.is_set():
            raise Interrupted(str(case))
        if timeout is not None and time.monotonic() - started > timeout:
            execution.cancel()
            raise CaseFailed(case, None, f"stopped after {timeout:g} s without an end", "timeout")
        cpu = execution.cpu_seconds() if cpu_limit is not None else None
        if cpu is not None and cpu_limit is not None and cpu > cpu_limit:
            execution.cancel()
            raise CaseFailed(case, None, f"stopped after {cpu_limit:g} s of CPU without an end",
                             "timeout")
        if progress is not None:
            progress(latest_solver_time(run_dir / SOLVER_LOG))
    return code


def clean_case(case: str | Path) -> None:
    """Remove what a case's Allrun wrote, through its ``Allclean``."""
    subprocess.run(["./Allclean"], cwd=Path(case), env=environ_with_foam(),
                   check=True, capture_output=True)
