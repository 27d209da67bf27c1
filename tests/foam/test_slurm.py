"""Campaigns through a real Slurm: a one-node cluster of this machine, started for these tests.

The cluster (:class:`slurm_node.OneNodeSlurm`, beside this file) has this
machine's cores; the campaigns' jobs ask for the whole node
(``--exclusive``, through the site file where the command line runs), so
one solver runs at a time and the others wait in the queue.  Where the
cluster cannot be started (not root, slurm-wlm or munge missing) the tests
are skipped with the reason.
"""

from __future__ import annotations

import json
import math
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import pytest
from slurm_node import PARTITION, OneNodeSlurm, cluster_for_this_process, unavailable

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
from pyanalysis.measures.sweep import measure_case

pytestmark = [pytest.mark.solver, pytest.mark.slurm]

TINY = {"nx": 16, "nz": 16, "periods": 4, "averageFrom": 1, "writeEvery": 1}
# A quick look at the queue, so that the tests do not wait on the poll; one job at a time
SETTINGS = SlurmSettings(poll=0.5, sbatch_args=("--exclusive",))
# Measures that time the run, not the physics
TIMINGS = {"wall_time_s"}


@pytest.fixture(scope="module")
def slurm() -> Iterator[OneNodeSlurm]:
    reason = unavailable()
    if reason is not None:
        pytest.skip(reason)
    with cluster_for_this_process() as cluster:
        yield cluster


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


def _queued_at_once(out: Path) -> bool:
    """Whether every job under ``out`` was submitted before the first of them ended."""
    listing = subprocess.run(["squeue", "--states=all", "--noheader", "-O",
                              "SubmitTime:|,EndTime:|,WorkDir:|"],
                             capture_output=True, text=True, check=True).stdout
    times = [line.split("|")[:2] for line in listing.splitlines()
             if line.split("|")[2].startswith(str(out) + "/")]
    # Slurm's times are whole seconds: the first job takes longer than one.
    return bool(times) and max(t[0] for t in times) < min(t[1] for t in times)


def _wait_for(condition: Callable[[], bool], timeout: float = 120.0) -> None:
    deadline = time.monotonic() + timeout
    while not condition():
        assert time.monotonic() < deadline, "timed out"
        time.sleep(0.1)


def _site(tmp_path: Path) -> Path:
    site = tmp_path / "slurm.toml"
    site.write_text(f"poll = {SETTINGS.poll}\nsbatch_args = {list(SETTINGS.sbatch_args)!r}\n")
    return site


def _sweep_command(out: Path, site: Path, *args: str) -> list[str]:
    return [sys.executable, "-m", "pyanalysis", "sweep", "--mesh", "16x16", "--set",
            "writeEvery=1", "--set", "averageFrom=1", "--executor", "slurm", "--site", str(site),
            "--partition", PARTITION, "--time", "10", "--out", str(out), *args]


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
    local = run_campaign(specs, tmp_path / "local", measure_case, progress=False)
    through = run_campaign(specs, tmp_path / "slurm", measure_case,
                           executor=SlurmExecutor(SETTINGS), progress=False)
    assert sorted(local.done) == sorted(through.done) == sorted(s.name for s in specs)
    tables = [read_results(tmp_path / name)["cases"] for name in ("local", "slurm")]
    for spec in specs:
        _same(tables[0][spec.name]["measures"], tables[1][spec.name]["measures"], spec.name)
    jobs = _jobs_under(tmp_path / "slurm")
    assert sorted(j.state for j in jobs.values()) == ["COMPLETED"] * 3
    assert _queued_at_once(tmp_path / "slurm")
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
    # The diverging case stops with the solver's fatal error inside its job
    # (the momentum form: the velocity form's maxCo is at most 1).
    diverging = TINY | {"Gamma": 3.0, "equationForm": "momentum", "maxCo": 50,
                        "maxAcousticCo": 500, "samplesPerPeriod": 2}
    specs = [CaseSpec("long", {"Gamma": 1.0}, TINY | {"Gamma": 1.0, "periods": 400}),
             CaseSpec("diverging", {"Gamma": 3.0}, diverging),
             CaseSpec("short", {"Gamma": 1.2}, TINY | {"Gamma": 1.2})]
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
    summary = run_campaign(specs, tmp_path, measure_case, executor=SlurmExecutor(SETTINGS),
                           progress=False)
    killer.join()
    assert sorted(summary.failed) == ["diverging", "long"] and summary.done == ["short"]
    rows = read_results(tmp_path)["cases"]
    assert rows["long"]["failure"] == "scheduler"
    assert "ended CANCELLED, at solver time" in rows["long"]["reason"]
    assert rows["diverging"]["failure"] == "fatal error"
    assert "rho <= 0" in rows["diverging"]["reason"]
    # A rerun keeps the failures and submits nothing.
    again = run_campaign(specs, tmp_path, measure_case, executor=SlurmExecutor(SETTINGS),
                         progress=False)
    assert sorted(again.skipped) == ["diverging", "long", "short"]
    assert len(_jobs_under(tmp_path)) == 3


