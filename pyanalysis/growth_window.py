"""The growth exponent of a seeded mode, over a window that the data choose.

Pure numpy: no files.  Input is one amplitude per drive period
(:func:`pyanalysis.growth.per_period_rms` of the seeded mode's projection
over the box, written by the template's ``modeProjection`` function object).
A linear perturbation of the periodic state is multiplied by its Floquet
multiplier every period, so ``ln`` of the amplitude is a straight line in the
period number while the mode is

- past the start, where the seed still holds other, faster decaying modes
  and the bouncing state itself is still settling;
- above the solver's floor, the level at which its own asymmetries feed the
  mode (where a decaying mode levels off);
- below saturation (where a growing mode stops growing).

The window is the longest run of whole periods after ``skip`` whose
amplitudes lie on a straight line to within ``max_residual`` (RMS, in ln)
and do not bend away from it (the best parabola's middle lies within
``max_residual`` of its chord: a window that runs into the floor or into
saturation bends); a fit with fewer than ``min_periods`` periods on its
line is no result.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from pyanalysis.errors import ParameterError, check_integer, check_positive

__all__ = ["WindowFit", "fit_growth_window"]


@dataclass(frozen=True)
class WindowFit:
    """A growth exponent and the window it was fitted over.

    Attributes
    ----------
    found : bool
        Whether a window passed the quality test; if not, every number is NaN
        and ``reason`` says why.
    exponent, stderr : float
        Growth rate per unit time and its standard error.
    residual : float
        RMS of ln(amplitude) about the fitted line.
    first_period, last_period : int
        The window, 1-based and inclusive.
    reason : str
        ``""`` when found.
    """

    found: bool
    exponent: float
    stderr: float
    residual: float
    first_period: int
    last_period: int
    reason: str = ""


def _line_fit(t: np.ndarray, y: np.ndarray) -> tuple[float, float, float, float]:
    """Slope, its standard error and the RMS residual of a least-squares line,
    and the bend of the best parabola: how far its middle lies off its chord."""
    design = np.column_stack([np.ones_like(t), t])
    coef, *_ = np.linalg.lstsq(design, y, rcond=None)
    res = y - design @ coef
    cov = float(res @ res) / (t.size - 2) * np.linalg.inv(design.T @ design)
    centred = (t - t.mean()) / np.ptp(t)
    curvature = np.linalg.lstsq(np.column_stack([np.ones_like(t), centred, centred**2]), y,
                                rcond=None)[0][2]
    return float(coef[1]), math.sqrt(cov[1, 1]), float(np.sqrt(np.mean(res**2))), \
        abs(float(curvature)) / 4


def fit_growth_window(end_time: ArrayLike, rms: ArrayLike, skip: int = 3,
                      min_periods: int = 5, max_residual: float = 0.05) -> WindowFit:
    """Fit ``rms_k = c exp(sigma t_k)`` over the longest window that is a straight line.

    Parameters
    ----------
    end_time, rms : array_like
        The end of each whole period and the mode's amplitude over it.
    skip : int
        Periods always left out at the start.
    min_periods : int
        The shortest window that counts as a result, ``>= 3``.
    max_residual : float
        Largest RMS residual of ln(rms) about the line: 0.05 lets each
        period's amplitude stray by 5% from the exponential.

    Returns
    -------
    WindowFit
    """
    t = np.asarray(end_time, dtype=float)
    r = np.asarray(rms, dtype=float)
    if t.shape != r.shape or t.ndim != 1:
        raise ParameterError("rms", r.shape, f"one value per period, shape {t.shape}")
    skip = check_integer("skip", skip, 0)
    min_periods = check_integer("min_periods", min_periods, 3)
    max_residual = check_positive("max_residual", max_residual)
    usable = np.isfinite(r) & (r > 0)
    y = np.where(usable, np.log(np.where(usable, r, 1.0)), np.nan)
    best: tuple[int, float, int, int, tuple[float, float, float, float]] | None = None
    for first in range(skip, t.size - min_periods + 1):
        for last in range(t.size, first + min_periods - 1, -1):
            if best is not None and last - first < best[0]:
                break
            window = slice(first, last)
            if not np.all(usable[window]):
                continue
            fit = _line_fit(t[window], y[window])
            if fit[2] <= max_residual and fit[3] <= max_residual:
                key = (last - first, -fit[2])
                if best is None or key > (best[0], best[1]):
                    best = (last - first, -fit[2], first, last, fit)
                break
    if best is None:
        return WindowFit(False, math.nan, math.nan, math.nan, 0, 0,
                         f"no {min_periods} or more whole periods after period {skip} lie on "
                         f"an exponential to {max_residual:g} (RMS of ln amplitude)")
    _, _, first, last, (slope, stderr, residual, _) = best
    return WindowFit(True, slope, stderr, residual, first + 1, last)
