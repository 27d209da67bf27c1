"""A one-node Slurm cluster of this machine, for the tests and the benchmark.

:class:`OneNodeSlurm` writes a ``slurm.conf`` for this machine (its cores,
most of its memory) in a private folder, starts ``munged`` (with its own key
and socket), ``slurmctld`` and ``slurmd`` there as foreground processes, and
stops them, with any job left, when it is closed.  Nothing needs systemd,
cgroups or a resolvable host name: the processes are tracked by
``proctrack/linuxproc`` with ``task/none``, the node and the controller are
addressed as 127.0.0.1, and the ports are free ones of this machine.
Slurm's clients find the cluster through ``SLURM_CONF`` (:attr:`environ`).

Needs root (slurmd runs jobs as their users) and Debian's slurm-wlm and
munge, which ``./Allwmake`` installs; :func:`unavailable` says why not.
"""

from __future__ import annotations

import ctypes
import logging
import os
import shutil
import signal
import socket
import subprocess
import tempfile
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from types import TracebackType
from typing import Any

__all__ = ["PARTITION", "DAEMONS", "unavailable", "OneNodeSlurm", "cluster_for_this_process"]

logger = logging.getLogger(__name__)

#: The cluster's one partition.
PARTITION = "debug"
#: The programs it runs, and Slurm's clients that the executor calls.
DAEMONS = ("munged", "slurmctld", "slurmd")
_CLIENTS = ("sbatch", "squeue", "scancel", "sinfo")
_SBIN = "/usr/sbin:/sbin:/usr/bin:/bin"


def _which(name: str) -> str | None:
    return shutil.which(name, path=os.environ.get("PATH", "") + ":" + _SBIN)


def unavailable() -> str | None:
    """Why a one-node cluster cannot be started here, or None if it can."""
    if os.geteuid() != 0:
        return "a one-node Slurm cluster needs root (slurmd starts the jobs)"
    missing = [name for name in DAEMONS + _CLIENTS if _which(name) is None]
    if missing:
        return (f"{', '.join(missing)} not installed: Debian's slurm-wlm and munge "
                "(./Allwmake installs them)")
    return None


def _free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def _memory_mb() -> int:
    for line in Path("/proc/meminfo").read_text().splitlines():
        if line.startswith("MemTotal:"):
            return int(line.split()[1]) // 1024
    raise RuntimeError("no MemTotal in /proc/meminfo")


def _die_with_parent() -> None:
    # PR_SET_PDEATHSIG: a daemon ends with the process that started it, even on kill -9.
    ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGTERM)


