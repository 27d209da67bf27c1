"""The discretisation of the x-uniform equations: one step, and a march over periods.

Pure numpy/scipy, no I/O.  With slip or periodic side walls the model's
bouncing state depends on the height z and the time only: a density
``rho(z, t)`` and a vertical velocity ``w(z, t)`` between the plate (z = 0)
and the lid (z = H) of the box, in the box frame,

    d(rho)/dt + d(rho w)/dz = 0
    dw/dt + w dw/dz = Gamma sin t - 1 - (1/rho) dP/dz + nu (1 + chi) d2w/dz2
    P = T rho/(1 - b rho),   nu = 1/R,   w = 0 at z = 0 and z = H,

the equations vibratedBedFoam integrates, restricted to x-uniform fields.
With a constant kinematic viscosity the velocity equation is itself a
conservation law, dw/dt + d(w^2/2 + e(rho))/dz = ..., with e the enthalpy
of the closure (de = dP/rho); its inviscid shocks keep w^2/2 + e, not the
momentum: a layer landing at Mach M is compressed about exp(M^2/2)-fold
(b = 0), not M^2-fold, which makes the low-T landing layer a thin film.
The shocks that cross the box twice a period are resolved by the physical
viscosity (their width is of order nu/c, 0.03 for the paper's scene), and
the scheme is conservative in rho and w, so that a shock still has the
model's jumps where it is thinner than the grid:

- space: finite volumes on a staggered grid, rho at the centres of ``nz``
  cells and w on the faces; the mass flux rho_f w with rho_f the harmonic
  mean of its cells (never more than twice the thinner one's, so that the
  dilute layer stays positive); the flux of w central; second order;
- time: TR-BDF2 (a trapezoidal stage to t + gamma h, then BDF2 to t + h,
  gamma = 2 - sqrt 2): one-step, second order and L-stable, so that the
  one-period map is a map of the state alone; every stage is solved by
  Newton's method with the exact banded Jacobian.

The state vector interleaves the unknowns cell by cell, ``(rho_0, w_1,
rho_1, w_2, ..., w_{nz-1}, rho_{nz-1})``, so that every Jacobian is banded
with two diagonals on each side.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass, field
from typing import Literal, overload

import numpy as np
from numpy.typing import NDArray

from pyanalysis.errors import ParameterError, StageFailed, check_integer
from pyanalysis.pde.banded import Factors, band_system, regular_factors, solve
from pyanalysis.pde.params import BedParameters, Grid

__all__ = [
    "TRBDF2_GAMMA",
    "Derivatives",
    "right_hand_side",
    "derivatives",
    "step",
    "march",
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



def _carried_density(below: Array, above: Array) -> tuple[Array, Array, Array]:
    """The density a face carries, 2 a b/(a + b), and its slopes in a and b.

    The harmonic mean: the arithmetic mean to second order where the
    density is resolved, and never more than twice the thinner cell's, so
    that a cell next to a dense layer cannot be emptied below zero.
    """
    total = below + above
    return 2.0 * below * above / total, 2.0 * (above / total) ** 2, 2.0 * (below / total) ** 2


def right_hand_side(y: Array, t: float, params: BedParameters, h: float) -> Array:
    """d y/dt of the semi-discrete equations at time ``t``."""
    nz = (y.size + 1) // 2
    rho, w = _split(y, nz)
    flux = np.zeros(nz + 1)
    flux[1:-1] = _carried_density(rho[:-1], rho[1:])[0] * w[1:-1]
    enthalpy = params.closure.enthalpy(rho)
    wi = w[1:-1]
    dw = (-(w[2:] ** 2 - w[:-2] ** 2) / (4.0 * h)
          + params.g * (params.gamma * math.sin(t) - 1.0)
          - (enthalpy[1:] - enthalpy[:-1]) / h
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
    c2 = params.closure.pressure_slope(rho)

    def padded(values: Array, below: bool) -> Array:
        """Cell entries that reach the cell below (above): none for the first (last)."""
        out = np.zeros(rho.shape)
        if below:
            out[..., 1:] = values
        else:
            out[..., :-1] = values
        return out

    # Mass: -(F_{j+1} - F_j)/h with F_i = rho_i' w_i, rho_i' carried from
    # cells i - 1 and i
    inner = w[..., 1:nz]
    carried, slope_below, slope_above = _carried_density(rho[..., :-1], rho[..., 1:])
    mass_rho_below = padded(slope_below * inner / h, True)
    mass_rho_above = padded(-slope_above * inner / h, False)
    mass_rho = (padded(slope_above * inner, True) - padded(slope_below * inner, False)) / h
    mass_w_below = padded(carried / h, True)
    mass_w_above = padded(-carried / h, False)
    # Momentum at the interior faces; w_0 and w_nz are the walls'
    nu = params.nu * (1.0 + params.chi)
    mom_w_below = w[..., :nz - 1] / (2.0 * h) + nu / h**2
    mom_w_above = -w[..., 2:] / (2.0 * h) + nu / h**2
    mom_w_below[..., 0] = 0.0
    mom_w_above[..., -1] = 0.0
    mom_w = np.full(inner.shape, -2.0 * nu / h**2)
    # The enthalpy's slope is c^2/rho
    mom_rho_below = c2[..., :-1] / (h * rho[..., :-1])
    mom_rho_above = -c2[..., 1:] / (h * rho[..., 1:])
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


def _factorise(y: Array, params: BedParameters, h: float, scale: float) -> Factors:
    """LU factors of I - scale J(y) (pyanalysis.pde.banded)."""
    system = band_system(2, 2, y.size)
    system[2:] = _bands(derivatives(y, params, h), scale)
    return regular_factors(system, 2, 2, "state")


def _solve_stage(y: Array, rhs: Array, t: float, params: BedParameters, h: float,
                 scale: float) -> Array:
    """Solve ``y - scale f(y, t) = rhs`` from the guess ``y``.

    Newton's method with the Jacobian of the guess (refreshed when the
    iteration slows): the guesses of :func:`step` are second-order
    accurate, so that a few corrections reach round-off.  A correction that
    would take more than 90% of a cell's density is shortened to that: the
    enthalpy has no value at rho <= 0.
    """
    factors = _factorise(y, params, h, scale)
    previous = math.inf
    for _ in range(_NEWTON_ITERATIONS):
        residual = y - scale * right_hand_side(y, t, params, h) - rhs
        correction = solve(*factors, 2, 2, residual)
        size = np.max(np.abs(correction))
        if not np.isfinite(size):
            y = y - correction
            break
        taken = np.max(correction[0::2] / y[0::2])
        if taken > 0.9:
            correction *= 0.9 / taken
        y = y - correction
        if size <= _NEWTON_TOLERANCE * max(1.0, np.max(np.abs(y))):
            return y
        if size > 0.1 * previous:
            factors = _factorise(y, params, h, scale)
        previous = size
    reason = ("the state is not finite" if not np.all(np.isfinite(y))
              else "the stage equations did not converge")
    raise StageFailed((y.size + 1) // 2, round(2.0 * math.pi * _HALF_GAMMA / scale), t, reason)


def step(y: Array, t: float, params: BedParameters, grid: Grid,
         guesses: tuple[Array, Array] | None = None) -> tuple[Array, Array]:
    """One TR-BDF2 step from ``(y, t)``: the stage state at t + gamma h and the new state.

    ``guesses``, the stage and the new state of a nearby solution (the same
    step of the period before), start the stages' Newton iterations in place
    of the extrapolations from ``y``; they change the iterations, not what
    they converge to.
    """
    h = grid.spacing(params.H)
    dt = grid.dt
    scale = _HALF_GAMMA * dt
    rate = right_hand_side(y, t, params, h)
    # Guesses: an Euler step to the stage, then the line through y and the
    # stage; where a guess empties a cell (a landing film), the last state
    guess = _positive_or(y + TRBDF2_GAMMA * dt * rate if guesses is None else guesses[0], y)
    stage = _solve_stage(guess, y + scale * rate, t + TRBDF2_GAMMA * dt, params, h, scale)
    guess = _positive_or(y + (stage - y) / TRBDF2_GAMMA if guesses is None else guesses[1],
                         stage)
    new = _solve_stage(guess, _GAMMA_WEIGHT * stage - _START_WEIGHT * y, t + dt, params, h, scale)
    return stage, new


def _positive_or(guess: Array, fallback: Array) -> Array:
    return guess if np.min(guess[0::2]) > 0 else fallback


@overload
def march(y: Array, params: BedParameters, grid: Grid, periods: int = 1, *,
          record: Literal[True], guide: tuple[Array, Array] | None = None
          ) -> tuple[Array, Array, Array]: ...
@overload
def march(y: Array, params: BedParameters, grid: Grid, periods: int = 1,
          record: Literal[False] = False, guide: tuple[Array, Array] | None = None
          ) -> tuple[Array, None, None]: ...
def march(y: Array, params: BedParameters, grid: Grid, periods: int = 1,
          record: bool = False, guide: tuple[Array, Array] | None = None
          ) -> tuple[Array, Array | None, Array | None]:
    """March ``periods`` whole periods from t = 0.

    ``guide``, the states and stages of a period recorded on this grid (the
    period before, of a state that nearly repeats), gives every step's
    Newton iterations their start: the guide's stage and new state, moved
    by this step's offset from the guide.  Where the state repeats to 1e-6
    that takes two or three iterations a stage instead of seven.

    Returns
    -------
    y : array
        The state after the last period.
    states, stages : array, shape (steps + 1, n) and (steps, n), or None
        With ``record``: the states at every step of the last period (from
        t = 0 to 2 pi) and its TR-BDF2 stage states.
    """
    periods = check_integer("periods", periods, 1)
    if guide is not None and guide[1].shape != (grid.steps, y.size):
        raise ParameterError("guide", guide[1].shape, f"one period: ({grid.steps}, {y.size})")

    def guesses(n: int, y: Array) -> tuple[Array, Array] | None:
        if guide is None:
            return None
        states, stages = guide
        offset = y - states[n]
        return stages[n] + offset, states[n + 1] + offset

    for _ in range(periods - 1 if record else periods):
        for n in range(grid.steps):
            _, y = step(y, n * grid.dt, params, grid, guesses(n, y))
    if not record:
        return y, None, None
    states = np.empty((grid.steps + 1, y.size))
    stages = np.empty((grid.steps, y.size))
    states[0] = y
    for n in range(grid.steps):
        stages[n], y = step(y, n * grid.dt, params, grid, guesses(n, y))
        states[n + 1] = y
    return y, states, stages
