"""Linear stability of the bouncing state: the paper's eqs. (5)-(11).

Pure mathematics, no I/O.  The amplitude ``rho_q(tau)`` of a density perturbation
``sin(pi m x / L) sin(q (xi - S(t)))`` obeys eq. (9),

.. math::
    \\ddot\\rho + (B + iC)\\dot\\rho + (D + iE)\\rho = iL_q\\dot\\rho + M_q\\rho + iN_q\\rho,

during flight (``0 <= tau < tau0``, ``tau`` the time since launch) and
``rho'' + B rho' + D0 rho = 0`` during contact.  This module gives the
coefficients, their flight-time averages in closed form, the frozen growth
rates ``sigma_pm`` of eq. (10), the paper's criterion ``sigma_eff(q)`` of eq. (11)
and its maximum over ``q``.  :mod:`pyanalysis.theory.floquet` solves eq. (9)
without the averaging.
"""

from __future__ import annotations

import functools
import inspect
import logging
import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, TypeVar

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import minimize_scalar

from pyanalysis.errors import (
    ParameterError,
    check_in_range,
    check_integer,
    check_nonnegative,
    check_positive,
)
from pyanalysis.theory.bounce import Bounce, bounce

__all__ = [
    "SCALES",
    "ModelParameters",
    "Coefficients",
    "Peak",
    "coefficients",
    "inhomogeneous_terms",
    "flight_averages",
    "sigma_pm",
    "sigma_pm_contact",
    "sigma_eff",
    "sigma_eff_zero",
    "growth_rate_averaged",
    "sigma_m",
    "maximise_over_q",
]

logger = logging.getLogger(__name__)

Array = NDArray[np.float64]

#: The range of R, T and L (and the top of chi's): their squares stay finite floats.
SCALES = (1e-100, 1e100)


@dataclass(frozen=True)
class ModelParameters:
    """Parameters of the linear problem other than the drive ``Gamma``.

    Attributes
    ----------
    R : float
        Reynolds number (the viscous term is ``(1/R)`` times the Laplacian), ``R > 0``.
    T : float
        Granular temperature ``T_e``, ``T > 0``.
    L : float
        Box width, ``L > 0``.
    chi : float
        Bulk viscosity ratio, ``chi >= 0``.
    m : int
        Horizontal mode number, ``m >= 1``.

    Raises
    ------
    ParameterError
        On construction, for any value out of range.
    """

    R: float = 10.0
    T: float = 10.0
    L: float = 10.0
    chi: float = 0.0
    m: int = 1

    def __post_init__(self) -> None:
        # The coefficients square R, L and the wavenumbers: beyond these scales a
        # float overflows (R = 1e160, L = 1e-300 did), long before any physics
        for name in ("R", "T", "L"):
            object.__setattr__(self, name, check_in_range(
                name, getattr(self, name), SCALES[0], SCALES[1], low_inclusive=True,
                high_inclusive=True, reason="its square must be a finite float"))
        object.__setattr__(self, "chi", check_in_range("chi", self.chi, 0.0, SCALES[1],
                                                        low_inclusive=True, high_inclusive=True))
        object.__setattr__(self, "m", check_integer("m", self.m, 1))
        if self.m > SCALES[1] * self.L:
            raise ParameterError("m", self.m, f"m <= {SCALES[1]:g} L",
                                 "(pi m/L)^2 must be a finite float")

    @property
    def Rh(self) -> float:
        """Effective Reynolds number ``R / (1 + chi)``."""
        return self.R / (1.0 + self.chi)

    @property
    def p2(self) -> float:
        """Squared horizontal wavenumber ``(pi m / L)^2``."""
        return (math.pi * self.m / self.L) ** 2


_F = TypeVar("_F", bound=Callable[..., Any])


def _checks_params(function: _F) -> _F:
    """Refuse a ``params`` argument that is not a :class:`ModelParameters`, naming it."""
    signature = inspect.signature(function)

    @functools.wraps(function)
    def checked(*args: Any, **kwargs: Any) -> Any:
        params = signature.bind(*args, **kwargs).arguments.get("params")
        if not isinstance(params, ModelParameters):
            raise ParameterError("params", params, "a ModelParameters")
        return function(*args, **kwargs)

    return checked  # type: ignore[return-value]


