"""Input validation shared by the whole package.

Every public function that takes a physical or numerical parameter checks it
through the helpers here, so that a bad value always raises the same
:class:`ParameterError`, which names the parameter and the range it must lie in.
The command line turns that error into one line on stderr and exit status 2.
"""

from __future__ import annotations

import logging
import math
from numbers import Integral, Real
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "ParameterError",
    "check_finite",
    "check_positive",
    "check_nonnegative",
    "check_integer",
    "check_in_range",
    "check_choice",
]

logger = logging.getLogger(__name__)


class ParameterError(ValueError):
    """A parameter lies outside the range in which the model is defined.

    Parameters
    ----------
    name : str
        Name of the parameter as the user spells it (``"gamma"``, ``"R"``, ...).
    value : object
        The offending value.
    allowed : str
        Human-readable description of the allowed range, e.g. ``"R > 0"``.
    reason : str, optional
        Why the range is what it is, appended to the message.
    """

    def __init__(self, name: str, value: Any, allowed: str, reason: str = "") -> None:
        self.name = name
        self.value = value
        self.allowed = allowed
        self.reason = reason
        message = f"{name} = {value!r} is out of range; allowed: {allowed}"
        if reason:
            message += f" ({reason})"
        super().__init__(message)


def _as_float(name: str, value: Any, allowed: str) -> float:
    # bool is an Integral; a flag passed as a number is always a mistake here.
    if isinstance(value, bool) or not isinstance(value, Real):
        raise ParameterError(name, value, allowed, "not a real number")
    return float(value)


def check_finite(name: str, value: Any) -> float:
    """Return ``value`` as a float after checking that it is a finite real number.

    Raises
    ------
    ParameterError
        If ``value`` is not a real number, or is NaN or infinite.
    """
    x = _as_float(name, value, "a finite real number")
    if not math.isfinite(x):
        raise ParameterError(name, value, "a finite real number")
    return x


def check_positive(name: str, value: Any) -> float:
    """Return ``value`` as a float after checking ``0 < value < inf``."""
    x = _as_float(name, value, f"0 < {name} < inf")
    if not (math.isfinite(x) and x > 0.0):
        raise ParameterError(name, value, f"0 < {name} < inf")
    return x


def check_nonnegative(name: str, value: ArrayLike) -> NDArray[np.float64]:
    """Return ``value`` as a float array after checking every entry is finite and >= 0.

    Used for wavenumber arrays; a scalar comes back as a 0-d array.
    """
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ParameterError(name, value, f"real {name} >= 0", "not numeric") from None
    bad = ~(np.isfinite(arr) & (arr >= 0.0))
    if np.any(bad):
        first = arr[bad].flat[0]
        raise ParameterError(name, float(first), f"0 <= {name} < inf")
    return arr


def check_integer(name: str, value: Any, minimum: int = 1) -> int:
    """Return ``value`` as an int after checking it is an integer ``>= minimum``.

    Floats are refused even when integral (``2.0``), since a mode number given
    as a float usually signals a mix-up of arguments.
    """
    allowed = f"integer {name} >= {minimum}"
    if isinstance(value, bool) or not isinstance(value, Integral):
        raise ParameterError(name, value, allowed, "not an integer")
    if int(value) < minimum:
        raise ParameterError(name, value, allowed)
    return int(value)


def check_in_range(
    name: str,
    value: Any,
    low: float,
    high: float,
    *,
    low_inclusive: bool = False,
    high_inclusive: bool = False,
    reason: str = "",
) -> float:
    """Return ``value`` as a float after checking that it lies between ``low`` and ``high``.

    Parameters
    ----------
    name, value
        Parameter name and value.
    low, high : float
        Bounds; either may be infinite.
    low_inclusive, high_inclusive : bool
        Whether the bounds themselves are allowed.
    reason : str
        Explanation attached to the error.
    """
    lo_sym = "<=" if low_inclusive else "<"
    hi_sym = "<=" if high_inclusive else "<"
    allowed = f"{low:.10g} {lo_sym} {name} {hi_sym} {high:.10g}"
    x = _as_float(name, value, allowed)
    ok_low = x >= low if low_inclusive else x > low
    ok_high = x <= high if high_inclusive else x < high
    if math.isnan(x) or not (ok_low and ok_high):
        raise ParameterError(name, value, allowed, reason)
    return x


def check_choice(name: str, value: Any, choices: tuple[str, ...]) -> str:
    """Return ``value`` after checking it is one of ``choices``."""
    if value not in choices:
        raise ParameterError(name, value, "one of " + ", ".join(choices))
    return str(value)