def _node_state() -> str:
    return subprocess.run(["sinfo", "--noheader", "--Node", "--format=%T"], capture_output=True,
                          text=True, check=True).stdout.strip()


def test_a_job_on_a_node_that_fails_is_recorded_as_node_fail(queue: OneNodeSlurm,
                                                             tmp_path: Path) -> None:
    specs = plan_cases({"Gamma": [1.0]}, TINY | {"periods": 400})
    case = tmp_path / specs[0].name

    def fail_the_node() -> None:
        _wait_for(lambda: (case / SOLVER_LOG).is_file()
                  and "Time = " in (case / SOLVER_LOG).read_text())
        subprocess.run(["scontrol", "update", f"nodename={queue.node}", "state=down",
                        "reason=test"], check=True)

    failer = threading.Thread(target=fail_the_node)
    failer.start()
    try:
        summary = run_campaign(specs, tmp_path, measure_case, executor=SlurmExecutor(SETTINGS),
                               progress=False)
    finally:
        failer.join()
        # slurmd answers at once, so the node comes back by itself
        _wait_for(lambda: _node_state() == "idle", timeout=60)
    row = summary.rows[specs[0].name]
    assert row["failure"] == "scheduler" and "ended NODE_FAIL, at solver time" in row["reason"]
    # The solver was stopped with its job: its log no longer grows.
    size = (case / SOLVER_LOG).stat().st_size
    time.sleep(1)
    assert (case / SOLVER_LOG).stat().st_size == size


def test_a_restarted_driver_adopts_the_queued_running_and_finished_jobs(
        queue: OneNodeSlurm, tmp_path: Path) -> None:
    out = tmp_path / "sweep"
    command = _sweep_command(out, _site(tmp_path), "--gamma", "1.0,1.1,1.2", "--periods", "6")
    first = subprocess.Popen(command, cwd=PROJECT_DIR, stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, text=True)
    cases = [out / f"Gamma{g}_sideWallsnoSlip" for g in ("1", "1.1", "1.2")]
    states: dict[str, str] = {}

    def one_running_two_queued() -> bool:
        states.update({i: j.state for i, j in _jobs_under(out).items()})
        return (all((c / JOB_FILE).is_file() for c in cases)
                and sorted(states.values()) == ["PENDING", "PENDING", "RUNNING"])

    _wait_for(one_running_two_queued)
    held = max((i for i, s in states.items() if s == "PENDING"), key=int)
    # Kept in the queue until the new driver has had several looks at it
    subprocess.run(["scontrol", "hold", held], check=True)
    first.kill()
    first.communicate()
    submitted = {c.name: (c / JOB_FILE).read_text().strip() for c in cases}
    assert sorted(states) == sorted(submitted.values())
    # The command line's partition and time limit, on every job
    asked = subprocess.run(["squeue", "--noheader", "-j", ",".join(states), "-O",
                            "Partition:|,TimeLimit:|"], capture_output=True, text=True,
                           check=True).stdout.split()
    assert asked == [f"{PARTITION}|10:00|"] * 3
    # One job ended with no driver to see it, the next one runs, one waits.
    _wait_for(lambda: sorted(j.state for j in _jobs_under(out).values())
              == ["COMPLETED", "PENDING", "RUNNING"])

    second = subprocess.Popen(command, cwd=PROJECT_DIR, stdout=subprocess.PIPE,
                              stderr=subprocess.PIPE, text=True)
    time.sleep(3 * SETTINGS.poll + 1)
    assert second.poll() is None and _jobs_under(out)[held].state == "PENDING"
    subprocess.run(["scontrol", "release", held], check=True)
    stdout, stderr = second.communicate(timeout=300)
    assert second.returncode == 0, stderr
    assert "3 done, 0 failed, 0 already settled" in stdout
    assert stderr.count("adopting Slurm job") == 3
    # No job was submitted twice, and each case ran once, in its first job.
    assert sorted(_jobs_under(out)) == sorted(submitted.values())
    for case in cases:
        assert (case / STATUS_FILE).read_text().split()[:2] == [submitted[case.name], "0"]
        assert len(json.loads((case / ".allrun.json").read_text())["attempts"]) == 1
        assert not list(case.glob(SOLVER_LOG + ".interrupted-*"))
    assert all(row["status"] == "done" for row in read_results(out)["cases"].values())


