"""Cases as Slurm batch jobs: :class:`SlurmExecutor`, the runner's executor for a cluster.

Each case is one job, submitted with ``sbatch`` from a script in its folder
that sources the project's ``etc/bashrc`` and runs its ``Allrun`` on
``--ntasks`` ranks (MPI started by ``mpirun`` inside the allocation, or by
``srun`` where the site wants that); Slurm's own commands do the rest
(``squeue``, ``sacct``, ``scancel``).  A case folder holds:

- ``.allrun.sbatch``: the job script (``sbatch .allrun.sbatch`` in the
  folder submits it again by hand);
- ``.allrun.job``: the id of its job, from submission until someone has seen
  the job end: a driver that was killed leaves it, and the next one adopts
  the job (queued, running or ended) instead of submitting another;
- ``.allrun.status``: written by the job when Allrun has ended: the job id,
  Allrun's exit status, and when Allrun began and ended.

How a job's end is known: its status file (Allrun ended by itself), else
Slurm's state, from one ``squeue`` of all of this user's jobs every ``poll``
seconds, or from ``sacct`` for a job that ``squeue`` no longer lists.  Without
accounting there is no ``sacct``, and ``squeue`` lists an ended job for the
site's ``MinJobAge`` only (300 s by default): a driver that polls sees every
end, but one that was killed and is rerun later finds a job id that Slurm has
forgotten.  It then goes by the case: a job that wrote its status file is
adopted and ends with Allrun's exit status from it; one that did not (Slurm
ended it) is dropped with a warning, and the case continues from its last
whole write (tests/foam/test_slurm_min_job_age.py).  A job
that Slurm ended (:data:`STOPPED`: its time limit, its memory, a cancel, a
failed node) raises :class:`~pyanalysis.errors.ExecutionFailed` with
Slurm's state.  A job is never requeued (``--no-requeue``): a case cut short
continues from its last whole write when the campaign runs again.

Every path of the campaign and of this project must be the same on the
compute nodes (a shared file system).
"""

from __future__ import annotations

import logging
import math
import os
import pwd
import shlex
import shutil
import subprocess
import threading
import time
import tomllib
from collections.abc import Sequence
from dataclasses import dataclass, field, fields
from datetime import datetime
from pathlib import Path
from typing import Any

from pyanalysis.errors import ExecutionFailed, ParameterError, check_choice, check_positive
from pyanalysis.foam.environment import PROJECT_DIR

__all__ = [
    "JOB_SCRIPT",
    "JOB_FILE",
    "STATUS_FILE",
    "SITE_FILE",
    "LAUNCHERS",
    "STOPPED",
    "SlurmSettings",
    "site_settings",
    "JobState",
    "parse_squeue",
    "parse_sacct",
    "job_script",
    "SlurmExecutor",
]

logger = logging.getLogger(__name__)

JOB_SCRIPT = ".allrun.sbatch"
JOB_FILE = ".allrun.job"
# Words of sbatch's refusals that mean no working Slurm here, not bad options
# ("Requested node configuration is not available" is the options' fault)
_NOT_CONFIGURED = ("slurm.conf", "unable to contact slurm controller", "munge",
                   "authentication")
STATUS_FILE = ".allrun.status"
#: The site's settings, read when present and no other file is named.
SITE_FILE = PROJECT_DIR / "etc" / "slurm.toml"
#: What starts a case's MPI ranks inside its job.
LAUNCHERS = ("mpirun", "srun")
#: Slurm's states of a job whose script ended by itself: Allrun's exit status tells the rest.
SELF_ENDED = ("COMPLETED", "FAILED")
#: Slurm's states of a job that Slurm ended: the case's failure.
STOPPED = ("CANCELLED", "TIMEOUT", "OUT_OF_MEMORY", "NODE_FAIL", "PREEMPTED", "BOOT_FAIL",
           "DEADLINE", "REVOKED")
