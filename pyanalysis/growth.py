"""Growth of a seeded perturbation, measured period by period from a probe line.

Pure numpy: no files.  The template's ``modeProbes`` function object samples
v_z and rho at every step on a line of points across the box at mid-height,
placed symmetrically about x = L/2.  Projected on a horizontal mode, or split
into its part odd in x - L/2, that line gives one amplitude per step; its root
mean square over each whole drive period is one number per period.

Why per period: the bouncing state is 2 pi-periodic, so a linear perturbation
grows by its Floquet multiplier from one period to the next
(``a(t + 2 pi) = mu a(t)``) and the ratio of successive periods' RMS is
``|mu|`` exactly, whatever the perturbation does within the period.  The
exponent ``ln|mu|/(2 pi)`` per unit time is what
:func:`pyanalysis.theory.floquet_exponent` computes for eq. (9).
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pyanalysis.errors import ParameterError, check_integer, check_positive

__all__ = [
    "GrowthFit",
    "HISTORY_KINDS",
    "mode_amplitude",
    "odd_part_amplitude",
    "per_period_rms",
    "noise_floor",
    "fit_growth",
    "classify_history",
]

logger = logging.getLogger(__name__)

#: What a sequence of per-window values does, in :func:`classify_history`.
HISTORY_KINDS = ("growing", "saturated", "decaying")


def _line(values: ArrayLike) -> NDArray[np.float64]:
    v = np.asarray(values, dtype=float)
    if v.ndim != 2 or v.shape[1] < 2:
        raise ParameterError("values", v.shape, "shape (times, points), points >= 2")
    return v


def mode_amplitude(x: ArrayLike, values: ArrayLike, L: float, m: int,
                   periodic: bool = False) -> NDArray[np.float64]:
    """Amplitude of the horizontal mode ``m`` on a line of equally spaced points.

    Parameters
    ----------
    x : array_like, shape (points,)
        Positions of the points, ``(j + 1/2) L/points``.
    values : array_like, shape (times, points)
        The probed field at each time.
    L : float
        Box width.
    m : int
        Mode number: wavenumber ``m pi/L`` (the theory's ``pi m/L``).
    periodic : bool
        Cyclic side walls: the phase of the mode is free, so the amplitude is
        that of ``cos`` and ``sin`` together.  With walls, only
        ``cos(m pi x/L)`` has no flux through them.

    Returns
    -------
    ndarray, shape (times,)
        ``|a_m(t)|`` with ``a_m = (2/N) sum_j v_j cos(m pi x_j/L)`` (and the
        ``sin`` part for periodic sides).  A field uniform in x gives 0.
    """
    v = _line(values)
    xs = np.asarray(x, dtype=float)
    if xs.shape != (v.shape[1],):
        raise ParameterError("x", xs.shape, f"one position per point, ({v.shape[1]},)")
    L = check_positive("L", L)
    m = check_integer("m", m, 1)
    if periodic and m % 2:
        raise ParameterError("m", m, "an even m with cyclic sides",
                             "only wavelengths that divide L fit a periodic box")
    k = m * math.pi / L
    scale = 2.0 / v.shape[1]
    cos_part = scale * v @ np.cos(k * xs)
    if not periodic:
        return np.abs(cos_part)
    return np.hypot(cos_part, scale * v @ np.sin(k * xs))


def odd_part_amplitude(values: ArrayLike) -> NDArray[np.float64]:
    """RMS over the line of the part odd about its middle, ``(v(x) - v(L - x))/2``.

    The points must be placed symmetrically about x = L/2 (point ``j`` the
    mirror of point ``N - 1 - j``), as the template's ``modeProbes`` are.
    With side walls that are mirror-symmetric, the bouncing state and the
    wall-driven circulation are even in x - L/2, so this part is zero but for
    a perturbation that breaks the symmetry (and round-off).
    """
    v = _line(values)
    odd = 0.5 * (v - v[:, ::-1])
    return np.sqrt(np.mean(odd**2, axis=1))


def per_period_rms(t: ArrayLike, amplitude: ArrayLike,
                   period: float = 2 * math.pi) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Root mean square of a signal over each whole period.

    Parameters
    ----------
    t : array_like, shape (n,)
        Sample times from 0, increasing; the spacing may vary.
    amplitude : array_like, shape (n,)
        The signal.
    period : float
        The drive period.

    Returns
    -------
    end_time, rms : ndarray, shape (periods,)
        The end of each complete period covered by samples, and the
        time-weighted RMS over it (trapezoidal weights).
    """
    time = np.asarray(t, dtype=float)
    a = np.asarray(amplitude, dtype=float)
    if time.shape != a.shape or time.ndim != 1:
        raise ParameterError("amplitude", a.shape, f"one value per time, shape {time.shape}")
    period = check_positive("period", period)
    index = np.floor(time / period * (1 + 1e-12)).astype(int)
    ends, rms = [], []
    for k in np.unique(index):
        inside = index == k
        # A period counts when samples reach within 2% of both its ends.
        if inside.sum() < 4 or time[inside][0] > (k + 0.02) * period \
                or time[inside][-1] < (k + 0.98) * period:
            continue
        tk, ak = time[inside], a[inside]
        ends.append((k + 1) * period)
        rms.append(math.sqrt(np.trapezoid(ak**2, tk) / (tk[-1] - tk[0])))
    return np.array(ends), np.array(rms)


def noise_floor(rms: ArrayLike, minimum: float = 1e-9, flat: float = 1.5,
                factor: float = 3.0) -> float:
    """The level below which a per-period amplitude is the solver's, not the seed's.

    Parameters
    ----------
    rms : array_like
        Per-period RMS of the seeded mode (:func:`per_period_rms`).
    minimum : float
        The floor when the run shows none (about round-off of the probes).
    flat : float
        The last quarter of the run is a plateau when the medians of its two
        halves are within this factor of each other (no trend) ...
    factor : float
        ... and its median lies below a tenth of the first period's value;
        the floor is then ``factor`` times that median.

    Notes
    -----
    The mirror symmetry (and, with cyclic sides, the uniformity in x) of the
    base state is not exact in the discrete solver: round-off and the order
    of its loops over the mesh feed every mode at a small, steady level (an
    unseeded 32 x 32 no-slip run at Gamma = 1 levels off at 3.7e-6 in v_z),
    which the runs show as a plateau, often with a pattern that repeats every
    few periods.  A seeded mode that decays ends on it; fitting into it would
    turn the decay into a spurious zero exponent.  Medians make the test
    indifferent to the plateau's occasional spikes.
    """
    r = np.asarray(rms, dtype=float)
    minimum = check_positive("minimum", minimum)
    if r.size < 8:
        return minimum
    tail = r[-(r.size // 4):]
    half = tail.size // 2
    early, late = float(np.median(tail[:half])), float(np.median(tail[half:]))
    level = float(np.median(tail))
    if min(early, late) > 0 and max(early, late) <= flat * min(early, late) \
            and level < 0.1 * r[0]:
        return max(minimum, factor * level)
    return minimum


@dataclass(frozen=True)
class GrowthFit:
    """A growth exponent fitted to per-period amplitudes.

    Attributes
    ----------
    exponent : float
        Growth rate per unit time (the Floquet exponent's units); NaN when
        fewer than three periods were usable: two give a slope but no error
        bar, and a slope without one is no result.
    stderr : float
        Its standard error from the least-squares fit (NaN with the exponent).
    residual : float
        RMS of the residual of ``ln rms`` about the fitted line: small for a
        clean exponential, large when the amplitude does something else.
    first_period, last_period : int
        The periods (1-based) used in the fit.
    stopped : str
        Why the fit window ended: ``"end of run"``, ``"saturated"`` (the
        amplitude passed ``cap``), ``"noise floor"`` (it fell below ``floor``).
    """

    exponent: float
    stderr: float
    residual: float
    first_period: int
    last_period: int
    stopped: str


def fit_growth(end_time: ArrayLike, rms: ArrayLike, skip: int = 2,
               cap: float = math.inf, floor: float = 1e-10, late: float = 0.5) -> GrowthFit:
    """Fit ``rms_k = c exp(sigma t_k)`` over the periods in which the mode is linear.

    Parameters
    ----------
    end_time, rms : array_like
        From :func:`per_period_rms`.
    skip : int
        Periods left out at the start, while the seed turns into the
        least stable Floquet mode; fewer when the mode reaches ``floor``
        too soon to leave three periods after them.
    cap : float
        The fit stops before the first period whose RMS exceeds ``cap``: the
        mode is no longer small and saturates.
    floor : float
        ... or falls below ``floor``, where the solver's own asymmetries
        (round-off, the order of mesh loops) take over.
    late : float
        The share of that linear window, at its end, that is fitted
        (0 < late <= 1): late in the window the least stable Floquet mode
        has outgrown the others that the seed excited.

    Returns
    -------
    GrowthFit
    """
    t = np.asarray(end_time, dtype=float)
    r = np.asarray(rms, dtype=float)
    skip = check_integer("skip", skip, 0)
    floor = check_positive("floor", floor)
    if not cap > floor:
        raise ParameterError("cap", cap, f"cap > floor = {floor:g} (inf for no cap)")
    last, stopped = r.size, "end of run"
    for k in range(skip, r.size):
        if r[k] > cap or r[k] < floor:
            last, stopped = k, "saturated" if r[k] > cap else "noise floor"
            break
    if not 0 < late <= 1:
        raise ParameterError("late", late, "0 < late <= 1")
    # A mode that reaches the floor within `skip` periods is still measured,
    # from the earliest periods, rather than not at all.
    if last - skip >= 3:
        first = max(skip, last - max(3, round(late * (last - skip))))
    else:
        first = max(0, last - 3)
    use = slice(first, last)
    n = last - first
    if n < 3:
        logger.debug("growth fit: only %d usable period(s)", max(n, 0))
        return GrowthFit(math.nan, math.nan, math.nan, first + 1, last, stopped)
    tt, y = t[use], np.log(r[use])
    design = np.column_stack([np.ones(n), tt])
    coef, *_ = np.linalg.lstsq(design, y, rcond=None)
    res = y - design @ coef
    cov = float(res @ res) / (n - 2) * np.linalg.inv(design.T @ design)
    return GrowthFit(exponent=float(coef[1]), stderr=float(math.sqrt(cov[1, 1])),
                     residual=float(np.sqrt(np.mean(res**2))), first_period=first + 1,
                     last_period=last, stopped=stopped)


def classify_history(values: ArrayLike, tolerance: float = 0.1) -> str:
    """Whether the last two values of a per-window history grow, stay or decay.

    Parameters
    ----------
    values : array_like
        E.g. the circulation amplitude A of each write window, in order.
    tolerance : float
        Relative change between the last two windows below which the history
        counts as saturated.

    Returns
    -------
    str
        One of :data:`HISTORY_KINDS`; ``"saturated"`` for fewer than two values
        would claim too much, so it is then ``"unknown"``.
    """
    v = np.asarray(values, dtype=float)
    tolerance = check_positive("tolerance", tolerance)
    if v.size < 2 or not np.all(np.isfinite(v[-2:])):
        return "unknown"
    before, last = v[-2], v[-1]
    if before == 0:
        return "growing" if last > 0 else "saturated"
    change = (last - before) / abs(before)
    if change > tolerance:
        return "growing"
    if change < -tolerance:
        return "decaying"
    return "saturated"
