"""The sweep report's figures: A, growth exponents and roll wavenumbers against Gamma.

Every number comes from the sweeps' measures and :mod:`pyanalysis.theory`;
:mod:`pyanalysis.reports.sweep` calls these.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Callable
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")  # before pyplot is imported: no display is needed
import matplotlib.pyplot as plt
import numpy as np

from pyanalysis.theory import ModelParameters, sigma_m

__all__ = ["PAPER_GAMMA_C", "plot_amplitude", "plot_growth", "plot_wavenumber"]

logger = logging.getLogger(__name__)

#: The paper's onset for L = 10, R = T = 10, m = 1.
PAPER_GAMMA_C = 1.12


def _finish(fig: Any, ax: Any, path: Path, ylabel: str) -> None:
    """Label a figure against Gamma and write it."""
    ax.set_xlabel("Gamma")
    ax.set_ylabel(ylabel)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def plot_amplitude(path: Path, sides: dict[str, list[dict[str, Any]]],
                   onsets: dict[str, dict[str, float]]) -> None:
    """A against Gamma per side-wall choice, with the theory's Gamma_c marked."""
    fig, ax = plt.subplots(figsize=(6, 4))
    for side, rows in sides.items():
        ax.semilogy([r["Gamma"] for r in rows], [r["A"] for r in rows], "o-", label=side)
    styles = {"averaged m=1": ("C2", "--"), "floquet m=1": ("C3", "--"),
              "averaged m=2": ("C2", ":"), "floquet m=2": ("C3", ":")}
    for key, (color, style) in styles.items():
        ax.axvline(onsets[key]["gamma_c"], color=color, ls=style,
                   label=f"{key}: {onsets[key]['gamma_c']:.3f}")
    ax.axvline(PAPER_GAMMA_C, color="k", lw=0.8, label=f"paper {PAPER_GAMMA_C}")
    _finish(fig, ax, path, "A = max |psi| of the mean mass flux")


def plot_growth(path: Path, sides: dict[str, list[dict[str, Any]]], gammas: np.ndarray,
                floquet: dict[int, np.ndarray]) -> None:
    """The fitted growth exponents beside the largest Floquet exponents of m = 1 and 2."""
    fig, ax = plt.subplots(figsize=(6, 4))
    for side, rows in sides.items():
        ok = [r for r in rows if r["growth_exponent"] is not None]
        ax.errorbar([r["Gamma"] for r in ok], [r["growth_exponent"] for r in ok],
                    yerr=[r["growth_stderr"] or 0 for r in ok], fmt="o", capsize=2,
                    label=f"simulation, {side}")
    for m, values in floquet.items():
        ax.plot(gammas, values, "-" if m == 1 else ":", label=f"Floquet, m = {m} (max over q)")
    ax.axhline(0, color="k", lw=0.6)
    _finish(fig, ax, path, "growth exponent per unit time")


def plot_wavenumber(path: Path, sides: dict[str, list[dict[str, Any]]], L: float,
                    model: Callable[[int], ModelParameters], gammas: np.ndarray) -> None:
    """Roll wavenumbers against the averaged theory's q_m; ``model(m)`` gives its parameters."""
    fig, ax = plt.subplots(figsize=(6, 4))
    for side, rows in sides.items():
        ok = [r for r in rows if r["q_rolls"] is not None]
        ax.plot([r["Gamma"] for r in ok], [r["q_rolls"] for r in ok], "o", label=f"rolls, {side}")
    qm = [sigma_m(float(g), model(1)).q for g in gammas]
    ax.plot(gammas, qm, "-", label="q_m (averaged theory, m = 1)")
    ax.axhline(2 * math.pi / L, color="k", lw=0.6, ls="--", label="2 pi/L")
    _finish(fig, ax, path, "wavenumber")


