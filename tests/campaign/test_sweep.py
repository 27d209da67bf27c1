"""Sweeps on real solver output: parsers, a kill and a restart, a failing case."""

from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import meshio
import numpy as np
import pytest

from pyanalysis.analysis.seeding import Seed
from pyanalysis.campaign import CaseSpec, plan_cases, read_results, run_campaign
from pyanalysis.experiments.sweep_report import PDE_CACHE, gather
from pyanalysis.foam import list_times, read_total_mass
from pyanalysis.foam.environment import PROJECT_DIR
from pyanalysis.foam.executors import PID_FILE
from pyanalysis.foam.tables import read_mode_projection
from pyanalysis.measures.sweep import MEAN_FLOW_VTU, measure_case
from pyanalysis.reports.sweep import write_report

pytestmark = pytest.mark.solver

TINY = {"nx": 12, "nz": 12, "periods": 6, "averageFrom": 2, "writeEvery": 2}


def test_sweep_parsers_read_what_the_solver_wrote(tmp_path: Path) -> None:
    seed = Seed(field="rho", shape="mode", m=2, amplitude=1e-2)
    specs = plan_cases({"Gamma": [0.9, 1.3], "sideWalls": ["cyclic"]}, TINY | {"periods": 16},
                       seed)
    summary = run_campaign(specs, tmp_path, measure_case, workers=2, progress=False)
    assert summary.failed == [] and len(summary.done) == 2
    table = read_results(tmp_path)
    for spec in specs:
        case = tmp_path / spec.name
        row = table["cases"][spec.name]["measures"]
        mass = read_total_mass(case)
        time, modes = read_mode_projection(case)
        # One row per time step in both function objects (12 and 17 digits);
        # the seeded mode m = 2 is cos(2 pi x/L) times 1% of the mean density,
        # whose projection is half of that (the mean of cos^2).
        assert time.shape == mass.time.shape
        assert np.allclose(time, mass.time, rtol=1e-11, atol=0)
        assert row["steps"] == mass.time.size and row["cell_steps"] == 144 * mass.time.size
        assert modes["cos2(rho)"][0] == pytest.approx(5e-3, rel=0.05)
        assert abs(modes["cos1(rho)"][0]) < 1e-6
        assert abs(row["mass_drift"]) < 1e-10
        assert row["growth"]["signal"] == "rho mode m = 2 over the box"
        rms = row["growth"]["period_rms"]
        assert len(rms) == 16
        # Below the Floquet onset of m = 2 (1.556) the seeded mode decays,
        # by 15-25 times in 16 periods on 12 x 12 (the first-order Euler
        # step of the old template damped it 200 times in 8).
        assert rms[-1] < 0.1 * rms[0]
        # 16 periods leave 6 after the settling ones: an exponent, or its named absence
        assert row["growth"]["no_result"] or row["growth_exponent"] < 0
        # The VTU holds the full-precision mean flux of the last write.
        vtu = meshio.read(case / MEAN_FLOW_VTU)
        assert vtu.cells[0].data.shape == (144, 4)
        flux = np.asarray(vtu.cell_data["rhoUMean"][0])
        assert flux.shape == (144, 3)
        assert np.max(np.abs(vtu.cell_data["psi"][0])) == pytest.approx(row["A"], rel=1e-12)
        manifest = json.loads((tmp_path / f"{spec.name}.json").read_text())
        assert len(manifest["solver"]["sha1"]) == 40 and manifest["revision"]
        assert manifest["parameters"]["Gamma"] == spec.point["Gamma"]
        assert manifest["seed"]["m"] == 2

    # The report reads the same folder: theory onsets beside the simulations.
    # A quarter of the PDE's resolving grid keeps the test short; the value
    # checked is the theory command's at the same grid.
    gathered = gather(tmp_path, frames=3, pde_fineness=0.25)
    report = write_report(gathered, tmp_path).read_text()
    assert "| averaged theory, m = 1 | 1.118 |" in report
    assert "| floquet theory, m = 1 | 1.183 |" in report
    assert "vertical n pi c/H = 0.993" in report
    for figure in ("amplitude.png", "growth.png", "wavenumber.png", "animation.gif"):
        assert (tmp_path / figure).stat().st_size > 1000
    # The seeded mode cos(2 pi x/L) between periodic sides is the PDE's cyclic
    # m = 1 (tests/experiments/test_sweep_report.py: the values are the theory
    # commands' own)
    (point,) = [t for t in gathered.theories["cyclic"] if t.gamma == 1.3]
    assert point.modes == (2,) and point.pde_m == 2 and point.pde is not None
    assert "| 1.300 |" in report and f"{point.pde:.4f}" in report
    # A second report computes no PDE state again
    cached = (tmp_path / PDE_CACHE).read_bytes()
    again = gather(tmp_path, animate="", pde_fineness=0.25)
    assert (tmp_path / PDE_CACHE).read_bytes() == cached
    assert again.theories == gathered.theories


