"""Onset of an instability from expensive samples of its growth exponent.

Pure Python and numpy, no I/O: :class:`OnsetSearch` proposes the drive
values to simulate next and is told the growth exponents measured there; the
caller runs the cases (:mod:`pyanalysis.sweep` does, several at once).  The
search brackets the sign change of the exponent on a coarse grid and then
narrows the bracket by k-section (bisection for one worker: with ``k``
workers, ``k`` interior points split the bracket into ``k + 1`` parts per
round), so that the cost grows with ``log(range/tolerance)`` instead of
``range/tolerance`` as for a uniform grid.

:func:`bifurcation_fit` tells a sharp (pitchfork-like) onset, where
``A^2`` rises linearly from zero above ``Gamma_c``, from a smooth growth of
the mean flow with no threshold.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike

from pyanalysis.errors import ParameterError, check_finite, check_integer, check_positive

__all__ = [
    "OnsetEstimate",
    "OnsetSearch",
    "find_onset",
    "BifurcationFit",
    "bifurcation_fit",
]

logger = logging.getLogger(__name__)


@dataclass(frozen=True)
class OnsetEstimate:
    """The outcome of an onset search.

    Attributes
    ----------
    found : bool
        Whether the exponent changes sign from negative to positive in the range.
    gamma_c : float
        The middle of the final bracket (NaN if not found): within
        ``tolerance`` of the sign change.
    bracket : tuple of float
        The last ``(below, above)`` pair, NaN if not found.
    tolerance : float
        The half-width asked for.
    samples : tuple of (float, float)
        Every ``(Gamma, exponent)`` evaluated, in Gamma order.
    message : str
        One line for a person: the onset, or why there is none (with the
        largest exponent found).
    """

    found: bool
    gamma_c: float
    bracket: tuple[float, float]
    tolerance: float
    samples: tuple[tuple[float, float], ...]
    message: str

    @property
    def evaluations(self) -> int:
        """The number of exponents evaluated (simulations run)."""
        return len(self.samples)


@dataclass
class OnsetSearch:
    """Bracket and k-section for the lowest Gamma at which an exponent turns positive.

    Parameters
    ----------
    low, high : float
        The range searched, ``low < high``.
    tolerance : float
        Stop when the bracket's half-width is at most this.
    workers : int
        Points proposed per round (the cases that can run at once).
    initial : int
        Points of the first, bracketing grid, ends included (>= 2).
    digits : int
        Decimals to which proposed points are rounded, so that they name
        cases (and come back from a caller) exactly.

    Notes
    -----
    Use: ``while not s.done: for g in s.propose(): s.record(g, sigma(g))``.
    The bracket is the first interval of the sampled grid, in rising Gamma,
    over which the exponent goes from ``< 0`` to ``>= 0``; a failed
    evaluation is recorded as NaN and ends the search, since the sign at that
    Gamma is unknown.
    """

    low: float
    high: float
    tolerance: float
    workers: int = 1
    initial: int = 3
    digits: int = 6
    samples: dict[float, float] = field(default_factory=dict)

    def __post_init__(self) -> None:
        self.low = check_finite("low", self.low)
        self.high = check_finite("high", self.high)
        if not self.high > self.low:
            raise ParameterError("high", self.high, f"high > low = {self.low:g}")
        self.tolerance = check_positive("tolerance", self.tolerance)
        self.workers = check_integer("workers", self.workers, 1)
        self.initial = check_integer("initial", self.initial, 2)
        self.digits = check_integer("digits", self.digits, 0)
        if 0.5 * 10.0 ** -self.digits >= self.tolerance:
            raise ParameterError("tolerance", self.tolerance,
                                 f"tolerance > {0.5 * 10.0 ** -self.digits:g}",
                                 f"points are rounded to {self.digits} decimals")
        self._pending: list[float] = []

    def _bracket(self) -> tuple[float, float] | None:
        points = sorted(self.samples.items())
        for (g0, s0), (g1, s1) in zip(points, points[1:]):
            if s0 < 0 <= s1:
                return g0, g1
        return None

    @property
    def failed(self) -> bool:
        """Whether an evaluation failed (NaN), which stops the search."""
        return any(math.isnan(s) for s in self.samples.values())

    @property
    def done(self) -> bool:
        """Whether the search has finished: converged, no onset, or failed."""
        if self._pending:
            return False
        if self.failed:
            return True
        if len(self.samples) < self.initial:
            return False
        bracket = self._bracket()
        return bracket is None or 0.5 * (bracket[1] - bracket[0]) <= self.tolerance

    def propose(self) -> list[float]:
        """The next Gamma values to evaluate (empty when :attr:`done`)."""
        if self.done:
            return []
        if len(self.samples) < self.initial:
            grid = np.linspace(self.low, self.high, self.initial)
        else:
            lo, hi = self._bracket()  # type: ignore[misc]
            # Enough points to finish in this round, if fewer than workers do.
            needed = math.ceil((hi - lo) / (2 * self.tolerance)) - 1
            k = max(1, min(self.workers, needed))
            grid = np.array([lo + (hi - lo) * i / (k + 1) for i in range(1, k + 1)])
        points = [round(float(g), self.digits) for g in grid]
        self._pending = [g for g in dict.fromkeys(points) if g not in self.samples]
        return list(self._pending)

    def record(self, gamma: float, exponent: float) -> None:
        """Store the exponent measured at ``gamma`` (NaN for a failed case)."""
        gamma = round(float(gamma), self.digits)
        self.samples[gamma] = float(exponent)
        self._pending = [g for g in self._pending if g != gamma]

    def result(self) -> OnsetEstimate:
        """The estimate; call when :attr:`done`."""
        samples = tuple(sorted(self.samples.items()))
        nan2 = (math.nan, math.nan)
        if self.failed:
            bad = ", ".join(f"{g:.4g}" for g, s in samples if math.isnan(s))
            return OnsetEstimate(False, math.nan, nan2, self.tolerance, samples,
                                 f"no onset: the case(s) at Gamma = {bad} gave no exponent "
                                 "(the run failed, or was too short or too irregular to fit)")
        bracket = self._bracket()
        if bracket is None:
            g_best, s_best = max(samples, key=lambda gs: gs[1])
            sign = "negative" if s_best < 0 else "non-negative"
            return OnsetEstimate(False, math.nan, nan2, self.tolerance, samples,
                                 f"no onset in {self.low:g} <= Gamma <= {self.high:g}: "
                                 f"the exponent is {sign} at all {len(samples)} points; "
                                 f"largest {s_best:.4g} at Gamma = {g_best:.4g}")
        gamma_c = 0.5 * (bracket[0] + bracket[1])
        return OnsetEstimate(True, gamma_c, bracket, self.tolerance, samples,
                             f"Gamma_c = {gamma_c:.4f} +- {0.5 * (bracket[1] - bracket[0]):.4f} "
                             f"({len(samples)} evaluations)")


def find_onset(evaluate: Callable[[Sequence[float]], Sequence[float]], low: float, high: float,
               tolerance: float, workers: int = 1, initial: int = 3) -> OnsetEstimate:
    """Run an :class:`OnsetSearch` with ``evaluate(gammas) -> exponents``.

    ``evaluate`` gets up to ``workers`` drive values at a time (to run at
    once) and returns one exponent per value, NaN for a failure.
    """
    search = OnsetSearch(low, high, tolerance, workers, initial)
    while not search.done:
        gammas = search.propose()
        for g, s in zip(gammas, evaluate(gammas), strict=True):
            search.record(g, s)
    estimate = search.result()
    logger.info("onset search: %s", estimate.message)
    return estimate


@dataclass(frozen=True)
class BifurcationFit:
    """``A^2 = slope (Gamma - gamma_c)_+ + offset`` fitted to a mean-flow amplitude.

    Attributes
    ----------
    gamma_c : float
        Where the fitted A^2 starts to rise (given, or fitted).
    slope : float
        d(A^2)/dGamma above it.
    offset : float
        A^2 below it: 0 for a pitchfork from a state at rest.
    residual : float
        RMS residual of the fit over the RMS of A^2.
    sharp : bool
        Whether the data show a threshold (see :func:`bifurcation_fit`).
    description : str
        ``"sharp threshold (supercritical-like)"`` or ``"no sharp threshold"``,
        with the numbers.
    """

    gamma_c: float
    slope: float
    offset: float
    residual: float
    sharp: bool
    description: str


def _kinked_fit(g: np.ndarray, a2: np.ndarray, gc: float) -> tuple[float, float, float]:
    design = np.column_stack([np.ones_like(g), np.maximum(g - gc, 0.0)])
    coef, *_ = np.linalg.lstsq(design, a2, rcond=None)
    res = a2 - design @ coef
    return float(coef[1]), float(coef[0]), float(np.sqrt(np.mean(res**2)))


def bifurcation_fit(gamma: ArrayLike, amplitude: ArrayLike, gamma_c: float | None = None,
                    max_offset: float = 0.1, max_residual: float = 0.15) -> BifurcationFit:
    """Character of the onset from A(Gamma): a threshold, or smooth growth.

    Parameters
    ----------
    gamma, amplitude : array_like
        Drive values and circulation amplitudes A (at least 4 points).
    gamma_c : float, optional
        The onset, e.g. from the growth exponents; fitted when not given
        (the kink position that minimises the residual, over the data range).
    max_offset : float
        Largest ``offset/max(A^2)`` of a sharp threshold: below onset A must
        be small against its values above.
    max_residual : float
        Largest relative residual of a sharp threshold.

    Returns
    -------
    BifurcationFit
        Sharp when the slope is positive, at least two points lie above
        ``gamma_c``, and the offset and residual are under their limits;
        otherwise "no sharp threshold".

    Notes
    -----
    Near a supercritical (pitchfork) onset the saturated amplitude obeys
    ``A^2 ~ (Gamma - Gamma_c)``.  A mean flow that is forced at every Gamma
    (the wall-driven circulation) has A^2 well above zero below any
    candidate kink, so the offset tells the two apart; the residual tells
    whether the straight line above the kink describes the data at all.
    """
    g = np.asarray(gamma, dtype=float)
    a = np.asarray(amplitude, dtype=float)
    if g.shape != a.shape or g.ndim != 1 or g.size < 4:
        raise ParameterError("amplitude", a.shape, "at least 4 values, one per Gamma")
    keep = np.isfinite(g) & np.isfinite(a)
    g, a2 = g[keep], a[keep] ** 2
    order = np.argsort(g)
    g, a2 = g[order], a2[order]
    if g.size < 4:
        raise ParameterError("amplitude", int(g.size), "at least 4 finite values")
    scale = float(np.sqrt(np.mean(a2)))
    if scale == 0:
        return BifurcationFit(math.nan, 0.0, 0.0, 0.0, False, "no mean flow at any Gamma")
    if gamma_c is None:
        # Kinks up to the third-highest point, so that two points lie above.
        candidates = np.linspace(g[0], g[-3], 200)
        gc = float(min(candidates, key=lambda c: _kinked_fit(g, a2, c)[2]))
    else:
        gc = check_finite("gamma_c", gamma_c)
    slope, offset, rms = _kinked_fit(g, a2, gc)
    residual = rms / scale
    above = int(np.count_nonzero(g > gc))
    relative_offset = max(offset, 0.0) / float(np.max(a2))
    sharp = slope > 0 and above >= 2 and relative_offset <= max_offset and residual <= max_residual
    numbers = (f"A^2 = {slope:.3g} (Gamma - {gc:.4f})_+ + {offset:.3g}, offset/max A^2 = "
               f"{relative_offset:.2f}, relative residual {residual:.2g}")
    description = ("sharp threshold (supercritical-like): " if sharp
                   else "no sharp threshold: ") + numbers
    return BifurcationFit(gc, slope, offset, residual, sharp, description)