class OneNodeSlurm:
    """munged, slurmctld and slurmd of a one-node cluster, in a folder of their own.

    Parameters
    ----------
    cpus : int, optional
        The node's CPUs; those of this process by default.
    memory_mb : int, optional
        The node's memory; 90% of this machine's by default.
    min_job_age : int
        Seconds that ``squeue`` keeps listing an ended job (Slurm's
        ``MinJobAge``; 300 by default in Slurm, 600 here, so that the tests
        see every end); without accounting, ``sacct`` knows none.

    Attributes
    ----------
    folder : Path
        Configuration, key, state, spool and logs (removed on :meth:`stop`).
    conf : Path
        Its ``slurm.conf``.
    node : str
        The node's name (this machine's short host name).

    Notes
    -----
    Use as a context manager: ``with OneNodeSlurm() as cluster:`` starts it and
    waits until the node is idle; leaving the block cancels the jobs and stops
    the daemons.
    """

    def __init__(self, cpus: int | None = None, memory_mb: int | None = None,
                 min_job_age: int = 600) -> None:
        reason = unavailable()
        if reason is not None:
            raise RuntimeError(reason)
        self.cpus = cpus or len(os.sched_getaffinity(0))
        self.memory_mb = memory_mb or int(0.9 * _memory_mb())
        self.min_job_age = min_job_age
        self.node = socket.gethostname().split(".")[0]
        self.folder = Path(tempfile.mkdtemp(prefix="vb-slurm-"))
        # munged wants every folder above its socket searchable by all.
        self.folder.chmod(0o755)
        self.conf = self.folder / "slurm.conf"
        self._processes: dict[str, subprocess.Popen[bytes]] = {}

    @property
    def environ(self) -> dict[str, str]:
        """The environment variables through which Slurm's clients find this cluster."""
        return {"SLURM_CONF": str(self.conf)}

    def _write_files(self) -> None:
        f = self.folder
        for sub in ("state", "spool", "munge"):
            (f / sub).mkdir(mode=0o755)
        key = f / "munge" / "munge.key"
        key.write_bytes(os.urandom(1024))
        key.chmod(0o400)
        self.conf.write_text(f"""\
# A one-node cluster of this machine, written by tests/foam/slurm_node.py
ClusterName=vibratedbed
SlurmctldHost={self.node}(127.0.0.1)
SlurmctldPort={_free_port()}
SlurmdPort={_free_port()}
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket={f}/munge/munge.socket
StateSaveLocation={f}/state
SlurmdSpoolDir={f}/spool
SlurmctldPidFile={f}/slurmctld.pid
SlurmdPidFile={f}/slurmd.pid
SlurmctldLogFile={f}/slurmctld.log
SlurmdLogFile={f}/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
MailProg=/bin/true
# No cgroups: processes tracked through /proc, no task binding
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/backfill
MpiDefault=none
ReturnToService=2
SlurmdParameters=config_overrides
# How long an ended job stays in squeue (no accounting: sacct knows none)
MinJobAge={self.min_job_age}
KillWait=5
NodeName={self.node} NodeAddr=127.0.0.1 CPUs={self.cpus} RealMemory={self.memory_mb} State=UNKNOWN
PartitionName={PARTITION} Nodes=ALL Default=YES MaxTime=INFINITE State=UP
""")

    def _spawn(self, name: str, *args: str) -> None:
        log = (self.folder / f"{name}.out").open("wb")
        self._processes[name] = subprocess.Popen(
            [_which(name) or name, *args], stdout=log, stderr=subprocess.STDOUT,
            stdin=subprocess.DEVNULL, env=os.environ | self.environ, start_new_session=True,
            preexec_fn=_die_with_parent)
        log.close()

    def _client(self, *argv: str) -> subprocess.CompletedProcess[str]:
        return subprocess.run([_which(argv[0]) or argv[0], *argv[1:]], capture_output=True,
                              text=True, env=os.environ | self.environ, timeout=30)

    def logs(self, lines: int = 15) -> str:
        """The last lines of every daemon's output, for an error message."""
        out = []
        for path in sorted(self.folder.glob("*.out")) + sorted(self.folder.glob("*.log")):
            tail = path.read_text(errors="replace").splitlines()[-lines:]
            out.append(f"--- {path.name}\n" + "\n".join(tail))
        return "\n".join(out)

    def start(self, timeout: float = 60.0) -> None:
        """Start the daemons and wait until the node takes jobs.

        Raises
        ------
        RuntimeError
            With the daemons' last output, if the node is not idle within
            ``timeout`` seconds or a daemon ends.
        """
        self._write_files()
        f = self.folder
        self._spawn("munged", "--foreground", f"--socket={f}/munge/munge.socket",
                    f"--key-file={f}/munge/munge.key", f"--pid-file={f}/munge/munged.pid",
                    f"--seed-file={f}/munge/munged.seed", f"--log-file={f}/munged.log")
        self._wait_for(lambda: (f / "munge" / "munge.socket").exists(), timeout, "munged")
        self._spawn("slurmctld", "-D", "-c", "-f", str(self.conf))
        self._wait_for(lambda: self._client("sinfo", "-h").returncode == 0, timeout,
                       "slurmctld")
        self._spawn("slurmd", "-D", "-f", str(self.conf), "-N", self.node)
        self._wait_for(self._node_idle, timeout, "slurmd")
        logger.info("one-node Slurm cluster up: %s (%d CPUs)", self.conf, self.cpus)

    def _node_idle(self) -> bool:
        state = self._client("sinfo", "-h", "-N", "-o", "%T").stdout.strip()
        return state == "idle"

    def _wait_for(self, ready: Callable[[], bool], timeout: float, name: str) -> None:
        deadline = time.monotonic() + timeout
        while not ready():
            ended = [n for n, p in self._processes.items() if p.poll() is not None]
            if ended or time.monotonic() > deadline:
                why = f"{', '.join(ended)} ended" if ended else f"not ready after {timeout:g} s"
                logs = self.logs()
                self.stop()
                raise RuntimeError(f"one-node Slurm cluster: {name}: {why}\n{logs}")
            time.sleep(0.2)

    def cancel_jobs(self, timeout: float = 60.0) -> None:
        """Cancel every job of this cluster and wait until none is left."""
        jobs = self._client("squeue", "-h", "-o", "%i").stdout.split()
        if jobs:
            self._client("scancel", *jobs)
        deadline = time.monotonic() + timeout
        while (self._client("squeue", "-h", "-o", "%i").stdout.split()
               and time.monotonic() < deadline):
            time.sleep(0.2)

    def stop(self) -> None:
        """Cancel every job of this cluster, stop the daemons, remove the folder."""
        if "slurmctld" in self._processes and self._processes["slurmctld"].poll() is None:
            self.cancel_jobs()
        for name in reversed(DAEMONS):
            process = self._processes.pop(name, None)
            if process is None or process.poll() is not None:
                continue
            process.terminate()
            try:
                process.wait(timeout=30)
            except subprocess.TimeoutExpired:
                process.kill()
                process.wait()
        shutil.rmtree(self.folder, ignore_errors=True)

    def __enter__(self) -> OneNodeSlurm:
        self.start()
        return self

    def __exit__(self, kind: type[BaseException] | None, value: BaseException | None,
                 traceback: TracebackType | None) -> None:
        self.stop()


