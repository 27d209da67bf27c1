"""The Floquet integrator against closed forms, and the Floquet onset beside the averaged one."""

import math

import numpy as np
import pytest
from scipy.linalg import expm

from pyanalysis.theory.bounce import bounce
from pyanalysis.theory.floquet import floquet_exponent, floquet_multipliers, monodromy, propagator
from pyanalysis.theory.onset import onset
from pyanalysis.theory.stability import ModelParameters, coefficients, flight_averages

PAPER = ModelParameters(R=10.0, T=10.0, L=10.0)


def const(value):
    return lambda t: np.full(t.shape, value, dtype=complex)


@pytest.mark.parametrize("a1, a0", [(0.3, 4.0), (0.2 + 0.7j, 1.5 - 0.4j), (3.0, 0.5),
                                    (0.0, 0.0), (2.0, 1.0), (-0.1, 9.0)])
def test_constant_coefficients_closed_form(a1, a0):
    """rho'' + a1 rho' + a0 rho = 0: Phi = expm(A t), eigenvalues exp(sigma_pm t)."""
    t_end = 2.3
    phi = propagator(const(a1), const(a0), t_end, n_steps=64)
    a = np.array([[0, 1], [-a0, -a1]], dtype=complex)
    assert np.allclose(phi, expm(a * t_end), rtol=1e-11, atol=1e-12)
    # Roots of sigma^2 + a1 sigma + a0 = 0, by hand; trace and determinant of Phi are the
    # sum and product of exp(sigma t), also where the roots coincide (a1 = 2, a0 = 1).
    disc = np.sqrt(complex(a1 * a1 - 4 * a0))
    mu = np.exp(np.array([-a1 + disc, -a1 - disc]) / 2 * t_end)
    assert np.trace(phi) == pytest.approx(mu.sum(), rel=1e-11, abs=1e-12)
    assert np.linalg.det(phi) == pytest.approx(mu.prod(), rel=1e-11, abs=1e-12)


def test_time_dependent_closed_form():
    """rho = exp(sin t) solves rho'' + (sin t - cos^2 t) rho = 0."""
    t_end = 5.0
    phi = propagator(const(0.0), lambda t: np.sin(t) - np.cos(t) ** 2, t_end, n_steps=2000)
    rho = phi @ np.array([1.0, 1.0])
    assert rho[0] == pytest.approx(math.exp(math.sin(t_end)), rel=1e-9)
    assert rho[1] == pytest.approx(math.cos(t_end) * math.exp(math.sin(t_end)), rel=1e-8)


def test_fourth_order_convergence():
    def end(n):
        return propagator(const(0.1), lambda t: 1.0 + 0.8 * np.cos(t), 6.0, n_steps=n)

    ref = end(4096)
    errors = [np.abs(end(n) - ref).max() for n in (32, 64, 128)]
    ratios = [errors[i] / errors[i + 1] for i in range(2)]
    assert all(13.0 < r < 19.0 for r in ratios)


def test_q_zero_closed_form():
    # At q = 0 every time-dependent term vanishes and D = D0: Re sigma = -B/2 (underdamped).
    b_coef = (math.pi / PAPER.L) ** 2 / PAPER.Rh
    assert float(floquet_exponent(0.0, 1.5, PAPER)) == pytest.approx(-b_coef / 2, rel=1e-12)


@pytest.mark.parametrize("gamma", [1.1, 2.0, 3.2])
def test_liouville_determinant(gamma):
    """det Phi = exp(-int a1) = exp(-2 pi B - i tau0 (C - <L_q>)), with <L_q> in closed form."""
    q = np.array([0.05, 0.4, 1.5])
    c = coefficients(q, gamma, PAPER)
    lbar, _, _ = flight_averages(q, gamma, PAPER)
    tau0 = bounce(gamma).tau0
    phi = monodromy(q, gamma, PAPER)
    det = np.linalg.det(phi)
    assert np.allclose(det, np.exp(-2 * math.pi * c.B - 1j * tau0 * (c.C - lbar)), rtol=1e-10)
    mu = floquet_multipliers(q, gamma, PAPER)
    assert np.allclose(mu[..., 0] * mu[..., 1], det, rtol=1e-10)
    assert np.all(np.abs(mu[..., 0]) >= np.abs(mu[..., 1]))


def test_default_steps_are_converged():
    q = np.array([0.22, 0.4, 1.0])
    coarse = floquet_exponent(q, 1.2, PAPER)
    fine = floquet_exponent(q, 1.2, PAPER, n_steps=2048)
    assert np.allclose(coarse, fine, rtol=0.0, atol=1e-11)


@pytest.mark.heavy
def test_floquet_onset_beside_averaged():
    """Both onsets for the paper's parameters.

    The Floquet onset lies above the paper's (averaged) one, and next to the onset
    of the time-weighted mean of Re sigma_+ (method "rate"): the averaging of the
    coefficients costs little; eq. (11)'s weighting is what lowers the onset.
    """
    averaged = onset(PAPER, "averaged")
    floquet = onset(PAPER, "floquet", xtol=1e-8)
    rate = onset(PAPER, "rate", xtol=1e-8)
    assert averaged.found and floquet.found and rate.found
    assert 0.03 < floquet.gamma_c - averaged.gamma_c < 0.1
    assert abs(floquet.gamma_c - rate.gamma_c) < 1e-3
    assert floquet.q_c == pytest.approx(averaged.q_c, rel=0.02)
    # At the Floquet onset the best mode neither grows nor decays from period to period.
    below = floquet_exponent(np.linspace(0.0, 1.0, 201), floquet.gamma_c - 1e-4, PAPER)
    above = float(floquet_exponent(floquet.q_c, floquet.gamma_c + 1e-4, PAPER))
    assert below.max() < 0.0 < above


def test_floquet_selects_longer_waves_at_gamma_1p2():
    """Finding, not a paper number: at Gamma = 1.2 the exact ODE's fastest-growing q is
    about 0.24, well below the averaged q_m = 0.41 (the paper's "about 0.4")."""
    from pyanalysis.theory.floquet import floquet_peak
    from pyanalysis.theory.stability import sigma_m

    exact = floquet_peak(1.2, PAPER)
    assert exact.value > 0.0
    assert 0.2 < exact.q < 0.27 < 0.4 < sigma_m(1.2, PAPER).q
