"""Physical units <-> the model's dimensionless parameters.

The model (SPEC section "Units") measures time in ``1/omega``, length in
``g/omega**2`` and velocity in ``g/omega``, so that gravity and the drive
frequency are both 1.  This module maps a physical set-up (gravity, drive
amplitude and frequency, box size, kinematic viscosity, granular temperature)
onto ``Gamma, L, H, R, T`` and back.
"""

from __future__ import annotations

import logging
import math
import sys
from dataclasses import dataclass

from pyanalysis.errors import ParameterError, check_positive

__all__ = [
    "STANDARD_GRAVITY",
    "Scales",
    "PhysicalSetup",
    "DimensionlessSetup",
    "scales",
    "to_dimensionless",
    "to_physical",
]

logger = logging.getLogger(__name__)

#: Standard gravity in m/s^2, the default for ``g``.
STANDARD_GRAVITY = 9.80665


@dataclass(frozen=True)
class Scales:
    """The units of the dimensionless model, in SI.

    Attributes
    ----------
    time : float
        ``1/omega`` in s.
    length : float
        ``g/omega**2`` in m.
    velocity : float
        ``g/omega`` in m/s.
    """

    time: float
    length: float
    velocity: float


@dataclass(frozen=True)
class PhysicalSetup:
    """A vibrated bed in SI units.

    Attributes
    ----------
    amplitude : float
        Plate displacement amplitude ``A`` in m.
    omega : float
        Angular drive frequency in rad/s (``2 pi`` times the frequency in Hz).
    box_width : float
        Box width in m.
    box_height : float
        Box height in m.
    nu : float
        Kinematic viscosity of the granular fluid in m^2/s.
    granular_temperature : float
        Granular temperature (velocity variance) in m^2/s^2.
    g : float
        Gravitational acceleration in m/s^2.
    """

    amplitude: float
    omega: float
    box_width: float
    box_height: float
    nu: float
    granular_temperature: float
    g: float = STANDARD_GRAVITY

    @property
    def frequency(self) -> float:
        """Drive frequency in Hz."""
        return self.omega / (2.0 * math.pi)


@dataclass(frozen=True)
class DimensionlessSetup:
    """The same bed in the model's units.

    Attributes
    ----------
    gamma : float
        Dimensionless acceleration ``A omega^2 / g``.
    L, H : float
        Box width and height in units of ``g/omega^2``.
    R : float
        Reynolds number ``g^2 / (omega^3 nu)``.
    T : float
        Granular temperature in units of ``(g/omega)^2``.
    """

    gamma: float
    L: float
    H: float
    R: float
    T: float


def scales(g: float = STANDARD_GRAVITY, *, omega: float | None = None,
           frequency: float | None = None) -> Scales:
    """Return the time, length and velocity units for gravity ``g`` and a drive.

    Exactly one of ``omega`` (rad/s) and ``frequency`` (Hz) must be given.

    Notes
    -----
    Time ``1/omega``, length ``g/omega^2``, velocity ``g/omega``.
    """
    g = check_positive("g", g)
    w = _angular_frequency(omega, frequency)
    return Scales(time=1.0 / w, length=g / w**2, velocity=g / w)


