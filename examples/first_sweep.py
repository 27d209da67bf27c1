"""A first sweep from Python: does a seeded perturbation grow, below and above the onset?

The paper's bed (R = T = 10, a 10 x 10 box, no-slip walls, units g = omega =
1: time in drive periods / 2 pi) is driven at Gamma = 1.0 and 1.2.  Each case
starts from the uniform state plus a small density perturbation odd about the
middle of the box (the default :class:`pyanalysis.Seed`), and the growth
exponent of that perturbation, per unit time, says whether rolls set in.
Beside the simulation: the paper's averaged onset Gamma_c (eq. 11) and the
exponent of the full equations' x-uniform state at Gamma = 1.2 (a coarse
grid: a sketch, not a converged number).  Last, a figure: the density and
velocity of the Gamma = 1.2 case at its last write, read through VTK's
OpenFOAM reader as ParaView reads it (``OUT/fields.png``).

Run, after ``./Allwmake``::

    .venv/bin/python examples/first_sweep.py [OUT]

Cost: two cases of 16 x 16 cells for 20 periods (the growth fit leaves the
first 10 out), one PDE exponent and one picture, about 40 seconds on one core.  The cases
go to OUT (default ``runs/first_sweep``); a second run finds them done and
only prints.
"""

import sys
from pathlib import Path

import pyanalysis as pa
from pyanalysis.reports.snapshot import render_snapshot

out = sys.argv[1] if len(sys.argv) > 1 else "runs/first_sweep"

settings = pa.case_settings(mesh=(16, 16), periods=20)
summary = pa.run_sweep({"Gamma": [1.0, 1.2]}, out, settings)
for name, row in summary.rows.items():
    measures = row["measures"]
    print(f"{name}: growth exponent {measures['growth_exponent']:+.4f}, "
          f"mean-flow amplitude A = {measures['A']:.3g}")

theory = pa.onset(pa.ModelParameters(R=10.0, T=10.0, L=10.0))
print(f"the paper's averaged onset: Gamma_c = {theory.gamma_c:.4f}")

pde = pa.pde_stability(pa.BedParameters(gamma=1.2), [1], grid=pa.Grid(64, 400), count=1)
print(f"the full equations at Gamma = 1.2 (64 cells): exponent {pde.exponents[0].exponent:+.4f}")

picture = render_snapshot(Path(out) / "Gamma1.2_sideWallsnoSlip", Path(out) / "fields.png")
print(f"the Gamma = 1.2 case's last write: {picture}")