_ENDED = SELF_ENDED + STOPPED
_COMMANDS = ("sbatch", "squeue", "scancel")
# sbatch options that the executor sets itself, with what sets them instead.
_OWN_OPTIONS = {
    "--ntasks": "--np", "-n": "--np", "--partition": "partition", "-p": "partition",
    "--time": "time", "-t": "time", "--chdir": "the case folder", "-D": "the case folder",
    "--output": "the executor", "-o": "the executor", "--error": "the executor",
    "-e": "the executor", "--job-name": "the executor", "-J": "the executor",
    "--array": "one job per case", "-a": "one job per case", "--wrap": "the job script",
    "--parsable": "the executor",
    "--requeue": "a rerun of the campaign, which resumes the case from its last whole write",
}
# Seconds between looks at a job's status file while waiting.
_NAP = 0.25
# Seconds that a job may be missing from Slurm's lists before it counts as gone
# (a shared file system may show its status file late).
_GRACE = 60.0
# Seconds to wait for a cancelled job to end (Slurm's KillWait is 30 s by default).
_CANCEL_WAIT = 120.0
_SUBMIT_TRIES = 3
_SQUEUE_FIELDS = "JobID:|,State:|,exit_code:|,StartTime:|,EndTime:|,WorkDir:|"


@dataclass(frozen=True)
class SlurmSettings:
    """How this site's jobs are submitted and followed.

    Attributes
    ----------
    partition : str or None
        ``sbatch --partition``; the cluster's default partition if None.
    time : str or None
        ``sbatch --time`` of each case's job, in Slurm's formats (``"90"``
        minutes, ``"2:00:00"``, ``"1-00:00:00"``); the partition's default if None.
    sbatch_args : tuple of str
        Further sbatch options, one per item (``"--account=granular"``,
        ``"--mem-per-cpu=2G"``); not those that the executor sets.
    mpi_launcher : str
        What starts a case's ranks in its job: ``"mpirun"`` (Open MPI takes
        the hosts from the allocation) or ``"srun"``.
    srun_args : tuple of str
        srun's options as the launcher (its MPI plugin).
    poll : float
        Seconds between looks at the queue (one ``squeue`` for all of this
        user's jobs).
    """

    partition: str | None = None
    time: str | None = None
    sbatch_args: tuple[str, ...] = ()
    mpi_launcher: str = "mpirun"
    srun_args: tuple[str, ...] = ("--mpi=pmix",)
    poll: float = 2.0

    def __post_init__(self) -> None:
        check_choice("mpi_launcher", self.mpi_launcher, LAUNCHERS)
        check_positive("poll", self.poll)
        for name in ("partition", "time"):
            value = getattr(self, name)
            if value is not None and (not isinstance(value, str) or not value.strip()
                                      or any(c.isspace() for c in value)):
                raise ParameterError(name, value, "one word, as sbatch takes it")
        for name in ("partition", "time", "sbatch_args", "srun_args"):
            value = getattr(self, name)
            for text in (value,) if isinstance(value, str) else value or ():
                if isinstance(text, str) and any(ord(c) < 32 or ord(c) == 127 for c in text):
                    # A newline would add a line to the job script: an #SBATCH the checks forbid
                    raise ParameterError(name, text, "text without control characters",
                                         "each option is one line of the job script")
        for arg in self.sbatch_args:
            if not isinstance(arg, str) or not arg.startswith("-"):
                raise ParameterError("sbatch_args", arg, "sbatch options, e.g. --account=NAME")
            option = arg.split("=", 1)[0].split()[0]
            short = arg[:2] if not arg.startswith("--") else option
            for name in (option, short):
                if name in _OWN_OPTIONS:
                    raise ParameterError("sbatch_args", arg, f"an option other than {name}",
                                         f"{_OWN_OPTIONS[name]} sets it")

    def sbatch_options(self) -> list[str]:
        """The site's sbatch options: partition, time limit, the rest."""
        return ([f"--partition={self.partition}"] if self.partition else []) + (
            [f"--time={self.time}"] if self.time else []) + list(self.sbatch_args)


