"""The solver's x-uniform column against the PDE's resolved periodic state, both equation forms.

Physics: the paper's scene (R = T = 10, H = L = 10, b = chi = 0) between
periodic side walls, 4 cells wide, so that the bouncing state is the 1D
state of :func:`pyanalysis.pde.base.periodic_state`.  Each run lasts
20 periods from the uniform bed; :func:`pyanalysis.measures.column.measure_column`
takes the last two (the column repeats to 1e-3 by then).  The reference is
the PDE on its resolving grid (800 cells and 800 steps a period at
Gamma = 1.2; 0.3% from its own limit in the exponent, 0.1% in the density
ratio).

Run:  .venv/bin/python benchmarks/column_against_pde.py [--gamma 1.2 2.0]
          [--cells 32 64 128 256 512] [--out runs/column]

Measures, written as ``column.md`` and ``column.json`` in ``--out``:

- the mesh series at the default step (both Courant limits as the template
  sets them) for ``equationForm velocity`` (the default) and ``momentum``:
  density ratio, largest density, Mach number, centre-probe amplitude and
  phase, and their errors against the PDE;
- the time step alone refined at 64 cells (both Courant limits divided by
  2 and 4) for the velocity form;
- observed orders from each three successive refinements.

One core; about 40 minutes with the defaults (the 512-cell runs are most
of it).  Runs already in ``--out`` are measured again, not rerun.
"""

from __future__ import annotations

import argparse
import json
import math
import subprocess
import time
from pathlib import Path
from typing import Any

from pyanalysis.analysis.convergence import phase_difference, richardson
from pyanalysis.campaign.provenance import provenance
from pyanalysis.foam import make_case
from pyanalysis.foam.environment import environ_with_foam, require_solver
from pyanalysis.measures.column import measure_column
from pyanalysis.pde.base import periodic_state
from pyanalysis.pde.params import BedParameters

OUTPUTS = ("density_ratio", "max_density", "mach", "probe_amplitude", "probe_phase")
#: Outputs compared as relative errors; the phase is compared in radians
RELATIVE = ("density_ratio", "max_density", "mach", "probe_amplitude")
FORMS = ("velocity", "momentum")
TIME_REFINEMENTS = (1, 2, 4)
TEMPLATE_MAX_CO, TEMPLATE_MAX_ACOUSTIC_CO = 0.5, 2.0


def pde_reference(gamma: float, out: Path) -> dict[str, float]:
    """The resolved PDE state's outputs, cached in ``out``."""
    path = out / f"pde_{gamma:g}.json"
    if path.is_file():
        return dict(json.loads(path.read_text()))
    state = periodic_state(BedParameters(gamma=gamma))
    summary = {k: float(v) for k, v in state.summary().items()}
    summary["max_density"] = float(state.density.max())
    summary["cells"] = state.grid.nz
    path.write_text(json.dumps(summary, indent=1))
    return summary


def run_column(out: Path, gamma: float, form: str, nz: int, step_divisor: int) -> dict[str, Any]:
    """One solver column, run unless it has finished before."""
    case = out / f"{form}_G{gamma:g}_nz{nz}_dt{step_divisor}"
    if not (case / "log.vibratedBedFoam").is_file() or \
            "End" not in (case / "log.vibratedBedFoam").read_text()[-200:]:
        if case.exists():
            subprocess.run(["rm", "-rf", str(case)], check=True)
        make_case(case, Gamma=gamma, sideWalls="cyclic", nx=4, nz=nz, periods=20,
                  averageFrom=18, writeEvery=10, equationForm=form,
                  maxCo=TEMPLATE_MAX_CO / step_divisor,
                  maxAcousticCo=TEMPLATE_MAX_ACOUSTIC_CO / step_divisor)
        start = time.monotonic()
        subprocess.run(["./Allrun"], cwd=case, env=environ_with_foam(), check=True,
                       capture_output=True)
        print(f"  {case.name}: {time.monotonic() - start:.0f} s", flush=True)
    measures = dict(measure_column(case))
    log = (case / "log.vibratedBedFoam").read_text()
    measures["steps"] = log.count("\nTime = ")
    measures["cpu_s"] = float(log.rsplit("ExecutionTime = ", 1)[1].split()[0])
    return measures


