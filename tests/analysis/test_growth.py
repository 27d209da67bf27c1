"""Per-period growth measures against signals with a known exponent."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pyanalysis.analysis.growth import (
    classify_history,
    fit_growth,
    fit_multiplier,
    mode_signal,
    per_period_rms,
)
from pyanalysis.errors import ParameterError

PERIOD = 2 * math.pi


def periods(n: int) -> np.ndarray:
    return PERIOD * np.arange(1, n + 1)


def columns(**values: float) -> dict[str, np.ndarray]:
    """modeProjection's rho columns, zero but for the named ones."""
    out = {f"{part}{m}(rho)": np.zeros(1) for m in range(1, 5) for part in ("cos", "sin")}
    for name, value in values.items():
        out[name.replace("_", "(") + "rho)"] = np.array([value])
    return out


def test_the_seeded_mode_and_the_odd_modes_are_taken_from_the_projections() -> None:
    box = columns(cos1_=0.3, cos2_=0.1, cos3_=0.4, sin1_=0.6)
    assert mode_signal(box, 2, periodic=False)[1][0] == pytest.approx(0.1)
    # A seed odd about L/2 between walls: cos(m pi x/L) for odd m; the sine
    # of m = 1 is the uniform part's projection, not a perturbation
    assert mode_signal(box, None, periodic=False)[1][0] == pytest.approx(0.5)
    periodic = columns(cos2_=0.3, sin2_=0.4, cos4_=1.0)
    assert mode_signal(periodic, 2, periodic=True)[1][0] == pytest.approx(0.5)
    assert mode_signal(periodic, None, periodic=True)[1][0] == pytest.approx(0.4)
    with pytest.raises(ParameterError, match="m"):
        mode_signal(periodic, 1, periodic=True)
    with pytest.raises(ParameterError, match="modes"):
        mode_signal(box, 5, periodic=False)


@pytest.mark.parametrize("sigma", [-0.03, 0.0, 0.02])
def test_fit_recovers_exponent_of_a_modulated_exponential(sigma: float) -> None:
    # a(t) = exp(sigma t) |sin(t) + 0.5 sin(2t)|: any shape within the period,
    # multiplied by exp(2 pi sigma) each period, as a Floquet mode is.
    rng = np.random.default_rng(0)
    t = np.sort(rng.uniform(0, 30 * PERIOD, 20000))
    a = np.exp(sigma * t) * np.abs(np.sin(t) + 0.5 * np.sin(2 * t))
    ends, rms = per_period_rms(t, a)
    assert ends.size >= 29
    fit = fit_growth(ends, rms)
    assert fit.found and fit.exponent == pytest.approx(sigma, abs=2e-4)
    assert (fit.first_period, fit.last_period) == (4, ends.size)


def test_a_decay_onto_a_floor_is_fitted_above_the_floor() -> None:
    t = periods(40)
    rng = np.random.default_rng(3)
    # Two modes at first, then the slow one, then a floor with spikes
    amplitude = 1e-2 * np.exp(-0.03 * t) + 5e-3 * np.exp(-0.3 * t)
    amplitude = np.maximum(amplitude, 2e-5 * (1 + 3 * rng.random(t.size)))
    fit = fit_growth(t, amplitude)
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
    fit = fit_growth(t, amplitude)
    assert fit.found and fit.exponent == pytest.approx(0.02, rel=0.05)
    assert amplitude[fit.last_period - 1] < 0.8e-2


def test_too_few_periods_or_noise_are_no_result() -> None:
    t = periods(6)
    fit = fit_growth(t[:5], np.exp(0.08 * t[:5]), skip=3)
    assert not fit.found and math.isnan(fit.exponent) and math.isnan(fit.stderr)
    assert "no 5 or more whole periods" in fit.reason
    noisy = np.random.default_rng(1).lognormal(sigma=1.0, size=30)
    assert not fit_growth(periods(30), noisy).found


def test_history_kinds() -> None:
    assert classify_history([1.0, 1.5]) == "growing"
    assert classify_history([1.0, 1.02]) == "saturated"
    assert classify_history([1.0, 0.5]) == "decaying"
    assert classify_history([1.0]) == "unknown"


