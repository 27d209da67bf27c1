"""Campaigns through a real Slurm: a one-node cluster of this machine, started for these tests.

The cluster (:class:`pyanalysis.foam.slurm_node.OneNodeSlurm`) has this
machine's cores (two here), so a third single-rank job waits in the queue.
Where it cannot be started (not root, slurm-wlm or munge missing) the tests
are skipped with the reason.
"""

from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import pytest

from pyanalysis.campaign import plan_cases, read_results, run_campaign
from pyanalysis.campaign.plan import CaseSpec
from pyanalysis.foam import make_case, run_case
from pyanalysis.foam.environment import PROJECT_DIR
from pyanalysis.foam.logs import SOLVER_LOG
from pyanalysis.foam.slurm import (
    JOB_FILE,
    LAUNCHERS,
    STATUS_FILE,
    SlurmExecutor,
    SlurmSettings,
    parse_squeue,
)
from pyanalysis.foam.slurm_node import OneNodeSlurm, unavailable
from pyanalysis.measures.sweep import measure_case

pytestmark = pytest.mark.slurm

TINY = {"nx": 16, "nz": 16, "periods": 4, "averageFrom": 1, "writeEvery": 1}
# A quick look at the queue, so that the tests do not wait on the poll
SETTINGS = SlurmSettings(poll=0.5)
# Measures that time the run, not the physics
TIMINGS = {"wall_time_s"}


@pytest.fixture(scope="module")
def slurm() -> Iterator[OneNodeSlurm]:
    reason = unavailable()
    if reason is not None:
        pytest.skip(reason)
    with OneNodeSlurm() as cluster:
        before = os.environ.get("SLURM_CONF")
        os.environ.update(cluster.environ)
        try:
            yield cluster
        finally:
            if before is None:
                os.environ.pop("SLURM_CONF")
            else:
                os.environ["SLURM_CONF"] = before


@pytest.fixture
def queue(slurm: OneNodeSlurm) -> Iterator[OneNodeSlurm]:
    """The cluster, with nothing of a test left in its queue afterwards."""
    yield slurm
    slurm.cancel_jobs()


def _jobs() -> dict[str, Any]:
    """Every job of the test cluster, ended ones included."""
    listing = subprocess.run(["squeue", "--states=all", "--noheader", "-O",
                              "JobID:|,State:|,exit_code:|,StartTime:|,EndTime:|,WorkDir:|"],
                             capture_output=True, text=True, check=True).stdout
    return parse_squeue(listing)


def _jobs_under(out: Path) -> dict[str, Any]:
    return {i: j for i, j in _jobs().items() if j.workdir.startswith(str(out) + "/")}


def _wait_for(condition: Callable[[], bool], timeout: float = 120.0) -> None:
    deadline = time.monotonic() + timeout
    while not condition():
        assert time.monotonic() < deadline, "timed out"
        time.sleep(0.1)


def _site(tmp_path: Path, extra: str = "") -> Path:
    site = tmp_path / "slurm.toml"
    site.write_text(f"poll = {SETTINGS.poll}\n{extra}")
    return site


def _sweep_command(out: Path, site: Path, *args: str) -> list[str]:
    return [sys.executable, "-m", "pyanalysis", "sweep", "--mesh", "16x16", "--set",
            "writeEvery=1", "--set", "averageFrom=1", "--executor", "slurm", "--site", str(site),
            "--out", str(out), *args]


def _same(a: Any, b: Any, where: str = "") -> None:
    """``a`` and ``b`` equal to round-off, key by key."""
    if isinstance(a, dict):
        assert sorted(a) == sorted(b), where
        for key in a:
            if key not in TIMINGS:
                _same(a[key], b[key], f"{where}.{key}")
    elif isinstance(a, list):
        assert len(a) == len(b), where
        for i, (x, y) in enumerate(zip(a, b)):
            _same(x, y, f"{where}[{i}]")
    elif isinstance(a, float) and isinstance(b, float):
        assert (math.isnan(a) and math.isnan(b)) or math.isclose(a, b, rel_tol=1e-12,
                                                                 abs_tol=1e-300), where
    else:
        assert a == b, where


def test_a_sweep_through_slurm_gives_the_local_results_table(queue: OneNodeSlurm,
                                                             tmp_path: Path) -> None:
    specs = plan_cases({"Gamma": [1.0, 1.1, 1.2]}, TINY)
    local = run_campaign(specs, tmp_path / "local", measure_case, workers=2, progress=False)
    through = run_campaign(specs, tmp_path / "slurm", measure_case, workers=3,
                           executor=SlurmExecutor(SETTINGS), progress=False)
    assert sorted(local.done) == sorted(through.done) == sorted(s.name for s in specs)
    tables = [read_results(tmp_path / name)["cases"] for name in ("local", "slurm")]
    for spec in specs:
        _same(tables[0][spec.name]["measures"], tables[1][spec.name]["measures"], spec.name)
    jobs = _jobs_under(tmp_path / "slurm")
    assert sorted(j.state for j in jobs.values()) == ["COMPLETED"] * 3
    for spec in specs:
        case = tmp_path / "slurm" / spec.name
        job_id = (case / STATUS_FILE).read_text().split()[0]
        assert jobs[job_id].workdir == str(case)
        # The wall time is Allrun's in its job, not the time in the queue.
        start, end = jobs[job_id].span
        assert 0 < through.rows[spec.name]["allrun_wall_time_s"] <= end - start + 1
        assert not (case / JOB_FILE).exists()


