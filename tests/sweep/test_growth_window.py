"""The data-chosen growth window on synthetic per-period amplitudes."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pyanalysis.growth_window import fit_growth_window

PERIOD = 2 * math.pi


def periods(n: int) -> np.ndarray:
    return PERIOD * np.arange(1, n + 1)


def test_a_decay_onto_a_floor_is_fitted_above_the_floor() -> None:
    t = periods(40)
    rng = np.random.default_rng(3)
    # Two modes at first, then the slow one, then a floor with spikes
    amplitude = 1e-2 * np.exp(-0.03 * t) + 5e-3 * np.exp(-0.3 * t)
    amplitude = np.maximum(amplitude, 2e-5 * (1 + 3 * rng.random(t.size)))
    fit = fit_growth_window(t, amplitude)
    assert fit.found
    assert fit.exponent == pytest.approx(-0.03, abs=1e-3)
    # The window ends where the slow mode reaches the floor's mean level
    reaches_floor = 1 + next(i for i, a in enumerate(1e-2 * np.exp(-0.03 * t)) if a < 5e-5)
    assert fit.last_period <= reaches_floor
    assert fit.first_period >= 4


def test_a_growth_that_saturates_is_fitted_before_saturation() -> None:
    t = periods(40)
    linear = 1e-4 * np.exp(0.02 * t)
    amplitude = linear / np.sqrt(1 + (linear / 1e-2) ** 2)
    fit = fit_growth_window(t, amplitude)
    assert fit.found and fit.exponent == pytest.approx(0.02, rel=0.05)
    assert amplitude[fit.last_period - 1] < 0.8e-2


def test_two_periods_or_noise_are_no_result() -> None:
    t = periods(6)
    fit = fit_growth_window(t[:5], np.exp(0.08 * t[:5]), skip=3)
    assert not fit.found and math.isnan(fit.exponent)
    assert "no 5 or more whole periods" in fit.reason
    noisy = np.random.default_rng(1).lognormal(sigma=1.0, size=30)
    assert not fit_growth_window(periods(30), noisy).found
