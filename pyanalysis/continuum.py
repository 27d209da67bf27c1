"""The model's pressure closure, and closed forms of its equations that verify the solver.

:class:`Closure` is the one home of ``P = T rho/(1 - b rho)`` and of what
follows from it (its slope, the sound speed, the enthalpy); the linear PDE
analysis (:mod:`pyanalysis.pde`) and the measures use it from here.

Three exact solutions of the model of SPEC section 2 (mass, momentum and
``P = T rho/(1 - b rho)``) that a discretisation must reproduce:

- the resting bed under constant gravity (hydrostatic balance),
- a small standing sound wave without gravity,
- a decaying shear wave without gravity.

Units are those of the caller (the solver's input): nothing here assumes
``g = omega = 1``.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import brentq

from pyanalysis.errors import ParameterError, check_finite, check_positive

__all__ = [
    "Closure",
    "pressure",
    "sound_speed",
    "hydrostatic_density",
    "StandingWave",
    "standing_wave",
    "shear_decay_rate",
]

logger = logging.getLogger(__name__)


def _check_closure(T: float, b: float) -> tuple[float, float]:
    T = check_positive("T", T)
    b = check_finite("b", b)
    if b < 0:
        raise ParameterError("b", b, "0 <= b < inf")
    return T, b


Array = NDArray[np.float64]


@dataclass(frozen=True)
class Closure:
    """The pressure closure ``P = T rho/(1 - b rho)``, its parameters checked once.

    The methods take densities inside ``0 < rho < 1/b`` and do not check
    them: they are the inner loops of the PDE analysis.

    Attributes
    ----------
    T : float
        Granular temperature, ``T > 0``.
    b : float
        Excluded volume, ``b >= 0``.
    """

    T: float
    b: float = 0.0

    def __post_init__(self) -> None:
        T, b = _check_closure(self.T, self.b)
        object.__setattr__(self, "T", T)
        object.__setattr__(self, "b", b)

    def pressure(self, rho: Array) -> Array:
        """``P = T rho/(1 - b rho)``."""
        return self.T * rho / (1.0 - self.b * rho)

    def pressure_slope(self, rho: Array) -> Array:
        """``dP/drho = T/(1 - b rho)^2``, the squared sound speed."""
        return self.T / (1.0 - self.b * rho) ** 2

    def sound_speed(self, rho: Array) -> Array:
        """``sqrt(dP/drho) = sqrt(T)/(1 - b rho)``."""
        return math.sqrt(self.T) / (1 - self.b * rho)

    def enthalpy(self, rho: Array) -> Array:
        """The potential of the pressure force, ``(1/rho) grad P = grad enthalpy(rho)``.

        ``T [ln(rho/(1 - b rho)) + 1/(1 - b rho)]``, whose slope is ``P'(rho)/rho``.
        """
        free = 1.0 - self.b * rho
        return self.T * (np.log(rho / free) + 1.0 / free)


def pressure(rho: ArrayLike, T: float, b: float = 0.0) -> NDArray[np.float64]:
    """The closure ``P = T rho/(1 - b rho)`` (:class:`Closure`), ``T`` and ``b`` checked."""
    return Closure(T, b).pressure(np.asarray(rho, dtype=float))


def sound_speed(rho: ArrayLike, T: float, b: float = 0.0) -> NDArray[np.float64]:
    """Isothermal sound speed ``sqrt(dP/drho) = sqrt(T)/(1 - b rho)``.

    Raises
    ------
    ParameterError
        If ``T <= 0``, ``b < 0``, or ``rho <= 0`` or ``b rho >= 1`` anywhere
        (the pressure diverges there).
    """
    closure = Closure(T, b)
    r = np.asarray(rho, dtype=float)
    packing = closure.b * r
    if np.any(packing >= 1) or np.any(r <= 0):
        raise ParameterError("rho", float(np.max(r)) if np.any(packing >= 1) else float(np.min(r)),
                             f"0 < rho < 1/b = {1 / b:.6g}" if b > 0 else "rho > 0")
    return closure.sound_speed(r)


def hydrostatic_density(z: ArrayLike, *, T: float, b: float, g: float, H: float,
                        mean_density: float) -> NDArray[np.float64]:
    """Density of a bed at rest under gravity ``g`` in a box of height ``H``.

    Parameters
    ----------
    z : array_like
        Heights, ``0 <= z <= H``.
    T, b : float
        Closure parameters.
    g : float
        Gravity (the body force is ``-g`` along z).
    H : float
        Box height.
    mean_density : float
        Mass per volume averaged over the height, ``(1/H) int_0^H rho dz``.

    Returns
    -------
    ndarray
        ``rho(z)``.

    Notes
    -----
    ``dP/dz = -rho g`` with ``dP/drho = T/(1 - b rho)^2`` integrates to

    .. math::
        T \\left[\\ln\\frac{\\rho}{1 - b\\rho} + \\frac{1}{1 - b\\rho}\\right] = C - g z,

    which for ``b = 0`` is ``rho = rho_0 exp(-g z/T)``.  The constant ``C``
    fixes the mass; each ``rho(z)`` is the root of the left side, which
    increases monotonically on ``0 < rho < 1/b``.
    """
    closure = Closure(T, b)
    T, b = closure.T, closure.b
    H = check_positive("H", H)
    g = check_positive("g", g)
    mean = check_positive("mean_density", mean_density)
    if b * mean >= 1:
        raise ParameterError("mean_density", mean, f"mean_density < 1/b = {1 / b:.6g}")
    z = np.asarray(z, dtype=float)

    if b == 0:
        scale = T / g
        return mean * (H / scale) / (1 - math.exp(-H / scale)) * np.exp(-z / scale)

    def potential(rho: float) -> float:
        return float(closure.enthalpy(np.array(rho)))

    def profile(C: float, heights: NDArray[np.float64]) -> NDArray[np.float64]:
        top = 1 / b
        return np.array([brentq(lambda r: potential(r) - (C - g * h), 1e-300, top * (1 - 1e-15),
                                xtol=1e-15, rtol=1e-15) for h in heights.ravel()]).reshape(heights.shape)

    # Gauss-Legendre quadrature of the mean density: the profile is smooth.
    nodes, weights = np.polynomial.legendre.leggauss(64)
    heights = 0.5 * H * (nodes + 1)

    def mass_error(C: float) -> float:
        return 0.5 * float(weights @ profile(C, heights)) - mean

    low = potential(mean) - g * H      # below: mean density everywhere would be too much
    high = potential(mean) + g * H
    while mass_error(low) > 0:
        low -= g * H
    while mass_error(high) < 0:
        high += g * H
    C = brentq(mass_error, low, high, xtol=1e-14, rtol=1e-15)
    return profile(C, z)


@dataclass(frozen=True)
class StandingWave:
    """A small standing sound wave ``rho' ~ exp(-decay t) cos(omega t) cos(k z)``.

    Attributes
    ----------
    omega : float
        Angular frequency.
    decay : float
        Amplitude decay rate.
    """

    omega: float
    decay: float


def standing_wave(k: float, *, T: float, b: float, rho0: float, nu: float,
                  chi: float = 0.0) -> StandingWave:
    """Frequency and damping of a linear standing sound wave of wavenumber ``k``.

    Notes
    -----
    Linearised about ``rho0`` at rest, with ``c`` the sound speed there and the
    viscous force ``nu [lap v + chi grad div v] = nu (1 + chi) d^2 w/dz^2`` for a
    wave along z:

    .. math::
        \\rho'_{tt} = c^2 \\rho'_{zz} + \\nu (1+\\chi)\\, \\rho'_{zzt},

    so a mode ``exp(s t) cos(k z)`` has ``s^2 + nu (1+chi) k^2 s + c^2 k^2 = 0``:
    decay ``nu (1+chi) k^2/2`` and frequency ``sqrt(c^2 k^2 - decay^2)``.
    """
    k = check_positive("k", k)
    c = float(sound_speed(check_positive("rho0", rho0), T, b))
    damping = 0.5 * check_positive("nu", nu) * (1 + chi) * k**2
    if damping >= c * k:
        raise ParameterError("nu", nu, f"nu (1 + chi) k < 2 c = {2 * c:.6g}",
                             "the mode is overdamped and does not oscillate")
    return StandingWave(omega=math.sqrt((c * k) ** 2 - damping**2), decay=damping)


def shear_decay_rate(k: float, nu: float) -> float:
    """Decay rate ``nu k^2`` of a shear wave ``u_x ~ sin(k z)`` at uniform density."""
    return check_positive("nu", nu) * check_positive("k", k) ** 2