@dataclass(frozen=True)
class Coefficients:
    """The constant coefficients of eq. (9) for an array of ``q``.

    Attributes
    ----------
    B, C, D, E : ndarray
        Flight-phase coefficients.
    D0 : ndarray
        Contact-phase restoring coefficient ``T k^2``.
    """

    B: Array
    C: Array
    D: Array
    E: Array
    D0: Array


@dataclass(frozen=True)
class Peak:
    """The maximum over ``q >= 0`` of a growth criterion.

    Attributes
    ----------
    value : float
        The maximum (``inf`` if the criterion grows without bound in ``q``).
    q : float
        Where it is reached (``inf`` if unbounded).
    """

    value: float
    q: float

    @property
    def bounded(self) -> bool:
        """Whether the maximum exists at finite ``q``."""
        return math.isfinite(self.value)


def _q_array(q: ArrayLike) -> Array:
    return check_nonnegative("q", q)


@_checks_params
def coefficients(q: ArrayLike, gamma: float, params: ModelParameters) -> Coefficients:
    """The coefficients ``B, C, D, E`` and ``D0`` of eq. (9).

    Parameters
    ----------
    q : array_like
        Vertical wavenumbers, ``q >= 0``.
    gamma : float
        Drive, ``1 < gamma < sqrt(1 + pi^2)``.
    params : ModelParameters

    Notes
    -----
    With :math:`k^2 = (\\pi m/L)^2 + q^2`, :math:`s = \\sqrt{\\Gamma^2 - 1}` and
    :math:`\\hat R = R/(1 + \\chi)`:

    .. math::
        B = k^2/\\hat R,\\quad C = 2qs,\\quad
        D = T k^2 - \\tfrac32 q^2\\Gamma^2 + q^2,\\quad
        E = -q + s q k^2/\\hat R,\\quad D_0 = T k^2 .
    """
    qa = _q_array(q)
    return _coefficients(qa, bounce(gamma), params)


def _coefficients(q: Array, b: Bounce, p: ModelParameters) -> Coefficients:
    k2 = p.p2 + q**2
    return Coefficients(
        B=k2 / p.Rh,
        C=2.0 * q * b.s,
        D=p.T * k2 - 1.5 * q**2 * b.gamma**2 + q**2,
        E=-q + b.s * q * k2 / p.Rh,
        D0=p.T * k2,
    )


@_checks_params
def inhomogeneous_terms(
    tau: ArrayLike, q: ArrayLike, gamma: float, params: ModelParameters
) -> tuple[Array, Array, Array]:
    """The time-dependent terms ``L_q(tau), M_q(tau), N_q(tau)`` of eq. (9).

    ``tau`` and ``q`` broadcast against each other.  The formulas hold during
    flight; they are not masked to zero in contact.

    Notes
    -----
    With :math:`\\ell(\\tau) = \\tau + s\\cos\\tau - \\sin\\tau`:

    .. math::
        L_q &= 2q\\,\\ell(\\tau),\\\\
        M_q &= q^2\\big[-2(\\Gamma^2 - 1)\\cos\\tau + 2s\\sin\\tau
              + \\tfrac12(\\Gamma^2 - 2)\\cos 2\\tau - s\\sin 2\\tau
              - 2s\\tau(1 - \\cos\\tau) - 2\\tau\\sin\\tau + \\tau^2\\big],\\\\
        N_q &= -qs\\sin\\tau - q\\cos\\tau + (q k^2/\\hat R)\\,\\ell(\\tau).
    """
    qa = _q_array(q)
    t = np.asarray(tau, dtype=float)
    return _inhomogeneous(t, qa, bounce(gamma), params)


def _inhomogeneous(t: Array, q: Array, b: Bounce, p: ModelParameters) -> tuple[Array, Array, Array]:
    s, g2 = b.s, b.gamma**2
    ct, st = np.cos(t), np.sin(t)
    ell = t + s * ct - st
    k2 = p.p2 + q**2
    lq = 2.0 * q * ell
    mq = q**2 * (-2.0 * (g2 - 1.0) * ct + 2.0 * s * st + 0.5 * (g2 - 2.0) * np.cos(2.0 * t)
                 - s * np.sin(2.0 * t) - 2.0 * s * t * (1.0 - ct) - 2.0 * t * st + t**2)
    nq = -q * s * st - q * ct + (q * k2 / p.Rh) * ell
    return lq, mq, nq