def test_a_job_cancelled_with_scancel_fails_its_case_only(queue: OneNodeSlurm,
                                                          tmp_path: Path) -> None:
    specs = [CaseSpec("long", {"Gamma": 1.0}, TINY | {"Gamma": 1.0, "periods": 400}),
             CaseSpec("short0", {"Gamma": 1.1}, TINY | {"Gamma": 1.1}),
             CaseSpec("short1", {"Gamma": 1.2}, TINY | {"Gamma": 1.2})]
    long_case = tmp_path / "long"

    def cancel_long() -> None:
        deadline = time.monotonic() + 120
        while not ((long_case / SOLVER_LOG).is_file()
                   and "Time = " in (long_case / SOLVER_LOG).read_text()):
            if time.monotonic() > deadline:
                return
            time.sleep(0.05)
        subprocess.run(["scancel", (long_case / JOB_FILE).read_text().strip()], check=True)

    killer = threading.Thread(target=cancel_long)
    killer.start()
    summary = run_campaign(specs, tmp_path, measure_case, workers=3,
                           executor=SlurmExecutor(SETTINGS), progress=False)
    killer.join()
    assert summary.failed == ["long"] and sorted(summary.done) == ["short0", "short1"]
    row = read_results(tmp_path)["cases"]["long"]
    assert row["failure"] == "scheduler"
    assert "ended CANCELLED, at solver time" in row["reason"]
    # A rerun keeps the failure and submits nothing.
    again = run_campaign(specs, tmp_path, measure_case, workers=3,
                         executor=SlurmExecutor(SETTINGS), progress=False)
    assert sorted(again.skipped) == ["long", "short0", "short1"]
    assert len(_jobs_under(tmp_path)) == 3


def test_a_restarted_driver_adopts_the_queued_running_and_finished_jobs(
        queue: OneNodeSlurm, tmp_path: Path) -> None:
    out = tmp_path / "sweep"
    command = _sweep_command(out, _site(tmp_path), "--gamma", "1.0,1.1,1.2", "--periods", "16")
    first = subprocess.Popen(command, cwd=PROJECT_DIR, stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, text=True)
    cases = [out / f"Gamma{g}_sideWallsnoSlip" for g in ("1", "1.1", "1.2")]
    states: dict[str, str] = {}

    def two_running_one_queued() -> bool:
        states.update({i: j.state for i, j in _jobs_under(out).items()})
        return (all((c / JOB_FILE).is_file() for c in cases)
                and sorted(states.values()) == ["PENDING", "RUNNING", "RUNNING"])

    _wait_for(two_running_one_queued)
    queued = next(i for i, s in states.items() if s == "PENDING")
    # Kept in the queue until the new driver has had several looks at it
    subprocess.run(["scontrol", "hold", queued], check=True)
    first.kill()
    first.communicate()
    submitted = {c.name: (c / JOB_FILE).read_text().strip() for c in cases}
    assert sorted(states) == sorted(submitted.values())
    _wait_for(lambda: "COMPLETED" in {j.state for j in _jobs_under(out).values()})

    second = subprocess.Popen(command, cwd=PROJECT_DIR, stdout=subprocess.PIPE,
                              stderr=subprocess.PIPE, text=True)
    time.sleep(4 * SETTINGS.poll + 2)
    assert second.poll() is None and _jobs_under(out)[queued].state == "PENDING"
    subprocess.run(["scontrol", "release", queued], check=True)
    stdout, stderr = second.communicate(timeout=300)
    assert second.returncode == 0, stderr
    assert "3 done, 0 failed, 0 already settled" in stdout
    assert "adopting Slurm job" in stderr
    # No job was submitted twice, and each case ran once, in its first job.
    assert sorted(_jobs_under(out)) == sorted(submitted.values())
    for case in cases:
        assert (case / STATUS_FILE).read_text().split()[:2] == [submitted[case.name], "0"]
        assert len(json.loads((case / ".allrun.json").read_text())["attempts"]) == 1
        assert not list(case.glob(SOLVER_LOG + ".interrupted-*"))
    assert all(row["status"] == "done" for row in read_results(out)["cases"].values())


