"""``python -m pyanalysis units``: caseParameters entries for a bed in SI units."""

from __future__ import annotations

import json
import math
import subprocess
import sys

import pytest

from pyanalysis.cli import main

# A 20 Hz bed: A = 2 mm, a box 6 mm x 6 mm, nu = 5e-3 m^2/s, T = 3 (g/omega)^2.
G, F = 9.81, 20.0
OMEGA = 2 * math.pi * F
UNIT = G / OMEGA**2
BED = ["--frequency", "20", "--amplitude", "0.002", "--width", "0.006", "--height", "0.006",
       "--nu", "5e-3", "--temperature", str(3 * (G / OMEGA) ** 2), "--g", "9.81"]


def test_units_prints_the_groups(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["units", *BED, "--si", "--json"]) == 0
    entries = json.loads(capsys.readouterr().out)
    assert entries["Gamma"] == pytest.approx(0.002 * OMEGA**2 / G, rel=1e-12)
    assert entries["L"] == pytest.approx(0.006 / UNIT, rel=1e-12)
    assert entries["R"] == pytest.approx(G**2 / (OMEGA**3 * 5e-3), rel=1e-12)
    assert entries["T"] == pytest.approx(3.0, rel=1e-12)
    assert entries["omega"] == pytest.approx(OMEGA, rel=1e-15)


def test_units_lines_are_case_parameter_entries(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["units", *BED]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert [line.split()[0] for line in lines] == ["Gamma", "R", "T", "L", "H"]
    assert all(line.endswith(";") for line in lines)


def test_units_bad_input_is_one_line() -> None:
    bad = [a if a != "5e-3" else "-1" for a in BED]
    result = subprocess.run([sys.executable, "-m", "pyanalysis", "units", *bad],
                            capture_output=True, text=True)
    assert result.returncode == 2
    assert result.stderr.strip().count("\n") == 0
    assert "nu" in result.stderr