@dataclass(frozen=True)
class _Averages:
    """Flight-time averages that do not depend on ``q``."""

    ell: float   # <tau + s cos tau - sin tau>
    m: float     # <M_q> / q^2
    cos: float   # <cos tau>
    sin: float   # <sin tau>


def _averages(b: Bounce) -> _Averages:
    T, s, g2 = b.tau0, b.s, b.gamma**2
    sT, cT = math.sin(T), math.cos(T)
    # Integrals over [0, T]; half-angle forms avoid cancellation at small T.
    i_cos = sT
    i_sin = 2.0 * math.sin(0.5 * T) ** 2
    i_cos2 = 0.5 * math.sin(2.0 * T)
    i_sin2 = sT**2
    i_t = 0.5 * T**2
    i_t2 = T**3 / 3.0
    i_tcos = T * sT - i_sin
    i_tsin = sT - T * cT
    ell = (i_t + s * i_cos - i_sin) / T
    m = (-2.0 * (g2 - 1.0) * i_cos + 2.0 * s * i_sin + 0.5 * (g2 - 2.0) * i_cos2 - s * i_sin2
         - 2.0 * s * (i_t - i_tcos) - 2.0 * i_tsin + i_t2) / T
    return _Averages(ell=ell, m=m, cos=i_cos / T, sin=i_sin / T)


@_checks_params
def flight_averages(q: ArrayLike, gamma: float, params: ModelParameters) -> tuple[Array, Array, Array]:
    """Flight-time averages ``<L_q>, <M_q>, <N_q>`` in closed form.

    Returns
    -------
    (ndarray, ndarray, ndarray)
        :math:`\\langle f\\rangle = \\tau_0^{-1}\\int_0^{\\tau_0} f\\,d\\tau` for each term.

    Notes
    -----
    Every term is a combination of :math:`\\int_0^{\\tau_0}\\tau^n d\\tau`,
    :math:`\\int\\cos(k\\tau)`, :math:`\\int\\sin(k\\tau)`, :math:`\\int\\tau\\cos\\tau`
    and :math:`\\int\\tau\\sin\\tau`, all elementary; for instance
    :math:`\\langle L_q\\rangle = (2q/\\tau_0)\\,[\\tau_0^2/2 + s\\sin\\tau_0 + \\cos\\tau_0 - 1]`.
    """
    qa = _q_array(q)
    b = bounce(gamma)
    return _flight_averages(qa, b, params, _averages(b))


def _flight_averages(q: Array, b: Bounce, p: ModelParameters, av: _Averages) -> tuple[Array, Array, Array]:
    k2 = p.p2 + q**2
    lbar = 2.0 * q * av.ell
    mbar = q**2 * av.m
    nbar = -q * (b.s * av.sin + av.cos) + (q * k2 / p.Rh) * av.ell
    return lbar, mbar, nbar


def _tilde(q: Array, b: Bounce, p: ModelParameters) -> tuple[Coefficients, Array, Array, Array]:
    c = _coefficients(q, b, p)
    lbar, mbar, nbar = _flight_averages(q, b, p, _averages(b))
    return c, c.C - lbar, c.D - mbar, c.E - nbar


@_checks_params
def sigma_pm(q: ArrayLike, gamma: float,
             params: ModelParameters) -> tuple[NDArray[np.complex128], NDArray[np.complex128]]:
    """Frozen flight-phase growth rates ``sigma_+`` and ``sigma_-`` of eq. (10).

    Notes
    -----
    With the averaged coefficients :math:`\\tilde C = C - \\langle L_q\\rangle`,
    :math:`\\tilde D = D - \\langle M_q\\rangle`, :math:`\\tilde E = E - \\langle N_q\\rangle`,

    .. math::
        \\sigma_\\pm = -\\frac{B + i\\tilde C}{2}
        \\pm \\frac12\\sqrt{(B + i\\tilde C)^2 - 4(\\tilde D + i\\tilde E)},

    with the principal square root, so that :math:`\\sigma_+` has the larger real part.
    """
    qa = _q_array(q)
    c, ct, dt, et = _tilde(qa, bounce(gamma), params)
    bc: NDArray[np.complex128] = c.B + 1j * ct
    root = np.sqrt(bc**2 - 4.0 * (dt + 1j * et))
    return 0.5 * (-bc + root), 0.5 * (-bc - root)


