"""Cost of the PDE's exponent at weak dissipation: one exponent against R.

Physics: the x-uniform bouncing state of the full equations between slip side
walls and the Floquet exponent of its m = 1 mode (pyanalysis.pde), at
Gamma = 1.2, H = L = T = 10, b = chi = 0, units g = omega = 1.  The grid that
resolves the shocks grows like R in cells and in steps, so a period costs
like R^2 and its linear map keeps 536 bytes a cell-step up to a budget
(pyanalysis.pde.params.map_memory).

Run:  .venv/bin/python benchmarks/bench_pde_weak.py [--quick] [--fineness F]
      .venv/bin/python benchmarks/bench_pde_weak.py --band | --banded | --r80

1. Side by side, at R = 20 on a quarter of the resolving grid: the periodic
   state with every period's stage iterations guided by the period before
   (the product) and without (the baseline, pyanalysis.pde.base.GUIDED = 0),
   each followed by the m = 1 exponent: the ratio of their times, and their
   exponents, which must agree to the solver's tolerance.
2. Side by side, on the same state: the m = 1 exponent with every stage's
   factors kept (the baseline) and with a quarter of them kept, the rest
   factorised again in every product (the product, for grids whose factors
   exceed pyanalysis.pde.params.FACTOR_MEMORY): the ratio of their times and
   of the factors' memory, and their exponents, which must agree exactly.
3. The product's cost against R = 10, 20, 40, 80 (--quick: 10, 20, 40) at
   ``--fineness`` (default 0.25) of the resolving grid: cells, steps, periods
   marched, seconds for the state and for the exponent, the exponent.
Takes about 6 minutes (2 with --quick) on one core.

--banded, alone: side by side, at R = 160 on 1584 x 1584 (the series' coarsest
grid there), the state from rest and its m = 1 exponent with the compiled banded
LU (pyanalysis.pde.banded, the product) and with scipy's LAPACK dgbtrf/dgbtrs
(the baseline, which it replaced): the ratio of their times, and the exponents,
which must agree to rounding.  About 10 minutes of one core.

--band, alone: side by side, the answer at R = 160 (Gamma = 1.2) with its
error shown, the m = 1 exponent's limit band from 3168 and 6336 cells at 3152
steps (the finer started from the coarser's state), with each state settled
until a period changes it by 1e-9 of its size (the baseline, settled_state's
default) and by 1e-5 (the product): the ratio of their times, and the two
bands, which must agree far inside their width.  About 25 minutes of one core.

--r80, alone: side by side, the R = 80 point (Gamma = 1.2, half its resolving
grid, 3168 x 3152) from rest and its m = 1 exponent, the state settled to 1e-9
(the baseline) and to 1e-5 (the product), as --band's: their minutes, against
the goal of 3, and the exponents.  About 8 minutes of one core.
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Iterator
from contextlib import contextmanager

from scipy.linalg.lapack import dgbtrf, dgbtrs
from weak_dissipation import ASYMPTOTIC_ORDERS

import pyanalysis.pde.banded as pde_banded
import pyanalysis.pde.base as pde_base
import pyanalysis.pde.floquet as pde_floquet
import pyanalysis.pde.scheme as pde_scheme
from pyanalysis.analysis.convergence import limit_band
from pyanalysis.pde.banded import Array
from pyanalysis.pde.floquet import floquet_modes
from pyanalysis.pde.params import FACTOR_BYTES_PER_CELL_STEP, BedParameters, Grid, map_memory
from pyanalysis.pde.stability import settled_state, wavenumber


def one_exponent(params: BedParameters, grid: Grid, tolerance: float = pde_base.SETTLED
                 ) -> tuple[float, float, float, int]:
    """The m = 1 exponent, the seconds of the state and of the exponent, the periods."""
    started = time.perf_counter()
    base = settled_state(params, grid, tolerance=tolerance)
    base_s = time.perf_counter() - started
    started = time.perf_counter()
    exponent = floquet_modes(base, wavenumber(1, 10.0), count=1).leading.exponent
    return exponent, base_s, time.perf_counter() - started, base.periods_marched


def side_by_side() -> None:
    params = BedParameters(gamma=1.2, R=20.0)
    grid = Grid.resolving(params, 0.25)
    guided = one_exponent(params, grid)
    kept, pde_base.GUIDED = pde_base.GUIDED, 0.0
    try:
        plain = one_exponent(params, grid)
    finally:
        pde_base.GUIDED = kept
    print(f"R = 20, {grid.nz} cells x {grid.steps} steps: state {guided[1]:.1f} s guided, "
          f"{plain[1]:.1f} s not (x {plain[1] / guided[1]:.2f}); exponent {guided[0]:.8f} "
          f"against {plain[0]:.8f} (difference {abs(guided[0] - plain[0]):.1e})")


def kept_factors_side_by_side() -> None:
    params = BedParameters(gamma=1.2, R=20.0)
    grid = Grid.resolving(params, 0.25)
    base = settled_state(params, grid)
    every = grid.nz * grid.steps * FACTOR_BYTES_PER_CELL_STEP
    times, exponents = [], []
    for memory in (every, every / 4):
        started = time.perf_counter()
        result = floquet_modes(base, wavenumber(1, 10.0), count=1, factor_memory=memory)
        times.append(time.perf_counter() - started)
        exponents.append(result.leading.exponent)
    print(f"R = 20, {grid.nz} cells x {grid.steps} steps, {result.matvecs} products: exponent "
          f"{times[0]:.1f} s with every factor kept ({every / 1e9:.2f} GB), {times[1]:.1f} s "
          f"with a quarter (x {times[1] / times[0]:.2f} the time, x 0.25 the memory); "
          f"exponents {exponents[0]:.10f} and {exponents[1]:.10f}")


@contextmanager
def lapack_banded() -> Iterator[None]:
    """Scipy's LAPACK banded LU and solve in place of the compiled ones, in the
    march and the Floquet maps (the baseline; its pivots stay its own, 0-based)."""
    def factorise(system: Array, kl: int, ku: int) -> tuple[Array, Array, int]:
        lu, pivots, info = dgbtrf(system, kl, ku, overwrite_ab=True)
        return lu, pivots, info

    def solve(lu: Array, pivots: Array, kl: int, ku: int, rhs: Array) -> Array:
        x, _ = dgbtrs(lu, kl, ku, rhs, pivots)
        return x

    # The stages factorise through banded.regular_factors and solve by their own names
    patched = [(pde_banded, "factorise", factorise), (pde_scheme, "solve", solve),
               (pde_floquet, "solve", solve)]
    compiled = [(module, name, getattr(module, name)) for module, name, _ in patched]
    for module, name, value in patched:
        setattr(module, name, value)
    try:
        yield
    finally:
        for module, name, value in compiled:
            setattr(module, name, value)


def banded_side_by_side() -> None:
    params = BedParameters(gamma=1.2, R=160.0)
    grid = Grid(1584, 1584)
    compiled = one_exponent(params, grid)
    with lapack_banded():
        lapack = one_exponent(params, grid)
    print(f"R = 160, 1584 cells x 1584 steps, {compiled[3]} and {lapack[3]} periods: state "
          f"{compiled[1]:.1f} s compiled, {lapack[1]:.1f} s LAPACK (x {lapack[1] / compiled[1]:.2f}); "
          f"exponent {compiled[2]:.1f} s against {lapack[2]:.1f} s (x {lapack[2] / compiled[2]:.2f}); "
          f"in all x {(lapack[1] + lapack[2]) / (compiled[1] + compiled[2]):.2f}; exponents "
          f"{compiled[0]:.12f} and {lapack[0]:.12f} (difference {abs(compiled[0] - lapack[0]):.1e})",
          flush=True)


#: The settle tolerance the band is measured with: on 1584 x 1584 at R = 160 the
#: exponent moved by 1.6e-9 between it and 1e-9 (docs/pde.md, "Weak dissipation")
BAND_TOLERANCE = 1e-5
#: The settle tolerances that --band and --r80 run side by side
TOLERANCES = (("baseline", pde_base.SETTLED), ("product", BAND_TOLERANCE))


def band_side_by_side() -> None:
    params = BedParameters(gamma=1.2, R=160.0)
    for label, tolerance in TOLERANCES:
        started, start, exponents, periods = time.perf_counter(), None, [], []
        for nz in (3168, 6336):
            base = settled_state(params, Grid(nz, 3152), tolerance=tolerance,
                                 start=None if start is None else pde_base.regrid(start, nz))
            exponents.append(floquet_modes(base, wavenumber(1, 10.0), count=2).leading.exponent)
            start = base.states[0]
            periods.append(base.periods_marched)
        low, high = limit_band(exponents[0], exponents[1], ASYMPTOTIC_ORDERS)
        print(f"R = 160, 3168 and 6336 x 3152, settled to {tolerance:g} ({label}): "
              f"{(time.perf_counter() - started) / 60:.1f} min, periods {periods}, exponents "
              f"{exponents[0]:+.9f} {exponents[1]:+.9f}, band {low:+.9f} to {high:+.9f}",
              flush=True)


def r80_side_by_side() -> None:
    params = BedParameters(gamma=1.2, R=80.0)
    grid = Grid.resolving(params, 0.5)
    for label, tolerance in TOLERANCES:
        exponent, base_s, floquet_s, periods = one_exponent(params, grid, tolerance)
        print(f"R = 80, {grid.nz} cells x {grid.steps} steps, settled to {tolerance:g} ({label}): "
              f"{(base_s + floquet_s) / 60:.2f} min (state {base_s:.1f} s, {periods} periods; "
              f"exponent {floquet_s:.1f} s), exponent {exponent:+.9f}", flush=True)


def against_R(values: list[float], fineness: float) -> None:
    print(f"R      cells  steps  periods  state s  exponent s  memory GB  exponent "
          f"(fineness {fineness:g})")
    for R in values:
        params = BedParameters(gamma=1.2, R=R)
        grid = Grid.resolving(params, fineness)
        exponent, base_s, floquet_s, periods = one_exponent(params, grid)
        memory = map_memory(grid.nz, grid.steps) / 1e9
        print(f"{R:<6g} {grid.nz:<6d} {grid.steps:<6d} {periods:<8d} {base_s:<8.1f} "
              f"{floquet_s:<11.1f} {memory:<10.2f} {exponent:+.6f}", flush=True)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="R = 10, 20, 40 only")
    parser.add_argument("--fineness", type=float, default=0.25,
                        help="of the resolving grid (default 0.25)")
    parser.add_argument("--band", action="store_true",
                        help="only the R = 160 band at two tolerances (about 25 minutes)")
    parser.add_argument("--r80", action="store_true",
                        help="only the R = 80 point at two tolerances (about 8 minutes)")
    parser.add_argument("--banded", action="store_true",
                        help="only the compiled banded LU against LAPACK's (about 10 minutes)")
    args = parser.parse_args()
    if args.band:
        band_side_by_side()
        return
    if args.banded:
        banded_side_by_side()
        return
    if args.r80:
        r80_side_by_side()
        return
    side_by_side()
    kept_factors_side_by_side()
    against_R([10.0, 20.0, 40.0] if args.quick else [10.0, 20.0, 40.0, 80.0], args.fineness)


if __name__ == "__main__":
    main()
