"""Where a case's ``Allrun`` runs: the seam between the runner and the machine.

:func:`pyanalysis.foam.runner.run_case` hands a case's command line to an
:class:`Executor`, which starts it and returns an :class:`Execution` to wait
on or cancel.  :class:`LocalExecutor` runs it as a process of this machine in
a session of its own, so that cancelling it stops exactly the processes it
started (mpirun and its ranks included); a batch-queue executor would submit
a job instead and poll the queue.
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

from pyanalysis.foam.environment import environ_with_foam

__all__ = ["Execution", "Executor", "LocalExecutor", "PID_FILE"]

logger = logging.getLogger(__name__)

#: The process id of a case's running Allrun, in the case folder.
PID_FILE = ".allrun.pid"


class Execution(Protocol):
    """One started Allrun."""

    def wait(self, seconds: float) -> int | None:
        """Wait up to ``seconds`` for the end; its exit status, or None if still running."""
        ...

    def cancel(self) -> None:
        """Stop it and everything it started; return when they have ended."""
        ...


class Executor(Protocol):
    """Starts Allruns, and finds those that a killed driver left running."""

    #: Cores that one case may use at once (its MPI ranks).
    slots: int

    def start(self, case: Path, argv: Sequence[str], stderr: Path) -> Execution:
        """Start ``argv`` in the folder ``case``, its standard error to ``stderr``."""
        ...

    def stop_leftover(self, case: Path) -> None:
        """Stop a run of ``case`` that an earlier, killed driver started."""
        ...


def _stop_group(pid: int, timeout: float = 10.0) -> None:
    """Stop the process group that ``pid`` leads: SIGTERM, then SIGKILL."""
    for sig in (signal.SIGTERM, signal.SIGKILL):
        try:
            os.killpg(pid, sig)
        except ProcessLookupError:
            return
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            try:
                os.killpg(pid, 0)
            except ProcessLookupError:
                return
            time.sleep(0.1)


class _LocalExecution:
    def __init__(self, process: subprocess.Popen[bytes], case: Path) -> None:
        self.process, self.case = process, case

    def wait(self, seconds: float) -> int | None:
        try:
            code = self.process.wait(timeout=seconds)
        except subprocess.TimeoutExpired:
            return None
        (self.case / PID_FILE).unlink(missing_ok=True)
        return code

    def cancel(self) -> None:
        # The pid file stays: a stopped group is found dead by stop_leftover.
        _stop_group(self.process.pid)
        self.process.wait()


class LocalExecutor:
    """Allrun as a local process in its own session, with OpenFOAM's environment."""

    def __init__(self) -> None:
        self.slots = len(os.sched_getaffinity(0))

    def start(self, case: Path, argv: Sequence[str], stderr: Path) -> _LocalExecution:
        with stderr.open("wb") as err:
            process = subprocess.Popen(list(argv), cwd=case, env=environ_with_foam(),
                                       stdout=subprocess.DEVNULL, stderr=err,
                                       start_new_session=True)
        (case / PID_FILE).write_text(f"{process.pid}\n")
        return _LocalExecution(process, case)

    def stop_leftover(self, case: Path) -> None:
        pid_file = case / PID_FILE
        if not pid_file.is_file():
            return
        pid = int(pid_file.read_text().split()[0])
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
