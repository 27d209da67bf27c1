"""The x-uniform bouncing state of the full equations, resolved in one dimension.

Pure numpy/scipy, no I/O.  With slip or periodic side walls the model's
bouncing state depends on the height z and the time only: a density
``rho(z, t)`` and a vertical velocity ``w(z, t)`` between the plate (z = 0)
and the lid (z = H) of the box, in the box frame,

    d(rho)/dt + d(rho w)/dz = 0
    dw/dt + w dw/dz = Gamma sin t - 1 - (1/rho) dP/dz + nu (1 + chi) d2w/dz2
    P = T rho/(1 - b rho),   nu = 1/R,   w = 0 at z = 0 and z = H,

the equations vibratedBedFoam integrates, restricted to x-uniform fields.
The shocks that cross the box twice a period are resolved by the physical
viscosity (their width is of order nu/c, 0.03 for the paper's scene), so a
central scheme converges to the solution of the equations themselves:

- space: finite volumes on a staggered grid, rho at the centres of ``nz``
  cells and w on the faces; central fluxes rho_f w with the face density the
  mean of its cells; second order;
- time: TR-BDF2 (a trapezoidal stage to t + gamma h, then BDF2 to t + h,
  gamma = 2 - sqrt 2): one-step, second order and L-stable, so that the
  one-period map is a map of the state alone; every stage is solved by
  Newton's method with the exact banded Jacobian;
- the periodic state: marched from the hydrostatic profile until the state
  repeats, then refined by Newton's method on the one-period map, whose
  derivative is the k = 0 case of :mod:`pyanalysis.theory.pde_floquet`.

The state vector interleaves the unknowns cell by cell, ``(rho_0, w_1,
rho_1, w_2, ..., w_{nz-1}, rho_{nz-1})``, so that every Jacobian is banded
with two diagonals on each side.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray
from scipy.linalg.lapack import dgbtrf, dgbtrs

from pyanalysis.errors import ParameterError, check_in_range, check_integer, check_positive

__all__ = [
    "TRBDF2_GAMMA",
    "BedParameters",
    "Grid",
    "Derivatives",
    "BaseState",
    "hydrostatic_state",
    "right_hand_side",
    "derivatives",
    "step",
    "march",
    "periodic_state",
]

logger = logging.getLogger(__name__)

Array = NDArray[np.float64]

#: The trapezoidal stage's share of a TR-BDF2 step: with 2 - sqrt 2 both
#: stages solve a system with the same coefficient gamma/2 in front of h J.
TRBDF2_GAMMA = 2.0 - math.sqrt(2.0)
_HALF_GAMMA = TRBDF2_GAMMA / 2.0
_GAMMA_WEIGHT = 1.0 / (TRBDF2_GAMMA * (2.0 - TRBDF2_GAMMA))
_START_WEIGHT = (1.0 - TRBDF2_GAMMA) ** 2 * _GAMMA_WEIGHT

_NEWTON_TOLERANCE = 1e-12
_NEWTON_ITERATIONS = 20


@dataclass(frozen=True)
class BedParameters:
    """The physics of the x-uniform state, in the paper's units (g = omega = 1).

    Attributes
    ----------
    gamma : float
        Drive, ``Gamma >= 0``.
    H : float
        Height of the box, ``H > 0``.
    R : float
        Reynolds number, ``nu = 1/R``, ``R > 0``.
    T : float
        Granular temperature, ``T > 0``.
    b : float
        Excluded volume, ``0 <= b < 1/rho_mean``.
    chi : float
        Bulk-viscosity ratio, ``chi >= 0``.
    rho_mean : float
        Mean density (the template's ``rho0``), ``rho_mean > 0``.
    g : float
        Gravity: 1 in the paper's units; 0 switches it off (with the drive),
        for checks against the closed forms of sound and shear waves.
    """

    gamma: float
    H: float = 10.0
    R: float = 10.0
    T: float = 10.0
    b: float = 0.0
    chi: float = 0.0
    rho_mean: float = 1.0
    g: float = 1.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "gamma", check_in_range("gamma", self.gamma, 0.0, math.inf,
                                                          low_inclusive=True))
        for name in ("H", "R", "T", "rho_mean"):
            object.__setattr__(self, name, check_positive(name, getattr(self, name)))
        object.__setattr__(self, "chi", check_in_range("chi", self.chi, 0.0, math.inf,
                                                        low_inclusive=True))
        object.__setattr__(self, "b", check_in_range("b", self.b, 0.0, 1.0 / self.rho_mean,
                                                      low_inclusive=True))
        object.__setattr__(self, "g", check_in_range("g", self.g, 0.0, 1.0, low_inclusive=True,
                                                      high_inclusive=True))

    @property
    def nu(self) -> float:
        """Kinematic viscosity 1/R."""
        return 1.0 / self.R

    def pressure(self, rho: Array) -> Array:
        """The closure P = T rho/(1 - b rho)."""
        return self.T * rho / (1.0 - self.b * rho)

    def pressure_slope(self, rho: Array) -> Array:
        """dP/drho = T/(1 - b rho)^2, the squared sound speed."""
        return self.T / (1.0 - self.b * rho) ** 2

    def pressure_curvature(self, rho: Array) -> Array:
        """d2P/drho2 = 2 b T/(1 - b rho)^3."""
        return 2.0 * self.b * self.T / (1.0 - self.b * rho) ** 3


@dataclass(frozen=True)
class Grid:
    """The resolution: ``nz`` cells over the height, ``steps`` steps a period.

    Attributes
    ----------
    nz : int
        Cells, ``nz >= 4``.
    steps : int
        Steps per drive period 2 pi, ``steps >= 8``.
    """

    nz: int = 800
    steps: int = 1600

    def __post_init__(self) -> None:
        object.__setattr__(self, "nz", check_integer("nz", self.nz, 4))
        object.__setattr__(self, "steps", check_integer("steps", self.steps, 8))

    @property
    def dt(self) -> float:
        """The time step 2 pi/steps."""
        return 2.0 * math.pi / self.steps

    def spacing(self, H: float) -> float:
        """Cell height H/nz."""
        return H / self.nz

    @classmethod
    def resolving(cls, params: BedParameters, fineness: float = 1.0) -> Grid:
        """The grid that resolves the shocks of ``params``.

        A shock is about nu (1 + chi)/c wide (c at the mean density): the cell
        is 0.4 of that, and the step the time sound takes to cross two cells,
        at least 400 a period; both over ``fineness``, rounded up to multiples
        of 16.  For the paper's scene (nu = 0.1, c = 3.16) that is 800 cells
        and 800 steps a period, where the exponents have converged in the
        step to 6e-4 of their value (README).
        """
        fineness = check_positive("fineness", fineness)
        c = math.sqrt(float(params.pressure_slope(np.array(params.rho_mean))))
        h = 0.4 * params.nu * (1.0 + params.chi) / c / fineness
        nz = 16 * math.ceil(params.H / h / 16 - 1e-9)
        steps = 16 * math.ceil(max(400 * fineness, math.pi * c * nz / params.H) / 16 - 1e-9)
        return cls(nz, steps)


def _split(y: Array, nz: int) -> tuple[Array, Array]:
    """Densities of the cells and velocities of all faces (zero on the walls),
    along the last axis of ``y``."""
    w = np.zeros(y.shape[:-1] + (nz + 1,))
    w[..., 1:nz] = y[..., 1::2]
    return y[..., 0::2], w


def _join(rho: Array, w: Array) -> Array:
    y = np.empty(2 * rho.size - 1)
    y[0::2] = rho
    y[1::2] = w[1:-1]
    return y


def hydrostatic_state(params: BedParameters, nz: int) -> Array:
    """The resting bed of mean density ``rho_mean`` in discrete balance.

    The discrete balance (P_j - P_{j-1})/h = -g (rho_{j-1} + rho_j)/2 is solved
    cell by cell upwards from a bottom density, which is then set by bisection
    so that the mean density is ``rho_mean``: at Gamma = 0 this state is at
    rest exactly, not to the order of the scheme.
    """
    nz = check_integer("nz", nz, 4)
    h = params.H / nz

    def column(rho_bottom: float) -> Array:
        rho = np.empty(nz)
        rho[0] = rho_bottom
        for j in range(1, nz):
            # P(rho_j) + g h rho_j/2 = P(rho_{j-1}) - g h rho_{j-1}/2: monotone in rho_j
            target = params.pressure(np.array(rho[j - 1]))[()] - 0.5 * params.g * h * rho[j - 1]
            lo, hi = 0.0, rho[j - 1]
            for _ in range(80):
                mid = 0.5 * (lo + hi)
                if params.pressure(np.array(mid))[()] + 0.5 * params.g * h * mid > target:
                    hi = mid
                else:
                    lo = mid
            rho[j] = 0.5 * (lo + hi)
        return rho

    lo, hi = 0.0, min(1.0 / params.b if params.b else math.inf,
                      params.rho_mean * (1.0 + params.H / params.T) * 4.0)
    for _ in range(80):
        mid = 0.5 * (lo + hi)
        if column(mid).mean() < params.rho_mean:
            lo = mid
        else:
            hi = mid
    rho = column(0.5 * (lo + hi))
    return _join(rho * params.rho_mean / rho.mean(), np.zeros(nz + 1))


def right_hand_side(y: Array, t: float, params: BedParameters, h: float) -> Array:
    """d y/dt of the semi-discrete equations at time ``t``."""
    nz = (y.size + 1) // 2
    rho, w = _split(y, nz)
    rho_face = 0.5 * (rho[:-1] + rho[1:])
    flux = np.zeros(nz + 1)
    flux[1:-1] = rho_face * w[1:-1]
    p = params.pressure(rho)
    wi = w[1:-1]
    dw = (-wi * (w[2:] - w[:-2]) / (2.0 * h)
          + params.g * (params.gamma * math.sin(t) - 1.0)
          - (p[1:] - p[:-1]) / (h * rho_face)
          + params.nu * (1.0 + params.chi) * (w[2:] - 2.0 * wi + w[:-2]) / h**2)
    out = np.empty_like(y)
    out[0::2] = -(flux[1:] - flux[:-1]) / h
    out[1::2] = dw
    return out


@dataclass(frozen=True)
class Derivatives:
    """The partial derivatives of the semi-discrete equations at one state.

    Mass of cell j (``mass_*``, length nz): with respect to rho_{j-1},
    rho_j, rho_{j+1}, w_j and w_{j+1}.  Momentum of interior face i
    (``mom_*``, length nz - 1, face i between cells i-1 and i): with
    respect to w_{i-1}, w_i, w_{i+1}, rho_{i-1} and rho_i.  Entries that
    reach past a wall are zero.  Also the base fields that the transverse
    terms of the linear problem need.
    """

    mass_rho_below: Array
    mass_rho: Array
    mass_rho_above: Array
    mass_w_below: Array
    mass_w_above: Array
    mom_w_below: Array
    mom_w: Array
    mom_w_above: Array
    mom_rho_below: Array
    mom_rho_above: Array
    rho: Array = field(repr=False)
    w: Array = field(repr=False)
    sound2: Array = field(repr=False)


def derivatives(y: Array, params: BedParameters, h: float) -> Derivatives:
    """The Jacobian of :func:`right_hand_side` at state ``y``, entry by entry.

    ``y`` may hold several states along its leading axes; every entry then
    has the same leading axes.
    """
    nz = (y.shape[-1] + 1) // 2
    rho, w = _split(y, nz)
    rho_face = 0.5 * (rho[..., :-1] + rho[..., 1:])
    p = params.pressure(rho)
    c2 = params.pressure_slope(rho)

    def padded(values: Array, below: bool) -> Array:
        """Cell entries that reach the cell below (above): none for the first (last)."""
        out = np.zeros(rho.shape)
        if below:
            out[..., 1:] = values
        else:
            out[..., :-1] = values
        return out

    # Mass: -(F_{j+1} - F_j)/h with F_i = (rho_{i-1} + rho_i) w_i/2
    inner = w[..., 1:nz]
    mass_rho_below = padded(0.5 * inner / h, True)
    mass_rho_above = padded(-0.5 * inner / h, False)
    mass_rho = -0.5 * (w[..., 1:] - w[..., :-1]) / h
    mass_w_below = padded(rho_face / h, True)
    mass_w_above = padded(-rho_face / h, False)
    # Momentum at the interior faces; w_0 and w_nz are the walls'
    nu = params.nu * (1.0 + params.chi)
    gradient = (p[..., 1:] - p[..., :-1]) / h
    mom_w_below = inner / (2.0 * h) + nu / h**2
    mom_w_above = -inner / (2.0 * h) + nu / h**2
    mom_w_below[..., 0] = 0.0
    mom_w_above[..., -1] = 0.0
    mom_w = -(w[..., 2:] - w[..., :-2]) / (2.0 * h) - 2.0 * nu / h**2
    mom_rho_below = c2[..., :-1] / (h * rho_face) + 0.5 * gradient / rho_face**2
    mom_rho_above = -c2[..., 1:] / (h * rho_face) + 0.5 * gradient / rho_face**2
    return Derivatives(mass_rho_below, mass_rho, mass_rho_above, mass_w_below, mass_w_above,
                       mom_w_below, mom_w, mom_w_above, mom_rho_below, mom_rho_above,
                       rho=rho, w=w, sound2=c2)


def _bands(d: Derivatives, scale: float) -> Array:
    """I - scale J in LAPACK band storage, two diagonals either side.

    Row 2 - o of the band holds the entries A[i, i + o].  Mass rows (2j) and
    momentum rows (2i - 1) alternate, so each diagonal takes the mass
    entries in the columns of one parity and the momentum entries in the
    other's.
    """
    nz = d.rho.size
    ab = np.zeros((5, 2 * nz - 1))
    ab[4, 0:2 * nz - 3:2] = d.mass_rho_below[1:]
    ab[2, 0::2] = d.mass_rho
    ab[0, 2::2] = d.mass_rho_above[:-1]
    ab[3, 1::2] = d.mass_w_below[1:]
    ab[1, 1::2] = d.mass_w_above[:-1]
    ab[4, 1:2 * nz - 4:2] = d.mom_w_below[1:]
    ab[2, 1::2] = d.mom_w
    ab[0, 3::2] = d.mom_w_above[:-1]
    ab[3, 0:2 * nz - 3:2] = d.mom_rho_below
    ab[1, 2::2] = d.mom_rho_above
    ab *= -scale
    ab[2] += 1.0
    return ab


def _factorise(y: Array, params: BedParameters, h: float, scale: float) -> tuple[Array, Array]:
    """LU factors of I - scale J(y), for LAPACK's banded solver."""
    system = np.zeros((7, y.size))
    system[2:] = _bands(derivatives(y, params, h), scale)
    lu, pivots, info = dgbtrf(system, 2, 2, overwrite_ab=True)
    if info != 0:
        raise ParameterError("state", "a stage matrix", "a regular system",
                             f"LAPACK dgbtrf info {info}")
    return lu, pivots


def _solve_stage(y: Array, rhs: Array, t: float, params: BedParameters, h: float,
                 scale: float) -> Array:
    """Solve ``y - scale f(y, t) = rhs`` from the guess ``y``.

    Newton's method with the Jacobian of the guess (refreshed when the
    iteration slows): the guesses of :func:`step` are second-order
    accurate, so that a few corrections reach round-off.
    """
    factors = _factorise(y, params, h, scale)
    previous = math.inf
    for iteration in range(_NEWTON_ITERATIONS):
        residual = y - scale * right_hand_side(y, t, params, h) - rhs
        correction, _ = dgbtrs(*factors[:1], 2, 2, residual, factors[1])
        y = y - correction
        size = np.max(np.abs(correction))
        if size <= _NEWTON_TOLERANCE * max(1.0, np.max(np.abs(y))):
            if np.all(np.isfinite(y)) and np.min(y[0::2]) > 0:
                return y
            break
        if not np.isfinite(size):
            break
        if size > 0.1 * previous:
            factors = _factorise(y, params, h, scale)
        previous = size
    rho = y[0::2]
    raise ParameterError("steps", f"a step at t = {t:.6g}",
                         "more steps per period or more cells",
                         "the stage equations did not converge" if np.all(np.isfinite(y))
                         else "the state is not finite"
                         + (f" (smallest rho {np.min(rho):.3g})" if np.all(np.isfinite(rho))
                            else ""))


def step(y: Array, t: float, params: BedParameters, grid: Grid) -> tuple[Array, Array]:
    """One TR-BDF2 step from ``(y, t)``: the stage state at t + gamma h and the new state."""
    h = grid.spacing(params.H)
    dt = grid.dt
    scale = _HALF_GAMMA * dt
    rate = right_hand_side(y, t, params, h)
    # Guesses: an Euler step to the stage, then the line through y and the stage
    stage = _solve_stage(y + TRBDF2_GAMMA * dt * rate, y + scale * rate,
                         t + TRBDF2_GAMMA * dt, params, h, scale)
    new = _solve_stage(y + (stage - y) / TRBDF2_GAMMA, _GAMMA_WEIGHT * stage - _START_WEIGHT * y,
                       t + dt, params, h, scale)
    return stage, new


def march(y: Array, params: BedParameters, grid: Grid, periods: int = 1,
          record: bool = False) -> tuple[Array, Array | None, Array | None]:
    """March ``periods`` whole periods from t = 0.

    Returns
    -------
    y : array
        The state after the last period.
    states, stages : array, shape (steps + 1, n) and (steps, n), or None
        With ``record``: the states at every step of the last period (from
        t = 0 to 2 pi) and its TR-BDF2 stage states.
    """
    periods = check_integer("periods", periods, 1)
    states = stages = None
    for p in range(periods):
        keep = record and p == periods - 1
        if keep:
            states = np.empty((grid.steps + 1, y.size))
            stages = np.empty((grid.steps, y.size))
            states[0] = y
        for n in range(grid.steps):
            stage, y = step(y, n * grid.dt, params, grid)
            if keep:
                stages[n] = stage
                states[n + 1] = y
    return y, states, stages


@dataclass(frozen=True)
class BaseState:
    """The periodic x-uniform state, recorded over one period.

    Attributes
    ----------
    params : BedParameters
    grid : Grid
    states : array, shape (steps + 1, 2 nz - 1)
        The interleaved state at t = n 2 pi/steps, n = 0 ... steps.
    stages : array, shape (steps, 2 nz - 1)
        The TR-BDF2 stage states, at t = (n + gamma) 2 pi/steps.
    periodicity : float
        max |y(2 pi) - y(0)| over max |y|: how nearly the state repeats.
    periods_marched : int
        Periods marched from the hydrostatic start before Newton's method.
    """

    params: BedParameters
    grid: Grid
    states: Array = field(repr=False)
    stages: Array = field(repr=False)
    periodicity: float
    periods_marched: int

    @property
    def z_cells(self) -> Array:
        """Heights of the cell centres."""
        h = self.grid.spacing(self.params.H)
        return (np.arange(self.grid.nz) + 0.5) * h

    @property
    def times(self) -> Array:
        """The times of :attr:`states`."""
        return np.arange(self.grid.steps + 1) * self.grid.dt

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
        sin t; the periodicity.
        """
        rho, w = self.density[:-1], self.velocity[:-1]
        c_min = np.sqrt(self.params.pressure_slope(rho.min(axis=1)))
        rho_face = 0.5 * (rho[:, :-1] + rho[:, 1:])
        local = np.abs(w[:, 1:-1]) / np.sqrt(self.params.pressure_slope(rho_face))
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
                "periodicity": self.periodicity}


def periodic_state(params: BedParameters, grid: Grid | None = None, *,
                   start: Array | None = None,
                   tolerance: float = 1e-9, max_periods: int = 400,
                   newton: Callable[[Array, BaseState], Array] | None = None,
                   progress: Callable[[int, float], None] | None = None) -> BaseState:
    """March from the hydrostatic bed until one period maps the state onto itself.

    Parameters
    ----------
    params : BedParameters
    grid : Grid, optional
        The resolution (default :meth:`Grid.resolving` ``params``).
    start : array, optional
        The state to march from (e.g. the periodic state of a nearby drive,
        rescaled to this mean density); the hydrostatic bed by default.
    tolerance : float
        Stop when max |y(t + 2 pi) - y(t)| <= tolerance max |y|.
    max_periods : int
        Give up after this many periods of marching (and Newton iterations).
    newton : callable, optional
        ``newton(y, base) -> y_new``: one Newton step on the one-period map
        from the recorded period ``base``, tried once marching has reduced
        the change per period below 1e-3; :func:`pyanalysis.theory.pde_floquet.newton_step`.
    progress : callable, optional
        Called with the period and its relative change.

    Raises
    ------
    ParameterError
        If the state does not repeat to the tolerance within ``max_periods``.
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
    change = math.inf
    for period in range(1, max_periods + 1):
        start = y
        y, states, stages = march(y, params, grid, record=True)
        change = float(np.max(np.abs(y - start)) / np.max(np.abs(y)))
        if progress is not None:
            progress(period, change)
        logger.debug("base state: period %d, change %.3g", period, change)
        base = BaseState(params, grid, states, stages, change, period)
        if change <= tolerance:
            return base
        if newton is not None and change < 1e-3:
            y = newton(start, base)
    raise ParameterError("max_periods", max_periods, f"more than {max_periods} periods",
                         f"the state still changes by {change:.3g} a period")