def test_a_long_floor_does_not_outvote_a_shorter_decay() -> None:
    """A decay over five decades whose rate beats (a complex pair), then a flat
    floor longer than any clean stretch of the decay: the floor is no result."""
    t = periods(40)
    decay = 1.3e-3 * np.exp(-0.075 * t) * (1 + 0.15 * np.sin(0.9 * t))
    rng = np.random.default_rng(5)
    amplitude = np.maximum(decay, 1.5e-8 * (1 + 0.2 * rng.random(t.size)))
    fit = fit_growth(t, amplitude)
    assert fit.found and fit.exponent == pytest.approx(-0.075, abs=0.01)
    assert amplitude[fit.last_period - 1] > 1.5e-7
    # A mode that stays near its start has no floor, however flat
    flat = 9e-4 * np.exp(-4e-4 * t)
    assert fit_growth(t, flat).exponent == pytest.approx(-4e-4, rel=1e-6)


# --- The multiplier by linear prediction --------------------------------------

PERIOD = 2 * math.pi


def _times(periods: int = 40) -> np.ndarray:
    """Unevenly spaced, as the solver's adaptive steps are."""
    rng = np.random.default_rng(7)
    return np.sort(np.concatenate([np.linspace(0, periods * PERIOD, 6001),
                                   rng.uniform(0, periods * PERIOD, 2000)]))


def test_a_complex_pair_is_found_where_the_rms_beats() -> None:
    """A pair turning 0.37 rad a period (the PDE's at k = 2 pi/L between
    periodic sides) with a faster mode beside it: the RMS beats, and no
    window of it is an exponential; the prediction has both the modulus and
    the turn."""
    t = _times()
    sigma, turn = -0.09, 0.37
    shape = 1 + 0.5 * np.cos(t)  # the Floquet mode's own periodic part
    cos_part = np.exp(sigma * t) * np.cos(turn * t / PERIOD + 0.3) * shape \
        + 0.5 * np.exp(-0.2 * t) * np.sin(t)
    sin_part = np.exp(sigma * t) * np.sin(turn * t / PERIOD + 0.3) * shape
    fit = fit_multiplier(t, [cos_part, sin_part])
    assert fit.found and fit.kind == "complex" and fit.order == 2
    assert fit.exponent == pytest.approx(sigma, abs=1e-4)
    assert abs(np.angle(fit.multiplier)) == pytest.approx(turn, abs=1e-3)
    assert fit.stderr < 1e-3
    ends, rms = per_period_rms(t, np.abs(cos_part))
    assert not fit_growth(ends, rms, skip=10).found


def test_two_real_multipliers_give_the_larger() -> None:
    t = _times()
    signal = np.exp(-0.04 * t) * (1 + 0.5 * np.cos(t)) + 3 * np.exp(-0.07 * t) * np.cos(t)
    fit = fit_multiplier(t, [signal])
    assert fit.found and fit.kind == "real positive"
    assert fit.exponent == pytest.approx(-0.04, abs=1e-5)


def test_one_real_multiplier_alone_is_order_one() -> None:
    t = _times()
    fit = fit_multiplier(t, [np.exp(0.02 * t) * (2 + np.sin(t))])
    assert fit.found and fit.order == 1 and fit.kind == "real positive"
    assert fit.exponent == pytest.approx(0.02, abs=1e-6)


def test_the_window_ends_above_the_floor() -> None:
    t = _times()
    signal = np.exp(-0.1 * t) * (1 + 0.5 * np.cos(t)) + 1e-8 * np.sin(7.3 * t)
    fit = fit_multiplier(t, [signal])
    assert fit.found and fit.last_period < 40
    assert fit.exponent == pytest.approx(-0.1, abs=1e-3)


def test_noise_and_bad_input_are_no_result_or_named() -> None:
    t = _times()
    noise = np.random.default_rng(3).normal(size=t.size)
    fit = fit_multiplier(t, [noise])
    assert not fit.found and "not predicted" in fit.reason
    assert not fit_multiplier(t[:400], [noise[:400]]).found  # under 6 periods
    with pytest.raises(ParameterError, match="channels"):
        fit_multiplier(t, [noise[:-1]])
    with pytest.raises(ParameterError, match="min_periods"):
        fit_multiplier(t, [noise], min_periods=2)
