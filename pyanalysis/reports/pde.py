"""Figures of the PDE's own stability: the maps and the three levels of theory.

The paper's two onsets (eq. 11 averaged, eq. 9 by Floquet) are drawn over
the PDE's map where the map's axis is one of their parameters (T, R, chi);
they do not depend on the box height H or on b.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from pyanalysis.jsonout import save_figure

if TYPE_CHECKING:
    from pyanalysis.pde.maps import LevelRow, StabilityMap

__all__ = ["plot_map", "plot_levels", "plot_weak_dissipation", "plot_bifurcation"]


def _paper_onsets(axis: str, values: list[float], base: dict[str, float],
                  L: float) -> dict[str, list[float]]:
    """Gamma_c of m = 1 from eq. 11 and eq. 9 at each value of the axis (NaN: none)."""
    from pyanalysis.theory.onset import Method, onset
    from pyanalysis.theory.stability import ModelParameters

    curves: dict[str, list[float]] = {"averaged (eq. 11)": [], "Floquet of eq. 9": []}
    for value in values:
        settings = {"R": base["R"], "T": base["T"], "chi": base["chi"]}
        if axis in settings:
            settings[axis] = value
        params = ModelParameters(L=L, m=1, **settings)
        methods: tuple[Method, ...] = ("averaged", "floquet")
        for label, method in zip(curves, methods):
            result = onset(params, method, xtol=1e-4)
            curves[label].append(result.gamma_c if result.found else math.nan)
    return curves


def plot_map(table: StabilityMap, path: str | Path) -> Path:
    """The largest exponent over (Gamma, axis), its zero contour and the paper's onsets."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.colors import TwoSlopeNorm

    from pyanalysis.pde.maps import exponent_grid

    path = Path(path)
    axis, values, gammas = table.axis, table.values, table.gammas
    grid = exponent_grid(table)
    fig, ax = plt.subplots(figsize=(7, 4.8))
    finite = grid[np.isfinite(grid)]
    low = min(float(finite.min()), -1e-3) if finite.size else -1.0
    high = max(float(finite.max()), 1e-3) if finite.size else 1.0
    mesh = ax.pcolormesh(gammas, values, grid, shading="nearest", cmap="RdBu_r",
                         norm=TwoSlopeNorm(0.0, low, high))
    fig.colorbar(mesh, ax=ax, label="largest growth exponent (per unit time)")
    if finite.size and finite.min() < 0 < finite.max() and min(grid.shape) > 1:
        ax.contour(gammas, values, grid, levels=[0.0], colors="k", linewidths=1.5)
    for (label, curve), style in zip(_paper_onsets(axis, values, table.base,
                                                    table.L).items(), ("--", ":")):
        ax.plot(curve, values, "k" + style, label=f"paper's onset, m = 1, {label}")
    if axis in ("H", "T", "R") and min(values) > 0:
        ax.set_yscale("log")
    ax.set_xlabel("Gamma")
    ax.set_ylabel(axis)
    ax.set_title(f"PDE Floquet: largest exponent over m = {min(table.modes)}.."
                 f"{max(table.modes)} ({table.sides} sides, L = {table.L:g})",
                 fontsize=9)
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=7, loc="upper right")
    fig.tight_layout()
    save_figure(fig, path, dpi=120)
    plt.close(fig)
    return path


def plot_levels(rows: list[LevelRow], path: str | Path) -> Path:
    """Exponent against Gamma per mode: averaged, eq. 9 Floquet and the PDE.

    ``rows`` (from :func:`pyanalysis.pde.maps.theory_levels`) hold ``gamma``
    and, per mode, ``averaged``, ``eq9`` and ``pde`` (None where undefined)."""
    from pyanalysis.errors import ParameterError

    if not rows:
        raise ParameterError("rows", rows, "one drive or more")
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    path = Path(path)
    modes = list(rows[0].modes)
    fig, axes = plt.subplots(1, len(modes), figsize=(5 * len(modes), 4), sharey=True,
                             squeeze=False)
    axes = axes[0]
    gammas = [r.gamma for r in rows]
    for ax, m in zip(axes, modes):
        for key, label, style in (("averaged", "averaged coefficients (max over q)", "--"),
                                  ("eq9", "Floquet of eq. 9 (max over q)", ":"),
                                  ("pde", "PDE Floquet (this model)", "-o")):
            values = [math.nan if (v := getattr(r.modes[m], key)) is None else v for r in rows]
            ax.plot(gammas, values, style, ms=3, label=label)
        ax.axhline(0.0, color="k", lw=0.8)
        ax.set_title(f"m = {m}")
        ax.set_xlabel("Gamma")
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("growth exponent (per unit time)")
    axes[0].legend(fontsize=7)
    fig.tight_layout()
    save_figure(fig, path, dpi=120)
    plt.close(fig)
    return path


def plot_weak_dissipation(series: dict[str, list[tuple[float, float]]],
                          path: str | Path) -> Path:
    """The m = 1 exponent against R, one line per grid (``label: [(R, exponent)]``)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    path = Path(path)
    fig, ax = plt.subplots(figsize=(6, 4))
    for label, points in series.items():
        points = sorted(points)
        ax.plot([p[0] for p in points], [p[1] for p in points], "-o", ms=4, label=label)
    ax.axhline(0.0, color="k", lw=0.8)
    ax.set_xscale("log")
    ax.set_xlabel("R")
    ax.set_ylabel("largest growth exponent, m = 1 (per unit time)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    save_figure(fig, path, dpi=120)
    plt.close(fig)
    return path


def plot_bifurcation(probes: dict[float, np.ndarray], path: str | Path,
                     title: str = "") -> Path:
    """The centre probe once a period against H (``H: values``): a bifurcation diagram."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    path = Path(path)
    fig, ax = plt.subplots(figsize=(6, 4))
    for H, values in sorted(probes.items()):
        ax.plot(np.full(len(values), H), values, "k.", ms=2)
    ax.set_xlabel("box height H")
    ax.set_ylabel("w(H/2) at t = 0 mod 2 pi")
    ax.set_title(title, fontsize=9)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    save_figure(fig, path, dpi=120)
    plt.close(fig)
    return path
