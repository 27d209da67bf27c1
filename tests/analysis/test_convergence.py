"""Richardson extrapolation, observed order and Pareto selection on analytic inputs."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pyanalysis.analysis.convergence import (
    limit_band,
    observed_order,
    pareto_front,
    phase_difference,
    relative_error,
    richardson,
)
from pyanalysis.errors import ParameterError


@pytest.mark.parametrize("order", [1.0, 2.0, 1.5])
@pytest.mark.parametrize("ratio", [2.0, 3.0])
def test_richardson_recovers_the_limit_and_the_order(order: float, ratio: float) -> None:
    # f(h) = f0 + C h^p exactly: the extrapolation is exact.
    f0, c, h = 3.0, -0.7, 0.05
    runs = [f0 + c * (h * ratio**k) ** order for k in (2, 1, 0)]
    ex = richardson(*runs, ratio=ratio)
    assert ex.monotone and ex.plausible
    assert ex.order == pytest.approx(order, rel=1e-9)
    assert ex.value == pytest.approx(f0, rel=1e-12)
    assert ex.fine_error == pytest.approx(abs(c) * h**order, rel=1e-9)


def test_richardson_with_a_higher_order_term_is_close() -> None:
    # f = 1 + h + h^2: the order tends to 1 as h -> 0, and the extrapolation
    # removes the leading error: it is more than 20 times closer than the finest run.
    f = [1 + h + h**2 for h in (0.04, 0.02, 0.01)]
    ex = richardson(*f)
    assert ex.order == pytest.approx(1.0, abs=0.05)
    assert abs(ex.value - 1) < abs(f[-1] - 1) / 20


@pytest.mark.parametrize("runs", [(1.0, 2.0, 1.5), (1.0, 1.1, 1.3), (2.0, 2.0, 2.0)])
def test_richardson_claims_nothing_outside_the_asymptotic_range(runs: tuple) -> None:
    # Oscillating, diverging or stagnant sequences: no order, the finest value stands.
    ex = richardson(*runs)
    assert not ex.monotone
    assert math.isnan(ex.order)
    assert ex.value == runs[-1]


def test_richardson_does_not_extrapolate_with_an_implausible_order() -> None:
    # Differences 1.0 and 0.9: monotone, but p = 0.15 would put the limit
    # about six differences beyond the finest run.
    ex = richardson(0.0, 1.0, 1.9)
    assert ex.monotone and not ex.plausible
    assert ex.order == pytest.approx(math.log2(1 / 0.9))
    assert ex.value == 1.9
    # The same runs with the range widened do extrapolate.
    assert richardson(0.0, 1.0, 1.9, order_range=(0.1, 4)).value > 1.9 + 5 * 0.9


def test_richardson_refuses_a_ratio_of_one() -> None:
    with pytest.raises(ParameterError, match="ratio"):
        richardson(1.0, 2.0, 3.0, ratio=1.0)


@pytest.mark.parametrize("order", [1.8, 2.0, 2.2])
def test_limit_band_holds_the_limit_of_runs_whose_order_lies_in_its_range(order: float) -> None:
    f0, c = -5e-4, 3e-3
    coarse, fine = (f0 + c * h**order for h in (1.0, 0.5))
    low, high = limit_band(coarse, fine, (1.75, 2.25))
    assert low <= f0 <= high
    # and the band's ends are those orders' exact limits
    assert high - low == pytest.approx((fine - coarse) * (1 / (2**2.25 - 1) - 1 / (2**1.75 - 1)))


def test_limit_band_misses_the_limit_of_runs_of_a_lower_order() -> None:
    # First-order runs extrapolated as if second-order stop short of their limit
    coarse, fine = 1.0 + 0.4, 1.0 + 0.2
    low, high = limit_band(coarse, fine, (1.75, 2.25))
    assert low > 1.0
    assert high < fine


@pytest.mark.parametrize("bad", [(0.0, 2.0), (2.25, 1.75), (-1.0, 2.0)])
def test_limit_band_refuses_an_order_range_that_is_not_positive_and_ordered(bad: tuple) -> None:
    with pytest.raises(ParameterError, match="order_range"):
        limit_band(1.0, 0.5, bad)


def test_observed_order_of_a_power_law() -> None:
    h = np.array([0.4, 0.2, 0.1, 0.05])
    assert observed_order(h, 5 * h**1.7) == pytest.approx(1.7, rel=1e-12)


@pytest.mark.parametrize(("spacing", "error"), [([0.1], [1.0]), ([0.1, 0.2], [0.0, 1.0]),
                                                ([0.1, 0.1], [1.0, 2.0])])
def test_observed_order_refuses_what_has_no_slope(spacing: list, error: list) -> None:
    with pytest.raises(ParameterError):
        observed_order(spacing, error)


def test_relative_error_and_phase_wrapping() -> None:
    assert relative_error(1.1, 1.0) == pytest.approx(0.1)
    with pytest.raises(ParameterError, match="reference"):
        relative_error(1.0, 0.0)
    # Across the branch cut the difference is the short way round.
    assert phase_difference(math.pi - 0.1, -math.pi + 0.1) == pytest.approx(-0.2)
    assert phase_difference(0.3, 0.1) == pytest.approx(0.2)
    assert phase_difference(math.pi, 0.0) == pytest.approx(math.pi)
    assert phase_difference(-math.pi, 0.0) == pytest.approx(math.pi)


def test_pareto_front_keeps_only_the_undominated() -> None:
    cost = [1, 2, 3, 4, 2.5, 5, np.nan]
    error = [0.5, 0.2, 0.3, 0.05, 0.2, 0.05, 0.0]
    # Run 2 is beaten by 1, run 4 ties 1 on error at a higher cost, run 5
    # ties 3 on error at a higher cost; the NaN cost is no run at all.
    assert pareto_front(cost, error).tolist() == [0, 1, 3]


def test_pareto_front_of_random_points_is_the_brute_force_answer() -> None:
    rng = np.random.default_rng(3)
    cost, error = rng.random(200), rng.random(200)
    dominated = {i for i in range(200) for j in range(200)
                 if cost[j] <= cost[i] and error[j] <= error[i]
                 and (cost[j] < cost[i] or error[j] < error[i])}
    expected = sorted(set(range(200)) - dominated, key=lambda i: cost[i])
    assert pareto_front(cost, error).tolist() == expected
