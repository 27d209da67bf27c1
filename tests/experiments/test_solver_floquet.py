"""The solver's Floquet multipliers against its own seeded growth, two independent measures.

Arnoldi on the one-period map (:mod:`pyanalysis.experiments.solver_floquet`) and the fit
of a seeded run's decay (:mod:`pyanalysis.analysis.growth`) share only the solver: if
either the linearisation, the symmetry restriction or the fit window were
wrong, the two exponents would part.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from pyanalysis.analysis.seeding import Seed
from pyanalysis.campaign import plan_cases, run_campaign
from pyanalysis.experiments.solver_floquet import solver_floquet
from pyanalysis.measures.sweep import measure_case

pytestmark = pytest.mark.solver

#: No-slip walls at Gamma = 2: at 16 x 16 the odd mode decays slowly
#: (about -0.006 per unit time), a real multiplier just inside the unit circle.
BOX = {"Gamma": 2.0, "sideWalls": "noSlip", "nx": 16, "nz": 16}


def test_leading_odd_multiplier_matches_the_seeded_decay(tmp_path: Path) -> None:
    floquet = solver_floquet(tmp_path / "floquet", BOX, settle_periods=20, count=3,
                             symmetry="odd")
    leading = floquet.multipliers[0]
    assert floquet.kinds[0] == "real positive" and abs(leading) < 1
    # The next mode is well separated, so the leading one is not a mixture
    assert abs(floquet.multipliers[1]) < abs(leading) - 0.1

    specs = plan_cases({"Gamma": [BOX["Gamma"]]},
                       {k: v for k, v in BOX.items() if k != "Gamma"}
                       | {"periods": 40, "writeEvery": 5, "averageFrom": 15}, Seed(amplitude=1e-3))
    row = run_campaign(specs, tmp_path / "seeded", measure_case, progress=False).rows[specs[0].name]
    seeded = row["measures"]
    assert seeded["growth_stderr"] < 1e-3
    # Measured: -0.00666 (Arnoldi) against -0.00647 +- 0.00003 (seeded, periods 11-40)
    assert abs(floquet.exponents[0] - seeded["growth_exponent"]) < 1e-3