@_checks_params
def sigma_pm_contact(q: ArrayLike,
                     params: ModelParameters) -> tuple[NDArray[np.complex128], NDArray[np.complex128]]:
    """Contact-phase growth rates ``sigma_pm = -B/2 +- sqrt(B^2 - 4 D0)/2``."""
    qa = _q_array(q)
    k2 = params.p2 + qa**2
    bb = k2 / params.Rh
    root: NDArray[np.complex128] = np.sqrt((bb**2 - 4.0 * params.T * k2).astype(complex))
    return 0.5 * (-bb + root), 0.5 * (-bb - root)


@_checks_params
def sigma_eff(q: ArrayLike, gamma: float, params: ModelParameters) -> Array:
    """The paper's averaged instability criterion ``sigma_eff(q)`` (eq. 11).

    Parameters
    ----------
    q : array_like
        Vertical wavenumbers, ``q >= 0``.
    gamma : float
        Drive, ``1 < gamma < sqrt(1 + pi^2)``.
    params : ModelParameters

    Returns
    -------
    ndarray
        ``sigma_eff`` with the shape of ``q``; positive means unstable.

    Notes
    -----
    .. math::
        \\sigma_\\mathrm{eff} = \\tau_0\\big[(\\tilde E - B\\tilde C/2)^2
        - B^2(\\tilde D + \\tilde C^2/4)\\big] + (2\\pi - \\tau_0)(-B^2 D_0).

    The flight bracket is the discriminant whose sign is that of
    :math:`\\mathrm{Re}\\,\\sigma_+` (a root :math:`\\sigma = i w` of
    :math:`\\sigma^2 + (B + i\\tilde C)\\sigma + \\tilde D + i\\tilde E` needs
    :math:`\\tilde E^2 - B\\tilde C\\tilde E - B^2\\tilde D = 0`); ``sigma_eff`` is a
    time-weighted sum of such criteria, not a growth rate.
    """
    qa = _q_array(q)
    b = bounce(gamma)
    c, ct, dt, et = _tilde(qa, b, params)
    flight = (et - 0.5 * c.B * ct) ** 2 - c.B**2 * (dt + 0.25 * ct**2)
    return b.tau0 * flight - (2.0 * math.pi - b.tau0) * c.B**2 * c.D0


@_checks_params
def sigma_eff_zero(params: ModelParameters) -> float:
    """Closed form of ``sigma_eff(q = 0) = -2 pi T (pi m / L)^6 / Rh^2``.

    Independent of ``Gamma``; for ``m = 1`` it is the paper's ``-2 pi^7 T / (Rh^2 L^6)``.
    """
    return -2.0 * math.pi * params.T * params.p2**3 / params.Rh**2


@_checks_params
def growth_rate_averaged(q: ArrayLike, gamma: float, params: ModelParameters) -> Array:
    """Time-weighted mean of ``Re sigma_+`` over one cycle, a growth rate per unit time.

    Notes
    -----
    .. math::
        \\bar\\sigma = \\frac{\\tau_0\\,\\mathrm{Re}\\,\\sigma_+^\\mathrm{flight}
        + (2\\pi - \\tau_0)\\,\\mathrm{Re}\\,\\sigma_+^\\mathrm{contact}}{2\\pi}

    This is the literal "average of Re sigma" of the paper's text; it has the
    units of the Floquet exponent and is compared with it.
    """
    b = bounce(gamma)
    plus, _ = sigma_pm(q, gamma, params)
    plus_c, _ = sigma_pm_contact(q, params)
    return (b.tau0 * plus.real + (2.0 * math.pi - b.tau0) * plus_c.real) / (2.0 * math.pi)


def _cubic(b: Bounce, p: ModelParameters) -> tuple[float, float, float]:
    """``(a, beta, c)`` with ``sigma_eff = a x - (p2 + x)^2 (c (p2 + x) + beta x) / Rh^2``, ``x = q^2``."""
    av = _averages(b)
    e1 = 1.0 - 1.5 * b.gamma**2 - av.m + (b.s - av.ell) ** 2
    return b.landing_velocity**2 / b.tau0, b.tau0 * e1, 2.0 * math.pi * p.T


