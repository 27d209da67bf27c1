"""Figures of the linear theory: the paper's Fig. 1 and a stability map.

Only plotting lives here; every number comes from :mod:`pyanalysis.theory`.
Matplotlib runs with the non-interactive Agg backend, so no display is needed.
"""

from __future__ import annotations

import logging
import math
from dataclasses import replace
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")  # before pyplot is imported: no display is needed
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.ticker import NullFormatter
from tqdm import tqdm

from pyanalysis.jsonout import save_figure
from pyanalysis.theory.onset import Method, onset
from pyanalysis.theory.stability import ModelParameters, sigma_eff

__all__ = ["plot_fig1", "stability_map_data", "plot_stability_map"]

logger = logging.getLogger(__name__)

#: Parameter ranges of the stability map (each varied with the others at their base values).
MAP_RANGES: dict[str, np.ndarray] = {
    "L": np.geomspace(3.0, 40.0, 12),
    "R": np.geomspace(1.0, 300.0, 12),
    "T": np.geomspace(1.0, 100.0, 12),
}
_MAP_TICKS: dict[str, list[float]] = {"L": [3, 5, 10, 20, 40], "R": [1, 10, 100], "T": [1, 10, 100]}


def plot_fig1(path: str | Path, params: ModelParameters | None = None, *,
              q_max: float = 0.6, n: int = 31) -> Path:
    """sigma_eff(q) at Gamma = 1.05, Gamma_c and 1.2, as the paper's Fig. 1.

    Parameters
    ----------
    path : str or Path
        Output image (PNG).
    params : ModelParameters, optional
        Defaults to the paper's ``L = 10, R = T = 10``.
    q_max, n : float, int
        Wavenumber range and number of plotted points.

    Returns
    -------
    Path
        The written file.
    """
    p = params if params is not None else ModelParameters()
    crit = onset(p, "averaged")
    q = np.linspace(0.0, q_max, n)
    fig, ax = plt.subplots(figsize=(5.5, 4.0), layout="constrained")
    curves = [(1.05, "D", r"$\Gamma = 1.05$")]
    if crit.found and math.isfinite(crit.q_c):
        curves.append((crit.gamma_c, "x", rf"$\Gamma_c = {crit.gamma_c:.4f}$"))
    curves.append((1.2, "s", r"$\Gamma = 1.2$"))
    for gamma, marker, label in curves:
        ax.plot(q, sigma_eff(q, gamma, p), marker=marker, ms=4, lw=0.8, label=label)
    ax.axhline(0.0, color="k", lw=0.5)
    ax.set_xlabel(r"$q$ (units of $\omega^2/g$)")
    ax.set_ylabel(r"$\sigma_\mathrm{eff}(q)$")
    ax.set_title(rf"$L = {p.L:g},\ R = {p.R:g},\ T = {p.T:g},\ m = {p.m}$", fontsize=10)
    ax.legend(frameon=False)
    out = Path(path)
    save_figure(fig, out, dpi=150)
    plt.close(fig)
    return out


def stability_map_data(params: ModelParameters | None = None,
                       methods: tuple[Method, ...] = ("averaged", "floquet"),
                       *, progress: bool = True) -> dict[str, dict[str, np.ndarray]]:
    """Gamma_c against L, R and T, each varied about ``params``.

    Returns
    -------
    dict
        ``data[name]["values"]`` the parameter values and ``data[name][method]`` the
        critical Gamma (NaN where there is no crossing onset).
    """
    p = params if params is not None else ModelParameters()
    jobs = [(name, method) for name in MAP_RANGES for method in methods]
    total = sum(MAP_RANGES[name].size for name, _ in jobs)
    data: dict[str, dict[str, np.ndarray]] = {n: {"values": v} for n, v in MAP_RANGES.items()}
    with tqdm(total=total, desc="stability map", disable=not progress, leave=False) as bar:
        for name, method in jobs:
            gc = []
            for value in MAP_RANGES[name]:
                changed: dict[str, Any] = {name: float(value)}
                r = onset(replace(p, **changed), method)
                gc.append(r.gamma_c if r.found and r.kind == "crossing" else math.nan)
                bar.update()
            data[name][method] = np.array(gc)
    return data


def plot_stability_map(path: str | Path, params: ModelParameters | None = None,
                       methods: tuple[Method, ...] = ("averaged", "floquet"),
                       *, progress: bool = True) -> Path:
    """Three panels: Gamma_c against L, R and T (the others at their base values).

    Parameters
    ----------
    path : str or Path
        Output image (PNG).
    params : ModelParameters, optional
        Base point; defaults to ``L = 10, R = T = 10``.
    methods : tuple of str
        Onset criteria to draw (see :data:`pyanalysis.theory.onset.METHODS`).
    progress : bool
        Show a progress bar (the Floquet onsets take about a second each).

    Returns
    -------
    Path
    """
    p = params if params is not None else ModelParameters()
    data = stability_map_data(p, methods, progress=progress)
    fig, axes = plt.subplots(1, 3, figsize=(11.0, 3.6), sharey=True, layout="constrained")
    markers = {"averaged": "o", "rate": "^", "floquet": "s"}
    for ax, name in zip(axes, MAP_RANGES):
        for method in methods:
            ax.plot(data[name]["values"], data[name][method], marker=markers[method], ms=4,
                    label=method)
        ax.axvline(getattr(p, name), color="0.6", lw=0.6, ls=":")
        ax.set_xscale("log")
        ax.xaxis.set_minor_formatter(NullFormatter())
        ax.set_xticks(_MAP_TICKS[name], labels=[f"{t:g}" for t in _MAP_TICKS[name]])
        ax.set_xlabel(name)
    axes[0].set_ylabel(r"$\Gamma_c$")
    axes[0].legend(frameon=False)
    fig.suptitle(rf"onset of convection, mode $m = {p.m}$ (base $L = {p.L:g}$, "
                 rf"$R = {p.R:g}$, $T = {p.T:g}$)", fontsize=10)
    out = Path(path)
    save_figure(fig, out, dpi=150)
    plt.close(fig)
    return out
