"""The sweep report's figures: A, growth exponents and roll wavenumbers against Gamma.

Every number comes from what :func:`pyanalysis.experiments.sweep_report.gather`
collected; :mod:`pyanalysis.reports.sweep` calls these.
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

from pyanalysis.experiments.sweep_report import SweepReport, simulated_rate
from pyanalysis.jsonout import save_figure

__all__ = ["PAPER_GAMMA_C", "plot_amplitude", "plot_growth", "plot_wavenumber"]

logger = logging.getLogger(__name__)

#: The paper's onset for L = 10, R = T = 10, m = 1.
PAPER_GAMMA_C = 1.12


def _finish(fig: Any, ax: Any, path: Path, ylabel: str, title: str) -> None:
    """Label a figure against Gamma and write it."""
    ax.set_xlabel(r"$\Gamma$")
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=8)
    ax.legend(fontsize=7)
    fig.tight_layout()
    save_figure(fig, path, dpi=120)
    plt.close(fig)


def _runs(sides: dict[str, list[dict[str, Any]]]) -> str:
    """The meshes and run lengths of the sweeps, for a title."""
    return "; ".join(f"{side} {rows[0]['mesh']}, {rows[0]['periods']:g} periods"
                     for side, rows in sides.items())


def plot_amplitude(path: Path, sides: dict[str, list[dict[str, Any]]],
                   onsets: dict[str, dict[str, float]]) -> None:
    """A against Gamma per side-wall choice, with the theory's Gamma_c marked."""
    fig, ax = plt.subplots(figsize=(6, 4))
    for side, rows in sides.items():
        ax.semilogy([r["Gamma"] for r in rows], [r["A"] for r in rows], "o-", label=side)
    styles = {"averaged m=1": ("C2", "--", "eq. 11"), "floquet m=1": ("C3", "--", "eq. 9"),
              "averaged m=2": ("C2", ":", "eq. 11"), "floquet m=2": ("C3", ":", "eq. 9")}
    for key, (color, style, name) in styles.items():
        m = key.split("=")[1]
        ax.axvline(onsets[key]["gamma_c"], color=color, ls=style,
                   label=rf"$\Gamma_c$ {name}, m = {m}: {onsets[key]['gamma_c']:.3f}")
    ax.axvline(PAPER_GAMMA_C, color="k", lw=0.8, label=rf"paper $\Gamma_c$ = {PAPER_GAMMA_C}")
    _finish(fig, ax, path, r"A = max $|\psi|$ of the mean mass flux",
            f"Circulation of the period-averaged flow ({_runs(sides)})")


def plot_growth(path: Path, report: SweepReport) -> None:
    """Per side-wall choice, the fitted exponents beside the three theories at their modes."""
    sides = report.sides
    fig, axes = plt.subplots(1, len(sides), figsize=(5.2 * len(sides), 4.2), squeeze=False)
    for ax, (side, rows) in zip(axes[0], sides.items()):
        rates = [simulated_rate(r) for r in rows]
        ok = [(r["Gamma"], s, e or 0.0) for r, (s, e) in zip(rows, rates) if s is not None]
        theories = report.theories[side]
        modes = theories[0].modes
        where = "k = " + ", ".join(f"{m}" for m in modes) + r" $\pi/L$"
        ax.plot(report.gammas, _nan(report.curves[side]["averaged"]), "-", color="C2",
                label="averaged coefficients (eqs. 10-11), max over q")
        ax.plot(report.gammas, _nan(report.curves[side]["eq9"]), "-", color="C3",
                label="Floquet of eq. 9, max over q")
        pde_label = ("PDE of this model (slip box: no x-uniform state with no-slip walls)"
                     if side == "noSlip" else "PDE of this model")
        ax.plot([t.gamma for t in theories], _nan([t.pde for t in theories]), "s--",
                color="C0", ms=3, label=pde_label)
        if ok:
            g, s, e = zip(*ok)
            ax.errorbar(g, s, yerr=e, fmt="o", color="k", ms=3, capsize=3, elinewidth=1.2,
                        label=f"simulation, {side}")
        ax.axhline(0, color="k", lw=0.6)
        ax.set_xlabel(r"$\Gamma$")
        ax.set_ylabel(r"growth exponent ($\omega$)")
        ax.set_title(f"{side}: {rows[0]['mesh']}, {rows[0]['periods']:g} periods; {where}",
                     fontsize=8)
        ax.legend(fontsize=6)
    fig.tight_layout()
    save_figure(fig, path, dpi=120)
    plt.close(fig)


def _nan(values: list[float | None]) -> np.ndarray:
    return np.array([math.nan if v is None else v for v in values], dtype=float)


def plot_wavenumber(path: Path, sides: dict[str, list[dict[str, Any]]], L: float,
                    gammas: np.ndarray, q_m: list[float]) -> None:
    """Roll wavenumbers against the averaged theory's q_m (m = 1) on ``gammas``."""
    fig, ax = plt.subplots(figsize=(6, 4))
    for side, rows in sides.items():
        ok = [r for r in rows if r["q_rolls"] is not None]
        ax.plot([r["Gamma"] for r in ok], [r["q_rolls"] for r in ok], "o",
                label=rf"rolls, {side}: $\pi$ rolls/L")
    ax.plot(gammas, q_m, "-", label=r"$q_m$ of eq. 11 (m = 1, vertical)")
    ax.axhline(2 * math.pi / L, color="k", lw=0.6, ls="--", label=r"$2\pi/L$")
    _finish(fig, ax, path, "wavenumber (1/length)", f"Roll wavenumbers ({_runs(sides)})")
