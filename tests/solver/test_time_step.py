"""The adaptive time step honours both the flow and the acoustic Courant limits."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from pyanalysis.foam import make_case, run_case


@pytest.mark.parametrize(("max_co", "max_acoustic_co"), [(0.5, 2.0), (1.0, 0.4)])
def test_courant_limits(tmp_path: Path, max_co: float, max_acoustic_co: float) -> None:
    case = make_case(tmp_path / "case", Gamma=1.2, nx=16, nz=16, periods=2, averageFrom=1,
                     writeEvery=2, maxCo=max_co, maxAcousticCo=max_acoustic_co,
                     samplesPerPeriod=10)
    run_case(case)
    log = (case / "log.vibratedBedFoam").read_text()
    # Each step prints the Courant numbers of the last step, then its own step.
    courant = np.array(re.findall(r"Courant Number max: (\S+) acoustic: (\S+)", log), dtype=float)
    steps = np.array(re.findall(r"^deltaT = (\S+)", log, flags=re.M), dtype=float)
    growth = steps[1:] / steps[:-1]
    flow, acoustic = courant[1:, 0] * growth, courant[1:, 1] * growth
    # Written times are hit exactly (whole periods for the averages): OpenFOAM
    # rounds the steps to the next write to a whole number n, which can
    # stretch a step by 1/(2n), under 5% with 10 or more steps per write.
    assert flow.max() <= 1.05 * max_co
    assert acoustic.max() <= 1.05 * max_acoustic_co
    # One of the two limits binds, or the cap period/samplesPerPeriod does.
    binding = np.maximum(flow / max_co, acoustic / max_acoustic_co)
    assert np.median(binding) > 0.9 or steps.max() >= 0.99 * 2 * np.pi / 10


def test_solver_tolerance_stops_the_final_solves(tmp_path: Path) -> None:
    iterations = {}
    for tolerance in (1e-10, 1e-4):
        case = make_case(tmp_path / f"tol{tolerance:g}", Gamma=1.2, nx=16, nz=16, periods=1,
                         averageFrom=0, writeEvery=1, solverTolerance=tolerance)
        run_case(case)
        log = (case / "log.vibratedBedFoam").read_text()
        # The U solves: every one converged to the tolerance
        found = re.findall(r"Solving for U[xz], Initial residual = (\S+), "
                           r"Final residual = (\S+), No Iterations (\d+)", log)
        initial, final, count = np.array(found, dtype=float).T
        assert np.all((final <= tolerance) | (initial <= tolerance))
        iterations[tolerance] = count.sum()
    assert iterations[1e-4] < 0.7 * iterations[1e-10]
