"""The solver's seeded growth exponent against the PDE's own Floquet exponent (slow).

Between slip side walls the bouncing state is x-uniform, so the PDE analysis
(:mod:`pyanalysis.theory.pde_stability`) gives the exact exponent of the mode
cos(pi x/L) that the solver is seeded with; the solver's fit of that mode's
decay (:mod:`pyanalysis.growth`) must come close to it.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from pyanalysis.campaign import plan_cases, run_campaign
from pyanalysis.measures.sweep import measure_case
from pyanalysis.seeding import Seed
from pyanalysis.theory.pde_params import BedParameters
from pyanalysis.theory.pde_stability import pde_stability

GAMMA = 1.6


@pytest.mark.slow
def test_seeded_slip_mode_decays_at_the_pde_rate(tmp_path: Path) -> None:
    """Measured: PDE -0.0457 (800 cells, 800 steps); solver 32 x 32, backward,
    -0.0485 (periods 18-25); 16 x 16 gives -0.035, 64 x 64 -0.051."""
    pde = pde_stability(BedParameters(gamma=GAMMA), [1]).exponents[0].exponent
    specs = plan_cases({"Gamma": [GAMMA]},
                       {"sideWalls": "slip", "nx": 32, "nz": 32, "periods": 40,
                        "writeEvery": 5, "averageFrom": 15}, Seed(shape="mode", m=1))
    row = run_campaign(specs, tmp_path, measure_case, progress=False).rows[specs[0].name]
    seeded = row["measures"]
    assert seeded["growth"]["signal"] == "rho mode m = 1 over the box"
    assert abs(seeded["growth_exponent"] - pde) < 0.005
