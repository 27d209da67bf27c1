"""The x-uniform bouncing state of the full equations: the periodic state itself.

Pure numpy, no I/O.  :func:`hydrostatic_state` is the resting bed in exact
discrete balance; :func:`periodic_state` marches the scheme of
:mod:`pyanalysis.pde.scheme` from it (or from a given state, such as
the periodic state of a nearby drive) until one period maps the state onto
itself, optionally speeding that up with Newton steps on the one-period map
(the k = 0 case of :mod:`pyanalysis.pde.floquet`); :class:`BaseState`
records that period for the linear analysis and reports what the solver
reports too (density ratio, Mach number, the centre probe's tone).
"""

from __future__ import annotations

import logging
import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from pyanalysis.errors import ParameterError, check_integer, check_positive
from pyanalysis.pde.params import BedParameters, Grid
from pyanalysis.pde.scheme import _join, march

__all__ = ["GUIDED", "NEWTON_AFTER", "BaseState", "hydrostatic_state", "periodic_state", "regrid"]

logger = logging.getLogger(__name__)

Array = NDArray[np.float64]

#: Periods of marching to the tolerance beyond which Newton steps are
#: cheaper: at the paper's scene they cost 75 s, 40 periods' worth, where
#: marching settles in 14 periods; at T = 30 marching takes over 400.
NEWTON_AFTER = 30
#: The periodic state's default tolerance: the change a period, over the
#: state's size, at which it counts as settled.  The exponents barely depend on
#: it: on 1584 x 1584 at R = 160, 1e-4 moves m = 1 by 1.2e-8 from 1e-9.
SETTLED = 1e-9
#: Change a period below which a period guides the next one's stage
#: iterations (:func:`~pyanalysis.pde.scheme.march`).
GUIDED = 1e-2
#: Halvings of a bisection's bracket: 2^-100 of the bottom density is below
#: round-off for every cell that the bed's exp(-H/T) range of densities holds.
_BISECTIONS = 100


def hydrostatic_state(params: BedParameters, nz: int) -> Array:
    """The resting bed of mean density ``rho_mean`` in discrete balance.

    The discrete balance (e(rho_j) - e(rho_{j-1}))/h = -g, with e the
    enthalpy of the scheme's pressure force, fixes every cell's enthalpy
    from the bottom one's, e(rho_j) = e(rho_0) - g h j; each density is
    found by bisection, all cells at once, and the bottom density by an
    outer bisection so that the mean density is ``rho_mean``: at Gamma = 0
    this state is at rest exactly, not to the order of the scheme.
    """
    nz = check_integer("nz", nz, 4)
    h = params.H / nz
    drop = params.g * h * np.arange(nz, dtype=float)

    def column(rho_bottom: float) -> Array:
        # e rises with rho, and no cell is denser than the bottom one
        target = params.closure.enthalpy(np.array(rho_bottom))[()] - drop
        lo, hi = np.zeros(nz), np.full(nz, rho_bottom)
        for _ in range(_BISECTIONS):
            mid = 0.5 * (lo + hi)
            above = params.closure.enthalpy(mid) > target
            hi = np.where(above, mid, hi)
            lo = np.where(above, lo, mid)
        rho = 0.5 * (lo + hi)
        rho[0] = rho_bottom
        return rho

    lo, hi = 0.0, min(1.0 / params.b if params.b else math.inf,
                      params.rho_mean * (1.0 + params.H / params.T) * 4.0)
    for _ in range(_BISECTIONS):
        mid = 0.5 * (lo + hi)
        if column(mid).mean() < params.rho_mean:
            lo = mid
        else:
            hi = mid
    rho = column(0.5 * (lo + hi))
    return _join(rho * params.rho_mean / rho.mean(), np.zeros(nz + 1))


