"""Discretisation error from a family of runs: Richardson extrapolation, observed order, Pareto front.

Pure numpy: no files and no OpenFOAM, so every function is testable against
analytic sequences.  :mod:`pyanalysis.experiments.study` measures runs and calls these.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pyanalysis.errors import ParameterError, check_finite

__all__ = [
    "Extrapolation",
    "richardson",
    "limit_band",
    "observed_order",
    "relative_error",
    "phase_difference",
    "pareto_front",
]

logger = logging.getLogger(__name__)


@dataclass(frozen=True)
class Extrapolation:
    """The limit of a quantity under refinement, estimated from three runs.

    Attributes
    ----------
    value : float
        The Richardson estimate of the limit when the runs are in the
        asymptotic range (``monotone`` and ``plausible``), else the finest
        run's value.
    order : float
        The observed order p; NaN when the sequence is not monotone.
    monotone : bool
        Whether the runs converge monotonically (the two differences have the
        same sign and shrink), the condition under which ``order`` means anything.
    plausible : bool
        Whether ``order`` lies in the range the caller allows: an order far
        below the scheme's says the runs are not yet asymptotic, and
        extrapolating with it would move the limit arbitrarily far.
    fine_error : float
        The finest run's estimated error, ``|f_fine - value|``; NaN when
        ``value`` is not an extrapolation.
    """

    value: float
    order: float
    monotone: bool
    plausible: bool
    fine_error: float


def richardson(coarse: float, medium: float, fine: float, ratio: float = 2.0,
               order_range: tuple[float, float] = (0.5, 4.0)) -> Extrapolation:
    """Richardson extrapolation of three runs refined by a constant ratio.

    Parameters
    ----------
    coarse, medium, fine : float
        The quantity on meshes of spacing ``h r^2``, ``h r`` and ``h``.
    ratio : float
        The refinement ratio r > 1.
    order_range : (float, float)
        Observed orders outside this range are reported but not used to
        extrapolate (the default brackets first- and second-order schemes).

    Returns
    -------
    Extrapolation

    Notes
    -----
    With ``f(h) = f0 + C h^p`` the differences ``e1 = coarse - medium`` and
    ``e2 = medium - fine`` satisfy ``e1/e2 = r^p``, so

        p = ln(e1/e2)/ln r,    f0 = fine + (fine - medium)/(r^p - 1).

    A change of sign between ``e1`` and ``e2``, or a difference that does
    not shrink, means the runs are not in the asymptotic range: no order is
    claimed and the finest value stands.  So it does when the order lies
    outside ``order_range``.
    """
    coarse, medium, fine = (check_finite(n, v) for n, v in
                            (("coarse", coarse), ("medium", medium), ("fine", fine)))
    ratio = check_finite("ratio", ratio)
    if ratio <= 1:
        raise ParameterError("ratio", ratio, "ratio > 1")
    e1, e2 = coarse - medium, medium - fine
    low, high = (check_finite("order_range", x) for x in order_range)
    if e1 * e2 <= 0 or abs(e2) >= abs(e1):
        logger.debug("richardson: not converging monotonically (%.6g, %.6g)", e1, e2)
        return Extrapolation(value=fine, order=math.nan, monotone=False, plausible=False,
                             fine_error=math.nan)
    order = math.log(e1 / e2) / math.log(ratio)
    if not low <= order <= high:
        logger.debug("richardson: observed order %.3g outside [%g, %g]", order, low, high)
        return Extrapolation(value=fine, order=order, monotone=True, plausible=False,
                             fine_error=math.nan)
    value = fine + (fine - medium) / (ratio**order - 1)
    return Extrapolation(value=value, order=order, monotone=True, plausible=True,
                         fine_error=abs(fine - value))


def limit_band(coarse: float, fine: float, order_range: tuple[float, float],
               ratio: float = 2.0) -> tuple[float, float]:
    """The limit from two runs, as the band that the orders in ``order_range`` give.

    Two runs cannot show their order; where a third was not affordable but
    neighbouring sequences of the same family measured theirs, the limit lies
    in ``fine + (fine - coarse)/(ratio^p - 1)`` for p over that range.

    Returns
    -------
    (low, high) : tuple of float
        The band's ends, ``low <= high``; it contains ``fine`` only when the runs agree.
    """
    coarse, fine = check_finite("coarse", coarse), check_finite("fine", fine)
    ratio = check_finite("ratio", ratio)
    if ratio <= 1:
        raise ParameterError("ratio", ratio, "ratio > 1")
    low, high = (check_finite("order_range", x) for x in order_range)
    if not 0 < low <= high:
        raise ParameterError("order_range", order_range, "0 < low <= high")
    ends = [fine + (fine - coarse) / (ratio**p - 1) for p in (low, high)]
    return min(ends), max(ends)


def observed_order(spacing: ArrayLike, error: ArrayLike) -> float:
    """The slope of log(error) against log(spacing), by least squares.

    Parameters
    ----------
    spacing : array_like, shape (n,)
        Mesh spacings (or time steps), all positive, n >= 2.
    error : array_like, shape (n,)
        The error at each, all positive.

    Returns
    -------
    float
        p such that ``error ~ C spacing^p``.
    """
    h = np.asarray(spacing, dtype=float)
    e = np.asarray(error, dtype=float)
    if h.shape != e.shape or h.ndim != 1 or h.size < 2:
        raise ParameterError("error", e.shape, f"one error per spacing, at least two, shape {h.shape}")
    for name, arr in (("spacing", h), ("error", e)):
        if not np.all(np.isfinite(arr) & (arr > 0)):
            raise ParameterError(name, arr.tolist(), f"finite {name} > 0")
    if np.ptp(h) == 0:
        raise ParameterError("spacing", h.tolist(), "at least two different spacings")
    slope, _ = np.polyfit(np.log(h), np.log(e), 1)
    return float(slope)


def relative_error(value: float, reference: float) -> float:
    """``|value - reference|/|reference|``; refuses a zero reference."""
    value, reference = check_finite("value", value), check_finite("reference", reference)
    if reference == 0:
        raise ParameterError("reference", reference, "reference != 0",
                             "a relative error needs a non-zero reference")
    return abs(value - reference) / abs(reference)


def phase_difference(phase: float, reference: float) -> float:
    """``phase - reference`` wrapped into (-pi, pi]."""
    d = check_finite("phase", phase) - check_finite("reference", reference)
    wrapped = math.remainder(d, 2 * math.pi)
    return math.pi if wrapped == -math.pi else wrapped


def pareto_front(cost: ArrayLike, error: ArrayLike) -> NDArray[np.int64]:
    """Indices of the runs that no other run beats on both cost and error.

    Parameters
    ----------
    cost, error : array_like, shape (n,)
        Lower is better for both; NaN entries (a failed run) are never on the front.

    Returns
    -------
    ndarray of int
        The non-dominated runs in order of increasing cost (and so of
        decreasing error).  Of runs with equal cost and error, the first is kept.
    """
    c = np.asarray(cost, dtype=float)
    e = np.asarray(error, dtype=float)
    if c.shape != e.shape or c.ndim != 1:
        raise ParameterError("error", e.shape, f"one error per cost, shape {c.shape}")
    valid = np.flatnonzero(np.isfinite(c) & np.isfinite(e))
    # By cost, ties broken by error: a run joins the front when it is more
    # accurate than every cheaper one.
    order = valid[np.lexsort((e[valid], c[valid]))]
    front: list[int] = []
    best = math.inf
    for i in order:
        if e[i] < best:
            front.append(int(i))
            best = e[i]
    return np.array(front, dtype=np.int64)
