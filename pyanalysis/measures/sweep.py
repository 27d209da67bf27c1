"""Measure one finished case of a sweep, and export its mean flow.

The scene measures (:func:`pyanalysis.measures.scene.measure_scene`: probe tone, the
period-averaged mass flux's circulation amplitude A and rolls, the per-window
history, Mach number, mass drift) are reused as they are; added here are the
growth exponent of the seeded perturbation, fitted period by period to its
density mode over the whole box (the ``modeProjection`` function object, over
a window of periods that the data choose: :mod:`pyanalysis.analysis.growth`), the trend of
A over the write windows, the cost in cell-steps, and a VTU file of the
period-averaged flow (meshio) for other tools.
"""

from __future__ import annotations

import logging
from pathlib import Path
from typing import Any, Protocol, TypedDict

import numpy as np

from pyanalysis.analysis.growth import (
    MultiplierFit,
    classify_history,
    fit_growth,
    fit_multiplier,
    mode_channels,
    mode_signal,
    per_period_rms,
)
from pyanalysis.analysis.seeding import Seed
from pyanalysis.foam.case import read_parameters
from pyanalysis.foam.fields import box_field, list_times, read_field
from pyanalysis.foam.tables import read_mode_projection, read_total_mass
from pyanalysis.measures.scene import MeanFlow, measure_scene

__all__ = ["MEAN_FLOW_VTU", "Seeded", "GrowthRecord", "MultiplierRecord", "CaseMeasures",
           "growth_signal", "growth_multiplier", "measure_case", "export_mean_flow"]

logger = logging.getLogger(__name__)

MEAN_FLOW_VTU = "meanFlow.vtu"
#: Periods always left out of the growth fit, while the bouncing state
#: settles from the uniform start: the scenes' A is constant from period 10
#: on, and with slip walls a perturbation decays more slowly (-0.031 against
#: -0.049 per unit time at 32 x 32, Gamma = 1.6) over periods 4-12 than
#: about the settled state, where the PDE's Floquet exponent is -0.046.
SKIP_PERIODS = 10


class GrowthRecord(TypedDict):
    """How a case's growth exponent was fitted: the signal, the window of
    periods (None without a fit, and then ``no_result`` says why) and the
    per-period RMS it was fitted to."""

    signal: str
    first_period: int | None
    last_period: int | None
    no_result: str | None
    period_end_time: list[float]
    period_rms: list[float]


class MultiplierRecord(TypedDict):
    """The leading multiplier by linear prediction (:func:`growth_multiplier`):
    the mode it is of, and the fit (None where there is none)."""

    m: int | None
    exponent: float | None
    stderr: float | None
    modulus: float | None
    turn_per_period: float | None
    kind: str
    order: int
    first_period: int | None
    last_period: int | None
    no_result: str | None


class CaseMeasures(TypedDict):
    """The measures of one sweep case, as its row of ``results.json`` holds them.

    Growth exponents are per unit of the case's time; ``A_windows`` is the
    scene's per-window history (:func:`pyanalysis.measures.scene.measure_scene`).
    """

    Gamma: float
    sideWalls: str
    mesh: str
    periods: float
    A: float
    A_trend: str
    A_windows: list[dict[str, Any]]
    rolls: int
    q_rolls: float | None
    growth_exponent: float | None
    growth_stderr: float | None
    growth_residual: float | None
    growth: GrowthRecord
    multiplier: MultiplierRecord
    probe_omega: float
    probe_amplitude: float
    mach_max: float
    density_ratio: float
    mean_density_ratio: float
    mass_drift: float
    cells: int
    steps: int
    cell_steps: int
    wall_time_s: float | None


class Seeded(Protocol):
    """What the measures need of a planned case: its seed (a campaign's CaseSpec has it)."""

    @property
    def seed(self) -> Seed | None: ...


def growth_signal(run_dir: Path, seed: Seed | None,
                  periodic: bool) -> tuple[str, np.ndarray, np.ndarray, dict[int, list[np.ndarray]]]:
    """The seeded density mode at every step.

    Returns
    -------
    signal, t, amplitude, channels
        A description of the signal, the times, the amplitude (of mode ``m``
        for a ``mode`` seed, else of the modes odd about x = L/2:
        :func:`pyanalysis.analysis.growth.mode_signal`) and each mode's signed
        projections (:func:`pyanalysis.analysis.growth.mode_channels`).
    """
    time, columns = read_mode_projection(run_dir)
    m = seed.m if seed is not None and seed.shape == "mode" else None
    signal, amplitude = mode_signal(columns, m, periodic)
    return signal, time, amplitude, mode_channels(columns, m, periodic)


