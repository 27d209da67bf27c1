"""A job that ended while no driver watched, and that ``squeue`` no longer lists.

Without accounting (``AccountingStorageType=accounting_storage/none``, no
``sacct``) Slurm keeps an ended job in ``squeue`` for ``MinJobAge`` seconds
(300 by default) and then forgets it.  A driver polls every 2 s, so it sees
every end it waits for; a driver that was killed, and rerun after that age,
finds the case's job id in ``.allrun.job`` and no job of that id.  It then
decides from the case itself:

- the job wrote its ``.allrun.status`` (Allrun ended by itself): the rerun
  adopts it and takes Allrun's exit status from that file, without running
  the case again;
- it wrote none (Slurm ended it: a time limit, a cancel, a failed node): the
  rerun drops the id with a warning and runs the case again, from its last
  whole write.

This cluster forgets ended jobs after ``MinJobAge=2``; slurmctld purges them
in its background loop, so a job leaves the listing within about a minute.
"""

from __future__ import annotations

import logging
import subprocess
import time
from collections.abc import Iterator
from pathlib import Path

import pytest
from slurm_node import OneNodeSlurm, cluster_for_this_process, unavailable

from pyanalysis.foam import make_case
from pyanalysis.foam.runner import allrun_command
from pyanalysis.foam.slurm import JOB_FILE, STATUS_FILE, SlurmExecutor, SlurmSettings

pytestmark = [pytest.mark.solver, pytest.mark.slurm]

TINY = {"nx": 8, "nz": 8, "periods": 1, "averageFrom": 0.5, "writeEvery": 1}


@pytest.fixture(scope="module")
def forgetful() -> Iterator[OneNodeSlurm]:
    reason = unavailable()
    if reason is not None:
        pytest.skip(reason)
    with cluster_for_this_process(min_job_age=2) as cluster:
        yield cluster


def _listed(job_id: str) -> bool:
    out = subprocess.run(["squeue", "--states=all", "--noheader", "-h", "-o", "%i"],
                         capture_output=True, text=True, check=True).stdout
    return job_id in out.split()


def test_a_rerun_decides_a_forgotten_job_from_its_status_file(
        forgetful: OneNodeSlurm, tmp_path: Path, caplog: pytest.LogCaptureFixture) -> None:
    settings = SlurmSettings(poll=0.5)
    first = SlurmExecutor(settings)
    cases = {name: make_case(tmp_path / name, **TINY) for name in ("ended", "stopped")}
    jobs = {name: first.start(case, allrun_command(), case / "allrun.err", 1).job_id
            for name, case in cases.items()}
    # The driver is gone: nobody waits for the jobs.  Both end, and Slurm forgets them.
    deadline = time.monotonic() + 150
    while any(_listed(j) for j in jobs.values()) or not all(
            (c / STATUS_FILE).is_file() for c in cases.values()):
        assert time.monotonic() < deadline, "squeue still lists the ended jobs"
        time.sleep(1)
    # Nor does accounting know them (there is none)
    assert subprocess.run(["sacct", "-n", "-j", jobs["ended"]], capture_output=True).returncode != 0
    # As if Slurm had ended the second before its Allrun did (time limit, cancel, node)
    (cases["stopped"] / STATUS_FILE).unlink()

    rerun = SlurmExecutor(settings)
    adopted = rerun.adopt(cases["ended"])
    assert adopted is not None and adopted.job_id == jobs["ended"]
    assert adopted.wait(10) == 0
    assert not (cases["ended"] / JOB_FILE).exists()

    with caplog.at_level(logging.WARNING, logger="pyanalysis.foam.slurm"):
        assert rerun.adopt(cases["stopped"]) is None
    assert f"Slurm no longer knows job {jobs['stopped']}; continuing the case" in caplog.text