def test_sigterm_and_cancel_stop_only_this_campaigns_jobs(queue: OneNodeSlurm,
                                                          tmp_path: Path) -> None:
    # Another job of the same user, held so that it takes no core
    foreign = subprocess.run(["sbatch", "--parsable", "--hold", "--output=/dev/null", "--wrap",
                              "sleep 600"], capture_output=True, text=True,
                             check=True).stdout.strip()
    out = tmp_path / "sweep"
    command = _sweep_command(out, _site(tmp_path), "--gamma", "1.0,1.1", "--periods", "400")
    cases = [out / "Gamma1_sideWallsnoSlip", out / "Gamma1.1_sideWallsnoSlip"]

    def campaign_states() -> list[str]:
        return sorted(j.state for j in _jobs_under(out).values())

    def one_running_one_queued() -> bool:
        return (all((c / JOB_FILE).is_file() for c in cases)
                and campaign_states()[-2:] == ["PENDING", "RUNNING"])

    driver = subprocess.Popen(command, cwd=PROJECT_DIR, stdout=subprocess.PIPE,
                              stderr=subprocess.PIPE, text=True)
    _wait_for(one_running_one_queued)
    # The campaign's lock: nobody cancels the jobs of a driver that runs.
    refused = subprocess.run(command + ["--cancel"], cwd=PROJECT_DIR, capture_output=True,
                             text=True, timeout=120)
    assert refused.returncode == 2
    assert f"in use by process {driver.pid}, which is running a campaign in it" in refused.stderr
    assert campaign_states()[-2:] == ["PENDING", "RUNNING"]
    driver.send_signal(signal.SIGTERM)
    stdout, _ = driver.communicate(timeout=120)
    assert driver.returncode == 130 and "interrupted: 0 done" in stdout
    assert campaign_states() == ["CANCELLED"] * 2
    assert _jobs()[foreign].state == "PENDING"

    # A killed driver's jobs go on, until --cancel stops them.
    driver = subprocess.Popen(command, cwd=PROJECT_DIR, stdout=subprocess.PIPE,
                              stderr=subprocess.PIPE, text=True)
    _wait_for(one_running_one_queued)
    driver.kill()
    driver.communicate()
    assert campaign_states() == ["CANCELLED", "CANCELLED", "PENDING", "RUNNING"]
    # --cancel of a local campaign would not see them: it says so instead.
    local = subprocess.run([sys.executable, "-m", "pyanalysis", "sweep", "--out", str(out),
                            "--cancel"], cwd=PROJECT_DIR, capture_output=True, text=True,
                           timeout=120)
    assert local.returncode == 2 and "holds the Slurm jobs of a killed driver" in local.stderr
    cancel = subprocess.run(command + ["--cancel"], cwd=PROJECT_DIR, capture_output=True,
                            text=True, timeout=120)
    assert cancel.returncode == 0, cancel.stderr
    assert "stopped 2 case(s)" in cancel.stdout
    assert campaign_states() == ["CANCELLED"] * 4
    assert not any((c / JOB_FILE).exists() for c in cases)
    assert _jobs()[foreign].state == "PENDING"


