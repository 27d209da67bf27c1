"""Growth of a seeded perturbation, measured period by period over the box.

Pure numpy: no files.  The template's ``modeProjection`` function object
writes, at every step, the density projected over the whole box on the
horizontal modes cos and sin(m pi x/L), m = 1 ... 4; :func:`mode_signal`
takes from them the seeded mode's amplitude, and :func:`per_period_rms` its
root mean square over each whole drive period, one number per period.

Why per period: the bouncing state is 2 pi-periodic, so a linear perturbation
grows by its Floquet multiplier from one period to the next
(``a(t + 2 pi) = mu a(t)``) and the ratio of successive periods' RMS is
``|mu|`` exactly, whatever the perturbation does within the period.  The
exponent ``ln|mu|/(2 pi)`` per unit time is what
:func:`pyanalysis.theory.floquet_exponent` (eq. 9) and
:mod:`pyanalysis.pde.floquet` (the model's own equations) compute.

:func:`fit_growth` fits it over a window that the data choose: the longest
run of whole periods after the start whose amplitudes lie on an exponential,
which leaves out the start (the seed's faster modes, the bouncing state's
own settling), the solver's floor (where a decaying mode levels off at the
level the solver's own asymmetries feed it, about 1e-6 here) and
saturation (where a growing mode stops growing).  A fit that no window
passes is no result.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pyanalysis.errors import ParameterError, check_integer, check_positive

__all__ = [
    "GrowthFit",
    "HISTORY_KINDS",
    "ODD_MODES",
    "signal_modes",
    "mode_signal",
    "per_period_rms",
    "FLOOR_DROP",
    "FLOOR_MARGIN",
    "solver_floor",
    "fit_growth",
    "classify_history",
]

logger = logging.getLogger(__name__)

#: What a sequence of per-window values does, in :func:`classify_history`.
HISTORY_KINDS = ("growing", "saturated", "decaying")


#: The modes odd about x = L/2 that modeProjection writes (wavenumber
#: m pi/L): between walls cos(m pi x/L) for odd m; in a periodic box the
#: sine parts of the even m, the only wavelengths that divide L.
ODD_MODES = {False: (1, 3), True: (2, 4)}


def signal_modes(m: int | None, periodic: bool) -> tuple[int, ...]:
    """The modes (wavenumber m pi/L) in the growth signal of :func:`mode_signal`:
    the seeded mode ``m``, or every odd mode for a seed odd about x = L/2."""
    if m is None:
        return ODD_MODES[periodic]
    m = check_integer("m", m, 1)
    if periodic and m % 2:
        raise ParameterError("m", m, "an even m with cyclic sides",
                             "only wavelengths that divide L fit a periodic box")
    return (m,)


def mode_signal(columns: Mapping[str, NDArray[np.float64]], m: int | None,
                periodic: bool) -> tuple[str, NDArray[np.float64]]:
    """The amplitude of the seeded density mode, from the box projections.

    Parameters
    ----------
    columns : mapping
        ``modeProjection``'s columns by name (``cos1(rho)``, ``sin1(rho)``, ...).
    m : int or None
        The seeded mode (wavenumber m pi/L); None for a seed odd about
        x = L/2 in every mode, whose amplitude is then that of all the odd
        modes written together (m = 1, 3 between walls; the sine parts of
        m = 2, 4 in a periodic box).
    periodic : bool
        Cyclic side walls: a mode's phase is free, so its amplitude is that
        of its cos and sin parts together; between walls only cos(m pi x/L)
        has no flux through them.

    Returns
    -------
    description, amplitude
    """
    def column(name: str) -> NDArray[np.float64]:
        if name not in columns:
            raise ParameterError("modes", name, "a mode that modeProjection wrote: "
                                 + ", ".join(c for c in columns if c.endswith("(rho)")))
        return np.asarray(columns[name], dtype=float)

    modes = signal_modes(m, periodic)
    if m is not None:
        if periodic:
            return (f"rho mode m = {m} over the box",
                    np.hypot(column(f"cos{m}(rho)"), column(f"sin{m}(rho)")))
        return f"rho mode m = {m} over the box", np.abs(column(f"cos{m}(rho)"))
    odd = [f"{'sin' if periodic else 'cos'}{k}(rho)" for k in modes]
    parts = [column(name) for name in odd if name in columns]
    if not parts:
        raise ParameterError("modes", sorted(columns), f"the odd modes {', '.join(odd)}")
    return (f"rho odd about x = L/2 over the box ({', '.join(odd)})",
            np.sqrt(np.sum(np.square(parts), axis=0)))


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


@dataclass(frozen=True)
class GrowthFit:
    """A growth exponent and the window of periods it was fitted over.

    Attributes
    ----------
    exponent, stderr : float
        Growth rate per unit time (the Floquet exponent's units) and its
        standard error; NaN when no window passed the quality test.
    residual : float
        RMS of ln(rms) about the fitted line.
    first_period, last_period : int
        The window, 1-based and inclusive (0, 0 when none).
    reason : str
        Why there is no result; empty when there is one.
    """

    exponent: float
    stderr: float
    residual: float
    first_period: int
    last_period: int
    reason: str = ""

    @property
    def found(self) -> bool:
        """Whether a window passed the quality test."""
        return not self.reason


def _line_fit(t: NDArray[np.float64], y: NDArray[np.float64]) -> tuple[float, float, float, float]:
    """Slope, its standard error and the RMS residual of a least-squares line,
    and the bend of the best parabola: how far its middle lies off its chord."""
    design = np.column_stack([np.ones_like(t), t])
    coef, *_ = np.linalg.lstsq(design, y, rcond=None)
    res = y - design @ coef
    cov = float(res @ res) / (t.size - 2) * np.linalg.inv(design.T @ design)
    centred = (t - t.mean()) / np.ptp(t)
    curvature = np.linalg.lstsq(np.column_stack([np.ones_like(t), centred, centred**2]), y,
                                rcond=None)[0][2]
    return (float(coef[1]), math.sqrt(cov[1, 1]), float(np.sqrt(np.mean(res**2))),
            abs(float(curvature)) / 4)


#: A floor lies at least this far below the largest amplitude ...
FLOOR_DROP = 1e-2
#: ... and is left out of the fit up to this factor above it.
FLOOR_MARGIN = 10.0


def solver_floor(rms: ArrayLike) -> float | None:
    """The level at which a decaying mode has levelled off, or None.

    The last quarter of the periods (three at least) is a floor when it is
    flat (within a factor 3) and lies below :data:`FLOOR_DROP` of the largest
    amplitude: the mode has decayed by decades onto the level at which the
    solver's own asymmetries feed it (1e-8 of the density in a periodic box,
    about 1e-6 between walls).  A mode that stays near its start, however
    slowly it decays, has none.
    """
    r = np.asarray(rms, dtype=float)
    r = r[np.isfinite(r) & (r > 0)]
    if r.size < 8:
        return None
    tail = r[-max(3, r.size // 4):]
    level = float(np.median(tail))
    if tail.max() <= 3 * tail.min() and level < FLOOR_DROP * r.max():
        return level
    return None


def fit_growth(end_time: ArrayLike, rms: ArrayLike, skip: int = 3, min_periods: int = 5,
               max_residual: float = 0.05) -> GrowthFit:
    """Fit ``rms_k = c exp(sigma t_k)`` over the longest window that is an exponential.

    Parameters
    ----------
    end_time, rms : array_like
        From :func:`per_period_rms`.
    skip : int
        Periods always left out at the start.
    min_periods : int
        The shortest window that counts as a result, ``>= 3``.  Periods on
        the solver's floor (:func:`solver_floor`), up to :data:`FLOOR_MARGIN`
        above it, are no part of any window.
    max_residual : float
        Largest RMS residual of ln(rms) about the line (0.05: each period
        within about 5% of the exponential), and largest bend: the best
        parabola's middle may lie no further off its chord, which a window
        that runs into the floor or into saturation does.

    Returns
    -------
    GrowthFit
    """
    t = np.asarray(end_time, dtype=float)
    r = np.asarray(rms, dtype=float)
    if t.shape != r.shape or t.ndim != 1:
        raise ParameterError("rms", r.shape, f"one value per period, shape {t.shape}")
    skip = check_integer("skip", skip, 0)
    min_periods = check_integer("min_periods", min_periods, 3)
    max_residual = check_positive("max_residual", max_residual)
    usable = np.isfinite(r) & (r > 0)
    # The floor is judged against the whole run: after a long skip the
    # start of the decay is gone and a floor would pass for a plateau
    floor = solver_floor(r)
    if floor is not None:
        usable &= r > FLOOR_MARGIN * floor
    y = np.log(np.where(usable, r, 1.0))
    best: tuple[int, float, int, int, tuple[float, float, float, float]] | None = None
    for first in range(skip, t.size - min_periods + 1):
        if best is not None and t.size - first < best[0]:
            break
        for last in range(t.size, first + min_periods - 1, -1):
            if best is not None and last - first < best[0]:
                break
            if not np.all(usable[first:last]):
                continue
            fit = _line_fit(t[first:last], y[first:last])
            if fit[2] <= max_residual and fit[3] <= max_residual:
                if best is None or (last - first, -fit[2]) > (best[0], best[1]):
                    best = (last - first, -fit[2], first, last, fit)
                break
    if best is None:
        return GrowthFit(math.nan, math.nan, math.nan, 0, 0,
                         f"no {min_periods} or more whole periods after period {skip} lie on "
                         f"an exponential to {max_residual:g} (RMS of ln amplitude)")
    _, _, first, last, (slope, stderr, residual, _) = best
    logger.debug("growth fit: periods %d-%d, exponent %.4g", first + 1, last, slope)
    return GrowthFit(slope, stderr, residual, first + 1, last)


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
