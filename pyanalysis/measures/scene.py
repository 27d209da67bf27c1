"""Measure a finished run of a scene: what the paper's Fig. 2 shows, with numbers.

The measures read what the function objects wrote and hand the arrays to the
pure functions of :mod:`pyanalysis.analysis.flow`:

- the centre probe's v_z: dominant frequency, amplitude, phase to the drive;
- the period-averaged mass flux ``rhoUMean``: stream function, circulation
  amplitude A = max |psi|, rolls; and the same for each write window
  (``rhoUMean_window``), whose history shows whether the average settled;
- the per-step extrema (``extrema``): Mach number and density ratio;
- the total mass at every step: relative drift;
- the solver log: execution and wall-clock time.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from pyanalysis.analysis.flow import (
    Tone,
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
from pyanalysis.errors import check_choice
from pyanalysis.foam.case import read_parameters
from pyanalysis.foam.fields import box_field, list_times, read_field, time_value
from pyanalysis.foam.logs import solver_times
from pyanalysis.foam.mesh import mesh_depth, read_labels
from pyanalysis.foam.parameters import CaseParameters
from pyanalysis.foam.tables import read_extrema, read_probes, read_total_mass

__all__ = ["MeanFlow", "SceneMeasures", "measure_scene"]

logger = logging.getLogger(__name__)


@dataclass(frozen=True)
class MeanFlow:
    """A mean mass flux on the box grid and what its stream function shows.

    Attributes
    ----------
    psi : ndarray, shape (nz, nx)
        Stream function of the mean mass flux.
    velocity : ndarray, shape (nz, nx, 2)
        The mass-flux-weighted mean velocity ``<rho U>/<rho>``, (x, z).
    amplitude : float
        A = max |psi|.
    rolls : int
        Sign changes of psi across x at mid-height, plus one.
    residual : float
        The flux's divergent share that psi does not carry (see
        :func:`pyanalysis.analysis.flow.solenoidal_residual`).
    """

    psi: NDArray[np.float64]
    velocity: NDArray[np.float64]
    amplitude: float
    rolls: int
    residual: float


@dataclass(frozen=True)
class SceneMeasures:
    """Everything measured on one run of a scene.

    Attributes
    ----------
    summary : dict
        JSON-ready numbers (see :func:`measure_scene`).
    probe_time, probe_vz : ndarray
        The centre probe's v_z against time.
    mean_flow : MeanFlow
        The period average over the whole averaging interval.
    x, z : ndarray
        Cell-centre coordinates of the box grid, shapes (nx,) and (nz,).
    """

    summary: dict[str, Any]
    probe_time: NDArray[np.float64]
    probe_vz: NDArray[np.float64]
    mean_flow: MeanFlow
    x: NDArray[np.float64]
    z: NDArray[np.float64]


def _mean_flow(run_dir: Path, time_name: str, suffix: str, params: CaseParameters) -> MeanFlow:
    """The mean flow of the averaged fields at a write; ``suffix`` "_window" for the window's."""
    nx, nz, L, H = params.nx, params.nz, params.width, params.height
    flux = box_field(read_field(run_dir, time_name, "rhoUMean" + suffix), nx, nz)
    rho = box_field(read_field(run_dir, time_name, "rhoMean" + suffix), nx, nz)
    fx, fz = flux[..., 0], flux[..., 2]
    faces = params.x_faces
    psi = stream_function(fx, fz, L, H, params.periodic, faces)
    velocity = np.stack([fx, fz], axis=-1) / rho[..., None]
    return MeanFlow(psi=psi, velocity=velocity, amplitude=circulation_amplitude(psi),
                    rolls=roll_count(psi, periodic_x=params.periodic),
                    residual=solenoidal_residual(fx, fz, psi, L, H, faces))


def _face_flux_x(run_dir: Path, time_name: str, nx: int, nz: int) -> NDArray[np.float64]:
    """``phiMean`` through the faces normal to x, shape (nz, nx + 1); 0 on the walls."""
    owner, neighbour = read_labels(run_dir, "owner"), read_labels(run_dir, "neighbour")
    phi = read_field(run_dir, time_name, "phiMean")
    owner = owner[: neighbour.size]
    # Neighbours in the same row of the box are x-neighbours, owner on the left.
    across_x = owner // nx == neighbour // nx
    faces = np.zeros((nz, nx + 1))
    row, column = owner[across_x] // nx, owner[across_x] % nx + 1
    faces[row, column] = phi[: neighbour.size][across_x]
    return faces


def _per_period_max(t: NDArray[np.float64], values: NDArray[np.float64], period: float,
                    from_time: float) -> float:
    """The median over whole periods after ``from_time`` of each period's maximum."""
    index = np.floor((t - from_time) / period).astype(int)
    keep = index >= 0
    peaks = [values[keep][index[keep] == k].max() for k in np.unique(index[keep])]
    return float(np.median(peaks)) if peaks else math.nan


def _tone_summary(tone: Tone, omega_drive: float, t_start: float) -> dict[str, Any]:
    # The tone was fitted in drive time omega t: its frequency is relative to the drive.
    return {"omega": tone.omega * omega_drive, "omega_over_drive": tone.omega,
            "amplitude": tone.amplitude,
            "phase_to_drive": tone.phase, "mean": tone.mean,
            "sine_fraction": tone.sine_fraction, "from_period": t_start * omega_drive / (2 * math.pi)}


