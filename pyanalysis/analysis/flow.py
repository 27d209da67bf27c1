"""Measures of a simulated vibrated bed, computed from plain arrays.

Pure numpy/scipy: no files and no OpenFOAM, so every function is testable
against analytic fields.  :mod:`pyanalysis.experiments.scenes` reads a run and calls
these.  Units are the paper's (g = omega = 1), so the drive's angular
frequency is 1 unless a caller says otherwise.

Fields on the box grid are arrays of shape ``(nz, nx)`` (z the row index,
x the column index), sampled at the cell centres of a uniform mesh of
``nx x nz`` cells filling ``[0, L] x [0, H]``, as
:func:`pyanalysis.foam.box_field` returns them.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass

import numpy as np
import scipy.fft
import scipy.linalg
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import minimize_scalar

from pyanalysis.continuum import sound_speed
from pyanalysis.errors import ParameterError, check_finite, check_integer, check_positive

__all__ = [
    "Tone",
    "dominant_tone",
    "check_x_faces",
    "stream_function",
    "stream_function_from_faces",
    "solenoidal_residual",
    "circulation_amplitude",
    "roll_count",
    "roll_wavenumber",
    "mach_number",
    "density_ratio",
]

logger = logging.getLogger(__name__)


@dataclass(frozen=True)
class Tone:
    """The strongest oscillation of a signal, ``mean + amplitude sin(omega t + phase)``.

    Attributes
    ----------
    omega : float
        Angular frequency (the drive's is 1 in the paper's units).
    amplitude : float
        Amplitude of that sine (for a square wave of half-height h, 4 h/pi).
    phase : float
        Phase in (-pi, pi] of the signal's component at the drive frequency
        against the drive ``sin(omega_drive t)``: positive when it leads.
    mean : float
        The signal's mean over the fitted interval.
    sine_fraction : float
        Share of the signal's variance that the fitted sine explains (the
        fit's R^2): 1 for a pure sine, 8/pi^2 = 0.81 for a square wave.
    """

    omega: float
    amplitude: float
    phase: float
    mean: float
    sine_fraction: float


def _time_weights(t: NDArray[np.float64]) -> NDArray[np.float64]:
    """Each sample's share of the record's duration (the trapezoidal rule's weights).

    A solver's adaptive step samples a shock-carrying signal most densely
    where it is steepest; weighted by count, a fit favours those instants
    (in the solver's column at 64 cells, Gamma = 1.2, it put the centre
    probe's phase 0.044 rad and its amplitude 1% off the drive-frequency
    Fourier component over the same periods).
    """
    weights = np.empty_like(t)
    weights[1:-1] = 0.5 * (t[2:] - t[:-2])
    weights[0], weights[-1] = 0.5 * (t[1] - t[0]), 0.5 * (t[-1] - t[-2])
    return weights


def _sine_fit(t: NDArray[np.float64], y: NDArray[np.float64], omega: float,
              weights: NDArray[np.float64]) -> tuple[NDArray[np.float64], float]:
    """Least-squares ``c + a cos(omega t) + b sin(omega t)`` in the time-weighted
    norm: coefficients and weighted residual."""
    basis = np.column_stack([np.ones_like(t), np.cos(omega * t), np.sin(omega * t)])
    root = np.sqrt(weights)
    coef, *_ = np.linalg.lstsq(basis * root[:, None], y * root, rcond=None)
    residual = y - basis @ coef
    return coef, float(weights @ residual**2)


def _window_from(t: NDArray[np.float64], y: NDArray[np.float64],
                 t_start: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The samples of ``[t_start, t[-1]]``, the window beginning exactly at ``t_start``.

    A sample written at ``t_start`` is kept although the probes' rounding may
    put it a hair before (12 digits: 4e-11 early at 8 periods); where no
    sample falls on ``t_start``, one is interpolated there.  Starting at the
    first later sample instead cuts a fraction of a step off whole periods:
    the fitted amplitude and phase then move by a fraction of the step, an
    error of first order in the time step.
    """
    tolerance = 1e-10 * max(abs(t_start), 1.0)
    first = int(np.searchsorted(t, t_start - tolerance))
    time, values = t[first:], y[first:]
    if 0 < first < t.size and time[0] > t_start + tolerance:
        start = np.interp(t_start, t[first - 1:first + 1], y[first - 1:first + 1])
        time, values = np.insert(time, 0, t_start), np.insert(values, 0, start)
    return time, values


def dominant_tone(t: ArrayLike, signal: ArrayLike, t_start: float = 0.0,
                  omega_drive: float = 1.0) -> Tone:
    """Frequency, amplitude and phase of the strongest oscillation after ``t_start``.

    Parameters
    ----------
    t : array_like, shape (n,)
        Sample times, increasing; the spacing may vary (an adaptive time step).
    signal : array_like, shape (n,)
        The samples, e.g. a probe's v_z.
    t_start : float
        Where the fitted window begins (exactly: see :func:`_window_from`);
        the spin-up before it is discarded.
    omega_drive : float
        The drive's angular frequency, the reference of the phase.

    Returns
    -------
    Tone

    Raises
    ------
    ParameterError
        If fewer than 16 samples or less than one period of the tone lie
        after ``t_start``, the signal is constant, or a time or value is not
        finite.

    Notes
    -----
    Two stages.  A Hann-windowed FFT of the signal interpolated onto a
    uniform grid picks the peak bin, refined by a parabola through the log
    magnitudes of the bin and its neighbours.  That estimate seeds a
    least-squares fit of ``c + a cos(omega t) + b sin(omega t)`` to the
    samples, each weighted by its share of the record's time, minimised over
    omega within one bin: the fitted frequency is limited by the noise, not
    by the bin width ``2 pi/(t_end - t_start)``,
    so a record of a few tens of periods resolves far below 1% of the drive.
    """
    t_all = np.asarray(t, dtype=float)
    y_all = np.asarray(signal, dtype=float)
    if t_all.shape != y_all.shape or t_all.ndim != 1:
        raise ParameterError("signal", y_all.shape, f"one value per time, shape {t_all.shape}")
    t_start = check_finite("t_start", t_start)
    omega_drive = check_positive("omega_drive", omega_drive)
    finite = np.isfinite(t_all) & np.isfinite(y_all)
    if not np.all(finite):
        raise ParameterError("signal", f"{int((~finite).sum())} of {finite.size} samples "
                             "not finite", "finite times and values")
    time, y = _window_from(t_all, y_all, t_start)
    if time.size < 16:
        raise ParameterError("t_start", t_start, f"t_start < t[-16] = {t_all[-16]:.6g}"
                             if t_all.size >= 16 else "a signal of at least 16 samples",
                             "too few samples after the spin-up")
    if not np.all(np.diff(time) > 0):
        raise ParameterError("t", "not increasing", "strictly increasing sample times")
    if np.ptp(y) == 0:
        raise ParameterError("signal", float(y[0]), "a signal that varies", "constant signal")

    duration = time[-1] - time[0]
    uniform = np.linspace(time[0], time[-1], time.size)
    windowed = (np.interp(uniform, time, y) - y.mean()) * np.hanning(time.size)
    spectrum = np.abs(np.fft.rfft(windowed))
    peak = 1 + int(np.argmax(spectrum[1:-1]))
    left, centre, right = np.log(spectrum[peak - 1: peak + 2] + 1e-300)
    curvature = left - 2 * centre + right
    offset = 0.5 * (left - right) / curvature if curvature < 0 else 0.0
    bin_width = 2 * math.pi / duration
    omega_guess = (peak + offset) * bin_width * (time.size - 1) / time.size
    if omega_guess * duration < 2 * math.pi:
        raise ParameterError("t_start", t_start, f"a record of at least one period "
                             f"({2 * math.pi / omega_guess:.4g}) after t_start",
                             "the tone is too slow for the record")

    weights = _time_weights(time)
    best = minimize_scalar(lambda w: _sine_fit(time, y, w, weights)[1],
                           bounds=(omega_guess - bin_width, omega_guess + bin_width),
                           method="bounded", options={"xatol": 1e-10 * omega_guess})
    omega = float(best.x)
    (c, a, b), residual = _sine_fit(time, y, omega, weights)
    amplitude = math.hypot(a, b)
    # a cos + b sin = r sin(omega t + phase).  The phase is taken from the
    # component at the drive frequency, so that a tone a hair off the drive
    # does not make it depend on the time origin.
    (_, a_drive, b_drive), _ = _sine_fit(time, y, omega_drive, weights)
    phase = math.atan2(a_drive, b_drive)
    logger.debug("tone: FFT %.6g, fit %.8g, amplitude %.6g", omega_guess, omega, amplitude)
    spread = float(weights @ (y - weights @ y / weights.sum()) ** 2)
    return Tone(omega=omega, amplitude=amplitude, phase=phase, mean=float(c),
                sine_fraction=1.0 - residual / spread)


def _check_box(name: str, field: NDArray[np.float64]) -> None:
    if field.ndim != 2 or min(field.shape) < 3:
        raise ParameterError(name, field.shape, "a box field of shape (nz, nx), nx, nz >= 3")
    if not np.all(np.isfinite(field)):
        raise ParameterError(name, "non-finite values", "finite values")


def _box_poisson(rhs: NDArray[np.float64], x_faces: NDArray[np.float64], dz: float,
                 periodic_x: bool) -> NDArray[np.float64]:
    """Solve lap(psi) = rhs at cell centres, psi = 0 on the walls.

    The type-II sine transform diagonalises the 5-point Laplacian in z with
    that condition (its modes vanish half a cell outside the first and last
    centre); along a periodic x the Fourier transform does.  Between side
    walls each z mode leaves a tridiagonal problem in x, solved on the
    cells' own widths, so a mesh graded toward the walls is solved exactly
    too (psi mirrored through each wall).
    """
    nz, nx = rhs.shape
    kz = np.pi * np.arange(1, nz + 1) / nz
    lz = -(2 - 2 * np.cos(kz)) / dz**2
    if periodic_x:
        dx = x_faces[1] - x_faces[0]
        kx = 2 * np.pi * np.fft.fftfreq(nx)
        eigen = lz[:, None] - (2 - 2 * np.cos(kx))[None, :] / dx**2
        spectrum = scipy.fft.fft(scipy.fft.dst(rhs, type=2, axis=0), axis=1)
        return scipy.fft.idst(scipy.fft.ifft(spectrum / eigen, axis=1).real, type=2, axis=0)
    width = np.diff(x_faces)
    centres = 0.5 * (x_faces[1:] + x_faces[:-1])
    # Distances between neighbouring centres, the walls' mirror images included
    gaps = np.concatenate([[2 * (centres[0] - x_faces[0])], np.diff(centres),
                           [2 * (x_faces[-1] - centres[-1])]])
    left, right = 1 / (width * gaps[:-1]), 1 / (width * gaps[1:])
    # The mirror image carries -psi: twice the difference across a wall
    diagonal = -left - right
    diagonal[0] -= left[0]
    diagonal[-1] -= right[-1]
    spectrum = scipy.fft.dst(rhs, type=2, axis=0)
    solution = np.empty_like(spectrum)
    for k in range(nz):
        bands = np.zeros((3, nx))
        bands[0, 1:], bands[2, :-1] = right[:-1], left[1:]
        bands[1] = lz[k] + diagonal
        solution[k] = scipy.linalg.solve_banded((1, 1), bands, spectrum[k])
    return scipy.fft.idst(solution, type=2, axis=0)


def check_x_faces(x_faces: ArrayLike | None, L: float, nx: int) -> NDArray[np.float64]:
    """The cell faces along x of a box L wide with nx cells: uniform for None,
    else checked to be nx + 1 increasing positions from 0 to L."""
    if x_faces is None:
        return np.linspace(0.0, L, nx + 1)
    faces = np.asarray(x_faces, dtype=float)
    if (faces.shape != (nx + 1,) or np.any(np.diff(faces) <= 0)
            or not np.allclose(faces[[0, -1]], [0.0, L], rtol=0, atol=1e-12 * L)):
        raise ParameterError("x_faces", faces.shape, f"{nx + 1} increasing positions from 0 to L")
    return faces


def stream_function(flux_x: ArrayLike, flux_z: ArrayLike, L: float, H: float,
                    periodic_x: bool = False,
                    x_faces: ArrayLike | None = None) -> NDArray[np.float64]:
    """Stream function of a mean 2D mass flux in a box.

    Parameters
    ----------
    flux_x, flux_z : array_like, shape (nz, nx)
        The mean mass flux ``<rho U>`` at the cell centres.
    L, H : float
        Box width and height.
    periodic_x : bool
        True for periodic (cyclic) sides: psi is then periodic in x instead
        of 0 on the side walls, and carries a net drift along x, if any.
    x_faces : array_like, shape (nx + 1,), optional
        The cell faces along x, for a mesh graded toward the side walls
        (:attr:`pyanalysis.foam.parameters.CaseParameters.x_faces`); uniform
        cells by default.

    Returns
    -------
    ndarray, shape (nz, nx)
        psi at the cell centres, with ``flux_x = d psi/dz`` and
        ``flux_z = -d psi/dx``.  A maximum of psi turns counter-clockwise
        with x to the right and z up: psi = sin(pi x/L) sin(pi z/H) carries
        the flux in +x along the bottom and up the right-hand wall.

    Notes
    -----
    The mean flux is divergence-free only approximately: it is interpolated
    to the cell centres, and over a finite window the mean of d rho/dt is
    not quite zero.  Integrating ``flux_x`` in z from the bottom would carry
    that error up to a non-zero psi on the top wall and depend on the
    direction of integration.  Instead psi solves

        lap(psi) = d flux_x/dz - d flux_z/dx,   psi = 0 on the walls,

    which makes ``curl psi`` the least-squares solenoidal part of the flux
    (the Helmholtz projection for impermeable walls) and discards the
    divergent remainder; :func:`solenoidal_residual` measures how large that
    remainder was.  The derivatives are second-order central differences
    (one-sided, also second order, next to a wall), the Poisson problem is
    solved exactly by a fast sine transform in z and, along x, a Fourier
    transform (periodic sides) or a tridiagonal solve per z mode.
    """
    fx = np.asarray(flux_x, dtype=float)
    fz = np.asarray(flux_z, dtype=float)
    _check_box("flux_x", fx)
    if fz.shape != fx.shape:
        raise ParameterError("flux_z", fz.shape, f"the shape of flux_x, {fx.shape}")
    _check_box("flux_z", fz)
    L, H = check_positive("L", L), check_positive("H", H)
    nz, nx = fx.shape
    faces, dz = check_x_faces(x_faces, L, nx), H / nz
    if periodic_x:
        if not np.allclose(np.diff(faces), L / nx):
            raise ParameterError("x_faces", "graded", "uniform cells with periodic_x")
        dfz_dx = (np.roll(fz, -1, axis=1) - np.roll(fz, 1, axis=1)) / (2 * L / nx)
    else:
        dfz_dx = np.gradient(fz, 0.5 * (faces[1:] + faces[:-1]), axis=1, edge_order=2)
    vorticity = np.gradient(fx, dz, axis=0, edge_order=2) - dfz_dx
    return _box_poisson(vorticity, faces, dz, periodic_x)


def stream_function_from_faces(face_flux_x: ArrayLike, depth: float) -> NDArray[np.float64]:
    """Stream function at the cell corners from the mass fluxes through the x-faces.

    Parameters
    ----------
    face_flux_x : array_like, shape (nz, nx + 1)
        The mean mass flux through each face normal to x (mass per time,
        positive in +x), the walls' faces included, row k the cells of row k.
    depth : float
        The mesh's depth in y, by which the face areas are divided.

    Returns
    -------
    ndarray, shape (nz + 1, nx + 1)
        psi at the corners, 0 along the bottom, with the convention of
        :func:`stream_function`.  For a flux that conserves mass through
        every cell, psi is 0 along the other walls too; its top row is the
        net flux through each column of faces, the closure error.

    Notes
    -----
    Finite-volume fluxes balance exactly, so summing the x-face fluxes up a
    column integrates ``d psi/dz = flux_x`` with no discretisation error:
    psi between two corners is the flux through the face that joins them.
    """
    faces = np.asarray(face_flux_x, dtype=float)
    if faces.ndim != 2 or faces.shape[1] < 2:
        raise ParameterError("face_flux_x", faces.shape, "shape (nz, nx + 1), nx >= 1")
    depth = check_positive("depth", depth)
    return np.vstack([np.zeros(faces.shape[1]), np.cumsum(faces, axis=0)]) / depth


def solenoidal_residual(flux_x: ArrayLike, flux_z: ArrayLike, psi: ArrayLike,
                        L: float, H: float, x_faces: ArrayLike | None = None) -> float:
    """Relative size of the part of a flux that ``curl psi`` does not carry.

    ``x_faces`` as for :func:`stream_function`.

    Returns
    -------
    float
        ``||F - curl psi|| / ||F||`` over the interior cells (RMS norms),
        0 for a discretely solenoidal flux up to the truncation error.
    """
    fx, fz = np.asarray(flux_x, dtype=float), np.asarray(flux_z, dtype=float)
    p = np.asarray(psi, dtype=float)
    nz, nx = p.shape
    faces = check_x_faces(x_faces, check_positive("L", L), nx)
    dz = check_positive("H", H) / nz
    inner = (slice(1, -1), slice(1, -1))
    dx_part = fx - np.gradient(p, dz, axis=0, edge_order=2)
    dz_part = fz + np.gradient(p, 0.5 * (faces[1:] + faces[:-1]), axis=1, edge_order=2)
    size = np.sqrt(np.mean(fx[inner]**2 + fz[inner]**2))
    if size == 0:
        return 0.0
    return float(np.sqrt(np.mean(dx_part[inner]**2 + dz_part[inner]**2)) / size)


def circulation_amplitude(psi: ArrayLike) -> float:
    """The mean-flow circulation amplitude A = max |psi|."""
    return float(np.max(np.abs(np.asarray(psi, dtype=float))))


def roll_count(psi: ArrayLike, threshold: float = 0.05, periodic_x: bool = False) -> int:
    """The number of rolls: sign changes of psi across x at mid-height, plus one.

    Parameters
    ----------
    psi : array_like, shape (nz, nx)
        Stream function on the box grid.
    threshold : float
        Values with ``|psi| < threshold * max |psi|`` on the mid-height line
        are taken as zero, so that noise about a node is not counted as rolls.
    periodic_x : bool
        True for periodic sides: the line closes on itself, so the rolls are
        as many as the sign changes around it (a single-signed psi, a drift,
        counts as one).

    Returns
    -------
    int
        Neighbouring rolls turn in opposite senses, so psi changes sign
        between them; 0 when psi vanishes on the whole line.
    """
    p = np.asarray(psi, dtype=float)
    _check_box("psi", p)
    threshold = check_positive("threshold", threshold)
    if threshold >= 1:
        raise ParameterError("threshold", threshold, "0 < threshold < 1")
    nz = p.shape[0]
    # Mid-height: the middle row, or the mean of the two middle rows.
    line = p[nz // 2] if nz % 2 else 0.5 * (p[nz // 2 - 1] + p[nz // 2])
    peak = np.max(np.abs(line))
    if peak == 0:
        return 0
    signs = np.sign(line[np.abs(line) >= threshold * peak])
    changes = int(np.count_nonzero(np.diff(signs)))
    if periodic_x:
        return max(changes + int(signs[-1] != signs[0]), 1)
    return changes + 1


def roll_wavenumber(rolls: int, L: float) -> float:
    """Horizontal wavenumber of ``rolls`` rolls filling a width ``L``.

    A pair of counter-rotating rolls is one wavelength, so
    ``q = 2 pi/(2 L/rolls) = pi rolls/L`` (two rolls in L = 10: q = 0.63).
    """
    return math.pi * check_integer("rolls", rolls, 1) / check_positive("L", L)


def mach_number(speed: ArrayLike, rho: ArrayLike, T: float, b: float = 0.0) -> NDArray[np.float64]:
    """Local Mach number |U|/c, c from :func:`pyanalysis.continuum.sound_speed`.

    Parameters
    ----------
    speed : array_like
        |U|, or vectors with the components along the last axis (length 3 or 2).
    rho : array_like
        Density, broadcastable against the speeds.
    T, b : float
        The closure's temperature and excluded volume.
    """
    u = np.asarray(speed, dtype=float)
    r = np.asarray(rho, dtype=float)
    if u.ndim == r.ndim + 1 and u.shape[-1] in (2, 3):
        u = np.linalg.norm(u, axis=-1)
    return u / sound_speed(r, T, b)


def density_ratio(rho: ArrayLike) -> float:
    """max(rho)/min(rho): how strongly the bed is compressed."""
    r = np.asarray(rho, dtype=float)
    if r.size == 0 or np.min(r) <= 0 or not np.all(np.isfinite(r)):
        raise ParameterError("rho", float(np.min(r)) if r.size else "empty",
                             "finite densities, all > 0")
    return float(np.max(r) / np.min(r))