#: Long enough that a solver left running by a killed driver is still running
#: when the rerun stops it, also on a loaded machine.
PERIODS = 40


def _sweep_command(out: Path) -> list[str]:
    return [sys.executable, "-m", "pyanalysis", "sweep", "--gamma", "0.9,1.0,1.1",
            "--mesh", "16x16", "--periods", str(PERIODS), "--set", "writeEvery=1",
            "--set", "averageFrom=4", "--workers", "1", "--out", str(out)]


def _wait_for(condition, timeout: float = 120.0) -> None:
    deadline = time.monotonic() + timeout
    while not condition():
        assert time.monotonic() < deadline, "timed out"
        time.sleep(0.1)


@pytest.mark.parametrize("kill", [signal.SIGTERM, signal.SIGKILL], ids=["SIGTERM", "SIGKILL"])
def test_killed_sweep_resumes_without_losing_or_repeating_cases(tmp_path: Path,
                                                                kill: signal.Signals) -> None:
    out = tmp_path / "sweep"
    first, second = out / "Gamma0.9_sideWallsnoSlip", out / "Gamma1_sideWallsnoSlip"
    proc = subprocess.Popen(_sweep_command(out), cwd=PROJECT_DIR, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)

    def one_done_and_second_written() -> bool:
        if not (out / "results.json").is_file():
            return False
        cases = read_results(out)["cases"]
        return (cases.get(first.name, {}).get("status") == "done" and second.is_dir()
                and len(list_times(second)) >= 3)

    _wait_for(one_done_and_second_written)
    proc.send_signal(kill)
    stdout, _ = proc.communicate(timeout=60)
    pid = int((second / PID_FILE).read_text())
    if kill == signal.SIGTERM:
        assert proc.returncode == 130
        assert "interrupted: 1 done" in stdout
        # The interrupted solver was stopped with the sweep, not left running.
        with pytest.raises(ProcessLookupError):
            os.killpg(pid, 0)
    done_log = first / "log.vibratedBedFoam"
    stamp = done_log.stat().st_mtime_ns
    # The last write may have been cut short by the kill: the resumed run
    # starts from the latest whole one, at most the last write.
    times = [float(t) for t in list_times(second)]

    rerun = subprocess.run(_sweep_command(out), cwd=PROJECT_DIR, capture_output=True,
                           text=True, timeout=300)
    assert rerun.returncode == 0, rerun.stderr
    # A solver that a killed driver left running was stopped before the resume.
    with pytest.raises(ProcessLookupError):
        os.killpg(pid, 0)
    assert "2 done, 0 failed, 1 already settled" in rerun.stdout
    assert done_log.stat().st_mtime_ns == stamp, "a finished case ran again"
    cases = read_results(out)["cases"]
    assert all(row["status"] == "done" for row in cases.values()) and len(cases) == 3
    # The cut-short case continued from its last written time, not from 0.
    assert (second / "log.vibratedBedFoam.interrupted-1").is_file()
    resumed = (second / "log.vibratedBedFoam").read_text()
    first_step = float(resumed.split("\nTime = ", 1)[1].split()[0])
    if kill == signal.SIGTERM:
        assert times[-2] < first_step < times[-1] + 1.0
    else:
        # The left-over solver wrote on until the rerun stopped it.
        assert times[-2] < first_step
    mass = read_total_mass(second)
    assert np.all(np.diff(mass.time) > 0)
    assert mass.time[-1] == pytest.approx(PERIODS * 2 * math.pi)
    assert np.max(np.abs(mass.values / mass.values[0] - 1)) < 1e-10


def test_failing_case_is_recorded_and_the_others_finish(tmp_path: Path) -> None:
    # The momentum form (the velocity form's maxCo is at most 1)
    diverging = {"Gamma": 3.0, "equationForm": "momentum", "maxCo": 50, "maxAcousticCo": 500,
                 "samplesPerPeriod": 2, "nx": 16, "nz": 16, "periods": 4, "averageFrom": 1, "writeEvery": 1}
    specs = [CaseSpec("diverging", {"Gamma": 3.0}, diverging),
             CaseSpec("fine0", {"Gamma": 0.9}, TINY | {"Gamma": 0.9}),
             CaseSpec("fine1", {"Gamma": 1.2}, TINY | {"Gamma": 1.2})]
    summary = run_campaign(specs, tmp_path, measure_case, workers=2, progress=False)
    assert summary.failed == ["diverging"]
    assert sorted(summary.done) == ["fine0", "fine1"]
    assert "1 failed" in summary.line
    row = read_results(tmp_path)["cases"]["diverging"]
    assert row["status"] == "failed" and "rho <= 0" in row["reason"]
    assert row["log"].endswith("log.vibratedBedFoam")
    # A second run leaves the failure recorded and runs nothing.
    again = run_campaign(specs, tmp_path, measure_case, workers=2, progress=False)
    assert again.done == [] and again.failed == [] and len(again.skipped) == 3
