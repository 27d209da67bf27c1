"""Where a case's ``Allrun`` runs: the seam between the runner and the machine.

:func:`pyanalysis.foam.runner.run_case` hands a case's command line to an
:class:`Executor`, which starts it and returns an :class:`Execution` to wait
on or cancel.  :class:`LocalExecutor` runs it as a process of this machine in
a session of its own, so that cancelling it stops exactly the processes it
started (mpirun and its ranks included);
:class:`pyanalysis.foam.slurm.SlurmExecutor` submits it as a batch job and
polls the queue.

A run that a killed driver left behind is either adopted (a batch job goes
on in the queue, and the next driver waits for it) or stopped, after which
the runner continues the case from its last whole write.
"""

from __future__ import annotations

import logging
import os
import signal
import subprocess
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Protocol

from pyanalysis import jsonout
from pyanalysis.errors import ParameterError, WriteFailed
from pyanalysis.foam.environment import environ_with_foam

__all__ = ["Execution", "Executor", "LocalExecutor", "PID_FILE"]

logger = logging.getLogger(__name__)

#: The process id of a case's running Allrun, in the case folder.
PID_FILE = ".allrun.pid"




class Execution(Protocol):
    """One started Allrun."""

    def wait(self, seconds: float) -> int | None:
        """Wait up to ``seconds`` for the end; its exit status, or None if still running.

        Raises
        ------
        ExecutionFailed
            If it ended without an exit status of Allrun's.
        """
        ...

    def cancel(self) -> None:
        """Stop it and everything it started; return when they have ended."""
        ...

    @property
    def span(self) -> tuple[float, float] | None:
        """When Allrun began and ended (seconds since the epoch), once known."""
        ...

    def cpu_seconds(self) -> float | None:
        """CPU time that Allrun and its children have used so far, where it can be seen here."""
        ...


class Executor(Protocol):
    """Starts Allruns, and finds those that a killed driver left behind."""

    #: Whether runs wait in a queue of the executor's own (a batch system), so
    #: that a campaign hands it all its cases at once.
    queued: bool

    def check(self, processes: int) -> None:
        """Refuse, before anything is written, runs of ``processes`` MPI ranks that cannot start.

        Raises
        ------
        ParameterError
        """
        ...

    def check_workers(self, workers: int) -> None:
        """Refuse, before anything is written, ``workers`` runs at once that would only share cores.

        Raises
        ------
        ParameterError
        """
        ...

    def start(self, case: Path, argv: Sequence[str], stderr: Path,
              processes: int) -> Execution:
        """Start ``argv`` (on ``processes`` ranks) in the folder ``case``, its standard error to ``stderr``.

        Raises
        ------
        ExecutionFailed
            If it could not be started.
        """
        ...

    def adopt(self, case: Path) -> Execution | None:
        """The run of ``case`` that a killed driver started and nobody saw end, if it can be followed."""
        ...

    def stop_leftover(self, case: Path) -> bool:
        """Stop a run of ``case`` that an earlier, killed driver started; whether there was one."""
        ...


def _stop_group(pid: int, timeout: float = 10.0) -> None:
    """Stop the process group that ``pid`` leads: SIGTERM, then SIGKILL."""
    for sig in (signal.SIGTERM, signal.SIGKILL):
        try:
            os.killpg(pid, sig)
        except ProcessLookupError:
            return
        deadline = time.monotonic() + timeout
        # Ended once only zombies are left: an unreaped Allrun (our own child,
        # reaped by the caller) kept killpg(pid, 0) true for the full 10 s
        while time.monotonic() < deadline and _group_alive(pid):
            time.sleep(0.05)
        if not _group_alive(pid):
            return


def _group_alive(group: int) -> bool:
    """Whether a process of the group runs (is not a zombie)."""
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except (OSError, IndexError):
            continue  # ended while being read
        if int(fields[2]) == group and fields[0] != "Z":
            return True
    return False


