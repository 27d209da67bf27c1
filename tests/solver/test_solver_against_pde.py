"""The solver's slowest odd mode between slip walls against the PDE's Floquet exponent (slow).

Between slip side walls the bouncing state is x-uniform, so the PDE analysis
(:mod:`pyanalysis.pde.stability`) gives the exact exponent of the mode
cos(pi x/L).  The solver's own multipliers come from Arnoldi on its
one-period map (:mod:`pyanalysis.experiments.solver_floquet`), restricted to perturbations
odd about x = L/2, the parity of that mode.  A seeded run is not used here:
the solver's slowest mode is a slowly turning complex pair, and the seeded
signal beats with it, so no window of it is one exponent (README).
"""

from __future__ import annotations

from pathlib import Path

import pytest

from pyanalysis.experiments.solver_floquet import solver_floquet
from pyanalysis.pde.params import BedParameters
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
