"""A periodic-sides sweep against the model's own linear theory at the same wavenumber (slow).

Between periodic sides the seed odd about x = L/2 excites sin(2 pi x/L) and
sin(4 pi x/L); the first decays slowest, so the fitted exponent is the PDE's
at k = 2 pi/L about the x-uniform bouncing state.  Measured at 32 x 32, 40
periods, momentum form (docs: the sweep report against the three theories):
simulated minus PDE is +0.0008 at Gamma = 1.2 and +0.0089 at 2.0, 1.0% and
8.6% of the PDE's -0.0841 and -0.1035; the gap grows with the drive, with
the shocks.  The test holds the mesh to 10%.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from pyanalysis.analysis.seeding import Seed
from pyanalysis.campaign import plan_cases, run_campaign
from pyanalysis.experiments.sweep_report import gather, simulated_rate
from pyanalysis.measures.sweep import measure_case

pytestmark = [pytest.mark.solver, pytest.mark.slow]

#: The largest relative gap at 32 x 32 that the test allows
TOLERANCE = 0.10


def test_a_periodic_sweep_at_32_squared_is_within_ten_percent_of_the_pde(tmp_path: Path) -> None:
    # The CLI's default seed: rho, 1e-2, odd about x = L/2
    specs = plan_cases({"Gamma": [1.2, 2.0], "sideWalls": ["cyclic"]},
                       {"nx": 32, "nz": 32, "periods": 40}, Seed())
    summary = run_campaign(specs, tmp_path, measure_case, workers=2, progress=False)
    assert summary.failed == []
    report = gather(tmp_path, animate="")
    rows, theories = report.sides["cyclic"], report.theories["cyclic"]
    for row, theory in zip(rows, theories):
        rate, err = simulated_rate(row)
        assert rate is not None and err is not None and theory.pde is not None
        assert theory.pde_m == 2  # k = 2 pi/L
        assert abs(rate - theory.pde) <= TOLERANCE * abs(theory.pde), (row["Gamma"], rate,
                                                                        theory.pde)
    # Both decay faster as the drive grows, the PDE more so
    (low, high), (t_low, t_high) = rows, theories
    assert simulated_rate(high)[0] < simulated_rate(low)[0]
    assert t_high.pde is not None and t_low.pde is not None and t_high.pde < t_low.pde
