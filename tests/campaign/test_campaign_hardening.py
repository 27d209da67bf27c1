"""Campaigns that could lose or fake a result, on real runs: each ends right or refused.

Every test here reproduces what a hostile or unlucky user did to the old
sweep code: two drivers in one folder, a deleted last write, a garbage probe
file, a report on runs too short to fit, a case written by hand.
"""

from __future__ import annotations

import math
import os
import re
import shutil
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Callable
from pathlib import Path

import pytest

from pyanalysis.campaign import plan_cases, read_results, run_campaign
from pyanalysis.campaign.plan import case_parameters
from pyanalysis.campaign.run import prepare_case
from pyanalysis.errors import ParameterError
from pyanalysis.foam import list_times, make_case, read_parameters, run_case
from pyanalysis.foam.environment import PROJECT_DIR
from pyanalysis.foam.logs import INTERRUPTED, SOLVER_LOG, solver_times
from pyanalysis.measures.sweep import measure_case

pytestmark = pytest.mark.solver

TINY = {"nx": 8, "nz": 8, "periods": 4, "averageFrom": 1, "writeEvery": 1}


def sweep(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "pyanalysis", *args], cwd=PROJECT_DIR,
                          capture_output=True, text=True, timeout=300)


def test_a_second_campaign_in_the_same_folder_is_refused(tmp_path: Path) -> None:
    """Before: the second stopped the first's solver, the first recorded the case
    as failed (exit -15) and every later rerun skipped it."""
    out = tmp_path / "sweep"
    command = [sys.executable, "-m", "pyanalysis", "sweep", "--gamma", "1.0,1.1",
               "--mesh", "16x16", "--periods", "12", "--out", str(out)]
    first = subprocess.Popen(command, cwd=PROJECT_DIR, stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 60
    while not list(out.glob("*/log.vibratedBedFoam")):
        assert time.monotonic() < deadline and first.poll() is None
        time.sleep(0.1)
    second = sweep(*command[3:])
    assert second.returncode == 2
    assert second.stderr.count("\n") == 1 and f"in use by process {first.pid}" in second.stderr
    stdout, _ = first.communicate(timeout=300)
    assert first.returncode == 0, stdout
    cases = read_results(out)["cases"]
    assert [row["status"] for row in cases.values()] == ["done", "done"]


def test_a_lost_last_write_is_run_again_not_measured(tmp_path: Path) -> None:
    """Before: a deleted final time folder was measured as done with another A
    (on a rerun after the table was deleted, and with --remeasure)."""
    specs = plan_cases({"Gamma": [1.2]}, TINY)
    run_campaign(specs, tmp_path, measure_case, progress=False)
    case = tmp_path / specs[0].name
    first = read_results(tmp_path)["cases"][specs[0].name]["measures"]["A"]
    last = float(list_times(case)[-1])

    for again in ("remeasure", "rerun without a table"):
        shutil.rmtree(case / list_times(case)[-1])
        if again == "remeasure":
            summary = run_campaign(specs, tmp_path, measure_case, progress=False, remeasure=True)
        else:
            (tmp_path / "results.json").unlink()
            summary = run_campaign(specs, tmp_path, measure_case, progress=False)
        assert summary.done == [specs[0].name], again
        assert float(list_times(case)[-1]) == pytest.approx(last, rel=1e-12)
        row = read_results(tmp_path)["cases"][specs[0].name]
        # Written at 12 digits, the continued average is the first one's
        assert row["measures"]["A"] == pytest.approx(first, rel=1e-9), again
    # Each rerun of the solver set its log aside, and its time counts.
    assert len(list(case.glob(SOLVER_LOG + INTERRUPTED + "*"))) == 2
    cpu, clock = solver_times(case)
    assert row["measures"]["wall_time_s"] == pytest.approx(clock)


def test_a_resumed_case_counts_every_start(tmp_path: Path) -> None:
    """Before: only the wall time after the restart was recorded."""
    case = make_case(tmp_path / "c", **(TINY | {"periods": 2}))
    first = run_case(case)
    params = read_parameters(case)
    path = case / "caseParameters"
    path.write_text(re.sub(r"^periods\s+[^;]*;", "periods 4;", path.read_text(), flags=re.M))
    second = run_case(case, resume=True)
    assert params.periods == 2 and read_parameters(case).periods == 4
    assert second.wall_s > first.wall_s
    clocks = [float(re.findall(r"ClockTime = (\S+) s", log.read_text())[-1])
              for log in case.glob(SOLVER_LOG + "*")]
    assert len(clocks) == 2 and solver_times(case)[1] == pytest.approx(sum(clocks))


def test_a_garbage_table_is_a_named_failure_on_remeasure(tmp_path: Path) -> None:
    """Before: a traceback."""
    out = tmp_path / "s"
    args = ["sweep", "--gamma", "1", "--mesh", "8x8", "--periods", "3", "--out", str(out)]
    assert sweep(*args).returncode == 0
    table = next(out.glob("*/postProcessing/modeProjection/*/modeProjection.dat"))
    table.write_text(table.read_text() + "not a number\n")
    again = sweep(*args, "--remeasure")
    assert again.returncode == 1 and "Traceback" not in again.stderr
    assert "line" in again.stdout and "is not a row of numbers" in again.stdout
    (row,) = read_results(out)["cases"].values()
    assert row["status"] == "failed" and row["reason"].startswith("not measurable")


def test_report_on_runs_too_short_to_fit_names_the_failed_case(tmp_path: Path) -> None:
    """Before: 'report' on runs of two periods ended in a TypeError, and a failed
    case was left out of report.md without a word."""
    out = tmp_path / "s"
    assert sweep("sweep", "--gamma", "0.9,1.2", "--mesh", "16x16", "--periods", "2",
                 "--out", str(out)).returncode == 0
    diverging = plan_cases({"Gamma": [3.0]}, {"equationForm": "momentum", "maxCo": 50, "maxAcousticCo": 500,
                                             "samplesPerPeriod": 2, "nx": 16, "nz": 16,
                                             "periods": 2, "averageFrom": 1, "writeEvery": 1})
    run_campaign(diverging, out / "diverging", measure_case, progress=False)
    rows = read_results(out)["cases"].values()
    assert all(r["measures"]["growth_exponent"] is None for r in rows)
    report = sweep("report", str(out), "--animate", "", "--pde-fineness", "0.25")
    assert report.returncode == 0, report.stderr
    text = (out / "report.md").read_text()
    assert "## Failed cases" in text and "| Gamma3 |" in text and "rho <= 0" in text


@pytest.mark.parametrize(("entry", "bad", "named"), [
    ("R", "R 0;", "R = 0"),            # before: a floating-point trap in #eval
    ("Gamma", "", "Gamma = None"),     # before: "Syntax error in expression"
    ("nx", "nx 0;", "nx = 0"),         # before: the same
])
def test_a_case_written_by_hand_is_checked_before_it_runs(tmp_path: Path, entry: str, bad: str,
                                                          named: str) -> None:
    case = make_case(tmp_path / "c", **TINY)
    path = case / "caseParameters"
    path.write_text(re.sub(rf"^{entry}\s+[^;]*;", bad, path.read_text(), count=1, flags=re.M))
    with pytest.raises(ParameterError) as error:
        run_case(case)
    assert named in str(error.value) and "caseParameters" in str(error.value)
    assert not list(case.glob("log.*"))


def test_a_killed_solver_fails_its_case_only(tmp_path: Path) -> None:
    """Already right: kill -9 of one solver fails that case; the others finish."""
    specs = plan_cases({"Gamma": [1.0, 1.1]}, TINY | {"periods": 30, "nx": 16, "nz": 16})
    def kill_first() -> None:
        log = tmp_path / specs[0].name / SOLVER_LOG
        deadline = time.monotonic() + 60
        while not (log.is_file() and "Time = " in log.read_text()):
            if time.monotonic() > deadline:
                return
            time.sleep(0.05)
        _kill_solver_in(tmp_path / specs[0].name)

    killer = threading.Thread(target=kill_first)
    killer.start()
    summary = run_campaign(specs, tmp_path, measure_case, progress=False)
    killer.join()
    assert summary.failed == [specs[0].name] and summary.done == [specs[1].name]
    assert "vibratedBedFoam failed" in summary.rows[specs[0].name]["reason"]
    assert math.isfinite(summary.rows[specs[1].name]["measures"]["A"])


def _kill_solver_in(case: Path) -> None:
    """SIGKILL the solver process whose working folder is ``case`` (this test's own)."""
    for pid in os.listdir("/proc"):
        if not pid.isdigit():
            continue
        try:
            if (Path(f"/proc/{pid}/cwd").resolve() == case.resolve()
                    and Path(f"/proc/{pid}/comm").read_text().strip() == "vibratedBedFoam"):
                os.kill(int(pid), signal.SIGKILL)
        except OSError:
            continue


def test_a_case_changed_by_hand_fails_alone_with_its_entry_named(tmp_path: Path) -> None:
    specs = plan_cases({"Gamma": [1.0, 1.1]}, TINY)
    prepare_case(tmp_path, specs[0], case_parameters(specs[0]), ["test"])
    path = tmp_path / specs[0].name / "caseParameters"
    path.write_text(re.sub(r"^R\s+[^;]*;", "R 0;", path.read_text(), flags=re.M))
    summary = run_campaign(specs, tmp_path, measure_case, progress=False)
    assert summary.failed == [specs[0].name] and summary.done == [specs[1].name]
    assert "R = 0" in summary.rows[specs[0].name]["reason"]


# --- Issue 20 ------------------------------------------------------------------------

@pytest.mark.parametrize(("name", "content"), [
    (".allrun.pid", ""),                      # what a full disk leaves
    (".allrun.pid", "garbage\n"),
    (".allrun.json", '{"attempts": [[1, '),
    (".allrun.json", '["not", "attempts"]'),
])
def test_unreadable_run_state_is_set_aside_and_the_case_continues(
        tmp_path: Path, name: str, content: str) -> None:
    """Before: ValueError, IndexError or JSONDecodeError on every rerun, and nothing removed it."""
    specs = plan_cases({"Gamma": [1.0]}, TINY | {"periods": 2})
    case = prepare_case(tmp_path, specs[0], case_parameters(specs[0]), ["test"])
    (case / name).write_text(content)
    summary = run_campaign(specs, tmp_path, measure_case, progress=False)
    assert summary.done == [specs[0].name]
    assert (case / f"{name}.unreadable-1").read_text() == content
    assert not (case / ".allrun.pid").exists()


def test_a_finished_case_edited_in_range_is_not_remeasured_as_another(tmp_path: Path) -> None:
    """Before: Gamma 1.2 -> 1.9 by hand in a finished case's caseParameters was
    remeasured and reported as Gamma 1.9."""
    specs = plan_cases({"Gamma": [1.2, 1.3]}, TINY | {"periods": 2})
    run_campaign(specs, tmp_path, measure_case, progress=False)
    path = tmp_path / specs[0].name / "caseParameters"
    path.write_text(re.sub(r"^Gamma\s+[^;]*;", "Gamma 1.9;", path.read_text(), flags=re.M))
    summary = run_campaign(specs, tmp_path, measure_case, progress=False, remeasure=True)
    assert summary.failed == [specs[0].name] and summary.skipped == [specs[1].name]
    reason = summary.rows[specs[0].name]["reason"]
    assert "Gamma = 1.9" in reason and "1.2" in reason and "changed by hand" in reason
    assert "measures" not in read_results(tmp_path)["cases"][specs[0].name]


def test_another_campaign_in_a_sweeps_folder_is_refused(tmp_path: Path) -> None:
    """Before: a sweep at 8x8, one at 16x16 and an onset in one folder were merged into
    one results.json, and 'report' fitted A^2 across both meshes."""
    out = str(tmp_path / "s")
    first = sweep("sweep", "--gamma", "1.0", "--mesh", "8x8", "--periods", "2", "--out", out)
    assert first.returncode == 0, first.stderr
    table = (tmp_path / "s" / "results.json").read_text()
    for other in (["sweep", "--gamma", "1.1", "--mesh", "16x16", "--periods", "2"],
                  ["sweep", "--gamma", "1.1", "--mesh", "8x8", "--periods", "2", "--no-seed"],
                  ["onset", "--mesh", "8x8", "--periods", "2"]):
        refused = sweep(*other, "--out", out)
        assert refused.returncode == 2, refused.stderr
        assert refused.stderr.count("\n") == 1 and "use another --out" in refused.stderr
    assert (tmp_path / "s" / "results.json").read_text() == table
    # More values of the same sweep are the same campaign
    more = sweep("sweep", "--gamma", "1.1", "--mesh", "8x8", "--periods", "2", "--out", out)
    assert more.returncode == 0 and len(read_results(tmp_path / "s")["cases"]) == 2


def test_a_full_disk_stops_the_sweep_with_its_name_and_a_rerun_continues(
        tmpfs: Callable[[str], Path], full_disk: Callable[..., Path]) -> None:
    """Before: a 72-line OSError after Popen, and the case recorded as failed for good."""
    disk = tmpfs("3m")
    out = disk / "s"
    args = ["sweep", "--gamma", "1.0,1.1", "--mesh", "8x8", "--periods", "2", "--out", str(out)]
    assert sweep(*args[:2], "1.0", *args[3:]).returncode == 0
    filler = full_disk(disk)
    stopped = sweep(*args)
    assert stopped.returncode == 1, stopped.stderr
    assert "Traceback" not in stopped.stderr
    assert "No space left on device" in stopped.stderr.splitlines()[-1]
    assert [r["status"] for r in read_results(out)["cases"].values()] == ["done"]
    filler.unlink()
    again = sweep(*args)
    assert again.returncode == 0, again.stderr
    assert [r["status"] for r in read_results(out)["cases"].values()] == ["done", "done"]
    assert sorted(p.name for p in out.glob("*/*.foam")) == [
        "Gamma1.1_sideWallsnoSlip.foam", "Gamma1_sideWallsnoSlip.foam"]
    assert not [p for p in out.rglob("*") if p.is_file() and p.stat().st_size == 0
                and p.name not in (".allrun.stderr",) and "log." not in p.name
                and p.parent.name != "uniform" and p.suffix != ".foam"]  # ParaView's marker


def test_sigterm_stops_a_sweep_and_its_solver_at_once(tmp_path: Path) -> None:
    """Before: the solver ran on for 10 s after the driver's SIGTERM."""
    out = tmp_path / "s"
    driver = subprocess.Popen([sys.executable, "-m", "pyanalysis", "sweep", "--gamma", "1.0",
                               "--mesh", "16x16", "--periods", "30", "--out", str(out)],
                              cwd=PROJECT_DIR, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                              text=True)
    log = out / "Gamma1_sideWallsnoSlip" / SOLVER_LOG
    deadline = time.monotonic() + 60
    while not (log.is_file() and "Time = " in log.read_text()):
        assert time.monotonic() < deadline and driver.poll() is None
        time.sleep(0.05)
    started = time.monotonic()
    driver.send_signal(signal.SIGTERM)
    driver.communicate(timeout=60)
    assert driver.returncode == 130
    assert time.monotonic() - started < 5
