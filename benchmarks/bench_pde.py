"""Cost of the PDE's own Floquet analysis: one exponent, and a map of 100 points.

Physics: the x-uniform bouncing state of the full equations between slip side
walls (pyanalysis.pde.base) and the Floquet exponents of its horizontal
modes (pyanalysis.pde.floquet), for the paper's scene R = T = 10,
H = L = 10, b = chi = 0, units g = omega = 1.

Run:  .venv/bin/python benchmarks/bench_pde.py [--quick]

1. One converged exponent on one core, at the resolving grid (800 cells,
   800 steps a period): the periodic state as the product settles it (here
   marched from the hydrostatic bed to 1e-9: marching is fast enough that
   no Newton step is taken), then the leading multipliers of m = 1.  Beside it the baseline
   of the same product without the factorised stages (every stage matrix
   assembled and solved anew), which is what made the map impractical.
2. A (Gamma, k) map of 100 points on two worker processes: 10 drives from
   1.0 to 2.2, modes m = 1 ... 10 at each (one base state per drive).
Goals from the issue: (1) under 30 s, (2) under 30 minutes.  --quick runs (1)
only.  Takes about 10 minutes in all.
"""

from __future__ import annotations

import argparse
import time
from concurrent.futures import ProcessPoolExecutor

import numpy as np
from scipy.linalg import solve_banded

from pyanalysis.errors import ParameterError
from pyanalysis.pde.floquet import PeriodMap, _apply, _linear_jacobian, floquet_modes
from pyanalysis.pde.params import BedParameters, Grid
from pyanalysis.pde.scheme import _GAMMA_WEIGHT, _HALF_GAMMA, _START_WEIGHT, derivatives
from pyanalysis.pde.stability import pde_stability, settled_state, wavenumber

SCENE = BedParameters(gamma=1.2)


def unfactorised_product(base, k: float, x: np.ndarray) -> np.ndarray:
    """Baseline: one period of the linear map, every stage assembled and solved anew."""
    p, grid = base.params, base.grid
    h = grid.spacing(p.H)
    scale = _HALF_GAMMA * grid.dt

    def system(state: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        jac = _linear_jacobian(derivatives(state[None], p, h), k, p.nu, p.chi, h)[0]
        ab = -scale * jac
        ab[3] += 1.0
        return ab, jac

    _, j_start = system(base.states[0])
    for n in range(grid.steps):
        ab, _ = system(base.stages[n])
        stage = solve_banded((3, 3), ab, x + scale * _apply(j_start, x))
        ab, j_start = system(base.states[n + 1])
        x = solve_banded((3, 3), ab, _GAMMA_WEIGHT * stage - _START_WEIGHT * x)
    return x


def one_exponent() -> None:
    grid = Grid.resolving(SCENE)
    started = time.perf_counter()
    base = settled_state(SCENE, grid)
    base_s = time.perf_counter() - started
    started = time.perf_counter()
    result = floquet_modes(base, wavenumber(1, 10.0), count=2)
    exponent_s = time.perf_counter() - started

    x = np.random.default_rng(0).standard_normal(PeriodMap(base, 0.1).size)
    fast = PeriodMap(base, 0.1)
    started = time.perf_counter()
    fast(x)
    fast_s = time.perf_counter() - started
    started = time.perf_counter()
    unfactorised_product(base, 0.1, x)
    slow_s = time.perf_counter() - started

    total = base_s + exponent_s
    print(f"one exponent, {grid.nz} cells x {grid.steps} steps, Gamma = 1.2, m = 1: "
          f"{result.leading.exponent:.5f} ({result.leading.kind})")
    print(f"  base state {base_s:.1f} s ({base.periods_marched} periods), multipliers "
          f"{exponent_s:.1f} s ({result.matvecs} products): {total:.1f} s "
          f"(goal < 30 s: {'met' if total < 30 else 'not met'})")
    print(f"  one period of the linear map {fast_s * 1e3:.0f} ms factorised, "
          f"{slow_s * 1e3:.0f} ms assembled anew (x {slow_s / fast_s:.1f})")


def map_column(gamma: float) -> tuple[float, list[float] | str, float]:
    params = BedParameters(gamma=gamma)
    started = time.perf_counter()
    try:
        result = pde_stability(params, range(1, 11), count=1)
    except ParameterError as exc:
        return gamma, str(exc), time.perf_counter() - started
    return gamma, [e.exponent for e in result.exponents], time.perf_counter() - started


def hundred_points() -> None:
    # The drives that the resolving grid carries (at 2.6 the dilute layer above
    # the bed needs a finer one)
    gammas = np.linspace(1.0, 2.2, 10)
    started = time.perf_counter()
    with ProcessPoolExecutor(max_workers=2) as pool:
        columns = list(pool.map(map_column, gammas))
    wall = time.perf_counter() - started
    done = [(g, e) for g, e, _ in columns if not isinstance(e, str)]
    largest = max((max(e), g) for g, e in done)
    print(f"map of {10 * len(done)} points ({len(done)} drives x m = 1..10) on 2 workers: "
          f"{wall / 60:.1f} min (goal < 30 min: {'met' if wall < 1800 else 'not met'}); "
          f"largest exponent {largest[0]:.4f} at Gamma = {largest[1]:.2f}")
    for gamma, exponents, seconds in columns:
        row = exponents if isinstance(exponents, str) else " ".join(f"{e:+.4f}" for e in exponents)
        print(f"  Gamma {gamma:.2f}: {row}  ({seconds:.0f} s)")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="the single exponent only")
    args = parser.parse_args()
    one_exponent()
    if not args.quick:
        hundred_points()


if __name__ == "__main__":
    main()
