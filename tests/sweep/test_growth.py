"""Per-period growth measures against signals with a known exponent."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pyanalysis.errors import ParameterError
from pyanalysis.growth import (
    classify_history,
    fit_growth,
    mode_amplitude,
    noise_floor,
    odd_part_amplitude,
    per_period_rms,
)

L = 10.0
X = (np.arange(16) + 0.5) * L / 16


def test_mode_projection_picks_one_mode() -> None:
    line = 2.0 + 0.3 * np.cos(math.pi * X / L) + 0.1 * np.cos(2 * math.pi * X / L)
    values = line[None, :]
    assert mode_amplitude(X, values, L, 1)[0] == pytest.approx(0.3, abs=1e-12)
    assert mode_amplitude(X, values, L, 2)[0] == pytest.approx(0.1, abs=1e-12)
    assert mode_amplitude(X, values, L, 3)[0] == pytest.approx(0.0, abs=1e-12)


def test_periodic_mode_is_phase_free() -> None:
    shifted = 0.2 * np.cos(2 * math.pi * X / L + 0.7)
    assert mode_amplitude(X, shifted[None, :], L, 2, periodic=True)[0] == pytest.approx(0.2, abs=1e-12)
    with pytest.raises(ParameterError, match="m"):
        mode_amplitude(X, shifted[None, :], L, 1, periodic=True)


def test_odd_part_ignores_symmetric_fields() -> None:
    even = np.cos(2 * math.pi * X / L) + np.cosh(X - L / 2)
    odd = 0.01 * np.cos(math.pi * X / L)
    assert odd_part_amplitude(even[None, :])[0] == pytest.approx(0.0, abs=1e-12)
    assert odd_part_amplitude((even + odd)[None, :])[0] == pytest.approx(
        np.sqrt(np.mean(odd**2)), rel=1e-12)


@pytest.mark.parametrize("sigma", [-0.03, 0.0, 0.02])
def test_fit_recovers_exponent_of_a_modulated_exponential(sigma: float) -> None:
    # a(t) = exp(sigma t) |sin(t) + 0.5 sin(2t)|: any shape within the period,
    # multiplied by exp(2 pi sigma) each period, as a Floquet mode is.
    rng = np.random.default_rng(0)
    t = np.sort(rng.uniform(0, 30 * 2 * math.pi, 20000))
    a = np.exp(sigma * t) * np.abs(np.sin(t) + 0.5 * np.sin(2 * t))
    ends, rms = per_period_rms(t, a)
    assert ends.size >= 29
    fit = fit_growth(ends, rms, skip=2)
    assert fit.exponent == pytest.approx(sigma, abs=2e-4)
    assert fit.stopped == "end of run"


def test_fit_stops_at_saturation() -> None:
    ends = np.arange(1, 31) * 2 * math.pi
    rms = np.minimum(1e-4 * np.exp(0.05 * ends), 1e-2)
    fit = fit_growth(ends, rms, skip=2, cap=5e-3, late=1.0)
    assert fit.stopped == "saturated"
    assert fit.exponent == pytest.approx(0.05, rel=1e-9)


def test_history_kinds() -> None:
    assert classify_history([1.0, 1.5]) == "growing"
    assert classify_history([1.0, 1.02]) == "saturated"
    assert classify_history([1.0, 0.5]) == "decaying"
    assert classify_history([1.0]) == "unknown"


def test_noise_floor_is_found_on_a_plateau_only() -> None:
    ends = np.arange(1, 41) * 2 * math.pi
    decaying = np.maximum(1e-3 * np.exp(-0.06 * ends), 2e-6 * (1 + 0.3 * np.sin(ends)))
    floor = noise_floor(decaying)
    assert 2e-6 < floor < 1e-5
    fit = fit_growth(ends, decaying, skip=3, floor=floor)
    assert fit.stopped == "noise floor"
    assert fit.exponent == pytest.approx(-0.06, rel=1e-6)
    # A growing mode has no plateau: the floor is the given minimum.
    assert noise_floor(1e-4 * np.exp(0.01 * ends), minimum=1e-9) == 1e-9
