"""Tall boxes: where the x-uniform bouncing state stops repeating every period.

Pure numpy/scipy, no I/O.  In a box of height H = 10 the bouncing state
repeats every drive period; at H = 20 it repeats every two (the flights
alternate).  Between them the period-one state loses stability: a
multiplier of the x-uniform (k = 0) perturbations leaves the unit circle,
through -1 for a flip (period doubling), +1 for a fold, or as a complex
pair.  :func:`pde_doubling` scans H at one drive and bisects where the
leading multiplier's modulus crosses 1, as
:func:`pyanalysis.pde.stability.pde_onset` bisects an exponent's sign along
Gamma, and reports the multiplier's kind there: which of the three it is is
measured, not assumed.

Each height is a period-one state (:func:`pyanalysis.pde.stability.settled_state`),
started from the state of the nearest height already computed
(:func:`pyanalysis.pde.base.regrid`), and its leading k = 0 multipliers
(:func:`pyanalysis.pde.floquet.floquet_modes`).  Near and past the crossing
marching alone leaves the period-one state, slowly, and the Newton steps on
the period map that :func:`~pyanalysis.pde.stability.settled_state` takes
where marching is slow keep it, unstable or not, if the start is close;
where the state found repeats only every two periods, or neither every one
nor every two within ``max_periods``, the height counts as past the loss
of stability, without a multiplier.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import NDArray

from pyanalysis.errors import (
    ParameterError,
    StageFailed,
    check_in_range,
    check_integer,
    check_positive,
)
from pyanalysis.pde.base import regrid
from pyanalysis.pde.floquet import FloquetMode, floquet_modes
from pyanalysis.pde.maps import _REFINEMENTS
from pyanalysis.pde.params import MAX_GRID, BedParameters, Grid, check_grid
from pyanalysis.pde.stability import MAX_SCAN, settled_state

__all__ = ["DoublingSample", "PdeDoubling", "Trajectory", "flip_multiplier", "pde_doubling",
           "trajectory"]

logger = logging.getLogger(__name__)

#: k = 0 multipliers computed at each height: a flip's need not lead.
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
        1 for a period-one state, 2 where a period-two state was found, 0
        where the state repeated neither every period nor every two.
    leading : complex or None
        The k = 0 multiplier of largest modulus of the period-one state, of
        its density and vertical velocity (``uniform``
        of :func:`~pyanalysis.pde.floquet.floquet_modes`; None without one).
    kind : str or None
        Its kind (:class:`~pyanalysis.pde.floquet.FloquetMode`).
    margin : float
        |leading| - 1: positive past the loss of stability (inf without a
        period-one state).
    flip : complex or None
        The real negative multiplier of largest modulus among the leading
        ones (None if none is): the one that a period doubling takes
        through -1.
    """

    H: float
    grid: tuple[int, int]
    periods: int
    leading: complex | None
    kind: str | None
    margin: float
    flip: complex | None


@dataclass(frozen=True)
class PdeDoubling:
    """Where the x-uniform state's period doubles as H rises, at one drive.

    Attributes
    ----------
    found : bool
        Whether the flip lies within the range searched.
    H_pd : float
        Its height (NaN if not found): where |mu| - 1 of the leading
        multiplier, interpolated linearly between the bracket's ends, is
        zero; the bracket's midpoint if either end has no period-one state.
    bracket : (float, float)
        Heights on either side of the flip, or the range searched.
    samples : tuple of DoublingSample
        Every height evaluated, in the order computed.
    message : str
        One line: the height, the kind of the multiplier that leaves the
        unit circle, or what the range showed.
    """

    found: bool
    H_pd: float
    bracket: tuple[float, float]
    samples: tuple[DoublingSample, ...]
    message: str


def flip_multiplier(modes: Sequence[FloquetMode]) -> complex | None:
    """The real negative multiplier of largest modulus among ``modes`` (None without one)."""
    negative = [m.multiplier for m in modes if m.kind == "real negative"]
    return max(negative, key=abs) if negative else None


