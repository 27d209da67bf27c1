"""``python -m pyanalysis study run``: its exit status and its limits, without the solver."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

import pyanalysis.experiments.study as study
import pyanalysis.reports.study as report
from pyanalysis.cli import main


def test_a_study_with_a_failed_run_exits_1(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                           capsys: pytest.CaptureFixture[str]) -> None:
    """Before: "37 runs, 1 failed" and exit status 0, where a sweep exits 1."""
    records = [{"scene": "convection", "name": "a"},
               {"scene": "convection", "name": "b", "failed": "not measurable: too short"}]

    def run_study(*args: Any, **kwargs: Any) -> tuple[list[dict[str, Any]], bool]:
        return records, False

    monkeypatch.setattr(study, "run_study", run_study)
    monkeypatch.setattr(study, "analyse_study", lambda results: {"convection": {"pareto": ["a"]}})
    monkeypatch.setattr(report, "write_study", lambda out, analysis, meta: [])
    assert main(["study", "run", "--scenes", "convection", "--out", str(tmp_path)]) == 1
    assert "2 runs, 1 failed" in capsys.readouterr().out
    records.pop()
    assert main(["study", "run", "--scenes", "convection", "--out", str(tmp_path)]) == 0


def test_a_study_over_the_cell_limit_says_how_to_raise_it(tmp_path: Path,
                                                          capsys: pytest.CaptureFixture[str]
                                                          ) -> None:
    """Before: "raise the limit on cells to run it", and study had no option for it."""
    from pyanalysis.foam import solver_available

    if not solver_available():
        pytest.skip("the limits follow the check that the solver is built")
    argv = ["study", "run", "--scenes", "convection", "--out", str(tmp_path / "o"),
            "--coarsest", "8", "--finest", "32", "--middle", "8"]
    assert main(argv + ["--max-cells", "500"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "at most max_cells = 500" in err and "--max-cells" in err
    assert not (tmp_path / "o").exists()