@contextmanager
def cluster_for_this_process(**options: Any) -> Iterator[OneNodeSlurm]:
    """A cluster (:class:`OneNodeSlurm` of ``options``) whose configuration this
    process's Slurm commands use while in the block; the previous one after it."""
    with OneNodeSlurm(**options) as cluster:
        before = os.environ.get("SLURM_CONF")
        os.environ.update(cluster.environ)
        try:
            yield cluster
        finally:
            if before is None:
                os.environ.pop("SLURM_CONF")
            else:
                os.environ["SLURM_CONF"] = before


def main() -> int:
    """``python tests/foam/slurm_node.py``: start a one-node cluster and keep it up until Ctrl-C.

    Prints the ``export SLURM_CONF=...`` through which another shell's
    ``sinfo``, ``srun``, ``sbatch`` and ``pyanalysis ... --executor slurm``
    find it.  Everything it writes is in one temporary folder, removed on exit.
    """
    import argparse

    parser = argparse.ArgumentParser(description="A one-node Slurm cluster of this machine, "
                                                 "until Ctrl-C (needs root, slurm-wlm, munge).")
    parser.add_argument("--min-job-age", type=int, default=300,
                        help="seconds that squeue lists an ended job (Slurm's default 300)")
    args = parser.parse_args()
    reason = unavailable()
    if reason is not None:
        print(f"slurm_node: {reason}")
        return 1
    def stop(signum: int, frame: object) -> None:
        raise KeyboardInterrupt

    signal.signal(signal.SIGTERM, stop)
    with OneNodeSlurm(min_job_age=args.min_job_age) as cluster:
        print(f"one-node cluster up, {cluster.cpus} CPUs, partition {PARTITION}; in another shell:\n"
              f"    export SLURM_CONF={cluster.conf}\n    sinfo; srun hostname\n"
              f"its slurm.conf: {cluster.conf}; Ctrl-C stops it", flush=True)
        try:
            signal.pause()
        except KeyboardInterrupt:
            pass
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