def site_settings(path: str | Path | None = None, *, partition: str | None = None,
                  time: str | None = None, sbatch_args: Sequence[str] = (),
                  mpi_launcher: str | None = None) -> SlurmSettings:
    """A site file's settings with the command line's on top.

    Parameters
    ----------
    path : path, optional
        A TOML file whose keys are :class:`SlurmSettings`' attributes;
        :data:`SITE_FILE` if it exists when None.
    partition, time, mpi_launcher : str, optional
        Replace the file's.
    sbatch_args : sequence of str
        Added to the file's.

    Raises
    ------
    ParameterError
        For a file that is missing or not TOML, a key that is not a setting,
        or a value of the wrong kind.
    """
    values: dict[str, Any] = {}
    if path is not None or SITE_FILE.is_file():
        source = Path(path) if path is not None else SITE_FILE
        try:
            values = tomllib.loads(source.read_text())
        except OSError as exc:
            raise ParameterError("site file", str(source), "a readable file", str(exc)) from None
        except tomllib.TOMLDecodeError as exc:
            raise ParameterError("site file", str(source), "a TOML file", str(exc)) from None
        known = {f.name for f in fields(SlurmSettings)}
        for key, value in values.items():
            if key not in known:
                raise ParameterError(f"{source}: {key}", value, "one of " + ", ".join(sorted(known)))
        for key in ("sbatch_args", "srun_args"):
            if key in values:
                if not isinstance(values[key], list):
                    raise ParameterError(f"{source}: {key}", values[key], "a list of strings")
                values[key] = tuple(values[key])
    given = {"partition": partition, "time": time, "mpi_launcher": mpi_launcher}
    values |= {k: v for k, v in given.items() if v is not None}
    values["sbatch_args"] = tuple(values.get("sbatch_args", ())) + tuple(sbatch_args)
    return SlurmSettings(**values)


@dataclass(frozen=True)
class JobState:
    """One job as Slurm lists it.

    Attributes
    ----------
    job_id, state : str
        Its id, and Slurm's state in capitals (``"RUNNING"``, ``"TIMEOUT"``).
    exit_code : int or None
        Its script's exit status (128 + the signal for a signal), once ended.
    start, end : float or None
        When it started and ended (seconds since the epoch), where known.
    workdir : str
        Its working folder: the case's.
    """

    job_id: str
    state: str
    exit_code: int | None
    start: float | None
    end: float | None
    workdir: str

    @property
    def span(self) -> tuple[float, float] | None:
        """``(start, end)`` when both are known."""
        return (self.start, self.end) if self.start is not None and self.end is not None else None


def _when(text: str) -> float | None:
    """A time that Slurm prints (local time, ``2026-12-15T07:01:27``), or None for ``N/A``."""
    try:
        return datetime.fromisoformat(text.strip()).timestamp()
    except ValueError:
        return None


def parse_squeue(text: str) -> dict[str, JobState]:
    """Jobs by id from ``squeue --noheader -O`` with the fields of this module (``|`` after each)."""
    jobs = {}
    for line in text.splitlines():
        parts = line.rstrip("|").split("|", 5)
        if len(parts) != 6:
            continue
        job_id, state, raw, start, end, workdir = parts
        # squeue gives the wait status: exit status << 8, or the signal
        status = int(raw) if raw.strip().isdigit() else None
        if status is not None:
            status = 128 + (status & 0x7F) if status & 0x7F else status >> 8
        jobs[job_id] = JobState(job_id, state.split()[0] if state.strip() else "UNKNOWN",
                                status, _when(start), _when(end), workdir)
    return jobs


def parse_sacct(text: str) -> dict[str, JobState]:
    """Jobs by id from ``sacct -n -P -X -o JobID,State,ExitCode,Start,End,WorkDir``."""
    jobs = {}
    for line in text.splitlines():
        parts = line.split("|", 5)
        if len(parts) != 6 or not parts[1].strip():
            continue
        job_id, state, code, start, end, workdir = parts
        status, _, signal = code.partition(":")
        exit_code = None
        if status.isdigit():
            exit_code = 128 + int(signal) if signal.isdigit() and int(signal) else int(status)
        # sacct writes "CANCELLED by 1000"
        jobs[job_id] = JobState(job_id, state.split()[0], exit_code, _when(start), _when(end),
                                workdir)
    return jobs


def _run(argv: Sequence[str], stdin: str | None = None,
         timeout: float = 60.0) -> subprocess.CompletedProcess[str]:
    """A Slurm command; a hung one counts as failed."""
    try:
        return subprocess.run(list(argv), input=stdin, capture_output=True, text=True,
                              timeout=timeout)
    except subprocess.TimeoutExpired:
        return subprocess.CompletedProcess(list(argv), 1, "", f"{argv[0]}: no answer in {timeout:g} s")
    except FileNotFoundError:
        return subprocess.CompletedProcess(list(argv), 127, "", f"{argv[0]}: not found")


