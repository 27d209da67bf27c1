"""The bouncing ball against the paper's numbers and against closed forms."""

import math

import numpy as np
import pytest
from scipy.optimize import brentq

from pyanalysis import ParameterError
from pyanalysis.theory.bounce import GAMMA_MAX, bounce, delta, v_rel


def delta_literal(t, t0, gamma):
    """Eq. (1) exactly as printed, independent of the package's rewritten form."""
    return gamma * (math.sin(t0) - np.sin(t)) + gamma * math.cos(t0) * (t - t0) - 0.5 * (t - t0) ** 2


def test_paper_t1_gamma_1p1():
    # Printed to six significant figures: 2.88225.
    assert abs(bounce(1.1).t1 - 2.88225) <= 0.5e-5


def test_paper_t0_t1_gamma_2():
    # Printed as (0.524, 5.18).
    b = bounce(2.0)
    assert abs(b.t0 - 0.524) <= 0.5e-3
    assert abs(b.t1 - 5.18) <= 0.5e-2


def test_paper_t0_gamma_1p1_is_a_misprint():
    """Documented disagreement: the paper prints t0 = 1.181 for Gamma = 1.1.

    arcsin(1/1.1) = 1.1411, and the paper's own t1 = 2.88225 follows from 1.1411:
    a launch at 1.181 would land at 2.87947, 550 units of the printed last digit away.
    So 1.181 is a misprint of t0 alone, not another convention.
    """
    b = bounce(1.1)
    assert b.t0 == pytest.approx(1.1411, abs=0.5e-4)
    assert abs(b.t0 - 1.181) > 0.03
    wrong_t1 = brentq(lambda t: delta_literal(t, 1.181, 1.1), 1.181 + 0.5, 1.181 + 2 * math.pi - 0.01)
    assert abs(wrong_t1 - 2.88225) > 100 * 0.5e-5


@pytest.mark.parametrize("gamma", [1.001, 1.05, 1.1, 1.5, 2.0, 2.7, 3.2])
def test_t1_is_the_true_landing(gamma):
    b = bounce(gamma)
    # A root of the printed formula, to 1e-10 in t1...
    assert abs(delta_literal(b.t1, b.t0, gamma)) < 1e-13
    ref = brentq(lambda t: delta_literal(t, b.t0, gamma), b.t1 - 1e-3, b.t1 + 1e-3, xtol=1e-14)
    assert abs(b.t1 - ref) < 1e-10
    # ...crossed downward, with the ball above the plate all through the flight (not t0's triple root).
    assert b.landing_velocity < 0.0
    t = np.linspace(b.t0, b.t1, 2001)[1:-1]
    assert np.all(delta(t, gamma) > 0.0)


def test_triple_root_at_launch():
    gamma = 1.3
    b = bounce(gamma)
    u = np.array([1e-6, 1e-4, 1e-2])
    cubic = gamma / 6.0 * math.cos(b.t0) * u**3
    assert np.allclose(delta(b.t0 + u, gamma) / cubic, 1.0, rtol=2.0 * u.max())
    assert v_rel(b.t0, gamma) == pytest.approx(0.0, abs=1e-15)


@pytest.mark.parametrize("gamma", [1.1, 2.0, 3.0])
def test_rewritten_form_matches_printed_formula(gamma):
    b = bounce(gamma)
    t = np.linspace(b.t0 + 0.05, b.t1, 50)
    assert np.allclose(delta(t, gamma), delta_literal(t, b.t0, gamma), rtol=1e-12, atol=1e-14)


def test_v_rel_is_derivative_and_solution_is_periodic():
    gamma = 1.7
    b = bounce(gamma)
    t = np.linspace(b.t0 + 0.1, b.t1 - 0.1, 20)
    h = 1e-5
    fd = (delta(t + h, gamma) - delta(t - h, gamma)) / (2 * h)
    assert np.allclose(v_rel(t, gamma), fd, atol=1e-8)
    assert np.allclose(delta(t + 2 * math.pi, gamma), delta(t, gamma), atol=1e-12)
    contact = np.linspace(b.t1 + 0.01, b.t0 + 2 * math.pi - 0.01, 10)
    assert np.all(delta(contact, gamma) == 0.0) and np.all(v_rel(contact, gamma) == 0.0)


def test_flight_time_near_threshold():
    # Delta ~ s u^3/6 - u^4/24 for small u, so tau0 -> 4 sqrt(Gamma^2 - 1) as Gamma -> 1.
    gamma = 1.0 + 1e-8
    b = bounce(gamma)
    assert b.tau0 / (4.0 * b.s) == pytest.approx(1.0, rel=1e-3)


def test_one_flight_per_period_limit():
    # Delta(t0 + 2 pi) = 2 pi (s - pi): landing exactly one period later at s = pi.
    def late(gamma):
        t0 = math.asin(1.0 / gamma)
        return delta_literal(t0 + 2.0 * math.pi, t0, gamma)

    numerical = brentq(late, 3.0, 3.5, xtol=1e-14)
    assert numerical == pytest.approx(GAMMA_MAX, abs=1e-12)
    assert GAMMA_MAX == pytest.approx(3.296908, abs=1e-6)
    assert bounce(GAMMA_MAX * (1.0 - 1e-10)).tau0 == pytest.approx(2.0 * math.pi, abs=1e-6)


@pytest.mark.parametrize("gamma, words", [(1.0, "no launch"), (0.5, "no launch"),
                                          (GAMMA_MAX, "2 pi"), (4.0, "2 pi"),
                                          (math.nan, "finite"), (math.inf, "finite")])
def test_gamma_out_of_range(gamma, words):
    with pytest.raises(ParameterError) as info:
        bounce(gamma)
    assert info.value.name == "gamma"
    assert words in str(info.value)
    if math.isfinite(gamma):
        assert "3.296908" in str(info.value)
