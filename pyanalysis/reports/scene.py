"""The scenes' report: the paper's Fig. 2a (probe signal) and 2b (mean flow), and summary.json.

Every number comes from :mod:`pyanalysis.measures.scene`, through
:func:`pyanalysis.experiments.scenes.measure_scenes`; this module draws.  Matplotlib runs
with the non-interactive Agg backend, so no display is needed.
"""

from __future__ import annotations

import logging
import math
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")  # before pyplot is imported: no display is needed
import matplotlib.pyplot as plt
import numpy as np

from pyanalysis.experiments.scenes import measure_scenes
from pyanalysis.jsonout import output_folder, save_figure
from pyanalysis.jsonout import write as write_json
from pyanalysis.measures.scene import SceneMeasures

__all__ = ["FIGURES", "plot_probe", "plot_mean_flow", "write_report"]

logger = logging.getLogger(__name__)

#: Figure files per scene: (probe signal, mean flow).  The paper shows the
#: probe at Gamma = 0.9 (its Fig. 2a) and the mean flow at 1.2 (Fig. 2b).
FIGURES: dict[str, tuple[str, str]] = {
    "bouncing": ("fig2a.png", "fig2b_bouncing.png"),
    "convection": ("fig2a_convection.png", "fig2b.png"),
}
#: Periods shown in the close-up of the probe signal.
CLOSE_UP_PERIODS = 4


def plot_probe(path: str | Path, measures: SceneMeasures) -> Path:
    """v_z at the centre probe against time, with the drive's phase (Fig. 2a).

    The top panel shows the whole run; the bottom one the last periods, with
    the drive's acceleration ``Gamma sin t`` on a second axis and its zero
    crossings upward marked.

    Returns
    -------
    Path
        The written PNG.
    """
    s = measures.summary
    t_periods = measures.probe_time / (2 * math.pi)
    probe = s["probe"]
    fig, (whole, close) = plt.subplots(2, 1, figsize=(7.0, 5.2), layout="constrained")
    whole.plot(t_periods, measures.probe_vz, lw=0.5, color="C0")
    whole.axvline(s["spin_up_periods"], color="0.5", ls=":", lw=0.8)
    whole.set_ylabel(r"$v_z$ at the centre")
    whole.set_xlabel(r"$t/2\pi$ (drive periods)")
    whole.set_title(rf"{s['scene']}: $\Gamma = {s['Gamma']:g}$, {s['mesh'][0]}$\times${s['mesh'][1]}; "
                    rf"tone $\omega/\omega_d = {probe['omega_over_drive']:.4f}$, "
                    rf"amplitude {probe['amplitude']:.3g}, phase {probe['phase_to_drive']:+.2f} rad",
                    fontsize=9)

    start = max(0.0, t_periods[-1] - CLOSE_UP_PERIODS)
    shown = t_periods >= start
    close.plot(t_periods[shown], measures.probe_vz[shown], lw=1.0, color="C0", label=r"$v_z$")
    close.set_xlabel(r"$t/2\pi$")
    close.set_ylabel(r"$v_z$")
    drive_axis = close.twinx()
    td = np.linspace(start, t_periods[-1], 800)
    drive_axis.plot(td, s["Gamma"] * np.sin(2 * math.pi * td), color="C3", lw=0.8, ls="--",
                    label=r"drive $\Gamma \sin t$")
    drive_axis.set_ylabel(r"plate acceleration $\Gamma \sin t$", color="C3")
    for k in np.arange(math.ceil(start), math.floor(t_periods[-1]) + 1):
        close.axvline(k, color="C3", lw=0.5, ls=":")
    lines = close.get_lines()[:1] + drive_axis.get_lines()
    close.legend(lines, [ln.get_label() for ln in lines], loc="upper right", fontsize=8,
                 frameon=False)
    out = Path(path)
    save_figure(fig, out, dpi=150)
    plt.close(fig)
    logger.info("wrote %s", out)
    return out


def plot_mean_flow(path: str | Path, measures: SceneMeasures, arrows: int = 16) -> Path:
    """Period-averaged velocity arrows over the stream function (Fig. 2b).

    The arrows are the mass-flux-weighted mean velocity <rho U>/<rho>; the
    colours the stream function of the mean mass flux <rho U>.

    Parameters
    ----------
    path : str or Path
        Output image (PNG).
    measures : SceneMeasures
        A measured scene.
    arrows : int
        Arrows along each side of the box.

    Returns
    -------
    Path
    """
    s = measures.summary
    flow = measures.mean_flow
    nz, nx = flow.psi.shape
    step_x, step_z = max(1, nx // arrows), max(1, nz // arrows)
    pick = (slice(step_z // 2, None, step_z), slice(step_x // 2, None, step_x))
    limit = flow.amplitude if flow.amplitude > 0 else 1.0
    fig, ax = plt.subplots(figsize=(6.0, 5.6), layout="constrained")
    shading = ax.contourf(measures.x, measures.z, flow.psi, levels=np.linspace(-limit, limit, 21),
                          cmap="RdBu_r")
    ax.contour(measures.x, measures.z, flow.psi, levels=[0.0], colors="k", linewidths=0.6)
    xx, zz = np.meshgrid(measures.x, measures.z)
    ax.quiver(xx[pick], zz[pick], flow.velocity[..., 0][pick], flow.velocity[..., 1][pick],
              color="k", pivot="middle", width=0.004)
    fig.colorbar(shading, ax=ax, shrink=0.8, label=r"$\psi$")
    ax.set_aspect("equal")
    ax.set_xlabel("x")
    ax.set_ylabel("z")
    mf = s["mean_flow"]
    ax.set_title(rf"{s['scene']}: $\Gamma = {s['Gamma']:g}$, mean of periods "
                 rf"{s['spin_up_periods']:g}-{s['periods']:g}: $A = \max|\psi| = {mf['A']:.3g}$, "
                 f"{mf['rolls']} roll(s) at mid-height\n"
                 r"colours: $\psi$ of $\langle\rho U\rangle$; arrows: mass-flux-weighted "
                 r"velocity $\langle\rho U\rangle/\langle\rho\rangle$"
                 f" (largest {mf['max_mean_speed']:.3g})", fontsize=8)
    out = Path(path)
    save_figure(fig, out, dpi=150)
    plt.close(fig)
    logger.info("wrote %s", out)
    return out


def write_report(out: Path, names: list[str], test: bool = False,
                 preset: str | None = None) -> dict[str, Any]:
    """Each scene's two figures and ``out/summary.json``, from its measured run.

    The measures come from :func:`pyanalysis.experiments.scenes.measure_scenes`.

    ``test`` reports the ``-test`` runs, ``preset`` the runs with that
    preset's numerics (``scene run --preset``).

    Returns
    -------
    dict
        The summary, by scene name.

    Raises
    ------
    ParameterError
        For an unknown scene, one that has not been run, or an output folder
        that cannot be written.
    """
    output_folder(out, "out")
    measured = measure_scenes(names, test, preset)
    summary: dict[str, Any] = {}
    for name, measures in measured.items():
        probe_png, flow_png = FIGURES[name]
        plot_probe(out / probe_png, measures)
        plot_mean_flow(out / flow_png, measures)
        summary[name] = measures.summary | {"figures": [probe_png, flow_png]}
    write_json(out / "summary.json", summary)
    return summary