def pde_doubling(params: BedParameters, low: float, high: float, tolerance: float = 0.1,
                 scan: int = 3, fineness: float = 0.5,
                 progress: Callable[[DoublingSample], None] | None = None,
                 max_grid: int = MAX_GRID, max_periods: int = 200) -> PdeDoubling:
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
    max_periods : int
        Periods after which a height that repeats neither every period nor
        every two counts as past the loss of stability.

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
    max_periods = check_integer("max_periods", max_periods, 1)
    # The tallest box has the largest grid: one check before the first state
    Grid.resolving(replace(params, H=high), fineness, max_grid)
    starts: dict[float, NDArray[np.float64]] = {}
    samples: list[DoublingSample] = []

    def evaluate(H: float) -> DoublingSample:
        at = replace(params, H=H)
        grid = Grid.resolving(at, fineness, max_grid)
        near = min(starts, key=lambda h: abs(h - H), default=None)
        start = None if near is None else regrid(starts[near], grid.nz)
        # As a map's column does: where the step is too long for the landing,
        # the same cells with half the step, twice at most
        for halving in range(_REFINEMENTS + 1):
            try:
                base = settled_state(at, grid, start=start, max_periods=max_periods)
                break
            except StageFailed:
                if halving == _REFINEMENTS:
                    raise
                grid = check_grid(Grid(grid.nz, 2 * grid.steps), max_grid)
            except ParameterError as exc:
                if exc.name != "max_periods":
                    raise
                return record(DoublingSample(H, (grid.nz, grid.steps), 0, None, None,
                                             math.inf, None))
        if base.periods == 2:
            return record(DoublingSample(H, (grid.nz, grid.steps), 2, None, None, math.inf,
                                         None))
        starts[H] = base.states[0]
        modes = floquet_modes(base, 0.0, count=_COUNT, uniform=True).modes
        lead = modes[0]
        return record(DoublingSample(H, (grid.nz, grid.steps), 1, lead.multiplier, lead.kind,
                                     abs(lead.multiplier) - 1.0, flip_multiplier(modes)))

    def record(sample: DoublingSample) -> DoublingSample:
        samples.append(sample)
        logger.info("H = %g: %s", sample.H, sample)
        if progress is not None:
            progress(sample)
        return sample

    heights = [low + (high - low) * i / (scan - 1) for i in range(scan)]
    values = [evaluate(h) for h in heights]
    crossing = next((i for i in range(1, scan)
                     if (values[i - 1].margin < 0) != (values[i].margin < 0)), None)
    if crossing is None:
        state = "not a stable period-one state" if values[0].margin >= 0 else \
            "a stable period-one state"
        return PdeDoubling(False, math.nan, (low, high), tuple(samples),
                           f"no loss of stability for {low:g} <= H <= {high:g}: {state} "
                           f"throughout (|mu| - 1 from {values[0].margin:.3g} to "
                           f"{values[-1].margin:.3g})")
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
    stable = lo if lo.margin < 0 else hi
    past = hi if stable is lo else lo
    after = {0: "no periodic state", 1: "period one, unstable", 2: "period two"}[past.periods]
    return PdeDoubling(True, H_pd, (lo.H, hi.H), tuple(samples),
                       f"H_pd = {H_pd:.4g} in [{lo.H:.4g}, {hi.H:.4g}]: the leading k = 0 "
                       f"multiplier is {stable.kind} ({_number(stable.leading)}) at H = "
                       f"{stable.H:.4g}; at H = {past.H:.4g}, {after}")


def _number(mu: complex | None) -> str:
    if mu is None:
        return "none"
    return f"{mu.real:.4g}" if mu.imag == 0 else f"{mu.real:.4g} {mu.imag:+.4g}i"


@dataclass(frozen=True)
class Trajectory:
    """The x-uniform state marched period by period, and perturbations carried along it.

    Attributes
    ----------
    params : BedParameters
    grid : Grid
    probe : array
        w at mid-height at the start of every period (the stroboscopic
        section of the centre probe), after the transient.
    ks : tuple of float
        The wavenumbers carried (0: the x-uniform perturbations, their mass
        kept fixed).
    growth : array, shape (len(ks), periods)
        ln of each period's growth of each perturbation's largest value,
        renormalised every period: its mean over 2 pi is the largest
        Lyapunov exponent of the linearised dynamics (per unit time).
    """

    params: BedParameters
    grid: Grid
    probe: NDArray[np.float64]
    ks: tuple[float, ...]
    growth: NDArray[np.float64]

    def exponent(self, i: int) -> tuple[float, float]:
        """Mean growth per unit time of perturbation ``i`` and the standard
        error of that mean from four equal blocks of periods."""
        rates = self.growth[i] / (2.0 * math.pi)
        blocks = np.array([b.mean() for b in np.array_split(rates, 4)])
        return float(rates.mean()), float(blocks.std(ddof=1) / 2.0)


def trajectory(params: BedParameters, grid: Grid, ks: Sequence[float], periods: int,
               transient: int = 50, start: NDArray[np.float64] | None = None,
               progress: Callable[[int], None] | None = None) -> Trajectory:
    """March ``transient`` periods, then ``periods`` more, carrying a perturbation of each k.

    Where no periodic state exists (a tall box) the growth of a perturbation
    over one period depends on the period: the mean of its logarithm over
    many periods is the Lyapunov exponent at k = 0 (the x-uniform motion
    itself) and, at k > 0, whether x-dependent perturbations grow on
    average.  Each period is recorded and its linear map
    (:class:`~pyanalysis.pde.floquet.PeriodMap`) applied once per k, from a
    random start.
    """
    from pyanalysis.pde.base import BaseState, hydrostatic_state
    from pyanalysis.pde.floquet import PeriodMap
    from pyanalysis.pde.scheme import march

    periods = check_integer("periods", periods, 4)
    transient = check_integer("transient", transient, 0)
    ks = tuple(check_in_range("k", k, 0.0, math.inf, low_inclusive=True) for k in ks)
    y = hydrostatic_state(params, grid.nz) if start is None else np.array(start, dtype=float)
    if transient:
        y, _, _ = march(y, params, grid, transient)
    rng = np.random.default_rng(12345)
    size = 3 * grid.nz - 1
    vectors = [rng.standard_normal(size) for _ in ks]
    growth = np.empty((len(ks), periods))
    probe = np.empty(periods)
    for n in range(periods):
        probe[n] = y[1::2][grid.nz // 2 - 1]
        y, states, stages = march(y, params, grid, record=True)
        base = BaseState(params, grid, states, stages, math.nan, 0)
        for i, k in enumerate(ks):
            v = vectors[i]
            if k == 0:
                v[1::3] = 0.0  # no horizontal velocity in an x-uniform perturbation
                v[0::3] -= v[0::3].mean()
            v = v / np.max(np.abs(v))
            after = PeriodMap(base, k)(v)
            if k == 0:
                after[0::3] -= after[0::3].mean()
            growth[i, n] = math.log(np.max(np.abs(after)))
            vectors[i] = after
        if progress is not None:
            progress(n)
    return Trajectory(params, grid, probe, ks, growth)
