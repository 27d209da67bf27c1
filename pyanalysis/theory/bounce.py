"""The bouncing solution: a completely inelastic ball on a sinusoidally vibrated plate.

Pure mathematics, no I/O.  Time is in units of ``1/omega`` and length in
``g/omega**2``; the plate moves as ``Gamma sin t``.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import brentq

from pyanalysis.errors import ParameterError, check_finite

__all__ = ["GAMMA_MAX", "Bounce", "bounce", "check_gamma", "delta", "v_rel"]

logger = logging.getLogger(__name__)

#: Largest Gamma with one flight per drive period: tau0 -> 2 pi as Gamma -> sqrt(1 + pi^2).
GAMMA_MAX: float = math.sqrt(1.0 + math.pi**2)

# Below this |u| the Taylor series is used, where the closed forms cancel catastrophically.
_SERIES_CUTOFF = 1.0
_SERIES_TERMS = 12


def check_gamma(gamma: float) -> float:
    """Return ``gamma`` as a float if ``1 < gamma < GAMMA_MAX``, else raise.

    Raises
    ------
    ParameterError
        For ``gamma <= 1`` (the plate never pulls away from the ball) and for
        ``gamma >= sqrt(1 + pi^2) = 3.29690`` (the flight would last a full period
        or longer, breaking the one-flight-per-period assumption of the model).
    """
    g = check_finite("gamma", gamma)
    allowed = f"1 < gamma < sqrt(1 + pi^2) = {GAMMA_MAX:.6f}"
    if g <= 1.0:
        raise ParameterError("gamma", gamma, allowed,
                             "no launch: for gamma <= 1 the plate never accelerates downward faster than g")
    if g >= GAMMA_MAX:
        raise ParameterError("gamma", gamma, allowed,
                             "flight time tau0 >= 2 pi: the ball would not land within one period")
    return g


def _u_minus_sin(u: NDArray[np.float64]) -> NDArray[np.float64]:
    """``u - sin u``, accurate also for small ``|u|``."""
    small = np.abs(u) < _SERIES_CUTOFF
    us = np.where(small, u, 0.0)
    term = us**3 / 6.0
    total = term.copy()
    for k in range(2, _SERIES_TERMS):
        term = -term * us**2 / ((2 * k) * (2 * k + 1))
        total += term
    return np.where(small, total, u - np.sin(u))


def _cos_minus_one_plus_half_u2(u: NDArray[np.float64]) -> NDArray[np.float64]:
    """``cos u - 1 + u^2/2``, accurate also for small ``|u|``."""
    small = np.abs(u) < _SERIES_CUTOFF
    us = np.where(small, u, 0.0)
    term = us**4 / 24.0
    total = term.copy()
    for k in range(3, _SERIES_TERMS + 1):
        term = -term * us**2 / ((2 * k - 1) * (2 * k))
        total += term
    return np.where(small, total, np.cos(u) - 1.0 + 0.5 * u**2)


def _height(u: NDArray[np.float64], s: float) -> NDArray[np.float64]:
    # Delta written in u = t - t0 using Gamma sin t0 = 1, Gamma cos t0 = s.
    return s * _u_minus_sin(u) - _cos_minus_one_plus_half_u2(u)


def _velocity(u: NDArray[np.float64], s: float) -> NDArray[np.float64]:
    return s * 2.0 * np.sin(0.5 * u) ** 2 - _u_minus_sin(u)


@dataclass(frozen=True)
class Bounce:
    """One period of the bouncing solution.

    Attributes
    ----------
    gamma : float
        Drive ``Gamma``.
    t0 : float
        Launch time ``arcsin(1/Gamma)``.
    t1 : float
        Landing time, the first root of ``Delta`` after ``t0``.
    tau0 : float
        Flight time ``t1 - t0``.
    s : float
        ``sqrt(Gamma^2 - 1) = Gamma cos t0``, the plate's velocity at launch.
    landing_velocity : float
        ``V_rel`` at landing (negative: the ball approaches the plate).
    """

    gamma: float
    t0: float
    t1: float
    tau0: float
    s: float
    landing_velocity: float


def bounce(gamma: float) -> Bounce:
    """Launch time, landing time and flight time of the completely inelastic ball.

    Parameters
    ----------
    gamma : float
        Drive, ``1 < gamma < sqrt(1 + pi^2)``.

    Returns
    -------
    Bounce

    Raises
    ------
    ParameterError
        Outside ``1 < gamma < sqrt(1 + pi^2)``; see :func:`check_gamma`.

    Notes
    -----
    With ``u = t - t0``, ``Gamma sin t0 = 1`` and ``s = Gamma cos t0 = sqrt(Gamma^2 - 1)``
    the height of eq. (1) becomes

    .. math:: \\Delta(u) = s\\,(u - \\sin u) - (\\cos u - 1 + u^2/2),

    with :math:`\\Delta''(u) = s \\sin u - (1 - \\cos u) = \\Gamma\\sin t - 1`.
    Near launch :math:`\\Delta \\approx s u^3/6`, a triple root at ``u = 0``.
    :math:`\\Delta'' > 0` on :math:`0 < u < u_* = 2\\arctan s = \\pi - 2t_0`, so
    :math:`\\Delta` is positive there, and :math:`\\Delta'' < 0` on
    :math:`u_* < u < 2\\pi`, so :math:`\\Delta` is concave there.  Since
    :math:`\\Delta(2\\pi) = 2\\pi(s - \\pi)`, a single sign change lies in
    :math:`[u_*, 2\\pi]` exactly when :math:`s < \\pi`, i.e.
    :math:`\\Gamma < \\sqrt{1 + \\pi^2}`; Brent's method on that bracket returns the
    true landing, never the triple root at launch.
    """
    g = check_gamma(gamma)
    s = math.sqrt(g * g - 1.0)
    t0 = math.asin(1.0 / g)
    u_star = 2.0 * math.atan(s)

    def height(u: float) -> float:
        return float(_height(np.asarray(u, dtype=float), s))

    tau0 = brentq(height, u_star, 2.0 * math.pi, xtol=1e-15, rtol=4.0 * np.finfo(float).eps)
    v1 = float(_velocity(np.asarray(tau0), s))
    return Bounce(gamma=g, t0=t0, t1=t0 + tau0, tau0=tau0, s=s, landing_velocity=v1)


def _phase(t: ArrayLike, b: Bounce) -> NDArray[np.float64]:
    # Time since the latest launch, reset every period as the ball rests until t0 + 2 pi.
    return np.mod(np.asarray(t, dtype=float) - b.t0, 2.0 * math.pi)


def delta(t: ArrayLike, gamma: float) -> NDArray[np.float64]:
    """Height ``Delta(t)`` of the ball above the plate (eq. 1), periodic in ``t``.

    Parameters
    ----------
    t : array_like
        Time in units of ``1/omega``.
    gamma : float
        Drive.

    Returns
    -------
    ndarray
        Eq. (1) during the flight ``t0 <= t <= t1`` (mod ``2 pi``), zero while the
        ball rests on the plate.

    Notes
    -----
    .. math:: \\Delta(t) = \\Gamma(\\sin t_0 - \\sin t) + \\Gamma\\cos t_0\\,(t - t_0) - (t - t_0)^2/2
    """
    b = bounce(gamma)
    u = _phase(t, b)
    return np.where(u <= b.tau0, _height(u, b.s), 0.0)


def v_rel(t: ArrayLike, gamma: float) -> NDArray[np.float64]:
    """Relative velocity ``V_rel = dDelta/dt`` of ball and plate, periodic in ``t``.

    Notes
    -----
    .. math:: V_\\mathrm{rel}(t) = \\Gamma(\\cos t_0 - \\cos t) - (t - t_0)

    during flight, zero during contact (the ball moves with the plate).
    """
    b = bounce(gamma)
    u = _phase(t, b)
    return np.where(u <= b.tau0, _velocity(u, b.s), 0.0)
