"""The scenes end to end on their -test runs (16 x 16, 2 periods), and the scene CLI."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import pytest

from pyanalysis.cli import main
from pyanalysis.experiments.scenes import SCENES, run_scene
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
