"""The scenes end to end on their -test runs (16 x 16, 2 periods), and the scene CLI."""

from __future__ import annotations

import json
import math
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import pytest

import pyanalysis.experiments.scenes as scenes
from pyanalysis.cli import main
from pyanalysis.experiments.scenes import SCENES, run_scene, scene_dir
from pyanalysis.foam.environment import PROJECT_DIR
from pyanalysis.foam.executors import PID_FILE
from pyanalysis.reports.scene import FIGURES, write_report

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def _numbers(obj: Any) -> list[float]:
    if isinstance(obj, dict):
        return [x for v in obj.values() for x in _numbers(v)]
    if isinstance(obj, list):
        return [x for v in obj for x in _numbers(v)]
    if isinstance(obj, (int, float)) and not isinstance(obj, bool):
        return [float(obj)]
    return []


@pytest.fixture(scope="module")
def test_report(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict[str, Any]]:
    for name in SCENES:
        run_scene(name, test=True, progress=False)
    out = tmp_path_factory.mktemp("scenes")
    write_report(out, list(SCENES), test=True)
    return out, json.loads((out / "summary.json").read_text())


@pytest.mark.solver
def test_report_writes_every_figure(test_report: tuple[Path, dict[str, Any]]) -> None:
    out, summary = test_report
    for name in SCENES:
        assert summary[name]["figures"] == list(FIGURES[name])
        for figure in FIGURES[name]:
            assert (out / figure).read_bytes()[:8] == PNG_SIGNATURE


@pytest.mark.solver
@pytest.mark.parametrize("name, gamma", [("bouncing", 0.9), ("convection", 1.2)])
def test_summary_of_a_test_run(test_report: tuple[Path, dict[str, Any]], name: str,
                               gamma: float) -> None:
    s = test_report[1][name]
    assert s["Gamma"] == gamma
    assert s["mesh"] == [16, 16] and s["periods"] == 2
    assert all(math.isfinite(x) for x in _numbers(s))
    # The solver conserves mass to round-off, however short the run.
    assert abs(s["mass"]["relative_drift"]) < 1e-10
    assert s["probe"]["amplitude"] > 0 and s["mean_flow"]["A"] > 0
    assert s["mach"]["max"] > 0 and s["density_ratio"]["max"] > 1
    assert [w["end_period"] for w in s["settling"]["windows"]] == pytest.approx([1.0, 2.0])


@pytest.mark.parametrize("argv", [["scene", "run", "nope"],
                                  ["scene", "report", "--out", "unused", "nope"],
                                  ["scene", "run", "bouncing", "--np", "0"]])
def test_cli_rejects_bad_input_in_one_line(argv: list[str], capsys: pytest.CaptureFixture[str]
                                           ) -> None:
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "out of range" in err


def _start_scene_run() -> tuple[subprocess.Popen[str], int]:
    """``scene run bouncing --test`` in a process group of its own, and its solver's group,
    once the solver runs."""
    proc = subprocess.Popen([sys.executable, "-m", "pyanalysis", "scene", "run", "bouncing",
                             "--test"], cwd=PROJECT_DIR, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, start_new_session=True)
    case = scene_dir("bouncing")

    def solver() -> int | None:
        # The pid file of an earlier run may be left: its process is gone.
        try:
            pid = int((case / PID_FILE).read_text())
            # Allrun -test works in the test folder
            running = Path(f"/proc/{pid}/cwd").resolve() == (case / "test").resolve()
        except (OSError, ValueError):
            return None
        return pid if running and (case / "test" / "log.vibratedBedFoam").is_file() else None

    deadline = time.monotonic() + 60
    while (pid := solver()) is None:
        assert time.monotonic() < deadline and proc.poll() is None, proc.communicate()
        time.sleep(0.05)
    return proc, pid


@pytest.mark.solver
@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_a_stopped_scene_run_stops_its_solver_and_says_so(sig: signal.Signals) -> None:
    """Before: the solver ran on (its own session); SIGINT printed a traceback, SIGTERM
    exited 143 without a word."""
    proc, solver = _start_scene_run()
    os.killpg(proc.pid, sig)  # as a terminal's Ctrl-C does, to the whole foreground group
    stdout, stderr = proc.communicate(timeout=60)
    assert proc.returncode == 130
    assert "interrupted" in stdout and "run again" in stdout
    assert "Traceback" not in stderr
    with pytest.raises(ProcessLookupError):
        os.killpg(solver, 0)


@pytest.mark.solver
def test_a_second_run_of_a_scene_is_refused_and_the_first_finishes(
        capsys: pytest.CaptureFixture[str]) -> None:
    """Before: the second's clean-up deleted the first's case under its solver."""
    proc, _ = _start_scene_run()
    assert main(["scene", "run", "bouncing", "--test"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and f"in use by process {proc.pid}" in err
    stdout, stderr = proc.communicate(timeout=120)
    assert proc.returncode == 0, stderr
    assert stdout.strip() == str(scene_dir("bouncing") / "test")


@pytest.mark.solver
def test_a_report_on_probes_of_nans_names_them(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                               capsys: pytest.CaptureFixture[str]) -> None:
    """Before: "the tone is too slow for the record"."""
    if not (scene_dir("bouncing") / "test" / "postProcessing").is_dir():
        run_scene("bouncing", test=True, progress=False)
    shutil.copytree(scene_dir("bouncing") / "test", tmp_path / "bouncing" / "test")
    for probe in (tmp_path / "bouncing" / "test" / "postProcessing" / "probes").glob("*/U"):
        lines = probe.read_text().splitlines()
        probe.write_text("\n".join(line if line.startswith("#") else
                                   line.split()[0] + " (nan nan nan)" * 3 for line in lines))
    monkeypatch.setattr(scenes, "scene_dir", lambda name: tmp_path / name)
    assert main(["scene", "report", "--test", "--out", str(tmp_path / "report"), "bouncing"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "are not finite" in err and "probes/*/U" in err