def _message(result: subprocess.CompletedProcess[str]) -> str:
    lines = [line.strip() for line in result.stderr.splitlines() if line.strip()]
    return "; ".join(lines) or f"{result.args[0]} exited with status {result.returncode}"


def _header(options: Sequence[str]) -> str:
    return "#!/bin/bash\n" + "".join(f"#SBATCH {option}\n" for option in options)


def _job_options(processes: int, settings: SlurmSettings) -> list[str]:
    return [f"--ntasks={processes}", "--no-requeue", *settings.sbatch_options()]


def job_script(case: Path, argv: Sequence[str], stderr: Path, processes: int,
               settings: SlurmSettings) -> str:
    """The batch script that runs ``argv`` (a case's Allrun) in ``case`` as one job.

    The site's options come after the executor's, so that sbatch takes the
    site's where both set one.
    """
    options = [f"--job-name={case.parent.name}/{case.name}", f"--chdir={case}",
               "--output=/dev/null", f"--error={stderr}", *_job_options(processes, settings)]
    launcher = ""
    if settings.mpi_launcher == "srun":
        # Allrun starts the solver's ranks with this instead of mpirun
        launcher = f"export VB_MPI_LAUNCHER={shlex.quote(shlex.join(['srun', *settings.srun_args]))}\n"
    return _header(options) + f"""\
# One case of a pyanalysis campaign (pyanalysis.foam.slurm): its Allrun in the
# project's environment; {STATUS_FILE} records the job, Allrun's exit status and
# when Allrun began and ended.
started=$(date +%s.%N)
. {shlex.quote(str(PROJECT_DIR / "etc" / "bashrc"))} || exit 1
{launcher}{shlex.join(argv)}
status=$?
echo "$SLURM_JOB_ID $status $started $(date +%s.%N)" > {STATUS_FILE}.part \\
    && mv {STATUS_FILE}.part {STATUS_FILE}
exit $status
"""


class _Queue:
    """This user's jobs as ``squeue`` lists them, asked at most once per ``poll`` seconds."""

    def __init__(self, poll: float) -> None:
        self.poll = poll
        self.user = pwd.getpwuid(os.getuid()).pw_name
        self._lock = threading.Lock()
        self._jobs: dict[str, JobState] = {}
        self._taken = -math.inf  # when the last listing that answered was asked for
        self._asked = -math.inf
        self._warned = -math.inf

    def jobs(self, refresh: bool = False) -> tuple[float, dict[str, JobState]]:
        """``(taken, jobs)``: the last listing that answered, and when it was asked for (monotonic).

        With ``refresh``, a listing asked for after this call: threads that
        ask at once (every case of a campaign starting) share one.
        """
        called = time.monotonic()
        with self._lock:
            now = time.monotonic()
            if (refresh and self._taken < called) or now - self._asked >= self.poll:
                self._asked = now
                result = _run(["squeue", f"--user={self.user}", "--states=all", "--noheader",
                               "-O", _SQUEUE_FIELDS])
                if result.returncode == 0:
                    self._taken, self._jobs = now, parse_squeue(result.stdout)
                elif now - self._warned > 60:
                    self._warned = now
                    logger.warning("squeue failed (%s); the jobs are taken as still running",
                                   _message(result))
            return self._taken, self._jobs


def _accounted(job_id: str) -> JobState | None:
    """The job as Slurm's accounting has it, or None (no accounting, or unknown)."""
    result = _run(["sacct", "-n", "-P", "-X", "-j", job_id, "-o",
                   "JobID,State,ExitCode,Start,End,WorkDir"])
    return parse_sacct(result.stdout).get(job_id) if result.returncode == 0 else None


def _read_id(path: Path) -> str | None:
    try:
        return path.read_text().split()[0]
    except (OSError, IndexError):
        return None


def _read_status(case: Path, job_id: str) -> tuple[int, float, float] | None:
    """Allrun's exit status, start and end, from the status file of job ``job_id``."""
    try:
        written_by, code, start, end = (case / STATUS_FILE).read_text().split()
        status = (int(code), float(start), float(end))
    except (OSError, ValueError):
        return None
    return status if written_by == job_id else None