def regrid(y: Array, nz: int) -> Array:
    """The state ``y`` on ``nz`` cells over the same (scaled) height.

    Densities and velocities are interpolated linearly in z/H, and the
    densities rescaled to the old mean: a start for a nearby box (another
    H on its own resolving grid), not a solution.
    """
    nz = check_integer("nz", nz, 4)
    old = (y.size + 1) // 2
    rho, w = y[0::2], np.concatenate([[0.0], y[1::2], [0.0]])
    rho_new = np.interp((np.arange(nz) + 0.5) / nz, (np.arange(old) + 0.5) / old, rho)
    w_new = np.interp(np.arange(nz + 1) / nz, np.arange(old + 1) / old, w)
    return _join(rho_new * rho.mean() / rho_new.mean(), w_new)


@dataclass(frozen=True)
class BaseState:
    """The periodic x-uniform state, recorded over its period.

    Attributes
    ----------
    params : BedParameters
    grid : Grid
    states : array, shape (periods steps + 1, 2 nz - 1)
        The interleaved state at t = n 2 pi/steps, n = 0 ... periods steps.
    stages : array, shape (periods steps, 2 nz - 1)
        The TR-BDF2 stage states, at t = (n + gamma) 2 pi/steps.
    periodicity : float
        max |y(2 pi periods) - y(0)| over max |y|: how nearly the state repeats.
    periods_marched : int
        Periods marched from the hydrostatic start, Newton steps included.
    periods : int
        Drive periods in one period of the state: 1, or 2 where the bouncing
        has doubled its period (a subharmonic state).
    """

    params: BedParameters
    grid: Grid
    states: Array = field(repr=False)
    stages: Array = field(repr=False)
    periodicity: float
    periods_marched: int
    periods: int = 1

    @property
    def z_cells(self) -> Array:
        """Heights of the cell centres."""
        h = self.grid.spacing(self.params.H)
        return (np.arange(self.grid.nz, dtype=float) + 0.5) * h

    @property
    def times(self) -> Array:
        """The times of :attr:`states`."""
        return np.arange(self.states.shape[0], dtype=float) * self.grid.dt

    @property
    def density(self) -> Array:
        """rho(t, z), shape (steps + 1, nz)."""
        return self.states[:, 0::2]

    @property
    def velocity(self) -> Array:
        """w(t, z) on the faces, walls included, shape (steps + 1, nz + 1)."""
        w = np.zeros((self.states.shape[0], self.grid.nz + 1))
        w[:, 1:-1] = self.states[:, 1::2]
        return w

    def summary(self) -> dict[str, float]:
        """The outputs the solver also reports, over the period.

        ``density_ratio``: the largest max(rho)/min(rho) of an instant;
        ``mach``: the largest max|w|/c(min rho) of an instant (the solver's
        bound, exact for b = 0); ``mach_local``: the largest |w|/c(rho) at a
        face; ``probe_amplitude``: the amplitude of the drive-frequency tone
        of w at mid-height (the solver's centre probe), with its phase to
        sin t; the periodicity and the periods.
        """
        rho, w = self.density[:-1], self.velocity[:-1]
        c_min = np.sqrt(self.params.closure.pressure_slope(rho.min(axis=1)))
        rho_face = 0.5 * (rho[:, :-1] + rho[:, 1:])
        local = np.abs(w[:, 1:-1]) / np.sqrt(self.params.closure.pressure_slope(rho_face))
        mid = w[:, self.grid.nz // 2] if self.grid.nz % 2 == 0 else \
            0.5 * (w[:, self.grid.nz // 2] + w[:, self.grid.nz // 2 + 1])
        t = self.times[:-1]
        # The state repeats exactly: the drive-frequency component is the
        # first Fourier coefficient over the period.
        a = 2.0 * np.mean(mid * np.cos(t))
        b = 2.0 * np.mean(mid * np.sin(t))
        return {"density_ratio": float(np.max(rho.max(axis=1) / rho.min(axis=1))),
                "mach": float(np.max(np.abs(w).max(axis=1) / c_min)),
                "mach_local": float(local.max()),
                "probe_amplitude": math.hypot(a, b),
                "probe_phase": math.atan2(a, b),
                "periodicity": self.periodicity, "periods": self.periods}


def periodic_state(params: BedParameters, grid: Grid | None = None, *,
                   start: Array | None = None,
                   tolerance: float = SETTLED, max_periods: int = 400,
                   newton: Callable[[Array, BaseState], Array] | None = None,
                   progress: Callable[[int, float], None] | None = None) -> BaseState:
    """March from the hydrostatic bed until the state repeats every period or every two.

    Parameters
    ----------
    params : BedParameters
    grid : Grid, optional
        The resolution (default :meth:`Grid.resolving` ``params``).
    start : array, optional
        The state to march from (e.g. the periodic state of a nearby drive,
        rescaled to this mean density); the hydrostatic bed by default.
    tolerance : float
        Stop when max |y(t + 2 pi) - y(t)| <= tolerance max |y|, or, for a
        state that one period moves by more than 1e-3 of its size (not a
        slowly settling period-one state), when two periods return it to
        that tolerance: the period-two state, recorded over both periods.
    max_periods : int
        Give up after this many periods of marching (and Newton iterations).
    newton : callable, optional
        ``newton(y, base) -> y_new``: one Newton step on the one-period map
        from the recorded period ``base``, tried once marching has reduced
        the change per period below 1e-3 and its rate of decay predicts more
        than :data:`NEWTON_AFTER` periods to the tolerance (a step costs tens
        of periods' worth of linear products);
        :func:`pyanalysis.pde.floquet.newton_step`.
    progress : callable, optional
        Called with the period and its relative change.

    Raises
    ------
    ParameterError
        If the state repeats to the tolerance neither every period nor every
        two within ``max_periods``.
    """
    grid = grid or Grid.resolving(params)
    tolerance = check_positive("tolerance", tolerance)
    max_periods = check_integer("max_periods", max_periods, 1)
    if start is None:
        y = hydrostatic_state(params, grid.nz)
    elif start.shape != (2 * grid.nz - 1,):
        raise ParameterError("start", start.shape, f"a state of shape ({2 * grid.nz - 1},)")
    else:
        y = np.array(start, dtype=float)
    change = double = math.inf
    before = None  # the period before the last: its start, states and stages
    guide = None
    for period in range(1, max_periods + 1):
        start, previous = y, change
        y, states, stages = march(y, params, grid, record=True, guide=guide)
        size = np.max(np.abs(y))
        change = float(np.max(np.abs(y - start)) / size)
        if progress is not None:
            progress(period, change)
        logger.debug("base state: period %d, change %.3g", period, change)
        base = BaseState(params, grid, states, stages, change, period)
        if change <= tolerance:
            return base
        if before is not None:
            double = float(np.max(np.abs(y - before[0])) / size)
            if change > 1e-3 and double <= tolerance:
                return BaseState(params, grid, np.concatenate([before[1], states[1:]]),
                                 np.concatenate([before[2], stages]), double, period, 2)
        # The next period starts its stages' iterations from the period that
        # it nearly repeats: the last, or, for a doubled state, the one before
        guide = ((states, stages) if change < GUIDED else
                 (before[1], before[2]) if before is not None and double < GUIDED else None)
        before = (start, states, stages)
        if newton is not None and change < 1e-3 and _slow(change, previous, tolerance):
            corrected = newton(start, base)
            if np.min(corrected[0::2]) > 0:  # not a step that empties a cell
                y, before = corrected, None
    raise ParameterError("max_periods", max_periods, f"more than {max_periods} periods",
                         f"the state still changes by {change:.3g} a period "
                         f"and by {double:.3g} every two")


def _slow(change: float, previous: float, tolerance: float) -> bool:
    """Whether marching, decaying from ``previous`` to ``change`` a period,
    needs more than :data:`NEWTON_AFTER` periods more to reach ``tolerance``."""
    rate = change / previous  # 0 on the first period: no rate measured yet
    if rate >= 1.0:
        return True
    return rate > 0.0 and math.log(tolerance / change) / math.log(rate) > NEWTON_AFTER