@_checks_params
def sigma_m(gamma: float, params: ModelParameters) -> Peak:
    """Maximum ``sigma_m`` of ``sigma_eff(q)`` over ``q >= 0`` and its position ``q_m``.

    Returns
    -------
    Peak
        ``value = sigma_m``, ``q = q_m``; both ``inf`` when ``sigma_eff`` grows
        without bound at large ``q`` (the averaged theory then has no selected
        wavenumber).

    Notes
    -----
    Writing :math:`\\tilde E - B\\tilde C/2 = q\\langle\\Delta''\\rangle = qV_1/\\tau_0`
    (``V_1`` the landing velocity) and :math:`\\tilde D + \\tilde C^2/4 = T k^2 + e_1 q^2`,
    eq. (11) becomes a cubic in :math:`x = q^2`, with :math:`y = p^2 + x`,
    :math:`p = \\pi m/L`:

    .. math::
        \\sigma_\\mathrm{eff} = a x - \\hat R^{-2}\\,[(c + \\beta)y^3 - \\beta p^2 y^2],\\qquad
        a = V_1^2/\\tau_0,\\ \\beta = \\tau_0 e_1,\\ c = 2\\pi T .

    If :math:`c + \\beta > 0`, :math:`d\\sigma/dx = 0` has exactly one positive root
    :math:`y_+` of :math:`3(c+\\beta)y^2 - 2\\beta p^2 y - a\\hat R^2 = 0`; the maximum
    is at :math:`x = y_+ - p^2` if that is positive, else at ``q = 0``.  No grid is
    involved, so ``sigma_m(Gamma)`` is smooth for the onset root finding.
    """
    b = bounce(gamma)
    a, beta, c = _cubic(b, params)
    p2, rh2 = params.p2, params.Rh**2
    lead = c + beta
    if lead <= 0.0:
        return Peak(value=math.inf, q=math.inf)
    root = math.sqrt(beta**2 * p2**2 + 3.0 * lead * a * rh2)
    # Of the two algebraically equal forms, take the one without cancellation.
    y_plus = (beta * p2 + root) / (3.0 * lead) if beta >= 0.0 else a * rh2 / (root - beta * p2)
    q_m = math.sqrt(y_plus - p2) if y_plus > p2 else 0.0
    value = float(sigma_eff(q_m, gamma, params))
    return Peak(value=value, q=q_m)


def maximise_over_q(
    fun: Callable[[Array], Array],
    q_max: float,
    n_grid: int = 64,
    *,
    xatol: float = 1e-9,
    max_extensions: int = 4,
) -> Peak:
    """Maximise a vectorised function of ``q`` on ``[0, q_max]``: coarse grid, then Brent.

    Parameters
    ----------
    fun : callable
        Maps an array of ``q`` to an array of values.
    q_max : float
        Upper end of the search; doubled (up to ``max_extensions`` times) while the
        grid maximum sits on it.
    n_grid : int
        Points of the coarse grid.
    xatol : float
        Absolute tolerance in ``q`` of the bounded refinement.

    Returns
    -------
    Peak

    Notes
    -----
    The refinement is a bounded scalar minimisation of ``-fun`` between the grid
    neighbours of the best grid point, so the result is a true local maximum,
    free of grid artefacts, as long as the grid resolves the peak.
    """
    hi = check_positive("q_max", q_max)
    n = check_integer("n_grid", n_grid, 3)
    for _ in range(max_extensions + 1):
        grid = np.linspace(0.0, hi, n)
        values = np.asarray(fun(grid), dtype=float)
        i = int(np.argmax(values))
        if i < n - 1:
            break
        logger.debug("maximum at q_max = %g; extending the search", hi)
        hi *= 2.0
    lo_b, hi_b = grid[max(i - 1, 0)], grid[min(i + 1, n - 1)]
    res = minimize_scalar(lambda x: -float(np.asarray(fun(np.array([x])))[0]),
                          bounds=(lo_b, hi_b), method="bounded", options={"xatol": xatol})
    if -res.fun >= values[i]:
        return Peak(value=float(-res.fun), q=float(res.x))
    return Peak(value=float(values[i]), q=float(grid[i]))