def measure_scene(run_dir: str | Path, name: str | None = None) -> SceneMeasures:
    """Measure a finished run of a scene.

    Parameters
    ----------
    run_dir : path
        The run's folder (the scene, or its ``test`` folder): a 2D box.
    name : str, optional
        The scene's name for the summary; the folder's by default.

    Returns
    -------
    SceneMeasures
        ``summary`` holds: Gamma, mesh, box, periods, ``spin_up_periods``;
        ``probe`` (the centre probe's v_z tone, after the spin-up, or over
        the whole record when fewer than two periods follow it);
        ``mean_flow`` (A, rolls, q, from the period-averaged mass flux);
        ``settling`` (A and rolls of every write window, and of the running
        period average at each write); ``mach`` and ``density_ratio`` (the
        largest over all steps, and the median of the per-period maxima
        after the spin-up); ``mass`` (relative drift); solver times.
    """
    run_dir = Path(run_dir)
    params = read_parameters(run_dir)
    check_choice("box", params.box, ("twoD",))
    omega, period = params.omega, params.period
    nx, nz = params.nx, params.nz
    L, H = params.width, params.height
    T, b = params.temperature, params.b
    periods, spin_up = params.periods, params.averageFrom

    velocity_probes = read_probes(run_dir, "U")
    centre = velocity_probes.nearest(L / 2, H / 2)
    t, vz = velocity_probes.time, velocity_probes.values[:, centre, 2]
    tone_start = spin_up * period if periods - spin_up >= 2 else 0.0
    tone = dominant_tone(t * omega, vz, t_start=tone_start * omega)

    times = list_times(run_dir)
    end = times[-1]
    periodic_x = params.periodic
    mean = _mean_flow(run_dir, end, "", params)
    face_flux = None
    if not periodic_x and (run_dir / end / "phiMean").is_file():
        face_psi = stream_function_from_faces(_face_flux_x(run_dir, end, nx, nz),
                                              mesh_depth(run_dir))
        face_flux = {"A": circulation_amplitude(face_psi), "rolls": roll_count(face_psi),
                     "closure": float(np.max(np.abs(face_psi[-1])) / circulation_amplitude(face_psi))}
    windows, running = [], []
    for name_t in times:
        written = time_value(run_dir, name_t)
        if (run_dir / name_t / "rhoUMean_window").is_file():
            w = _mean_flow(run_dir, name_t, "_window", params)
            windows.append({"end_period": written / period, "A": w.amplitude, "rolls": w.rolls})
        # The running average starts at the spin-up's end: skip its first write.
        if (run_dir / name_t / "rhoUMean").is_file() and written > spin_up * period * 1.001:
            r = _mean_flow(run_dir, name_t, "", params)
            running.append({"end_period": written / period, "A": r.amplitude, "rolls": r.rolls})
    settled = [w["A"] for w in windows if w["end_period"] > spin_up + 1e-6]

    extrema = read_extrema(run_dir)
    # c grows with rho, so |U|max/c(rho_min) bounds the Mach number; equal for b = 0.
    mach = mach_number(extrema[:, 2], extrema[:, 3], T, b)
    compression = extrema[:, 4] / extrema[:, 3]
    worst = int(np.argmax(mach))

    mass = read_total_mass(run_dir)
    cpu, clock = solver_times(run_dir)

    summary: dict[str, Any] = {
        "scene": name or run_dir.name,
        "run_dir": str(run_dir),
        "Gamma": params.Gamma,
        "R": params.R, "T": params.T, "b": b, "chi": params.chi,
        "box": {"L": L, "H": H}, "mesh": [nx, nz], "side_walls": params.sideWalls,
        "side_wall_grading": params.sideWallGrading,
        "periods": periods, "spin_up_periods": spin_up,
        "probe": {"location": velocity_probes.locations[centre].tolist(), "field": "U_z",
                  **_tone_summary(tone, omega, tone_start),
                  "half_range": 0.5 * float(np.ptp(vz[t >= tone_start]))},
        "mean_flow": {"field": "rhoUMean", "time": time_value(run_dir, end),
                      "A": mean.amplitude, "rolls": mean.rolls,
                      "q": roll_wavenumber(mean.rolls, L) if mean.rolls else None,
                      "solenoidal_residual": mean.residual,
                      "max_mean_speed": float(np.max(np.linalg.norm(mean.velocity, axis=-1))),
                      # Cross-check from phiMean: exact face fluxes, summed up the columns.
                      "face_flux": face_flux},
        "settling": {
            "window_periods": params.writeEvery,
            "windows": windows,
            "running_average": running,
            "A_window_spread": (float(np.std(settled) / np.mean(settled))
                                if len(settled) > 1 else None),
        },
        "mach": {"max": float(mach[worst]), "at_period": float(extrema[worst, 0] / period),
                 "typical_period_max": _per_period_max(extrema[:, 0], mach, period,
                                                       spin_up * period),
                 "definition": "max|U| / c(min rho) per step; exact for b = 0"},
        "density_ratio": {"max": float(compression.max()),
                          "typical_period_max": _per_period_max(extrema[:, 0], compression,
                                                                period, spin_up * period),
                          "last_snapshot": density_ratio(read_field(run_dir, end, "rho"))},
        # The first total is after the first step, the earliest written.
        "mass": {"initial": float(mass.values[0]), "final": float(mass.values[-1]),
                 "relative_drift": float((mass.values[-1] - mass.values[0]) / mass.values[0]),
                 "max_relative_deviation": float(np.max(np.abs(mass.values - mass.values[0]))
                                                 / mass.values[0])},
        "solver_execution_time_s": cpu,
        "wall_time_s": clock,
    }
    x, z = params.cell_centres
    return SceneMeasures(summary=summary, probe_time=t, probe_vz=vz, mean_flow=mean, x=x, z=z)
