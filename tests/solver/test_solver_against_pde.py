"""The solver against the PDE: the x-uniform column, and the slowest odd mode between slip walls.

Between slip side walls the bouncing state is x-uniform, so the PDE analysis
(:mod:`pyanalysis.pde.stability`) gives the exact exponent of the mode
cos(pi x/L).  The solver's own multipliers come from Arnoldi on its
one-period map (:mod:`pyanalysis.experiments.solver_floquet`), restricted to perturbations
odd about x = L/2, the parity of that mode.  A seeded run is not used here:
the solver's slowest mode is a slowly turning complex pair, and the seeded
signal beats with it, so no window of it is one exponent (docs/pde.md).
"""

from __future__ import annotations

from pathlib import Path

import pytest

from pyanalysis.experiments.solver_floquet import solver_floquet
from pyanalysis.foam.case import make_case
from pyanalysis.foam.runner import run_case
from pyanalysis.measures.column import ColumnMeasures, measure_column
from pyanalysis.pde.base import periodic_state
from pyanalysis.pde.params import BedParameters, Grid
from pyanalysis.pde.stability import pde_stability

GAMMA = 1.6


@pytest.mark.slow
def test_slowest_odd_mode_approaches_the_pde_exponent(tmp_path: Path) -> None:
    """Measured: PDE -0.0460 (800 cells, 800 steps a period); solver
    -0.0384 at 32 x 32, -0.0435 at 64 x 64, the cheapest mesh within 0.005."""
    pde = pde_stability(BedParameters(gamma=GAMMA), [1]).exponents[0].exponent
    solver = solver_floquet(tmp_path, {"Gamma": GAMMA, "sideWalls": "slip", "nx": 64,
                                       "nz": 64}, settle_periods=20, count=2, symmetry="odd")
    assert abs(solver.exponents[0] - pde) < 0.005


@pytest.mark.slow
def test_the_velocity_forms_slowest_odd_mode_is_real_as_the_pdes(tmp_path: Path) -> None:
    """Measured: 0.785 real (-0.0385) at 32 x 32, the next 0.694 real; the PDE
    -0.0460 (0.749, real), the next real too.  The momentum form's is a
    complex pair there (0.780 +- 0.090i)."""
    pde = pde_stability(BedParameters(gamma=GAMMA), [1]).exponents[0].exponent
    solver = solver_floquet(tmp_path, {"Gamma": GAMMA, "sideWalls": "slip", "nx": 32, "nz": 32,
                                       "equationForm": "velocity"},
                            settle_periods=20, count=2, symmetry="odd")
    assert solver.kinds[0] == "real positive"
    assert abs(solver.exponents[0] - pde) < 0.01


def _column(path: Path, form: str) -> ColumnMeasures:
    case = make_case(path, Gamma=1.2, sideWalls="cyclic", nx=4, nz=64, periods=20,
                     averageFrom=18, writeEvery=10, equationForm=form)
    run_case(case)
    return measure_column(case)


def test_the_column_at_64_cells_has_the_pde_state_in_the_velocity_form_only(
        tmp_path: Path) -> None:
    """The x-uniform column at 64 cells in z, both equation forms, against the
    PDE's periodic state on 128 cells (within 0.001 of its limit in the probe's
    amplitude and phase, 1% below it in the density ratio).

    Measured (docs/pde.md): velocity form 22.47, 3.5050, -0.2891; momentum form
    20.90, 3.5039, -0.0725; PDE 22.79, 3.5125, -0.2922 (resolved: 23.01,
    3.512, -0.293).  The momentum form's captured shocks carry momentum
    jumps: its phase is 0.22 rad off.
    """
    state = periodic_state(BedParameters(gamma=1.2), Grid(128, 800)).summary()
    velocity = _column(tmp_path / "velocity", "velocity")
    momentum = _column(tmp_path / "momentum", "momentum")

    assert abs(velocity["probe_phase"] - state["probe_phase"]) < 0.02
    assert velocity["probe_amplitude"] == pytest.approx(state["probe_amplitude"], rel=0.005)
    assert velocity["density_ratio"] == pytest.approx(state["density_ratio"], rel=0.03)

    assert abs(momentum["probe_phase"] - state["probe_phase"]) > 0.1
    assert abs(momentum["density_ratio"] / state["density_ratio"] - 1) > 0.05