def test_an_onset_search_queues_a_round_at_once_and_records_its_exponents(
        queue: OneNodeSlurm, tmp_path: Path) -> None:
    out = tmp_path / "onset"
    result = subprocess.run(
        [sys.executable, "-m", "pyanalysis", "onset", "--range", "1.0:1.2", "--initial", "2",
         "--tol", "0.05", "--mesh", "8x8", "--periods", "16", "--set", "writeEvery=1",
         "--executor", "slurm", "--site", str(_site(tmp_path)), "--out", str(out)],
        cwd=PROJECT_DIR, capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr
    jobs = _jobs_under(out / "noSlip")
    assert sorted(j.state for j in jobs.values()) == ["COMPLETED"] * 2
    # Bisection (one Gamma per round), yet the first round's two points were queued together.
    assert _queued_at_once(out / "noSlip")
    onset = json.loads((out / "noSlip" / "onset.json").read_text())
    table = read_results(out / "noSlip")["cases"]
    exponents = {r["measures"]["Gamma"]: r["measures"]["growth_exponent"]
                 for r in table.values()}
    assert {g: e for g, e, _ in onset["samples"]} == exponents
    assert sorted(exponents) == [1.0, 1.2] and all(math.isfinite(e) for e in exponents.values())
    # Both decay at this resolution (docs/sweeps.md: no onset up to Gamma = 1.6 at 32 x 32).
    assert onset["complete"] and not onset["found"]
    assert f"noSlip: {onset['message']}" in result.stdout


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


@pytest.mark.parametrize(("command", "option", "value", "says"), [
    ("sweep", "--partition", "nowhere", "Invalid partition name"),
    ("sweep", "--np", "64", "Requested node configuration is not available"),
    ("sweep", "--time", "soon", "Invalid --time specification"),
    ("onset", "--partition", "nowhere", "Invalid partition name"),
    ("study", "--partition", "nowhere", "Invalid partition name"),
])
def test_a_job_that_sbatch_refuses_is_an_error_before_any_case_is_written(
        queue: OneNodeSlurm, tmp_path: Path, command: str, option: str, value: str,
        says: str) -> None:
    out = tmp_path / "out"
    plan = {"sweep": ["--gamma", "1.0,1.1", "--mesh", "16x16", "--periods", "4"],
            "onset": ["--range", "1.0:1.2", "--mesh", "16x16", "--periods", "9"],
            "study": ["run", "--finest", "64", "--middle", "16", "--periods", "4",
                      "--spin-up", "2"]}[command]
    result = subprocess.run([sys.executable, "-m", "pyanalysis", command, *plan, "--executor",
                             "slurm", "--site", str(_site(tmp_path)), "--out", str(out),
                             option, value],
                            cwd=PROJECT_DIR, capture_output=True, text=True, timeout=120)
    assert result.returncode == 2
    assert result.stderr.count("\n") == 1 and says in result.stderr, result.stderr
    assert option.lstrip("-") in result.stderr or value in result.stderr
    assert not out.exists()


@pytest.mark.slow
def test_a_job_over_its_time_limit_is_recorded_as_timeout(queue: OneNodeSlurm,
                                                          tmp_path: Path) -> None:
    specs = plan_cases({"Gamma": [1.2]}, TINY | {"periods": 5000})
    executor = SlurmExecutor(SlurmSettings(poll=SETTINGS.poll, time="1"))
    summary = run_campaign(specs, tmp_path, measure_case, executor=executor, progress=False)
    row = summary.rows[specs[0].name]
    assert row["failure"] == "scheduler" and "ended TIMEOUT, at solver time" in row["reason"]
