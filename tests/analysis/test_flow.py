"""pyanalysis.analysis.flow against analytic signals and fields."""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.fft

from pyanalysis.analysis.flow import (
    circulation_amplitude,
    density_ratio,
    dominant_tone,
    mach_number,
    roll_count,
    roll_wavenumber,
    solenoidal_residual,
    stream_function,
    stream_function_from_faces,
)
from pyanalysis.continuum import sound_speed
from pyanalysis.errors import ParameterError
from pyanalysis.foam.mesh import graded_faces

L, H = 10.0, 8.0


def _uneven_times(periods: float, rng: np.random.Generator) -> np.ndarray:
    # An adaptive time step: spacings vary by a factor of three.
    steps = rng.uniform(0.02, 0.06, size=int(periods * 2 * math.pi / 0.02))
    return np.cumsum(steps)


def _centres(n: int, length: float) -> np.ndarray:
    return (np.arange(n) + 0.5) * length / n


def _box(nx: int, nz: int) -> tuple[np.ndarray, np.ndarray]:
    x, z = np.meshgrid(_centres(nx, L), _centres(nz, H))
    return x, z


def _flux_of(dpsi_dz: np.ndarray, dpsi_dx: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    return dpsi_dz, -dpsi_dx


# --- dominant_tone --------------------------------------------------------

@pytest.mark.parametrize("omega", [1.0, 1.013, 0.5, 2.0])
def test_tone_frequency_amplitude_phase_of_a_sine(omega: float) -> None:
    rng = np.random.default_rng(1)
    t = _uneven_times(30, rng)
    phase = 0.7
    y = 0.3 + 2.5 * np.sin(omega * t + phase)
    tone = dominant_tone(t, y)
    assert tone.omega == pytest.approx(omega, rel=1e-6)
    assert tone.amplitude == pytest.approx(2.5, rel=1e-6)
    assert tone.mean == pytest.approx(0.3, abs=1e-6)
    assert tone.sine_fraction == pytest.approx(1.0, rel=1e-3)
    if omega == 1.0:
        assert tone.phase == pytest.approx(phase, abs=1e-6)


def test_tone_resolves_one_percent_of_the_drive_under_noise() -> None:
    # A bin of a 20-period record is 5% of the drive; the fit must do far better.
    rng = np.random.default_rng(2)
    t = _uneven_times(20, rng)
    for omega in (0.99, 1.0, 1.01):
        y = np.sin(omega * t) + 0.2 * rng.standard_normal(t.size)
        assert abs(dominant_tone(t, y).omega - omega) < 1e-3


def test_tone_of_a_square_wave_is_its_fundamental() -> None:
    rng = np.random.default_rng(3)
    t = _uneven_times(40, rng)
    y = np.sign(np.sin(t))
    tone = dominant_tone(t, y)
    assert tone.omega == pytest.approx(1.0, rel=1e-3)
    assert tone.amplitude == pytest.approx(4 / math.pi, rel=1e-2)
    assert tone.sine_fraction == pytest.approx(8 / math.pi**2, rel=1e-2)
    assert tone.phase == pytest.approx(0.0, abs=1e-2)


def test_a_signal_of_nans_is_named_as_such() -> None:
    """Before: an all-NaN signal was "too slow for the record"."""
    t = np.linspace(0.0, 20 * math.pi, 400)
    with pytest.raises(ParameterError, match="400 of 400 samples not finite"):
        dominant_tone(t, np.full_like(t, np.nan))


def test_tone_ignores_the_spin_up() -> None:
    t = np.linspace(0, 60 * math.pi, 6000)
    y = np.where(t < 20 * math.pi, 10 * np.sin(0.3 * t), np.cos(t))
    tone = dominant_tone(t, y, t_start=20 * math.pi)
    assert tone.omega == pytest.approx(1.0, rel=1e-4)
    assert tone.phase == pytest.approx(math.pi / 2, abs=1e-3)


def _harmonic_signal(t: np.ndarray) -> np.ndarray:
    # A bouncing probe: a fundamental and harmonics, so that a window cut
    # short of whole periods moves the fit.
    return np.sin(t + 0.3) + 0.4 * np.sin(2 * t) + 0.2 * np.cos(3 * t + 1.0)


def test_a_sample_rounded_a_hair_before_t_start_stays_in_the_window() -> None:
    """Before: the probes' 12 digits put the sample of t_start 4e-11 early, the window lost
    its first step, and the phase moved by a fraction of the step (first order in time)."""
    t_start = 8 * 2 * math.pi
    t = np.linspace(0.0, 12 * 2 * math.pi, 12 * 300 + 1)
    rounded = np.array([float(f"{v:.12g}") for v in t])
    assert rounded[8 * 300] < t_start
    # The exact window starts at the sample itself, however linspace rounded it
    exact = dominant_tone(t, _harmonic_signal(t), t[8 * 300])
    written = dominant_tone(rounded, _harmonic_signal(t), t_start)
    assert written.amplitude == pytest.approx(exact.amplitude, rel=1e-9)
    assert written.phase == pytest.approx(exact.phase, abs=1e-9)


def test_a_window_between_samples_converges_at_second_order() -> None:
    """t_start between samples: the interpolated first sample keeps the trapezoidal fit
    second order in the step (cut to the next sample, it was first order)."""
    t_start = 8 * 2 * math.pi + 0.37e-2
    errors = []
    for steps in (300, 600, 1200):
        # Uneven samples, none of them on t_start
        base = np.linspace(0.0, 12 * 2 * math.pi, 12 * steps + 1)
        t = base + 0.3 * (base[1] - base[0]) * np.sin(7 * base) ** 2
        t[-1] = base[-1]
        tone = dominant_tone(t, _harmonic_signal(t), t_start)
        reference = dominant_tone(np.linspace(t_start, t[-1], 200001),
                                  _harmonic_signal(np.linspace(t_start, t[-1], 200001)), t_start)
        errors.append(abs(tone.phase - reference.phase) + abs(tone.amplitude - reference.amplitude))
    assert errors[0] / errors[1] > 3.5 and errors[1] / errors[2] > 3.5


@pytest.mark.parametrize("t, y, t_start, name", [
    (np.linspace(0, 10, 100), np.ones(100), 0.0, "signal"),
    (np.linspace(0, 100, 100), np.sin(np.linspace(0, 100, 100)), 99.0, "t_start"),
    (np.linspace(0, 100, 100), np.sin(np.linspace(0, 100, 50)), 0.0, "signal"),
    (np.linspace(0, 100, 100), np.sin(np.linspace(0, 100, 100)), math.nan, "t_start"),
])
def test_tone_rejects_bad_input(t: np.ndarray, y: np.ndarray, t_start: float, name: str) -> None:
    with pytest.raises(ParameterError) as err:
        dominant_tone(t, y, t_start)
    assert err.value.name == name


# --- stream function and rolls ---------------------------------------------

@pytest.mark.parametrize("m, rolls", [(1, 1), (2, 2), (3, 3)])
def test_stream_function_of_m_rolls(m: int, rolls: int) -> None:
    x, z = _box(64, 48)
    kx, kz = m * math.pi / L, math.pi / H
    psi_exact = np.sin(kx * x) * np.sin(kz * z)
    fx, fz = _flux_of(kz * np.sin(kx * x) * np.cos(kz * z), kx * np.cos(kx * x) * np.sin(kz * z))
    psi = stream_function(fx, fz, L, H)
    assert np.max(np.abs(psi - psi_exact)) < 2e-3 * m**2
    assert circulation_amplitude(psi) == pytest.approx(np.max(np.abs(psi_exact)), rel=2e-3 * m**2)
    assert roll_count(psi) == rolls
    assert roll_wavenumber(roll_count(psi), L) == pytest.approx(kx)
    assert solenoidal_residual(fx, fz, psi, L, H) < 1e-2


def test_stream_function_converges_at_second_order() -> None:
    errors = []
    for n in (16, 32, 64):
        x, z = _box(n, n)
        kx, kz = math.pi / L, math.pi / H
        fx, fz = _flux_of(kz * np.sin(kx * x) * np.cos(kz * z), kx * np.cos(kx * x) * np.sin(kz * z))
        errors.append(np.max(np.abs(stream_function(fx, fz, L, H) - np.sin(kx * x) * np.sin(kz * z))))
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all(orders > 1.8)


@pytest.mark.parametrize("grading", [1.0, 4.0])
def test_stream_function_on_a_graded_mesh_converges_at_second_order(grading: float) -> None:
    """Cells graded toward the side walls: the same Laplacian on the cells' own widths."""
    errors = []
    for n in (16, 32, 64):
        faces = graded_faces(L, n, grading)
        x, z = np.meshgrid(0.5 * (faces[1:] + faces[:-1]), _centres(n, H))
        kx, kz = math.pi / L, math.pi / H
        # A roll whose flux is concentrated at the walls, where a graded mesh has its cells
        psi_exact = np.sin(kx * x) ** 2 * np.sin(kz * z)
        fx = kz * np.sin(kx * x) ** 2 * np.cos(kz * z)
        fz = -2 * kx * np.sin(kx * x) * np.cos(kx * x) * np.sin(kz * z)
        psi = stream_function(fx, fz, L, H, x_faces=faces)
        errors.append(np.max(np.abs(psi - psi_exact)))
        assert solenoidal_residual(fx, fz, psi, L, H, faces) < 0.1
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all(orders > 1.8)


def test_uniform_faces_give_the_sine_transform_solution() -> None:
    # The tridiagonal solve along x is the sine transform's operator: same psi.
    rng = np.random.default_rng(3)
    fx, fz = rng.normal(size=(2, 12, 20))
    faces = graded_faces(L, 20, 1.0)
    x, z = _box(20, 12)
    spectral = scipy.fft.idstn(scipy.fft.dstn(
        np.gradient(fx, H / 12, axis=0, edge_order=2)
        - np.gradient(fz, L / 20, axis=1, edge_order=2), type=2)
        / (-(2 - 2 * np.cos(np.pi * np.arange(1, 13) / 12))[:, None] / (H / 12) ** 2
           - (2 - 2 * np.cos(np.pi * np.arange(1, 21) / 20))[None, :] / (L / 20) ** 2), type=2)
    assert np.allclose(stream_function(fx, fz, L, H, x_faces=faces), spectral, rtol=0, atol=1e-12)


def test_stream_function_discards_a_divergent_part() -> None:
    # A gradient with no flux through the walls adds divergence but no curl.
    x, z = _box(64, 64)
    kx, kz = math.pi / L, math.pi / H
    fx, fz = _flux_of(kz * np.sin(kx * x) * np.cos(kz * z), kx * np.cos(kx * x) * np.sin(kz * z))
    grad_x = -kx * np.sin(kx * x) * np.cos(kz * z)
    grad_z = -kz * np.cos(kx * x) * np.sin(kz * z)
    clean = stream_function(fx, fz, L, H)
    mixed = stream_function(fx + 0.5 * grad_x, fz + 0.5 * grad_z, L, H)
    assert np.max(np.abs(mixed - clean)) < 2e-3
    assert solenoidal_residual(fx + 0.5 * grad_x, fz + 0.5 * grad_z, mixed, L, H) > 0.2


@pytest.mark.parametrize("phase", [0.0, 0.7, math.pi / 2])
def test_periodic_stream_function_of_rolls_at_any_phase(phase: float) -> None:
    # Periodic sides fix no node of psi at x = 0: rolls may sit at any phase,
    # and psi = 0 on the side walls would cut them off there.
    errors = []
    for n in (32, 64):
        x, z = _box(n, n)
        kx, kz = 2 * math.pi / L, math.pi / H
        psi_exact = np.sin(kx * x + phase) * np.sin(kz * z)
        fx, fz = _flux_of(kz * np.sin(kx * x + phase) * np.cos(kz * z),
                          kx * np.cos(kx * x + phase) * np.sin(kz * z))
        psi = stream_function(fx, fz, L, H, periodic_x=True)
        errors.append(np.max(np.abs(psi - psi_exact)))
        assert roll_count(psi, periodic_x=True) == 2
    assert errors[1] < 2e-3
    assert math.log2(errors[0] / errors[1]) > 1.8
    walled = stream_function(fx, fz, L, H)
    if phase != 0.0:
        assert np.max(np.abs(walled - psi_exact)) > 10 * errors[1]


def test_periodic_stream_function_carries_a_net_drift() -> None:
    # A horizontal shear flow, no vertical flux: psi depends on z alone.
    x, z = _box(48, 64)
    kz = math.pi / H
    psi_exact = np.sin(kz * z) + 0 * x
    fx, fz = _flux_of(kz * np.cos(kz * z) + 0 * x, np.zeros_like(x))
    psi = stream_function(fx, fz, L, H, periodic_x=True)
    assert np.max(np.abs(psi - psi_exact)) < 2e-3
    assert np.ptp(psi, axis=1).max() < 1e-12
    assert roll_count(psi, periodic_x=True) == 1


def test_sign_convention_of_the_stream_function() -> None:
    # Flux in +x along the bottom half, -x along the top: a counter-clockwise roll.
    x, z = _box(32, 32)
    kx, kz = math.pi / L, math.pi / H
    fx, fz = _flux_of(kz * np.sin(kx * x) * np.cos(kz * z), kx * np.cos(kx * x) * np.sin(kz * z))
    assert stream_function(fx, fz, L, H).max() > 0.99


def test_roll_count_ignores_noise_about_a_node() -> None:
    x, z = _box(64, 32)
    psi = np.sin(2 * math.pi * x / L) * np.sin(math.pi * z / H)
    noisy = psi + 1e-3 * np.random.default_rng(4).standard_normal(psi.shape)
    assert roll_count(noisy) == 2
    assert roll_count(np.zeros_like(psi)) == 0


def test_stream_function_rejects_bad_input() -> None:
    good = np.zeros((8, 8))
    with pytest.raises(ParameterError, match="flux_z"):
        stream_function(good, np.zeros((8, 9)), L, H)
    with pytest.raises(ParameterError, match="flux_x"):
        stream_function(np.full((8, 8), np.nan), good, L, H)
    with pytest.raises(ParameterError, match="L"):
        stream_function(good, good, -1.0, H)
    with pytest.raises(ParameterError, match="x_faces"):
        stream_function(good, good, L, H, x_faces=np.linspace(0, L, 8))
    with pytest.raises(ParameterError, match="x_faces"):
        stream_function(good, good, L, H, x_faces=np.linspace(L, 0, 9))
    with pytest.raises(ParameterError, match="x_faces"):
        stream_function(good, good, L, H, periodic_x=True, x_faces=graded_faces(L, 8, 3.0))
    with pytest.raises(ParameterError, match="threshold"):
        roll_count(good + 1, threshold=1.5)


# --- Mach number and density ---------------------------------------------

def test_sound_speed_of_the_closure() -> None:
    # c^2 = dP/drho for P = T rho/(1 - b rho), by a centred difference.
    T, b, rho = 10.0, 0.5, np.array([0.1, 0.8, 1.5])
    h = 1e-6
    pressure = lambda r: T * r / (1 - b * r)  # noqa: E731
    dp = (pressure(rho + h) - pressure(rho - h)) / (2 * h)
    assert np.allclose(sound_speed(rho, T, b) ** 2, dp, rtol=1e-8)
    assert np.allclose(sound_speed(rho, T), math.sqrt(T))


def test_mach_number_of_vectors_and_speeds() -> None:
    u = np.array([[3.0, 0.0, 4.0], [0.0, 0.0, 0.0]])
    rho = np.array([1.0, 2.0])
    assert np.allclose(mach_number(u, rho, T=25.0), [1.0, 0.0])
    assert np.allclose(mach_number(np.array([5.0, 5.0]), rho, T=25.0, b=0.25), [0.75, 0.5])


def test_closure_rejects_packed_or_empty_states() -> None:
    with pytest.raises(ParameterError, match="rho"):
        sound_speed(np.array([1.0, 2.0]), 10.0, b=0.5)
    with pytest.raises(ParameterError, match="T"):
        sound_speed(1.0, 0.0)
    with pytest.raises(ParameterError, match="rho"):
        density_ratio(np.array([1.0, 0.0]))


def test_density_ratio() -> None:
    assert density_ratio(np.array([[0.5, 2.0], [20.0, 1.0]])) == pytest.approx(40.0)


def test_stream_function_from_faces_is_exact() -> None:
    # The flux through each x-face is the difference of psi between its corners.
    nx, nz, depth = 20, 12, 0.5
    xc, zc = np.meshgrid(np.linspace(0, L, nx + 1), np.linspace(0, H, nz + 1))
    psi_exact = np.sin(2 * math.pi * xc / L) * np.sin(math.pi * zc / H)
    faces = depth * np.diff(psi_exact, axis=0)
    psi = stream_function_from_faces(faces, depth)
    assert np.allclose(psi, psi_exact, atol=1e-14)
    assert roll_count(psi) == 2


def test_stream_function_from_faces_agrees_with_the_cell_centred_one() -> None:
    nx, nz = 64, 48
    kx, kz = math.pi / L, math.pi / H
    xc, zc = np.meshgrid(np.linspace(0, L, nx + 1), np.linspace(0, H, nz + 1))
    corners = np.sin(kx * xc) * np.sin(kz * zc)
    x, z = _box(nx, nz)
    fx, fz = _flux_of(kz * np.sin(kx * x) * np.cos(kz * z), kx * np.cos(kx * x) * np.sin(kz * z))
    from_faces = stream_function_from_faces(np.diff(corners, axis=0), 1.0)
    assert circulation_amplitude(from_faces) == pytest.approx(
        circulation_amplitude(stream_function(fx, fz, L, H)), rel=2e-3)