@dataclass
class _SlurmJob:
    """One case's job, from its submission (or adoption) until its end is seen."""

    executor: SlurmExecutor
    case: Path
    job_id: str
    submitted: float  # monotonic; -inf for an adopted job
    span: tuple[float, float] | None = None
    _missing_since: float | None = field(default=None, repr=False)
    _sacct_asked: float = field(default=-math.inf, repr=False)

    def _accounted(self) -> JobState | None:
        """The job in Slurm's accounting, asked at most once per poll."""
        now = time.monotonic()
        if now - self._sacct_asked < self.executor.settings.poll:
            return None
        self._sacct_asked = now
        return _accounted(self.job_id)

    def _outcome(self) -> int | None:
        """Allrun's exit status once the job has ended, else None."""
        status = _read_status(self.case, self.job_id)
        if status is not None and status[0] == 0:
            self.span = status[1:]
            return 0
        taken, jobs = self.executor.queue.jobs()
        if taken == -math.inf or taken < self.submitted:
            return None  # no listing since the submission yet
        job = jobs.get(self.job_id) or self._accounted()
        if job is not None:
            self._missing_since = None
            if job.state not in _ENDED:
                return None
            self.span = job.span
            if job.state in STOPPED:
                raise ExecutionFailed(f"Slurm job {self.job_id} ended {job.state}")
        if status is not None:
            self.span = status[1:]
            return status[0]
        if job is not None:
            return job.exit_code if job.exit_code is not None else 1
        now = time.monotonic()
        if self._missing_since is None:
            self._missing_since = now
        if now - self._missing_since < _GRACE:
            return None
        raise ExecutionFailed(f"Slurm job {self.job_id} is gone: neither squeue nor sacct "
                              f"lists it (without accounting squeue forgets an ended job "
                              f"after MinJobAge), and it wrote no {STATUS_FILE}")

    def _seen(self) -> None:
        """Its end is seen: a later driver must not adopt it."""
        if _read_id(self.case / JOB_FILE) == self.job_id:
            (self.case / JOB_FILE).unlink(missing_ok=True)

    def wait(self, seconds: float) -> int | None:
        deadline = time.monotonic() + seconds
        try:
            while (code := self._outcome()) is None:
                left = deadline - time.monotonic()
                if left <= 0:
                    return None
                time.sleep(min(left, _NAP))
        except ExecutionFailed:
            self._seen()
            raise
        self._seen()
        return code

    def cpu_seconds(self) -> None:
        # The job's processes run under slurmd, out of this driver's sight.
        return None

    def cancel(self) -> None:
        result = _run(["scancel", self.job_id])
        if result.returncode != 0 and "already completing or completed" not in result.stderr \
                and "Invalid job id" not in result.stderr:
            # The job file stays, so that a rerun stops or adopts the job.
            logger.error("could not cancel Slurm job %s of %s: %s; cancel it with "
                         "'scancel %s'", self.job_id, self.case.name, _message(result),
                         self.job_id)
            return
        cancelled = time.monotonic()
        while time.monotonic() - cancelled < _CANCEL_WAIT:
            taken, jobs = self.executor.queue.jobs()
            job = jobs.get(self.job_id)
            if taken > cancelled and (job is None or job.state in _ENDED):
                self.span = job.span if job is not None else None
                self._seen()
                return
            time.sleep(_NAP)
        logger.error("Slurm job %s of %s has not ended %g s after scancel", self.job_id,
                     self.case.name, _CANCEL_WAIT)


