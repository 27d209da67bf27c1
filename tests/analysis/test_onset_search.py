"""The onset finder and the bifurcation fit on synthetic problems with a known answer."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pyanalysis.analysis.onset_search import OnsetSearch, bifurcation_fit, find_onset
from pyanalysis.errors import ParameterError

GAMMA_C = 1.2345


def model_exponent(gamma: float) -> float:
    """A growth exponent with a known root: a Floquet-like curve, not a straight line."""
    return 0.05 * math.tanh(3.0 * (gamma - GAMMA_C)) - 0.002 * (gamma - GAMMA_C) ** 2


def batch(gammas):
    return [model_exponent(g) for g in gammas]


@pytest.mark.parametrize("workers", [1, 2, 3])
@pytest.mark.parametrize("tolerance", [0.01, 0.001])
def test_recovers_known_onset(workers: int, tolerance: float) -> None:
    estimate = find_onset(batch, 0.8, 1.6, tolerance, workers=workers)
    assert estimate.found
    assert abs(estimate.gamma_c - GAMMA_C) <= tolerance
    lo, hi = estimate.bracket
    assert model_exponent(lo) < 0 <= model_exponent(hi)
    assert 0.5 * (hi - lo) <= tolerance


def test_bisection_cost_is_logarithmic() -> None:
    # 3 bracketing points, then halvings of the 0.4-wide bracket to <= 0.02:
    # 5 more, against 81 points of a uniform 0.01 grid.
    estimate = find_onset(batch, 0.8, 1.6, 0.01, workers=1)
    assert estimate.evaluations == 3 + math.ceil(math.log2(0.4 / 0.02))


def test_one_sign_reports_largest_exponent() -> None:
    estimate = find_onset(lambda gs: [-1.0 + 0.1 * g for g in gs], 0.8, 1.6, 0.01)
    assert not estimate.found and math.isnan(estimate.gamma_c)
    assert "negative at all 3 points" in estimate.message
    assert "-0.84" in estimate.message and "1.6" in estimate.message


def test_failed_case_stops_the_search() -> None:
    estimate = find_onset(lambda gs: [math.nan if g > 1.5 else -1.0 for g in gs], 0.8, 1.6, 0.01)
    assert not estimate.found
    assert "failed" in estimate.message and "1.6" in estimate.message


def test_search_refuses_bad_ranges() -> None:
    with pytest.raises(ParameterError, match="high"):
        OnsetSearch(1.6, 0.8, 0.01)
    with pytest.raises(ParameterError, match="tolerance"):
        OnsetSearch(0.8, 1.6, 0.0)


def test_sharp_threshold_recovered() -> None:
    rng = np.random.default_rng(1)
    gamma = np.arange(0.8, 1.61, 0.05)
    a2 = 0.3 * np.maximum(gamma - GAMMA_C, 0) + 1e-5
    amplitude = np.sqrt(a2 * (1 + 0.02 * rng.standard_normal(gamma.size)))
    fit = bifurcation_fit(gamma, amplitude)
    assert fit.sharp, fit.description
    assert abs(fit.gamma_c - GAMMA_C) < 0.03
    assert fit.slope == pytest.approx(0.3, rel=0.05)


def test_smooth_forced_flow_has_no_threshold() -> None:
    # A wall-driven circulation: present at every Gamma, growing smoothly.
    gamma = np.arange(0.8, 1.61, 0.05)
    fit = bifurcation_fit(gamma, 0.2 + 0.1 * gamma)
    assert not fit.sharp
    assert fit.description.startswith("no sharp threshold")


def test_rounded_proposals_come_back_exactly() -> None:
    # A caller that names cases by the proposed values gets them back as given;
    # a search whose every proposal is recorded ends (no endless k-section).
    search = OnsetSearch(0.8, 1.6, 0.01, workers=2, initial=5)
    rounds = 0
    while not search.done:
        gammas = search.propose()
        assert all(g == round(g, 6) for g in gammas)
        for g in gammas:
            search.record(g, model_exponent(g))
        rounds += 1
        assert rounds < 20
    assert abs(search.result().gamma_c - GAMMA_C) <= 0.01