def observed_order(values: list[float]) -> float | None:
    """Order from the last three of a series refined by 2, None where they do not converge."""
    if len(values) < 3:
        return None
    order = richardson(*values[-3:]).order
    return None if math.isnan(order) else order


def error(name: str, value: float, reference: float) -> float:
    """Signed: relative for the magnitudes, in radians for the phase."""
    return value / reference - 1 if name in RELATIVE else phase_difference(value, reference)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--gamma", type=float, nargs="+", default=[1.2, 2.0])
    parser.add_argument("--cells", type=int, nargs="+", default=[32, 64, 128, 256, 512])
    parser.add_argument("--momentum-cells", type=int, nargs="+", default=[32, 64, 128, 256])
    parser.add_argument("--out", type=Path, default=Path("runs/column"))
    args = parser.parse_args()
    require_solver()
    args.out.mkdir(parents=True, exist_ok=True)

    results: dict[str, Any] = {"provenance": provenance(), "gammas": {}}
    lines = ["# The solver's column against the PDE", "",
             f"Commit {results['provenance']['commit']}, {results['provenance']['date']}; "
             "20 periods, the last two measured; errors against the resolved PDE "
             "(relative; the phase in rad).", ""]
    for gamma in args.gamma:
        reference = pde_reference(gamma, args.out)
        entry: dict[str, Any] = {"pde": reference, "space": {}, "time": {}}
        lines += [f"## Gamma = {gamma:g}", "",
                  "PDE (" + f"{reference['cells']:g} cells): " + ", ".join(
                      f"{k} {reference[k]:.5g}" for k in OUTPUTS), ""]
        for form in FORMS:
            cells = args.cells if form == "velocity" else args.momentum_cells
            series = {nz: run_column(args.out, gamma, form, nz, 1) for nz in cells}
            entry["space"][form] = series
            lines += [f"Mesh series, {form} form, default step:", "",
                      "| cells in z | " + " | ".join(OUTPUTS) + " | steps | CPU s |",
                      "| --- " * (len(OUTPUTS) + 3) + "|"]
            for nz, m in series.items():
                lines.append(f"| {nz} | " + " | ".join(
                    f"{m[k]:.5g} ({error(k, m[k], reference[k]):+.2{'%' if k in RELATIVE else 'f'}})"
                    for k in OUTPUTS) + f" | {m['steps']} | {m['cpu_s']:.0f} |")
            orders = {k: observed_order([m[k] for m in series.values()]) for k in OUTPUTS}
            entry["space"][form + "_orders"] = orders
            lines += ["", "Observed orders (last three meshes): " + ", ".join(
                f"{k} {'not monotone' if v is None else f'{v:.2f}'}" for k, v in orders.items()), ""]
        steps = {d: run_column(args.out, gamma, "velocity", 64, d) for d in TIME_REFINEMENTS}
        entry["time"]["velocity_64"] = steps
        lines += ["Time step alone, velocity form, 64 cells (Courant limits divided by):", "",
                  "| divisor | " + " | ".join(OUTPUTS) + " | steps |",
                  "| --- " * (len(OUTPUTS) + 2) + "|"]
        for d, m in steps.items():
            lines.append(f"| {d} | " + " | ".join(f"{m[k]:.5g}" for k in OUTPUTS)
                         + f" | {m['steps']} |")
        orders = {k: observed_order([m[k] for m in steps.values()]) for k in OUTPUTS}
        entry["time"]["velocity_64_orders"] = orders
        lines += ["", "Observed orders in time: " + ", ".join(
            f"{k} {'not monotone' if v is None else f'{v:.2f}'}" for k, v in orders.items()), ""]
        results["gammas"][f"{gamma:g}"] = entry
        (args.out / "column.json").write_text(json.dumps(results, indent=1))
        (args.out / "column.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