class SlurmExecutor:
    """Each case as one Slurm batch job (:mod:`pyanalysis.foam.slurm`).

    Parameters
    ----------
    settings : SlurmSettings, optional
        The site's partition, time limit, sbatch options, MPI launcher, poll.
    """

    queued = True

    def __init__(self, settings: SlurmSettings | None = None) -> None:
        self.settings = settings or SlurmSettings()
        self.queue = _Queue(self.settings.poll)
        self._checked: set[int] = set()

    def check(self, processes: int) -> None:
        """Ask ``sbatch --test-only`` whether it takes this site's jobs of ``processes`` tasks.

        Raises
        ------
        ParameterError
            With sbatch's message, if it refuses them (e.g. no such
            partition, more tasks than the partition has cores), or if
            Slurm's commands are not on PATH.
        """
        if processes in self._checked:
            return
        for command in _COMMANDS:
            if shutil.which(command) is None:
                raise ParameterError("executor", "slurm", "a machine with Slurm's commands",
                                     f"{command} is not on PATH")
        options = _job_options(processes, self.settings)
        result = _run(["sbatch", "--test-only"], stdin=_header(options) + "true\n")
        if result.returncode != 0:
            message = _message(result)
            if any(word in message.lower() for word in _NOT_CONFIGURED):
                # Not the options' fault: no Slurm that works on this machine
                raise ExecutionFailed(f"Slurm does not work on this machine: {message}")
            raise ParameterError("sbatch options", " ".join(options),
                                 "options that sbatch accepts here", message)
        self._checked.add(processes)

    def check_workers(self, workers: int) -> None:
        """Any number: the jobs wait in the queue for their nodes."""

    def _alive_in(self, case: Path, refresh: bool = False) -> list[str]:
        """Ids of this user's queued or running jobs in folder ``case``, newest last."""
        _, jobs = self.queue.jobs(refresh)
        return sorted((j.job_id for j in jobs.values()
                       if j.workdir == str(case) and j.state not in _ENDED), key=int)

    def _submit(self, case: Path, script: Path) -> str:
        for attempt in range(_SUBMIT_TRIES):
            result = _run(["sbatch", "--parsable", str(script)])
            if result.returncode == 0 and result.stdout.strip():
                return result.stdout.strip().split(";")[0]
            # A submission that timed out may still have gone through.
            alive = self._alive_in(case, refresh=True)
            if alive:
                return alive[-1]
            if attempt + 1 < _SUBMIT_TRIES:
                logger.warning("%s: sbatch failed (%s); trying again", case.name, _message(result))
                time.sleep(2.0 ** attempt)
        raise ExecutionFailed(f"sbatch refused the job: {_message(result)}")

    def start(self, case: Path, argv: Sequence[str], stderr: Path,
              processes: int) -> _SlurmJob:
        script = case / JOB_SCRIPT
        script.write_text(job_script(case, argv, stderr, processes, self.settings))
        (case / STATUS_FILE).unlink(missing_ok=True)
        stderr.write_bytes(b"")
        job_id = self._submit(case, script)
        (case / JOB_FILE).write_text(f"{job_id}\n")
        logger.info("%s: Slurm job %s", case.name, job_id)
        return _SlurmJob(self, case, job_id, time.monotonic())

    def adopt(self, case: Path) -> _SlurmJob | None:
        """The job of ``case`` whose end no driver has seen: queued, running, or ended since.

        None if there is none, or if Slurm no longer knows how it ended and it
        wrote no status (the case then continues from its last whole write).
        """
        job_id = _read_id(case / JOB_FILE)
        if job_id is None:
            # Submitted by a driver that was killed before it wrote the id down
            alive = self._alive_in(case)
            if not alive:
                return None
            job_id = alive[-1]
            (case / JOB_FILE).write_text(f"{job_id}\n")
        else:
            taken, jobs = self.queue.jobs()
            known = (job_id in jobs or taken == -math.inf
                     or _read_status(case, job_id) is not None or _accounted(job_id) is not None)
            if not known:
                logger.warning("%s: Slurm no longer knows job %s; continuing the case",
                               case.name, job_id)
                return None
        logger.warning("%s: adopting Slurm job %s, which an earlier driver submitted",
                       case.name, job_id)
        return _SlurmJob(self, case, job_id, -math.inf)

    def stop_leftover(self, case: Path) -> bool:
        """Cancel this case's queued or running jobs (a killed driver's), and forget them."""
        alive = self._alive_in(case, refresh=True)
        for job_id in alive:
            logger.warning("%s: cancelling Slurm job %s, left by an earlier driver",
                           case.name, job_id)
            _SlurmJob(self, case, job_id, -math.inf).cancel()
        (case / JOB_FILE).unlink(missing_ok=True)
        return bool(alive)
