"""The solver against closed forms: a resting bed, a sound wave, a shear wave.

Each compares a short run with :mod:`pyanalysis.continuum` and checks
that the error falls under refinement at the order of the scheme.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from casetools import switch_off_gravity
from scipy.optimize import curve_fit

from pyanalysis.continuum import hydrostatic_density, shear_decay_rate, sound_speed, standing_wave
from pyanalysis.foam import (
    box_field,
    list_times,
    make_case,
    read_field,
    read_probes,
    run_case,
    write_internal_field,
)

T, R, H, L = 10.0, 10.0, 10.0, 10.0
NU = 1 / R


def cell_heights(nz: int) -> np.ndarray:
    return (np.arange(nz) + 0.5) * H / nz


def observed_order(errors: list[float], ratio: float = 2.0) -> list[float]:
    return [math.log(abs(a / b), ratio) for a, b in zip(errors, errors[1:])]


# --- A bed at rest: Gamma = 0, hydrostatic profile --------------------------

def run_rest(tmp_path: Path, b: float, nz: int, form: str) -> tuple[float, float]:
    """Max |U| and max relative density error after two periods at rest."""
    nx = 4
    case = make_case(tmp_path / f"rest_b{b}_nz{nz}_{form}", Gamma=0.0, b=b, nx=nx, nz=nz,
                     periods=2, averageFrom=1, writeEvery=2, equationForm=form)
    rho = hydrostatic_density(cell_heights(nz), T=T, b=b, g=1.0, H=H, mean_density=1.0)
    write_internal_field(case, "rho", np.repeat(rho, nx))
    run_case(case)
    last = list_times(case)[-1]
    speed = float(np.abs(read_field(case, last, "U")).max())
    final = box_field(read_field(case, last, "rho"), nx, nz)
    return speed, float(np.abs(final / rho[:, None] - 1).max())


@pytest.mark.parametrize("b", [0.0, 0.5])
def test_rest_state_is_the_discrete_balance_of_the_velocity_form(tmp_path: Path,
                                                                 b: float) -> None:
    """The hydrostatic bed has de/dz = -g exactly, and the velocity form's balance
    on a face is the same difference of e: sampled at the cell centres, the
    analytic profile stays at rest to round-off."""
    c = float(sound_speed(1.0, T, b))
    for nz in (16, 32):
        speed, density_error = run_rest(tmp_path, b, nz, "velocity")
        assert speed < 1e-10 * c
        assert density_error < 1e-10  # the fields are written to 12 digits


@pytest.mark.parametrize("b", [0.0, 0.5])
def test_rest_state_keeps_the_hydrostatic_profile_in_the_momentum_form(tmp_path: Path,
                                                                       b: float) -> None:
    coarse = run_rest(tmp_path, b, 16, "momentum")
    fine = run_rest(tmp_path, b, 32, "momentum")
    c = float(sound_speed(1.0, T, b))
    for speed, density_error in (coarse, fine):
        # The analytic profile differs from the discrete balance of P by
        # O(dz^2): the bed adjusts with a spurious speed far below the sound speed.
        assert speed < 1e-3 * c
        assert density_error < 3e-4
    # ... and the adjustment shrinks with the cells (about second order).
    assert fine[0] < 0.5 * coarse[0]


# --- A standing sound wave without gravity ------------------------------------

def standing_wave_error(tmp_path: Path, nz: int, b: float) -> float:
    """Relative error of the frequency of the first vertical mode."""
    # Small steps: at an acoustic Courant number of 2 the Euler step alone
    # shifts the frequency by about -2e-3 (the speed-accuracy study measures it).
    case = make_case(tmp_path / f"sound_b{b}_nz{nz}", Gamma=0.0, b=b, nx=2, nz=nz,
                     periods=3, averageFrom=1, writeEvery=3, sideWalls="cyclic",
                     samplesPerPeriod=1000, maxAcousticCo=0.5)
    switch_off_gravity(case)
    k, rho0, amplitude = math.pi / H, 1.0, 1e-3
    density = rho0 * (1 + amplitude * np.cos(k * cell_heights(nz)))
    write_internal_field(case, "rho", np.repeat(density, 2))
    run_case(case)

    probes = read_probes(case, "rho")
    quarter = int(np.argmin(np.abs(probes.locations[:, 2] - H / 4)))
    signal = probes.values[:, quarter] - rho0
    exact = standing_wave(k, T=T, b=b, rho0=rho0, nu=NU)

    def wave(t, a, decay, omega, phase):
        return a * np.exp(-decay * t) * np.cos(omega * t + phase)

    fit, _ = curve_fit(wave, probes.time, signal,
                       p0=[amplitude * rho0 / math.sqrt(2), exact.decay, exact.omega, 0.0])
    return fit[2] / exact.omega - 1


@pytest.mark.parametrize("b", [0.0, 0.3])
def test_sound_wave_frequency_converges_at_second_order(tmp_path: Path, b: float) -> None:
    """c = sqrt(T)/(1 - b rho0): b = 0.3 raises the frequency by 1.43."""
    errors = [standing_wave_error(tmp_path, nz, b) for nz in (16, 32, 64)]
    assert abs(errors[0]) < 1e-2
    assert min(observed_order(errors)) > 1.6


# --- A shear wave without gravity ---------------------------------------------

def shear_wave_error(tmp_path: Path, nz: int) -> float:
    """Relative error of the decay rate nu k^2 of u_x = sin(k z)."""
    case = make_case(tmp_path / f"shear_nz{nz}", Gamma=0.0, nx=2, nz=nz, periods=2,
                     averageFrom=1, writeEvery=2, sideWalls="cyclic", samplesPerPeriod=2000)
    switch_off_gravity(case)
    k = math.pi / H
    velocity = np.zeros((2 * nz, 3))
    velocity[:, 0] = np.repeat(1e-2 * np.sin(k * cell_heights(nz)), 2)
    write_internal_field(case, "U", velocity)
    run_case(case)

    probes = read_probes(case, "U")
    centre = int(np.argmin(np.abs(probes.locations[:, 2] - H / 2)))
    slope = np.polyfit(probes.time, np.log(probes.values[:, centre, 0]), 1)[0]
    return -slope / shear_decay_rate(k, NU) - 1


def test_shear_wave_decays_at_nu_k2_with_second_order_error(tmp_path: Path) -> None:
    errors = [shear_wave_error(tmp_path, nz) for nz in (16, 32, 64)]
    assert abs(errors[0]) < 5e-3
    assert min(observed_order(errors)) > 1.7
