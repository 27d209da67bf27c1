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

The RMS fit assumes one real multiplier.  Where the slowest mode is a
complex pair (the PDE's at k = 2 pi/L between periodic sides turns by 0.37
rad a period), its RMS beats, and a window picks part of a beat.
:func:`fit_multiplier` needs no such assumption: sampled once a period at
fixed phases, a perturbation that two multipliers carry obeys
``a_k = p a_(k-1) + q a_(k-2)`` (linear prediction, Prony's method), and the
roots of ``mu^2 = p mu + q`` are the multipliers, real or a pair.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pyanalysis.errors import ParameterError, check_integer, check_positive

__all__ = [
    "GrowthFit",
    "HISTORY_KINDS",
    "ODD_MODES",
    "signal_modes",
    "mode_channels",
    "mode_signal",
    "per_period_rms",
    "FLOOR_DROP",
    "FLOOR_MARGIN",
    "solver_floor",
    "fit_growth",
    "classify_history",
    "MultiplierFit",
    "MULTIPLIER_PHASES",
    "fit_multiplier",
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


def mode_channels(columns: Mapping[str, NDArray[np.float64]], m: int | None,
                  periodic: bool) -> dict[int, list[NDArray[np.float64]]]:
    """The signed projections of each mode in the growth signal.

    Parameters
    ----------
    columns : mapping
        ``modeProjection``'s columns by name (``cos1(rho)``, ``sin1(rho)``, ...).
    m : int or None
        The seeded mode (wavenumber m pi/L); None for a seed odd about
        x = L/2 in every mode (m = 1, 3 between walls; m = 2, 4 in a
        periodic box: :func:`signal_modes`).
    periodic : bool
        Cyclic side walls: a seeded mode's phase is free, so it has a cos and
        a sin part; an odd seed has only sin parts.  Between walls only
        cos(m pi x/L) has no flux through them.

    Returns
    -------
    dict
        By mode, its projections, each a linear function of the perturbation.
    """
    def column(name: str) -> NDArray[np.float64]:
        if name not in columns:
            raise ParameterError("modes", name, "a mode that modeProjection wrote: "
                                 + ", ".join(c for c in columns if c.endswith("(rho)")))
        return np.asarray(columns[name], dtype=float)

    modes = signal_modes(m, periodic)
    if m is not None:
        parts = ("cos", "sin") if periodic else ("cos",)
        return {m: [column(f"{part}{m}(rho)") for part in parts]}
    part = "sin" if periodic else "cos"
    present = {k: [column(f"{part}{k}(rho)")] for k in modes if f"{part}{k}(rho)" in columns}
    if not present:
        raise ParameterError("modes", sorted(columns),
                             "the odd modes " + ", ".join(f"{part}{k}(rho)" for k in modes))
    return present


def mode_signal(columns: Mapping[str, NDArray[np.float64]], m: int | None,
                periodic: bool) -> tuple[str, NDArray[np.float64]]:
    """The amplitude of the seeded density mode, from the box projections:
    that of all the projections of :func:`mode_channels` written together.

    Returns
    -------
    description, amplitude
    """
    channels = mode_channels(columns, m, periodic)
    amplitude = np.sqrt(sum(np.square(c) for parts in channels.values() for c in parts))
    if m is not None:
        return f"rho mode m = {m} over the box", amplitude
    odd = ", ".join(f"{'sin' if periodic else 'cos'}{k}(rho)" for k in channels)
    return f"rho odd about x = L/2 over the box ({odd})", amplitude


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


@dataclass(frozen=True)
class MultiplierFit:
    """The leading Floquet multiplier of a perturbation, from its samples once a period.

    Attributes
    ----------
    exponent, stderr : float
        ln|mu| per unit time and its jackknife standard error over the
        window's periods; NaN when there is no result.
    multiplier : complex
        The leading multiplier mu (per period).
    kind : str
        ``real positive``, ``real negative`` or ``complex`` (as
        :mod:`pyanalysis.pde.floquet` names them); empty without a result.
    order : int
        Multipliers in the model: 1, or 2 where a second one is needed.
    residual : float
        RMS of the prediction error relative to the RMS of the samples.
    first_period, last_period : int
        The window, 1-based and inclusive (0, 0 when none).
    reason : str
        Why there is no result; empty when there is one.
    """

    exponent: float
    stderr: float
    multiplier: complex
    kind: str
    order: int
    residual: float
    first_period: int
    last_period: int
    reason: str = ""

    @property
    def found(self) -> bool:
        """Whether the window passed the quality test."""
        return not self.reason


#: Phases a period at which :func:`fit_multiplier` samples each channel.
MULTIPLIER_PHASES = 16


def _stroboscopic(t: NDArray[np.float64], channels: list[NDArray[np.float64]],
                  period: float, phases: int) -> NDArray[np.float64]:
    """Samples at ``phases`` fixed phases of every whole period: rows are periods
    from the first whole one, columns the channels at each phase."""
    first = math.ceil(t[0] / period * (1 - 1e-12))
    last = math.floor(t[-1] / period * (1 + 1e-12))
    offsets = (np.arange(phases) + 0.5) / phases * period
    rows = [np.concatenate([np.interp(k * period + offsets, t, c) for c in channels])
            for k in range(first, last)]
    return np.array(rows).reshape(len(rows), len(channels) * phases)


def _predict(samples: NDArray[np.float64], order: int,
             drop: int | None = None) -> tuple[NDArray[np.float64], float, float]:
    """Coefficients of ``a_k = sum_j c_j a_(k-j)``, j = 1 ... order, by least
    squares over the rows of ``samples`` (each period's equations scaled by the
    RMS of the row before, so that every period counts alike), their relative
    RMS residual and the condition number of the design.  ``drop`` leaves out
    the equations of one period (row ``order + drop``), for the jackknife."""
    scale = np.sqrt(np.mean(samples[order - 1:-1] ** 2, axis=1))[:, None]
    target = samples[order:] / scale
    lagged = [samples[order - j:samples.shape[0] - j] / scale for j in range(1, order + 1)]
    keep = np.ones(target.shape[0], dtype=bool)
    if drop is not None:
        keep[drop] = False
    y = target[keep].ravel()
    design = np.column_stack([lag[keep].ravel() for lag in lagged])
    coef, *_ = np.linalg.lstsq(design, y, rcond=None)
    residual = float(np.linalg.norm(y - design @ coef) / np.linalg.norm(y))
    return coef, residual, float(np.linalg.cond(design))


def _leading_root(coef: NDArray[np.float64]) -> complex:
    roots = np.roots(np.concatenate([[1.0], -coef]))
    return complex(roots[np.argmax(np.abs(roots))])


def fit_multiplier(t: ArrayLike, channels: Sequence[ArrayLike], period: float = 2 * math.pi,
                   skip: int = 3, min_periods: int = 6, max_residual: float = 0.05,
                   phases: int = MULTIPLIER_PHASES) -> MultiplierFit:
    """The leading multiplier of one mode's projections, by linear prediction once a period.

    Parameters
    ----------
    t : array_like, shape (n,)
        Sample times, increasing.
    channels : list of array_like, shape (n,)
        Signed projections of one mode (e.g. its cos and sin parts): a linear
        perturbation's, which all carry the same multipliers.
    period : float
        The drive period.
    skip : int
        Periods always left out at the start.
    min_periods : int
        The fewest periods in the window, ``>= 4``.  The window runs from
        ``skip`` to the last period above the solver's floor
        (:func:`solver_floor` of the per-period RMS, with :data:`FLOOR_MARGIN`).
    max_residual : float
        Largest RMS prediction error relative to the samples' RMS.
    phases : int
        Samples a period per channel.

    Returns
    -------
    MultiplierFit
        With one multiplier, or two where the second brings the prediction
        error down by half or more and is well determined (a real multiplier
        alone makes the two-term design singular).
    """
    time = np.asarray(t, dtype=float)
    series = [np.asarray(c, dtype=float) for c in channels]
    if not series or any(c.shape != time.shape for c in series) or time.ndim != 1:
        raise ParameterError("channels", [c.shape for c in series],
                             f"one or more arrays with one value per time, shape {time.shape}")
    period = check_positive("period", period)
    skip = check_integer("skip", skip, 0)
    min_periods = check_integer("min_periods", min_periods, 4)
    max_residual = check_positive("max_residual", max_residual)
    phases = check_integer("phases", phases, 1)

    def none(reason: str) -> MultiplierFit:
        return MultiplierFit(math.nan, math.nan, complex(math.nan), "", 0, math.nan, 0, 0, reason)

    samples = _stroboscopic(time, series, period, phases)
    offset = math.ceil(time[0] / period * (1 - 1e-12))
    rms = np.sqrt(np.mean(samples**2, axis=1)) if samples.size else np.zeros(0)
    usable = np.isfinite(rms) & (rms > 0)
    floor = solver_floor(rms)
    if floor is not None:
        usable &= rms > FLOOR_MARGIN * floor
    first = max(skip - offset, 0)
    last = first
    while last < rms.size and usable[last]:
        last += 1
    if last - first < min_periods:
        return none(f"fewer than {min_periods} whole periods after period {skip} above the "
                    "solver's floor")
    window = samples[first:last]

    fits = {order: _predict(window, order) for order in (1, 2)}
    two = fits[2][1] <= 0.5 * fits[1][1] and fits[2][2] < 1e8
    order = 2 if two else 1
    coef, residual, _ = fits[order]
    if residual > max_residual:
        return none(f"periods {offset + first + 1}-{offset + last} are not predicted to "
                    f"{max_residual:g} by one or two multipliers (error {residual:.3g})")
    mu = _leading_root(coef)
    if abs(mu) == 0:
        return none("the leading multiplier is zero")

    leave_one_out = np.array([math.log(abs(_leading_root(_predict(window, order, k)[0]))) / period
                              for k in range(window.shape[0] - order)])
    n = leave_one_out.size
    stderr = math.sqrt((n - 1) / n * float(np.sum((leave_one_out - leave_one_out.mean()) ** 2)))
    if abs(mu.imag) > 1e-12 * abs(mu):
        kind = "complex"
    else:
        kind = "real positive" if mu.real > 0 else "real negative"
    logger.debug("multiplier fit: periods %d-%d, mu = %s, order %d", offset + first + 1,
                 offset + last, mu, order)
    return MultiplierFit(math.log(abs(mu)) / period, stderr, mu, kind, order, residual,
                         offset + first + 1, offset + last)
