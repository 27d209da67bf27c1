"""Cost of the simulated onset: bisection against a uniform sweep, and 2-worker efficiency.

Physics: the onset Gamma_c is where the growth exponent of a seeded,
x-antisymmetric density perturbation changes sign (pyanalysis.campaign.onset).  A
uniform sweep needs every point of a 0.01 grid to place it to +-0.01; the
onset search brackets it on a coarse grid and bisects, so its cost grows with
log2(range/tolerance).  Both run here, on the same machine in one process,
on a coarse mesh; the cost is counted as solver runs and as cell-steps (cells
times time steps, from each case's totalMass table), which do not depend on
the machine's load.  The script then runs the same few cases with 1 and with
2 workers and reports the parallel efficiency T1 / (2 T2), which does.

Units: the paper's (g = omega = 1).  Run from the project folder:

    .venv/bin/python benchmarks/sweep_cost.py [--mesh 16x16] [--periods 20]
        [--range 0.8:1.6] [--sides noSlip] [--out runs/bench-sweep-cost]

Cost: at 16x16 and 20 periods about 2 s of CPU per case: the uniform sweep of
81 cases takes about 1.5 min on 2 cores, the rest under a minute.  Writes
``results.json`` in the output folder and prints a table.
"""

from __future__ import annotations

import argparse
import logging
import shutil
import time
from pathlib import Path

from pyanalysis import jsonout
from pyanalysis.analysis.seeding import Seed
from pyanalysis.campaign import (
    case_settings,
    plan_cases,
    read_results,
    run_campaign,
    run_onset_search,
)
from pyanalysis.campaign.plan import parse_mesh, parse_range, parse_value, parse_values
from pyanalysis.measures.sweep import measure_case

logger = logging.getLogger(__name__)


def _uniform_onset(out: Path, every: int = 1) -> tuple[float | None, int, int]:
    """Gamma_c from a uniform sweep (every ``every``-th point): the middle of its first - to + step.

    Returns the estimate and the runs and cell-steps of the points used.
    """
    rows = sorted((r["measures"]["Gamma"], r["measures"]["growth_exponent"],
                   r["measures"]["cell_steps"])
                  for r in read_results(out)["cases"].values() if r.get("status") == "done")
    rows = rows[::every]
    onset = None
    for (g0, s0, _), (g1, s1, _) in zip(rows, rows[1:]):
        if s0 is not None and s1 is not None and s0 < 0 <= s1:
            onset = 0.5 * (g0 + g1)
            break
    return onset, len(rows), sum(r[2] for r in rows)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--mesh", default="16x16")
    parser.add_argument("--periods", type=int, default=20)
    parser.add_argument("--range", default="0.8:1.6", dest="gamma_range")
    parser.add_argument("--sides", default="noSlip")
    parser.add_argument("--tol", type=float, default=0.01)
    parser.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                        help="a caseParameters entry for every case, e.g. R=100")
    parser.add_argument("--out", type=Path, default=Path("runs/bench-sweep-cost"))
    args = parser.parse_args()
    logging.basicConfig(level=logging.WARNING)

    low, high = parse_range("--range", args.gamma_range)
    settings = {name: parse_value(value) for name, _, value in
                (item.partition("=") for item in args.set)}
    fixed = case_settings(periods=args.periods, mesh=parse_mesh(args.mesh),
                          settings=settings | {"sideWalls": args.sides})
    seed = Seed(amplitude=1e-3)
    if args.out.exists():
        shutil.rmtree(args.out)

    # The uniform sweep of step tol; every other point of it (step 2 tol) is
    # the coarsest uniform grid whose step middles are within tol of any onset.
    grid = parse_values("Gamma", f"{low}:{high}:{args.tol}")
    t0 = time.perf_counter()
    run_campaign(plan_cases({"Gamma": grid}, fixed, seed), args.out / "uniform", measure_case,
                 workers=2, progress=False)
    uniform_time = time.perf_counter() - t0
    uniform_gc, uniform_runs, uniform_steps = _uniform_onset(args.out / "uniform")
    coarse_gc, coarse_runs, coarse_steps = _uniform_onset(args.out / "uniform", every=2)

    searches = {}
    for workers in (1, 2):
        t0 = time.perf_counter()
        result = run_onset_search(fixed, seed, low, high, args.tol,
                                  args.out / f"bisection-{workers}", workers=workers, initial=3)
        searches[workers] = result | {"wall_time_s": time.perf_counter() - t0}

    # Parallel efficiency: the same four cases, one and two at a time.
    timing = {}
    for workers in (1, 2):
        specs = plan_cases({"Gamma": [1.0, 1.1, 1.2, 1.3]}, fixed, seed)
        t0 = time.perf_counter()
        run_campaign(specs, args.out / f"parallel-{workers}", measure_case, workers=workers,
                     progress=False)
        timing[workers] = time.perf_counter() - t0
    efficiency = timing[1] / (2 * timing[2])

    summary = {
        "mesh": args.mesh, "periods": args.periods, "range": [low, high], "tolerance": args.tol,
        "sideWalls": args.sides, "set": args.set,
        "uniform": {"step": args.tol, "runs": uniform_runs, "cell_steps": uniform_steps,
                    "wall_time_s": uniform_time, "gamma_c": uniform_gc},
        "uniform_every_other": {"step": 2 * args.tol, "runs": coarse_runs,
                                "cell_steps": coarse_steps, "gamma_c": coarse_gc},
        "bisection": {w: {k: s[k] for k in ("gamma_c", "message", "evaluations", "cell_steps",
                                             "wall_time_s")} for w, s in searches.items()},
        "parallel": {"wall_time_1_s": timing[1], "wall_time_2_s": timing[2],
                     "efficiency": efficiency},
    }
    for w, s in searches.items():
        summary["bisection"][w]["cost_ratio_runs"] = s["evaluations"] / uniform_runs
        summary["bisection"][w]["cost_ratio_cell_steps"] = s["cell_steps"] / uniform_steps
        summary["bisection"][w]["cost_ratio_to_every_other"] = s["cell_steps"] / coarse_steps
    jsonout.write(args.out / "results.json", summary)

    print(f"mesh {args.mesh}, {args.periods} periods, Gamma {low}..{high}, tolerance {args.tol}, "
          f"side walls {args.sides}, set {args.set}")
    print(f"{'method':<22}{'runs':>6}{'cell-steps':>14}{'wall s':>9}{'ratio':>8}  Gamma_c")
    print(f"{'uniform, step ' + format(args.tol, 'g'):<22}{uniform_runs:>6}"
          f"{uniform_steps:>14.4g}{uniform_time:>9.1f}{1:>8.3f}  "
          f"{uniform_gc if uniform_gc is not None else 'none in range'}")
    print(f"{'uniform, step ' + format(2 * args.tol, 'g'):<22}{coarse_runs:>6}"
          f"{coarse_steps:>14.4g}{'':>9}{coarse_steps / uniform_steps:>8.3f}  "
          f"{coarse_gc if coarse_gc is not None else 'none in range'}")
    for w, s in searches.items():
        b = summary["bisection"][w]
        print(f"{f'bisection, {w} worker(s)':<22}{s['evaluations']:>6}{s['cell_steps']:>14.4g}"
              f"{s['wall_time_s']:>9.1f}{b['cost_ratio_cell_steps']:>8.3f}  {s['message']}")
    print(f"parallel: 4 cases in {timing[1]:.1f} s with 1 worker, {timing[2]:.1f} s with 2: "
          f"efficiency {efficiency:.2f}")


if __name__ == "__main__":
    main()
