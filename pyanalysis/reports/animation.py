"""One period of a case as a GIF: density and velocity.

Draws the frames that :func:`pyanalysis.experiments.animation.run_period`
ran and read; nothing here runs or reads a case.
"""

from __future__ import annotations

import logging
import os
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")  # before pyplot is imported: no display is needed
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.animation import FuncAnimation, PillowWriter

from pyanalysis.experiments.animation import PeriodFrames

__all__ = ["draw_period"]

logger = logging.getLogger(__name__)


def draw_period(period: PeriodFrames, out_gif: Path) -> Path:
    """A GIF of the frames of one period: density as colour, velocity as arrows."""
    params = period.params
    nx, nz = params.nx, params.nz
    L, H = params.L, params.H
    data = list(zip(period.times, period.density, period.velocity))
    fig, ax = plt.subplots(figsize=(5, 4.6))
    vmax = max(float(d[1].max()) for d in data)
    image = ax.imshow(data[0][1], origin="lower", extent=(0, L, 0, H), cmap="viridis",
                      vmin=0, vmax=vmax)
    fig.colorbar(image, ax=ax, label=r"$\rho$")
    step = max(1, nx // 16)
    x, z = params.cell_centres
    # One arrow length for the whole film, keyed to a round speed near the largest
    speed = max(float(np.hypot(d[2][..., 0], d[2][..., 2]).max()) for d in data)
    key = float(10 ** np.floor(np.log10(speed))) if speed > 0 else 1.0
    arrows = ax.quiver(x[::step], z[::step], data[0][2][::step, ::step, 0],
                       data[0][2][::step, ::step, 2], color="white", scale=10 * key,
                       scale_units="width")
    ax.quiverkey(arrows, 0.8, 1.06, key, rf"$|U|$ = {key:g} g/$\omega$", labelpos="E",
                 coordinates="axes", fontproperties={"size": 7})
    title = ax.set_title("", loc="left", fontsize=8)
    ax.set_xlabel("x (g/$\\omega^2$)")
    ax.set_ylabel("z (g/$\\omega^2$)")

    def draw(i: int) -> Any:
        t, rho, U = data[i]
        image.set_data(rho)
        arrows.set_UVC(U[::step, ::step, 0], U[::step, ::step, 2])
        title.set_text(rf"$\Gamma$ = {params.Gamma:g}, {nx}x{nz}, "
                       f"phase t/T = {t / params.period - period.start:.2f}")
        return image, arrows, title

    # Whole or not at all: the writer fills a file of its own, renamed when done
    part = out_gif.with_name(f".{out_gif.stem}.part{out_gif.suffix}")
    try:
        FuncAnimation(fig, draw, frames=len(data)).save(part, writer=PillowWriter(fps=8))
        os.replace(part, out_gif)
    finally:
        part.unlink(missing_ok=True)
        plt.close(fig)
    return out_gif
