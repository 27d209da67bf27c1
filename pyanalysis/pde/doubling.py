"""Tall boxes: where the x-uniform bouncing state doubles its period.

Pure numpy/scipy, no I/O.  In a box of height H = 10 the bouncing state
repeats every drive period; at H = 20 it repeats every two (the flights
alternate).  Between them a real negative multiplier of the x-uniform
(k = 0) perturbations crosses -1: a flip bifurcation of the one-period
map.  :func:`pde_doubling` scans H at one drive and bisects the crossing,
as :func:`pyanalysis.pde.stability.pde_onset` bisects an exponent's sign
along Gamma.

Each height is a period-one state (:func:`pyanalysis.pde.stability.settled_state`),
started from the state of the nearest height already computed
(:func:`pyanalysis.pde.base.regrid`), and its leading k = 0 multipliers
(:func:`pyanalysis.pde.floquet.floquet_modes`).  Near and past the crossing
marching alone leaves the period-one state, slowly, and the Newton steps on
the period map that :func:`~pyanalysis.pde.stability.settled_state` takes
where marching is slow keep it, unstable or not; where the state found
repeats only every two periods, the height counts as doubled without a
multiplier.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import NDArray

from pyanalysis.errors import ParameterError, check_in_range, check_integer, check_positive
from pyanalysis.pde.base import regrid
from pyanalysis.pde.floquet import floquet_modes
from pyanalysis.pde.params import MAX_GRID, BedParameters, Grid
from pyanalysis.pde.stability import MAX_SCAN, settled_state

__all__ = ["DoublingSample", "PdeDoubling", "flip_margin", "pde_doubling"]

logger = logging.getLogger(__name__)

#: k = 0 multipliers computed at each height: the flip multiplier need not lead.
_COUNT = 4


@dataclass(frozen=True)
class DoublingSample:
    """One height of a doubling search.

    Attributes
    ----------
    H : float
        The box height.
    grid : (int, int)
        Its cells and steps a period.
    periods : int
        1 for a period-one state, 2 where only a period-two state was found.
    multiplier : complex or None
        The real negative k = 0 multiplier of largest modulus of the
        period-one state (None for a period-two state, or if none is real
        negative among the leading ones).
    margin : float
        |multiplier| - 1: positive past the flip (inf for a period-two
        state, -inf without a real negative multiplier).
    leading : complex or None
        The k = 0 multiplier of largest modulus (None for a period-two state).
    """

    H: float
    grid: tuple[int, int]
    periods: int
    multiplier: complex | None
    margin: float
    leading: complex | None


@dataclass(frozen=True)
class PdeDoubling:
    """Where the x-uniform state's period doubles as H rises, at one drive.

    Attributes
    ----------
    found : bool
        Whether the flip lies within the range searched.
    H_pd : float
        Its height (NaN if not found): where |mu| - 1 of the flip multiplier,
        interpolated linearly between the bracket's ends, is zero; the
        bracket's midpoint if either end has no multiplier.
    bracket : (float, float)
        Heights on either side of the flip, or the range searched.
    samples : tuple of DoublingSample
        Every height evaluated, in the order computed.
    message : str
        One line: the flip, or what the range showed.
    """

    found: bool
    H_pd: float
    bracket: tuple[float, float]
    samples: tuple[DoublingSample, ...]
    message: str


def flip_margin(multipliers: list[complex]) -> tuple[complex | None, float]:
    """The real negative multiplier of largest modulus among ``multipliers``
    and |mu| - 1 (-inf without one)."""
    negative = [mu for mu in multipliers
                if abs(mu.imag) <= 1e-8 * abs(mu) and mu.real < 0]
    if not negative:
        return None, -math.inf
    mu = max(negative, key=abs)
    return mu, abs(mu) - 1.0


def pde_doubling(params: BedParameters, low: float, high: float, tolerance: float = 0.1,
                 scan: int = 3, fineness: float = 0.5,
                 progress: Callable[[DoublingSample], None] | None = None,
                 max_grid: int = MAX_GRID) -> PdeDoubling:
    """Scan H over [low, high] at ``params.gamma``, then bisect the first flip.

    Parameters
    ----------
    params : BedParameters
        Every parameter but the height (its ``H`` is replaced).
    low, high : float
        The range of H, ``0 < low < high``.
    tolerance : float
        Width of the final bracket, ``tolerance > 0``.
    scan : int
        Evenly spaced heights of the first pass, ``2 <= scan <=`` :data:`MAX_SCAN`.
    fineness : float
        Of :meth:`Grid.resolving`, at each height.
    progress : callable, optional
        Called with each sample.
    max_grid : int
        The largest grid (cells times steps) allowed.

    Raises
    ------
    ParameterError
        Before any state is computed: for a range, tolerance, scan or grid
        out of range.
    """
    if not isinstance(params, BedParameters):
        raise ParameterError("params", params, "a BedParameters (pyanalysis.pde.params)")
    low = check_positive("low", low)
    high = check_positive("high", high)
    if high <= low:
        raise ParameterError("high", high, f"high > low = {low:g}")
    tolerance = check_in_range("tolerance", tolerance, 0.0, math.inf,
                               reason="each halving of the bracket costs a base state")
    scan = check_integer("scan", scan, 2)
    if scan > MAX_SCAN:
        raise ParameterError("scan", scan, f"2 <= scan <= {MAX_SCAN}",
                             "each height of the scan costs a base state")
    # The tallest box has the largest grid: one check before the first state
    Grid.resolving(replace(params, H=high), fineness, max_grid)
    starts: dict[float, NDArray[np.float64]] = {}
    samples: list[DoublingSample] = []

    def evaluate(H: float) -> DoublingSample:
        at = replace(params, H=H)
        grid = Grid.resolving(at, fineness, max_grid)
        near = min(starts, key=lambda h: abs(h - H), default=None)
        start = None if near is None else regrid(starts[near], grid.nz)
        base = settled_state(at, grid, start=start)
        if base.periods == 2:
            sample = DoublingSample(H, (grid.nz, grid.steps), 2, None, math.inf, None)
        else:
            starts[H] = base.states[0]
            modes = floquet_modes(base, 0.0, count=_COUNT).modes
            mu, margin = flip_margin([m.multiplier for m in modes])
            sample = DoublingSample(H, (grid.nz, grid.steps), 1, mu, margin, modes[0].multiplier)
        samples.append(sample)
        logger.info("H = %g: %s", H, sample)
        if progress is not None:
            progress(sample)
        return sample

    heights = [low + (high - low) * i / (scan - 1) for i in range(scan)]
    values = [evaluate(h) for h in heights]
    crossing = next((i for i in range(1, scan)
                     if (values[i - 1].margin < 0) != (values[i].margin < 0)), None)
    if crossing is None:
        state = "doubled" if values[0].margin >= 0 else "period one"
        return PdeDoubling(False, math.nan, (low, high), tuple(samples),
                           f"no flip for {low:g} <= H <= {high:g}: {state} throughout "
                           f"(|mu| - 1 from {values[0].margin:.3g} to {values[-1].margin:.3g})")
    lo, hi = values[crossing - 1], values[crossing]
    while hi.H - lo.H > tolerance:
        mid = evaluate(0.5 * (lo.H + hi.H))
        if (mid.margin < 0) == (lo.margin < 0):
            lo = mid
        else:
            hi = mid
    if math.isfinite(lo.margin) and math.isfinite(hi.margin):
        H_pd = lo.H + (hi.H - lo.H) * -lo.margin / (hi.margin - lo.margin)
    else:
        H_pd = 0.5 * (lo.H + hi.H)
    direction = "doubled above" if lo.margin < 0 else "doubled below"
    return PdeDoubling(True, H_pd, (lo.H, hi.H), tuple(samples),
                       f"H_pd = {H_pd:.4g} in [{lo.H:.4g}, {hi.H:.4g}] ({direction})")
