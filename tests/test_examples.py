"""The examples run as a user runs them, and print what they say they print."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"

pytestmark = pytest.mark.solver


def test_first_sweep_runs_and_reports_both_drives(tmp_path: Path) -> None:
    result = subprocess.run([sys.executable, str(EXAMPLES / "first_sweep.py"), str(tmp_path / "s")],
                            capture_output=True, text=True, timeout=600)
    assert result.returncode == 0, result.stderr
    lines = result.stdout.splitlines()
    assert [line.split(":")[0] for line in lines[:2]] == ["Gamma1_sideWallsnoSlip",
                                                         "Gamma1.2_sideWallsnoSlip"]
    assert "Gamma_c = 1.1185" in lines[2]
    assert lines[-1].endswith("fields.png") and (tmp_path / "s" / "fields.png").stat().st_size > 10000
