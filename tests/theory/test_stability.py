"""Coefficients, averages and sigma_eff against closed forms, quadrature and the paper."""

import math

import numpy as np
import pytest
from scipy.integrate import quad

from pyanalysis import ParameterError
from pyanalysis.theory.bounce import bounce
from pyanalysis.theory.stability import (
    ModelParameters,
    coefficients,
    flight_averages,
    inhomogeneous_terms,
    maximise_over_q,
    sigma_eff,
    sigma_eff_zero,
    sigma_m,
    sigma_pm,
)

PAPER = ModelParameters(R=10.0, T=10.0, L=10.0)


def test_coefficients_by_hand():
    # q = 0.5, Gamma = 2, paper parameters: k2 = (pi/10)^2 + 1/4, s = sqrt(3).
    k2 = (math.pi / 10) ** 2 + 0.25
    c = coefficients(0.5, 2.0, PAPER)
    assert float(c.B) == pytest.approx(k2 / 10)
    assert float(c.C) == pytest.approx(math.sqrt(3.0))
    assert float(c.D) == pytest.approx(10 * k2 - 1.5 + 0.25)
    assert float(c.E) == pytest.approx(-0.5 + math.sqrt(3.0) * 0.5 * k2 / 10)
    assert float(c.D0) == pytest.approx(10 * k2)


@pytest.mark.parametrize("gamma", [1.05, 1.2, 2.0, 3.1])
@pytest.mark.parametrize("q", [0.1, 0.7, 2.5])
def test_flight_averages_against_quadrature(gamma, q):
    params = ModelParameters(R=7.0, T=3.0, L=6.0, chi=0.4, m=2)
    tau0 = bounce(gamma).tau0
    closed = flight_averages(q, gamma, params)
    for k in range(3):
        integral, _ = quad(lambda t: float(inhomogeneous_terms(t, q, gamma, params)[k]), 0.0, tau0,
                           epsabs=1e-14, epsrel=1e-13, limit=200)
        assert float(closed[k]) == pytest.approx(integral / tau0, rel=1e-10, abs=1e-13)


@pytest.mark.parametrize("gamma", [1.05, 1.5, 2.5])
@pytest.mark.parametrize("params", [PAPER, ModelParameters(R=3.0, T=2.0, L=17.0, chi=0.5)])
def test_sigma_eff_zero_closed_form(gamma, params):
    rh = params.R / (1.0 + params.chi)
    expected = -2.0 * math.pi**7 * params.T / (rh**2 * params.L**6)
    assert float(sigma_eff(0.0, gamma, params)) == pytest.approx(expected, rel=1e-12)
    assert sigma_eff_zero(params) == pytest.approx(expected, rel=1e-14)


def test_fig1_signs():
    q = np.linspace(0.0, 3.0, 3001)
    assert np.all(sigma_eff(q, 1.05, PAPER) < 0.0)
    s12 = sigma_eff(q, 1.2, PAPER)
    band = q[s12 > 0.0]
    # One contiguous band of unstable q, away from q = 0, as in Fig. 1.
    assert band.size > 0 and s12[0] < 0.0
    assert np.all(np.diff(band) < 1.5e-3)
    assert 0.05 < band[0] < 0.1 and 0.5 < band[-1] < 0.6


def test_q_m_at_gamma_1p2():
    # The paper says "about 0.4".
    pk = sigma_m(1.2, PAPER)
    assert abs(pk.q - 0.4) <= 0.05
    assert pk.value > 0.0


@pytest.mark.parametrize("gamma", [1.05, 1.12, 1.2, 1.8, 3.0])
@pytest.mark.parametrize("params", [PAPER, ModelParameters(R=2.0, T=3.0, L=10.0),
                                    ModelParameters(R=50.0, T=20.0, L=4.0, m=3)])
def test_analytic_maximum_matches_grid_refinement(gamma, params):
    """The cubic-in-q^2 maximiser against a brute maximisation of the literal eq. (11)."""
    exact = sigma_m(gamma, params)
    if not exact.bounded:
        # (T = 3 at Gamma = 3): then eq. (11) must indeed grow without bound.
        assert np.all(np.diff(sigma_eff(np.array([10.0, 20.0, 40.0]), gamma, params)) > 0.0)
        return
    brute = maximise_over_q(lambda q: sigma_eff(q, gamma, params), 4.0, 400, xatol=1e-12)
    assert exact.value >= brute.value - 1e-14 * max(1.0, abs(brute.value))
    assert exact.value == pytest.approx(brute.value, rel=1e-10, abs=1e-16)
    assert exact.q == pytest.approx(brute.q, abs=1e-5)


def test_unbounded_sigma_eff_is_flagged():
    # For T = 10 the q^6 coefficient of eq. (11) changes sign near Gamma = 3.22.
    assert math.isinf(sigma_m(3.25, PAPER).value)
    assert float(sigma_eff(50.0, 3.25, PAPER)) > 0.0
    assert sigma_m(3.2, PAPER).bounded


def test_flight_term_sign_is_sign_of_re_sigma_plus():
    """Eq. (11)'s flight bracket is the stability discriminant of eq. (10)."""
    rng = np.random.default_rng(1)
    for gamma in rng.uniform(1.01, 3.2, 20):
        params = ModelParameters(R=rng.uniform(1, 50), T=rng.uniform(0.5, 30), L=rng.uniform(3, 30))
        q = rng.uniform(0.0, 2.0, 50)
        b = bounce(gamma)
        contact = -(2 * math.pi - b.tau0) * coefficients(q, gamma, params).B ** 2 * \
            coefficients(q, gamma, params).D0
        flight = (sigma_eff(q, gamma, params) - contact) / b.tau0
        plus, _ = sigma_pm(q, gamma, params)
        clear = np.abs(plus.real) > 1e-9
        assert np.all(np.sign(flight[clear]) == np.sign(plus.real[clear]))


def test_sigma_pm_solves_characteristic_equation():
    q = np.linspace(0.0, 2.0, 11)
    gamma = 1.4
    c = coefficients(q, gamma, PAPER)
    lbar, mbar, nbar = flight_averages(q, gamma, PAPER)
    plus, minus = sigma_pm(q, gamma, PAPER)
    for s in (plus, minus):
        residual = s**2 + (c.B + 1j * (c.C - lbar)) * s + (c.D - mbar) + 1j * (c.E - nbar)
        assert np.allclose(residual, 0.0, atol=1e-12)
    assert np.all(plus.real >= minus.real)


def test_vectorised_over_q():
    q = np.linspace(0.0, 1.0, 12).reshape(3, 4)
    out = sigma_eff(q, 1.2, PAPER)
    assert out.shape == (3, 4)
    assert out[1, 2] == float(sigma_eff(q[1, 2], 1.2, PAPER))


@pytest.mark.parametrize("kwargs, name", [({"R": 0.0}, "R"), ({"R": -1.0}, "R"), ({"T": 0.0}, "T"),
                                          ({"L": -5.0}, "L"), ({"T": math.nan}, "T"),
                                          ({"m": 0}, "m"), ({"m": 1.5}, "m"), ({"chi": -0.1}, "chi")])
def test_bad_parameters(kwargs, name):
    with pytest.raises(ParameterError) as info:
        ModelParameters(**kwargs)
    assert info.value.name == name
    assert name in info.value.allowed


@pytest.mark.parametrize("q", [-0.1, math.nan, [0.1, -1.0]])
def test_bad_wavenumber(q):
    with pytest.raises(ParameterError) as info:
        sigma_eff(q, 1.2, PAPER)
    assert info.value.name == "q" and "0 <= q" in info.value.allowed
