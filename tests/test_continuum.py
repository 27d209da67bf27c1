"""The closed forms that verify the solver, checked against their equations."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import quad

from pyanalysis.continuum import hydrostatic_density, pressure, shear_decay_rate, sound_speed, standing_wave
from pyanalysis.errors import ParameterError


def test_hydrostatic_ideal_gas_is_the_barometric_law() -> None:
    z = np.linspace(0, 10, 11)
    rho = hydrostatic_density(z, T=10, b=0, g=1, H=10, mean_density=1)
    assert np.allclose(rho[1:] / rho[:-1], math.exp(-0.1), rtol=1e-14)
    assert quad(lambda h: hydrostatic_density(h, T=10, b=0, g=1, H=10, mean_density=1), 0, 10)[0] \
        == pytest.approx(10, rel=1e-12)


@pytest.mark.heavy
@pytest.mark.parametrize("b", [0.3, 0.9])
def test_hydrostatic_excluded_volume_balances_gravity(b: float) -> None:
    """dP/dz = -rho g along the implicit profile, with the requested mass."""
    T, g, H, mean = 2.0, 1.0, 10.0, 1.0
    z = np.linspace(0.5, 9.5, 19)
    step = 1e-4
    rho = hydrostatic_density(z, T=T, b=b, g=g, H=H, mean_density=mean)
    dP = (pressure(hydrostatic_density(z + step, T=T, b=b, g=g, H=H, mean_density=mean), T, b)
          - pressure(hydrostatic_density(z - step, T=T, b=b, g=g, H=H, mean_density=mean), T, b))
    assert np.allclose(dP / (2 * step), -rho * g, rtol=1e-6)
    assert np.all(b * rho < 1)
    total = quad(lambda h: float(hydrostatic_density(h, T=T, b=b, g=g, H=H, mean_density=mean)), 0, H)[0]
    assert total == pytest.approx(mean * H, rel=1e-10)


def test_hydrostatic_refuses_a_bed_denser_than_close_packing() -> None:
    with pytest.raises(ParameterError, match="mean_density"):
        hydrostatic_density([0.0], T=1, b=0.5, g=1, H=1, mean_density=2.0)


def test_standing_wave_solves_its_dispersion_relation() -> None:
    k, T, b, rho0, nu, chi = 0.7, 3.0, 0.2, 1.5, 0.05, 0.4
    wave = standing_wave(k, T=T, b=b, rho0=rho0, nu=nu, chi=chi)
    s = complex(-wave.decay, wave.omega)
    c = float(sound_speed(rho0, T, b))
    assert c == pytest.approx(math.sqrt(T) / (1 - b * rho0))
    assert abs(s**2 + nu * (1 + chi) * k**2 * s + c**2 * k**2) < 1e-12


def test_overdamped_standing_wave_is_refused() -> None:
    with pytest.raises(ParameterError, match="nu"):
        standing_wave(10.0, T=1, b=0, rho0=1, nu=10.0)


def test_shear_decay_rate() -> None:
    assert shear_decay_rate(math.pi / 10, 0.1) == pytest.approx(0.1 * math.pi**2 / 100)