class _LocalExecution:
    def __init__(self, process: subprocess.Popen[bytes], case: Path, started: float) -> None:
        self.process, self.case, self.started = process, case, started
        self.span: tuple[float, float] | None = None

    def wait(self, seconds: float) -> int | None:
        try:
            code = self.process.wait(timeout=seconds)
        except subprocess.TimeoutExpired:
            return None
        self.span = (self.started, time.time())
        (self.case / PID_FILE).unlink(missing_ok=True)
        return code

    def cancel(self) -> None:
        # The pid file stays: a stopped group is found dead by stop_leftover.
        _stop_group(self.process.pid)
        self.process.wait()
        # Gone once the solver's zombie, Allrun's child, is reaped by init too
        deadline = time.monotonic() + 5.0
        while time.monotonic() < deadline:
            try:
                os.killpg(self.process.pid, 0)
            except ProcessLookupError:
                break
            time.sleep(0.02)
        self.span = (self.started, time.time())

    def cpu_seconds(self) -> float | None:
        return _group_cpu_seconds(self.process.pid)


def _group_cpu_seconds(group: int) -> float:
    """CPU time of the live processes of a process group and of the children they reaped.

    Each live member counts its own user and system time and that of its
    reaped children (cutime, cstime): Allrun's shell holds blockMesh's once
    it has ended, the solver its own while it runs.
    """
    ticks = 0
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            # The command name in parentheses may hold spaces: split after it.
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except (OSError, IndexError):
            continue  # ended while being read
        if int(fields[2]) == group:  # pgrp
            ticks += sum(int(f) for f in fields[11:15])  # utime stime cutime cstime
    return ticks / os.sysconf("SC_CLK_TCK")


class LocalExecutor:
    """Allrun as a local process in its own session, with OpenFOAM's environment.

    Attributes
    ----------
    slots : int
        The cores that one case may use (its MPI ranks): those of this process.
    """

    queued = False

    def __init__(self) -> None:
        self.slots = len(os.sched_getaffinity(0))

    def check(self, processes: int) -> None:
        if processes > self.slots:
            raise ParameterError("processes", processes, f"at most {self.slots}",
                                 "the cores that one case may use here")

    def check_workers(self, workers: int) -> None:
        if workers > self.slots:
            raise ParameterError("workers", workers, f"at most {self.slots}",
                                 "the cores here, one a run; a batch queue "
                                 "(--executor slurm) takes more")

    def start(self, case: Path, argv: Sequence[str], stderr: Path,
              processes: int) -> _LocalExecution:
        started = time.time()
        with stderr.open("wb") as err:
            process = subprocess.Popen(list(argv), cwd=case, env=environ_with_foam(),
                                       stdout=subprocess.DEVNULL, stderr=err,
                                       start_new_session=True)
        try:
            jsonout.write_text(case / PID_FILE, f"{process.pid}\n")
        except WriteFailed:
            # A run that no record names would outlive a killed driver
            _stop_group(process.pid)
            process.wait()
            raise
        return _LocalExecution(process, case, started)

    def adopt(self, case: Path) -> None:
        # Not a child of this process, it cannot be waited for: stop_leftover stops it.
        return None

    def stop_leftover(self, case: Path) -> bool:
        pid_file = case / PID_FILE
        if not pid_file.is_file():
            return False
        try:
            pid = int(pid_file.read_text().split()[0])
        except (ValueError, IndexError, UnicodeDecodeError) as exc:
            # Garbage, or empty as a full disk leaves it: no run that it could name
            jsonout.set_aside(pid_file, f"not a process id: {exc}")
            return False
        # Still the Allrun started in this case (a reused pid has another cwd)?
        try:
            alive = Path(f"/proc/{pid}/cwd").resolve() == case.resolve()
        except OSError:
            alive = False
        if alive:
            logger.warning("%s: stopping the run left over from a killed driver (pid %d)",
                           case.name, pid)
            _stop_group(pid)
        pid_file.unlink()
        return alive
