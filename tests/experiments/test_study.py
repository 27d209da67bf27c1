"""A tiny speed-accuracy study end to end: runs, errors, order, Pareto front, files, resume."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest

from pyanalysis.experiments.study import analyse_study, run_study, study_plan
from pyanalysis.reports.study import write_study

pytestmark = pytest.mark.solver

META = {"periods": 3, "spin_up": 1, "date": "today", "machine": "test", "commit": "test"}


def test_tiny_study(tmp_path: Path) -> None:
    plan = study_plan(("convection",), meshes=(8, 16, 32), middle=8, presets=False)
    results, interrupted = run_study(tmp_path, plan, periods=3, spin_up=1, progress=False)
    assert not interrupted
    assert len(results) == len(plan)
    # On 8 x 8 the central face density of the enthalpy equation empties a
    # cell (the time step collapses, a named failure): recorded as a failure,
    # the rest analysed without it.
    failed = {r["label"]: r["failed"] for r in results if "failed" in r}
    assert set(failed) == {"linear"}
    assert all("the run is dying" in reason for reason in failed.values())
    analysis = analyse_study(results)["convection"]

    mesh = [r for r in analysis["runs"] if r["group"] == "mesh"]
    assert [r["cells"] for r in mesh] == [64, 256, 1024]
    # Refinement brings the probe's amplitude towards the reference.
    errors = [r["errors"]["probe_amplitude"] for r in mesh]
    assert errors[0] > errors[1] > errors[2]
    for r in analysis["runs"]:
        if "failed" in r:
            continue
        assert r["mass_deviation"] < 1e-10
        assert r["cell_steps_per_cpu_s"] > 0
    # A smaller Courant limit takes more steps on the same mesh.
    courant = {r["label"]: r["steps"] for r in analysis["runs"]
               if r["group"] == "Courant" and "failed" not in r}
    assert courant["Co 0.2 acoustic 0.8"] > courant["Co 1 acoustic 4"]

    # No run off the front is both cheaper and more accurate than one on it.
    front = [r for r in analysis["runs"] if r["name"] in analysis["pareto"]]
    for f in front:
        assert not any(r["cpu_s"] < f["cpu_s"] and r["error"] < f["error"]
                       for r in analysis["runs"] if "failed" not in r)

    files = write_study(tmp_path, {"convection": analysis}, META)
    table = json.loads(files[1].read_text())
    assert math.isfinite(table["scenes"]["convection"]["reference"]["probe_amplitude"]["value"])
    assert files[2].read_bytes()[:4] == b"\x89PNG"
    assert "| mesh | 32x32 | 1024 |" in files[0].read_text()

    # Resuming reruns nothing: the runs' logs are left as they were.
    stamps = {p: p.stat().st_mtime_ns for p in tmp_path.glob("convection/*/log.vibratedBedFoam")}
    assert len(stamps) == len(plan)
    again, _ = run_study(tmp_path, plan, periods=3, spin_up=1, progress=False)
    assert {p: p.stat().st_mtime_ns for p in stamps} == stamps
    assert [r.get("probe_amplitude") for r in again] == [r.get("probe_amplitude") for r in results]

    # --remeasure measures the finished runs again from their files (after a change to the
    # measures), still without running them; a plain resume keeps the recorded measures.
    table = tmp_path / "convection" / "results.json"
    recorded = json.loads(table.read_text())
    first = plan[0].name
    recorded["cases"][first]["measures"]["probe_amplitude"] = -1.0
    table.write_text(json.dumps(recorded))
    reused, _ = run_study(tmp_path, plan, periods=3, spin_up=1, progress=False)
    assert reused[0]["probe_amplitude"] == -1.0
    remeasured, _ = run_study(tmp_path, plan, periods=3, spin_up=1, progress=False, remeasure=True)
    assert remeasured[0]["probe_amplitude"] == results[0]["probe_amplitude"]
    assert {p: p.stat().st_mtime_ns for p in stamps} == stamps
