"""Linear stability of the x-uniform bouncing state: Floquet analysis of the full equations.

Pure numpy/scipy, no I/O.  A perturbation of one horizontal wavenumber k of
the state of :mod:`pyanalysis.pde.base`,

    rho = rho0(z, t) + rho1(z, t) cos kx,   w = w0 + w1 cos kx,   u = u1 sin kx,

fits a box with slip side walls for k = m pi/L (u = 0 and dw/dx = 0 on the
walls) and a periodic box for k = 2 m pi/L.  Linearised about the base,

    d(rho1)/dt = -d(rho0 w1 + rho1 w0)/dz - k rho0 u1
    d(u1)/dt = -w0 du1/dz + k c0^2 rho1/rho0
               + nu [d2u1/dz2 - k^2 u1 - chi k (k u1 + dw1/dz)]
    d(w1)/dt = -d(w0 w1)/dz - d(c0^2 rho1)/dz/rho0 + (dP0/dz) rho1/rho0^2
               + nu [(1 + chi) d2w1/dz2 - k^2 w1 + chi k du1/dz]

with c0^2 = P'(rho0), w1 = 0 on the plate and the lid and u1 = 0 there (the
solver's top and bottom walls are no-slip).  The discretisation is the exact
linearisation of the base state's scheme (the same staggered grid, u1 at
the cell centres, the same TR-BDF2 stages about the recorded base states),
so that at k = 0 the linear map is the derivative of the discrete one-period
map.  Its leading eigenvalues, the Floquet multipliers mu, come from Arnoldi
iteration (ARPACK through :func:`scipy.sparse.linalg.eigs`) with the
one-period map as the operator; the growth exponent is ln|mu|/(2 pi) per
unit time.  About a period-two state (the bouncing doubled) the map runs
over both drive periods and the exponent is ln|mu|/(4 pi).

Linear unknowns, cell by cell: ``(rho1_0, u1_0, w1_1, rho1_1, u1_1, w1_2,
..., rho1_{nz-1}, u1_{nz-1})``, a band of three diagonals on each side.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.sparse.linalg import LinearOperator, eigs, gmres

from pyanalysis.errors import ParameterError, check_in_range, check_integer
from pyanalysis.pde.banded import Factors, band_system, regular_factors, solve
from pyanalysis.pde.base import BaseState
from pyanalysis.pde.params import FACTOR_BYTES_PER_CELL_STEP, FACTOR_MEMORY
from pyanalysis.pde.scheme import (
    _GAMMA_WEIGHT,
    _HALF_GAMMA,
    _START_WEIGHT,
    Derivatives,
    derivatives,
)

__all__ = [
    "FloquetMode",
    "FloquetResult",
    "linear_size",
    "PeriodMap",
    "floquet_modes",
    "newton_step",
]

logger = logging.getLogger(__name__)

Array = NDArray[np.float64]

_BAND = 3  # diagonals on either side
_CHUNK = 100  # stages assembled and factorised at once: bounds the memory of assembly


def linear_size(nz: int) -> int:
    """Unknowns of the linear problem on ``nz`` cells."""
    return 3 * nz - 1


def _linear_jacobian(d: Derivatives, k: float, nu: float, chi: float, h: float) -> Array:
    """The Jacobian J_k of the linear equations in band storage (row u + i - j),
    for every state along the leading axis of ``d``'s entries."""
    levels, nz = d.rho.shape
    n = linear_size(nz)
    ab = np.zeros((levels, 2 * _BAND + 1, n))
    cells = np.arange(nz)
    # The unknowns interleave cell by cell: rho_j at 3 j, u1_j at 3 j + 1, w1 of face i at 3 i - 1
    i_rho, i_u, i_w = (0, nz), (1, nz), (2, nz - 1)

    def put(rows: tuple[int, int], offset: int, values: Array | float) -> None:
        """Add ``values`` to A[r, r + offset] for the rows r = first + 3 j
        (j < count) whose column is inside the matrix: a strided slice of a band."""
        first, count = rows
        start = first + offset
        lo = (-start + 2) // 3 if start < 0 else 0
        hi = min(count, (n - 1 - start) // 3 + 1)
        values = np.broadcast_to(values, (levels, count))
        ab[:, _BAND - offset, start + 3 * lo:start + 3 * (hi - 1) + 1:3] += values[:, lo:hi]

    # Mass of cell j: the base scheme's derivatives, and the horizontal flux
    put(i_rho, -3, d.mass_rho_below)
    put(i_rho, 0, d.mass_rho)
    put(i_rho, 3, d.mass_rho_above)
    put(i_rho, -1, d.mass_w_below)
    put(i_rho, 2, d.mass_w_above)
    put(i_rho, 1, -k * d.rho)

    # Vertical momentum of face i: the base scheme's, and the transverse terms
    put(i_w, -3, d.mom_w_below)
    put(i_w, 0, d.mom_w - nu * k**2)
    put(i_w, 3, d.mom_w_above)
    put(i_w, -2, d.mom_rho_below)
    put(i_w, 1, d.mom_rho_above)
    put(i_w, -1, -nu * chi * k / h)  # u1 of the cell below
    put(i_w, 2, nu * chi * k / h)    # u1 of the cell above

    # Horizontal momentum of cell j; u1 = 0 on plate and lid by odd ghosts
    w_centre = 0.5 * (d.w[:, :-1] + d.w[:, 1:])
    below = w_centre / (2.0 * h) + nu / h**2
    above = -w_centre / (2.0 * h) + nu / h**2
    diagonal = np.full((levels, nz), -2.0 * nu / h**2 - nu * k**2 * (1.0 + chi))
    diagonal[:, 0] -= below[:, 0]     # ghost u1_{-1} = -u1_0
    diagonal[:, -1] -= above[:, -1]   # ghost u1_nz = -u1_{nz-1}
    put(i_u, -3, np.where(cells > 0, below, 0.0))
    put(i_u, 0, diagonal)
    put(i_u, 3, np.where(cells < nz - 1, above, 0.0))
    put(i_u, -1, k * d.sound2 / d.rho)
    # -nu chi k dw1/dz at the centre, from the faces below (j) and above (j + 1)
    put(i_u, -2, np.where(cells > 0, nu * chi * k / h, 0.0))
    put(i_u, 1, np.where(cells < nz - 1, -nu * chi * k / h, 0.0))
    return ab


def _apply(ab: Array, x: Array) -> Array:
    """The banded matrix of ``ab`` times ``x``."""
    n = x.size
    y = ab[_BAND] * x
    for offset in range(1, _BAND + 1):
        # Above the diagonal: A[i, i + offset] = ab[BAND - offset, i + offset]
        y[:n - offset] += ab[_BAND - offset, offset:] * x[offset:]
        # Below: A[i + offset, i] = ab[BAND + offset, i]
        y[offset:] += ab[_BAND + offset, :n - offset] * x[:n - offset]
    return y


class PeriodMap:
    """The linear map of a perturbation of wavenumber ``k`` over the recorded period.

    Every stage's matrix I - (gamma h/2) J_k is factorised once and kept, as
    far as ``factor_memory`` allows, so that a product costs two banded
    triangular solves a step; the stages beyond it are factorised again, a
    hundred at a time, in every product (such a stage costs about nine times
    its solves, docs/performance.md).  J_k x at the start of a step is not
    formed: the step before solved (I - s J_k) x = r, so s J_k x = x - r.

    Parameters
    ----------
    base : BaseState
    k : float
        Horizontal wavenumber, ``k >= 0``.
    factor_memory : float
        Bytes of factors to keep, ``>= 0``
        (:data:`pyanalysis.pde.params.FACTOR_MEMORY`).

    Attributes
    ----------
    size : int
        Unknowns, :func:`linear_size` of the base's cells.
    kept : int
        Stages (two a step) whose factors are kept.
    """

    def __init__(self, base: BaseState, k: float,
                 factor_memory: float = FACTOR_MEMORY) -> None:
        self.k = check_in_range("k", k, 0.0, math.inf, low_inclusive=True)
        factor_memory = check_in_range("factor_memory", factor_memory, 0.0, math.inf,
                                       low_inclusive=True)
        self._base = base
        p, grid = base.params, base.grid
        self._h = grid.spacing(p.H)
        self.steps = base.stages.shape[0]
        self.scale = _HALF_GAMMA * grid.dt
        self.size = linear_size(grid.nz)
        self._start = self._jacobians(base.states[:1])[0]
        per_stage = FACTOR_BYTES_PER_CELL_STEP / 2 * grid.nz
        self.kept = min(2 * self.steps, int(factor_memory // per_stage))
        self._factors: list[Factors] = []
        for first in range(0, self.kept, _CHUNK):
            self._factors += self._factorise(first, min(first + _CHUNK, self.kept))
        self._chunk_first = self.kept
        self._chunk: list[Factors] = []

    def _jacobians(self, states: Array) -> Array:
        p = self._base.params
        return _linear_jacobian(derivatives(states, p, self._h), self.k, p.nu, p.chi, self._h)

    def _factorise(self, first: int, last: int) -> list[Factors]:
        """The LU factors of stages ``first`` to ``last`` - 1, in the order the
        product uses them: the stage of each step, then its end."""
        base = self._base
        levels = np.empty((last - first, base.states.shape[1]))
        for row, level in enumerate(range(first, last)):
            levels[row] = base.stages[level // 2] if level % 2 == 0 else \
                base.states[level // 2 + 1]
        factors = []
        for jac in self._jacobians(levels):
            system = band_system(_BAND, _BAND, self.size)
            system[_BAND:] = -self.scale * jac
            system[2 * _BAND] += 1.0
            factors.append(regular_factors(system, _BAND, _BAND, "base"))
        return factors

    def _solve(self, level: int, rhs: Array) -> Array:
        if level < self.kept:
            lu, pivots = self._factors[level]
        else:
            if not self._chunk_first <= level < self._chunk_first + len(self._chunk):
                self._chunk_first = level
                self._chunk = self._factorise(level, min(level + _CHUNK, 2 * self.steps))
            lu, pivots = self._chunk[level - self._chunk_first]
        return solve(lu, pivots, _BAND, _BAND, rhs)

    def __call__(self, x: Array) -> Array:
        """M x."""
        x = np.asarray(x, dtype=float).ravel()
        start = x + self.scale * _apply(self._start, x)
        for n in range(self.steps):
            stage = self._solve(2 * n, start)
            rhs = _GAMMA_WEIGHT * stage - _START_WEIGHT * x
            x = self._solve(2 * n + 1, rhs)
            start = 2.0 * x - rhs  # x + s J x, with s J x = x - rhs
        return x


@dataclass(frozen=True)
class FloquetMode:
    """One Floquet multiplier of the map over the base state's period.

    Attributes
    ----------
    multiplier : complex
        mu: a perturbation of this mode is multiplied by mu every period of
        the base state (one drive period, or two about a period-two state).
    exponent : float
        ln|mu| over the base state's period: growth rate per unit time
        (positive: unstable).
    kind : str
        ``real positive`` (the mode keeps its sign period to period),
        ``real negative`` (subharmonic: it flips every period) or
        ``complex`` (a pair; the mode drifts in phase).
    """

    multiplier: complex
    exponent: float
    kind: str


@dataclass(frozen=True)
class FloquetResult:
    """The leading Floquet multipliers at one wavenumber.

    Attributes
    ----------
    k : float
        The horizontal wavenumber.
    modes : tuple of FloquetMode
        By decreasing |mu| (a complex pair once).
    matvecs : int
        One-period linear integrations that Arnoldi used.
    """

    k: float
    modes: tuple[FloquetMode, ...]
    matvecs: int

    @property
    def leading(self) -> FloquetMode:
        """The mode of largest |mu|."""
        return self.modes[0]


def _classify(mu: complex) -> str:
    if abs(mu.imag) <= 1e-8 * abs(mu):
        return "real positive" if mu.real > 0 else "real negative"
    return "complex"


def floquet_modes(base: BaseState, k: float, count: int = 4,
                  tolerance: float = 1e-10, uniform: bool = False,
                  factor_memory: float = FACTOR_MEMORY) -> FloquetResult:
    """The ``count`` leading Floquet multipliers of wavenumber ``k``.

    Parameters
    ----------
    base : BaseState
        From :func:`pyanalysis.pde.base.periodic_state`.
    k : float
        Horizontal wavenumber, ``k >= 0``.  At k = 0 the perturbations keep
        their mass: a change of mass moves the state to the periodic state of
        another mass (multiplier 1), which is left out.
    count : int
        Multipliers wanted, ``count >= 1``.
    tolerance : float
        ARPACK's relative accuracy of the multipliers.
    uniform : bool
        At k = 0, the x-uniform state's own perturbations only (density and
        vertical velocity): the horizontal velocity's modes, decoupled from
        them at k = 0, are left out.  They can lead (at R = 1, H = 10 a
        shear mode's 0.226 against 0.140), and they are not the bouncing
        state's: a period doubling is in the others.
    factor_memory : float
        Bytes of stage factors the map keeps (:class:`PeriodMap`).

    Returns
    -------
    FloquetResult
    """
    count = check_integer("count", count, 1)
    apply = PeriodMap(base, k, factor_memory)
    n = apply.size
    calls = 0

    if uniform and k != 0:
        raise ParameterError("uniform", uniform, "uniform = True only at k = 0")

    def without_mass(x: Array) -> Array:
        x = x.copy()
        x[0::3] -= x[0::3].mean()
        if uniform:
            x[1::3] = 0.0
        return x

    def counted(x: Array) -> Array:
        nonlocal calls
        calls += 1
        return without_mass(apply(without_mass(x))) if k == 0 else apply(x)

    operator = LinearOperator((n, n), matvec=counted, dtype=float)
    start = np.random.default_rng(12345).standard_normal(n)
    values = eigs(operator, k=min(count + 1, n - 2), which="LM", tol=tolerance, v0=start,
                  ncv=min(n - 1, max(2 * count + 3, 20)), return_eigenvectors=False)
    modes: list[FloquetMode] = []
    for mu in sorted((complex(v) for v in values), key=lambda v: (-abs(v), -v.imag)):
        if any(abs(m.multiplier - mu.conjugate()) <= 1e-8 * abs(mu) for m in modes):
            continue  # the partner of a complex pair
        exponent = math.log(abs(mu)) / (2 * math.pi * base.periods)
        modes.append(FloquetMode(mu, exponent, _classify(mu)))
    logger.debug("Floquet k = %g: %s (%d matvecs)", k, modes[0], calls)
    return FloquetResult(k, tuple(modes[:count]), calls)


def newton_step(y: Array, base: BaseState, tolerance: float = 1e-8) -> Array:
    """One Newton step towards the periodic state: solve (M - I) d = -(Phi(y) - y).

    ``base`` is the period recorded from ``y``, so that ``Phi(y)`` is its last
    state and ``M`` (the k = 0 linear map) the derivative of the period map
    at ``y``.  GMRES on the density and vertical velocity, among the changes
    that keep the mass: M - I is singular in the direction of a change of
    mass (the periodic state of another mass; for b = 0 the same state
    rescaled), and without the restriction round-off in that direction grows
    unchecked once the residual is near round-off (a step at a residual of
    1e-8 once took the mass from 100 to 1.5).
    """
    apply = PeriodMap(base, 0.0)
    n = apply.size
    keep = np.ones(n, dtype=bool)
    keep[1::3] = False  # u1: not part of the x-uniform state

    def lift(v: Array) -> Array:
        x = np.zeros(n)
        x[keep] = v
        x[0::3] -= x[0::3].mean()
        return x

    products = 0

    def keeping_mass(v: Array) -> Array:
        nonlocal products
        products += 1
        x = lift(v)
        return apply(x)[keep] - x[keep]

    residual = base.states[-1] - y
    size = residual.size
    operator = LinearOperator((size, size), dtype=float, matvec=keeping_mass)
    correction, info = gmres(operator, -residual, rtol=tolerance,
                             atol=1e-15 * np.max(np.abs(y)), restart=60, maxiter=10)
    if info < 0:
        raise ParameterError("base", "the one-period map", "a well-posed Newton system",
                             "GMRES broke down")
    logger.debug("Newton step: |residual| %.3g, GMRES info %d after %d products",
                 np.max(np.abs(residual)), info, products)
    return y + lift(correction)[keep]
