"""The model's options: the plate-contact multiplier and physical units."""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest

from pyanalysis.foam import list_times, make_case, read_field, read_probes, run_case
from pyanalysis.theory import bounce

SMALL = dict(nx=8, nz=8, periods=3, averageFrom=1, writeEvery=1)


def contact_events(case: Path, kind: str) -> np.ndarray:
    log = (case / "log.vibratedBedFoam").read_text()
    return np.array([float(t) for t in re.findall(rf"the bed {kind} at t = (\S+)", log)])


def test_plate_contact_follows_the_bouncing_ball(tmp_path: Path) -> None:
    """Launch and landing of the solver's block against the ball of section 1."""
    gamma = 1.2
    case = make_case(tmp_path / "case", Gamma=gamma, plateContact=True, **SMALL)
    run_case(case)
    ball = bounce(gamma)
    step = 2 * math.pi / 100  # maxDeltaT: period/samplesPerPeriod
    launches, landings = contact_events(case, "leaves the plate"), contact_events(case, "lands")
    cycles = 2 * math.pi * np.arange(3)
    assert len(launches) == len(landings) == 3
    # Events are seen at the first step after them.
    assert np.all((launches - (ball.t0 + cycles) >= 0) & (launches - (ball.t0 + cycles) < step))
    assert np.all((landings - (ball.t1 + cycles) >= -1e-9) & (landings - (ball.t1 + cycles) < step))


def test_plate_contact_keeps_a_weakly_driven_bed_fixed(tmp_path: Path) -> None:
    """Gamma < 1 with lambda: the plate holds the bed, rho0 and v = 0 stay exact."""
    case = make_case(tmp_path / "case", Gamma=0.9, plateContact=True, **SMALL)
    run_case(case)
    last = list_times(case)[-1]
    assert contact_events(case, "leaves the plate").size == 0
    assert np.abs(read_field(case, last, "U")).max() < 1e-12
    assert np.abs(read_field(case, last, "rho") - 1).max() < 1e-12


def test_physical_units_give_the_same_dimensionless_flow(tmp_path: Path) -> None:
    """A 20 Hz bed in SI units is the dimensionless scene, rescaled."""
    g, omega = 9.81, 2 * math.pi * 20
    scene = dict(Gamma=1.2, nx=16, nz=16, periods=2, averageFrom=1, writeEvery=1)
    model = make_case(tmp_path / "model", **scene)
    physical = make_case(tmp_path / "physical", g=g, omega=omega, **scene)
    run_case(model)
    run_case(physical)

    log = (physical / "log.vibratedBedFoam").read_text()
    line = re.search(r"^Dimensionless groups.*$", log, flags=re.M).group(0)
    groups = dict(re.findall(r"\b(Gamma|L|H|R|T) = ([-0-9.e]+)", line))
    assert {k: float(v) for k, v in groups.items()} == pytest.approx(
        {"Gamma": 1.2, "L": 10, "H": 10, "R": 10, "T": 10}, rel=1e-9)

    # The two runs are the same to 1e-7, not to round-off: while controlDict
    # is read, #eval expands $omega at 7 significant digits (v1912 applies
    # writePrecision only afterwards), which shifts the first time step of the
    # SI run by 5e-8 relative.
    a, b = read_probes(model, "U"), read_probes(physical, "U")
    assert np.allclose(b.time * omega, a.time, rtol=1e-7)
    velocity_unit = g / omega
    scale = np.abs(a.values).max()
    assert np.abs(b.values / velocity_unit - a.values).max() < 1e-5 * scale


def test_drive_is_any_function1(tmp_path: Path) -> None:
    """A table drive that cancels gravity leaves a uniform bed exactly at rest."""
    case = make_case(tmp_path / "case", Gamma=1.2, **SMALL)
    path = case / "constant" / "granularProperties"
    text, count = re.subn(r"^drive\s*\{.*?^\}", "drive table ((0 1) (100 1));", path.read_text(),
                          flags=re.M | re.S)
    assert count == 1
    path.write_text(text)
    run_case(case)
    assert "Gamma = 1," in (case / "log.vibratedBedFoam").read_text()
    last = list_times(case)[-1]
    assert np.abs(read_field(case, last, "U")).max() < 1e-12
    assert np.abs(read_field(case, last, "rho") - 1).max() < 1e-12