def growth_multiplier(t: np.ndarray, channels: dict[int, list[np.ndarray]],
                      period: float) -> tuple[int | None, MultiplierFit]:
    """The leading multiplier of the slowest-decaying mode of the signal: each
    mode fitted alone (their multipliers differ), the largest exponent found."""
    fits = {m: fit_multiplier(t, parts, period, skip=SKIP_PERIODS) for m, parts in channels.items()}
    found = {m: f for m, f in fits.items() if f.found}
    if not found:
        m = next(iter(fits))
        return m, fits[m]
    m = max(found, key=lambda k: found[k].exponent)
    return m, found[m]


def export_mean_flow(run_dir: Path, time_name: str, mean: MeanFlow, nx: int, nz: int,
                     L: float, H: float, path: Path) -> None:
    """Write the period-averaged flow on the x-z plane as a VTU file (meshio).

    Cell data: ``rhoUMean`` and ``UMean`` (vectors, full precision from the
    field files), ``rhoMean``, and the stream function ``psi``.
    """
    import meshio

    xs = np.linspace(0, L, nx + 1)
    zs = np.linspace(0, H, nz + 1)
    zz, xx = np.meshgrid(zs, xs, indexing="ij")
    points = np.column_stack([xx.ravel(), np.zeros(xx.size), zz.ravel()])
    i, k = np.meshgrid(np.arange(nx), np.arange(nz))
    corner = (k * (nx + 1) + i).ravel()
    quads = np.column_stack([corner, corner + 1, corner + nx + 2, corner + nx + 1])
    data = {name: [read_field(run_dir, time_name, name)]
            for name in ("rhoUMean", "UMean", "rhoMean")}
    data["psi"] = [mean.psi.ravel()]
    meshio.write(path, meshio.Mesh(points, [("quad", quads)], cell_data=data))


def measure_case(run_dir: Path, spec: Seeded | None = None) -> CaseMeasures:
    """JSON-ready measures of a finished sweep case.

    Parameters
    ----------
    run_dir : Path
        The case folder.
    spec : CaseSpec, optional
        Its plan entry (:class:`pyanalysis.campaign.plan.CaseSpec`), for the seed.

    Returns
    -------
    CaseMeasures
        Flat numbers for the table and nested detail (``A_windows``,
        ``growth`` with the per-period RMS).
    """
    run_dir = Path(run_dir)
    scene = measure_scene(run_dir, run_dir.name)
    s = scene.summary
    params = read_parameters(run_dir)
    nx, nz = params.nx, params.nz
    L, H = s["box"]["L"], s["box"]["H"]
    seed = spec.seed if spec is not None else None

    signal, t, amplitude, channels = growth_signal(run_dir, seed, params.periodic)
    ends, rms = per_period_rms(t, amplitude, params.period)
    fit = fit_growth(ends, rms, skip=SKIP_PERIODS)
    mode, mult = growth_multiplier(t, channels, params.period)

    windows = s["settling"]["windows"]
    mass = read_total_mass(run_dir)
    cells = params.cells
    end = list_times(run_dir)[-1]
    try:
        export_mean_flow(run_dir, end, scene.mean_flow, nx, nz, L, H, run_dir / MEAN_FLOW_VTU)
    except (OSError, ValueError) as exc:
        logger.warning("%s: no VTU export: %s", run_dir.name, exc)
    flow = s["mean_flow"]
    rho_mean = box_field(read_field(run_dir, end, "rhoMean"), nx, nz)
    return {
        "Gamma": s["Gamma"], "sideWalls": s["side_walls"], "mesh": f"{nx}x{nz}",
        "periods": s["periods"],
        "A": flow["A"], "A_trend": classify_history([w["A"] for w in windows]),
        "A_windows": windows,
        "rolls": flow["rolls"], "q_rolls": flow["q"],
        "growth_exponent": fit.exponent, "growth_stderr": fit.stderr,
        "growth_residual": fit.residual,
        "growth": {"signal": signal, "first_period": fit.first_period,
                   "last_period": fit.last_period, "no_result": fit.reason,
                   "period_end_time": ends.tolist(), "period_rms": rms.tolist()},
        "multiplier": {"m": mode if mult.found else None,
                       "exponent": mult.exponent, "stderr": mult.stderr,
                       "modulus": abs(mult.multiplier) if mult.found else None,
                       "turn_per_period": abs(float(np.angle(mult.multiplier))) if mult.found else None,
                       "kind": mult.kind, "order": mult.order,
                       "first_period": mult.first_period or None,
                       "last_period": mult.last_period or None,
                       "no_result": mult.reason or None},
        "probe_omega": s["probe"]["omega_over_drive"], "probe_amplitude": s["probe"]["amplitude"],
        "mach_max": s["mach"]["max"], "density_ratio": s["density_ratio"]["max"],
        "mean_density_ratio": float(rho_mean.max() / rho_mean.min()),
        "mass_drift": s["mass"]["relative_drift"],
        "cells": cells, "steps": int(mass.time.size), "cell_steps": cells * int(mass.time.size),
        "wall_time_s": s["wall_time_s"],
    }