def test_sigterm_and_cancel_stop_only_this_campaigns_jobs(queue: OneNodeSlurm,
                                                          tmp_path: Path) -> None:
    foreign = subprocess.run(["sbatch", "--parsable", "--output=/dev/null", "--wrap", "sleep 600"],
                             capture_output=True, text=True, check=True).stdout.strip()
    out = tmp_path / "sweep"
    command = _sweep_command(out, _site(tmp_path), "--gamma", "1.0,1.1", "--periods", "400")
    cases = [out / "Gamma1_sideWallsnoSlip", out / "Gamma1.1_sideWallsnoSlip"]

    def campaign_states() -> list[str]:
        return sorted(j.state for j in _jobs_under(out).values())

    driver = subprocess.Popen(command, cwd=PROJECT_DIR, stdout=subprocess.PIPE,
                              stderr=subprocess.PIPE, text=True)
    _wait_for(lambda: all((c / JOB_FILE).is_file() for c in cases))
    driver.send_signal(signal.SIGTERM)
    stdout, _ = driver.communicate(timeout=120)
    assert driver.returncode == 130 and "interrupted: 0 done" in stdout
    assert campaign_states() == ["CANCELLED"] * 2
    assert _jobs()[foreign].state == "RUNNING"

    # A killed driver's jobs go on, until --cancel stops them.
    driver = subprocess.Popen(command, cwd=PROJECT_DIR, stdout=subprocess.PIPE,
                              stderr=subprocess.PIPE, text=True)
    _wait_for(lambda: all((c / JOB_FILE).is_file() for c in cases))
    driver.kill()
    driver.communicate()
    assert campaign_states().count("CANCELLED") == 2 and len(campaign_states()) == 4
    cancel = subprocess.run(command + ["--cancel"], cwd=PROJECT_DIR, capture_output=True,
                            text=True, timeout=120)
    assert cancel.returncode == 0, cancel.stderr
    assert "stopped 2 case(s)" in cancel.stdout
    assert campaign_states() == ["CANCELLED"] * 4
    assert not any((c / JOB_FILE).exists() for c in cases)
    assert _jobs()[foreign].state == "RUNNING"


@pytest.mark.parametrize("launcher", LAUNCHERS)
def test_a_two_rank_case_runs_as_one_job_of_two_tasks(queue: OneNodeSlurm, tmp_path: Path,
                                                      launcher: str) -> None:
    if launcher == "srun":
        plugins = subprocess.run(["srun", "--mpi=list"], capture_output=True, text=True)
        if "pmix" not in plugins.stdout + plugins.stderr:
            pytest.skip("srun has no pmix plugin here (Debian's libpmix-dev)")
    # Small: ranks that share a busy machine's cores are slow
    case = make_case(tmp_path / "c", **TINY | {"nx": 8, "nz": 8, "periods": 1,
                                                "averageFrom": 0.5})
    settings = SlurmSettings(poll=SETTINGS.poll, mpi_launcher=launcher)
    run_case(case, processes=2, executor=SlurmExecutor(settings))
    log = (case / SOLVER_LOG).read_text()
    assert "nProcs : 2" in log and log.rstrip().endswith("Finalising parallel run")
    assert (case / "processor1").is_dir() and (case / "log.reconstructPar").is_file()
    job_id = (case / STATUS_FILE).read_text().split()[0]
    tasks = subprocess.run(["squeue", "--states=all", "--noheader", "-j", job_id, "-O",
                            "NumTasks"], capture_output=True, text=True, check=True).stdout
    assert tasks.split() == ["2"]


@pytest.mark.parametrize(("option", "value", "says"), [
    ("--partition", "nowhere", "Invalid partition name"),
    ("--np", "64", "Requested node configuration is not available"),
])
def test_a_job_that_sbatch_refuses_is_an_error_before_any_case_is_written(
        queue: OneNodeSlurm, tmp_path: Path, option: str, value: str, says: str) -> None:
    out = tmp_path / "sweep"
    result = subprocess.run(_sweep_command(out, _site(tmp_path), "--gamma", "1.0,1.1",
                                           "--periods", "4", option, value),
                            cwd=PROJECT_DIR, capture_output=True, text=True, timeout=120)
    assert result.returncode == 2
    assert result.stderr.count("\n") == 1 and says in result.stderr, result.stderr
    assert not out.exists()


@pytest.mark.slow
def test_a_job_over_its_time_limit_is_recorded_as_timeout(queue: OneNodeSlurm,
                                                          tmp_path: Path) -> None:
    specs = plan_cases({"Gamma": [1.2]}, TINY | {"periods": 5000})
    executor = SlurmExecutor(SlurmSettings(poll=SETTINGS.poll, time="1"))
    summary = run_campaign(specs, tmp_path, measure_case, executor=executor, progress=False)
    row = summary.rows[specs[0].name]
    assert row["failure"] == "scheduler" and "ended TIMEOUT, at solver time" in row["reason"]