def to_dimensionless(
    *,
    amplitude: float,
    box_width: float,
    box_height: float,
    nu: float,
    granular_temperature: float,
    omega: float | None = None,
    frequency: float | None = None,
    g: float = STANDARD_GRAVITY,
) -> DimensionlessSetup:
    """Map a physical set-up (SI units) onto the model's parameters.

    Parameters
    ----------
    amplitude : float
        Plate amplitude ``A`` in m.
    box_width, box_height : float
        Box size in m.
    nu : float
        Kinematic viscosity in m^2/s.
    granular_temperature : float
        Granular temperature in m^2/s^2.
    omega, frequency : float, optional
        The drive as angular frequency (rad/s) or as frequency (Hz); give exactly one.
    g : float
        Gravity in m/s^2.

    Returns
    -------
    DimensionlessSetup

    Notes
    -----
    With the scales above,

    .. math::
        \\Gamma = A\\omega^2/g,\\quad L = L_\\mathrm{phys}\\,\\omega^2/g,\\quad
        R = g^2/(\\omega^3\\nu),\\quad T = T_\\mathrm{phys}\\,\\omega^2/g^2 .

    ``R`` follows from writing the viscous term ``nu lap v`` in the model's units:
    it becomes ``(nu omega^3/g^2) lap' v'``, i.e. ``1/R``.  The paper's own
    estimate ``R = U L_r / nu`` (its "physical" set) uses a different velocity and
    length and is not this quantity.
    """
    g = check_positive("g", g)
    w = _angular_frequency(omega, frequency)
    a = check_positive("amplitude", amplitude)
    width = check_positive("box_width", box_width)
    height = check_positive("box_height", box_height)
    nu = check_positive("nu", nu)
    temp = check_positive("granular_temperature", granular_temperature)
    try:
        length = g / w**2
        groups = {"gamma": a / length, "L": width / length, "H": height / length,
                  "R": g**2 / (w**3 * nu), "T": temp * w**2 / g**2}
    except (OverflowError, ZeroDivisionError) as exc:
        raise ParameterError("omega", w, "a drive within double precision of g and the bed",
                             f"the groups overflow: {exc}") from None
    return DimensionlessSetup(**_finite_groups(groups))


def to_physical(
    setup: DimensionlessSetup,
    *,
    omega: float | None = None,
    frequency: float | None = None,
    g: float = STANDARD_GRAVITY,
) -> PhysicalSetup:
    """Map the model's parameters back to SI units for a given drive and gravity.

    The dimensionless set does not fix the drive frequency: one of ``omega``
    (rad/s) or ``frequency`` (Hz) chooses the physical scale.

    Returns
    -------
    PhysicalSetup
        The inverse of :func:`to_dimensionless`.
    """
    g = check_positive("g", g)
    w = _angular_frequency(omega, frequency)
    for name in ("gamma", "L", "H", "R", "T"):
        check_positive(name, getattr(setup, name))
    length = g / w**2
    return PhysicalSetup(
        amplitude=setup.gamma * length,
        omega=w,
        box_width=setup.L * length,
        box_height=setup.H * length,
        nu=g**2 / (w**3 * setup.R),
        granular_temperature=setup.T * g**2 / w**2,
        g=g,
    )


#: The range of every dimensionless group (:data:`pyanalysis.theory.stability.SCALES`).
_SCALES = (1e-100, 1e100)


def _finite_groups(groups: dict[str, float]) -> dict[str, float]:
    """``groups``, after checking that none overflowed to inf or underflowed to 0."""
    for name, value in groups.items():
        if not (math.isfinite(value) and value > 0):
            raise ParameterError(name, value, f"0 < {name} < inf",
                                 "the inputs are too far apart in scale for double precision")
        # The model's scales (its squares stay floats): L = 1e-316 from a width
        # of 1e-320 m was printed, then refused by every command it fed
        if not _SCALES[0] <= value <= _SCALES[1]:
            raise ParameterError(name, value, f"{_SCALES[0]:g} <= {name} <= {_SCALES[1]:g}",
                                 "the inputs are too far apart in scale for the model")
    return groups


def _angular_frequency(omega: float | None, frequency: float | None) -> float:
    if (omega is None) == (frequency is None):
        raise ParameterError("omega/frequency", (omega, frequency),
                             "exactly one of omega (rad/s) or frequency (Hz)")
    if omega is not None:
        return check_positive("omega", omega)
    w = 2.0 * math.pi * check_positive("frequency", frequency)
    if not math.isfinite(w):
        raise ParameterError("frequency", frequency, f"frequency < {sys.float_info.max / (2 * math.pi):.3g}",
                             "2 pi times it overflows")
    return w
