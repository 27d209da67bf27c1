"""Gamma_c and q_c: the paper's values, the root itself and the limiting cases."""

import math

import pytest

from pyanalysis import ParameterError
from pyanalysis.theory.onset import onset, onset_over_modes
from pyanalysis.theory.stability import ModelParameters, sigma_m

PAPER = ModelParameters(R=10.0, T=10.0, L=10.0)


def test_paper_onset():
    # Printed as Gamma_c ~ 1.12 and q_c = 0.22.
    r = onset(PAPER)
    assert r.found and r.kind == "crossing"
    assert abs(r.gamma_c - 1.12) <= 0.005
    assert abs(r.q_c - 0.22) <= 0.005


def test_onset_is_the_root():
    r = onset(PAPER, xtol=1e-12)
    assert abs(sigma_m(r.gamma_c, PAPER).value) < 1e-13
    assert sigma_m(r.gamma_c - 1e-8, PAPER).value < 0.0 < sigma_m(r.gamma_c + 1e-8, PAPER).value


@pytest.mark.parametrize("params", [PAPER, ModelParameters(R=2.0, T=3.0, L=10.0),
                                    ModelParameters(R=100.0, T=10.0, L=20.0, m=2)])
def test_critical_wavenumber_law(params):
    """q_c -> pi m / (sqrt(2) L) when |beta| << 2 pi T.

    With eq. (11) as the cubic a x - c (p^2 + x)^3 / Rh^2 (x = q^2), sigma = 0 and
    d sigma/dx = 0 together give x = p^2 / 2.
    """
    r = onset(params)
    assert r.q_c == pytest.approx(math.pi * params.m / (math.sqrt(2.0) * params.L), rel=0.01)


def test_lowest_mode_is_m1():
    best, modes = onset_over_modes(PAPER, 3)
    assert [r.params.m for r in modes] == [1, 2, 3]
    assert best.params.m == 1
    assert modes[0].gamma_c < modes[1].gamma_c < modes[2].gamma_c


def test_no_onset_is_reported_not_invented():
    r = onset(ModelParameters(R=1.0, T=20.0, L=10.0))
    assert not r.found and r.kind == "none" and math.isnan(r.gamma_c)
    assert "no onset" in r.message and "3.296908" in r.message


def test_short_wave_onset_of_averaged_theory():
    # L = 1: sigma_eff blows up at large q (near Gamma = 3.22 for T = 10) before any crossing.
    r = onset(ModelParameters(R=10.0, T=10.0, L=1.0))
    assert r.found and r.kind == "short-wave" and math.isinf(r.q_c)
    assert 3.2 < r.gamma_c < 3.25


def test_bad_method():
    with pytest.raises(ParameterError) as info:
        onset(PAPER, "exact")
    assert info.value.name == "method"
    with pytest.raises(ParameterError):
        onset_over_modes(PAPER, 0)
