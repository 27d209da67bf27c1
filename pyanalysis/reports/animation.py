"""One period of a finished case as a GIF: density and velocity.

The period is run anew from the case's last write, in a copy, through the
one runner (:func:`pyanalysis.foam.runner.run_case`) with its parameters
changed and checked by :func:`pyanalysis.foam.case.write_parameters`.
"""

from __future__ import annotations

import logging
import shutil
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")  # before pyplot is imported: no display is needed
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.animation import FuncAnimation, PillowWriter

from pyanalysis.errors import check_integer
from pyanalysis.foam.case import read_parameters, write_parameters
from pyanalysis.foam.fields import box_field, list_times, read_cells
from pyanalysis.foam.runner import run_case

__all__ = ["animate_case"]

logger = logging.getLogger(__name__)


def animate_case(case: Path, out_gif: Path, frames: int = 16) -> Path:
    """A GIF of one more period of a finished case: density and velocity.

    The case's last written state is copied to ``<out_gif's folder>/animation/``
    and run for one period with a write every ``1/frames`` of it; the frames
    are read through pyvista (float32 is enough for a picture).
    """
    frames = check_integer("frames", frames, 2)
    work = out_gif.parent / "animation" / case.name
    if work.exists():
        shutil.rmtree(work)
    work.mkdir(parents=True)
    for name in ("Allrun", "caseParameters", "system", "constant", "0.orig"):
        source = case / name
        (shutil.copytree if source.is_dir() else shutil.copy2)(source, work / name)
    shutil.rmtree(work / "constant" / "polyMesh", ignore_errors=True)
    last = list_times(case)[-1]
    shutil.copytree(case / last, work / last)
    params = read_parameters(case)
    period = params.period
    start = float(last) / period
    write_parameters(work, periods=round(start) + 1, writeEvery=1.0 / frames)
    run_case(work)
    nx, nz = params.nx, params.nz
    L, H = params.L, params.H
    times = [float(t) for t in list_times(work) if float(t) > float(last) + 1e-9]
    data = []
    for t in times:
        cells = read_cells(work, t)
        data.append((t, box_field(cells["rho"], nx, nz), box_field(cells["U"], nx, nz)))
    fig, ax = plt.subplots(figsize=(5, 4.6))
    vmax = max(float(d[1].max()) for d in data)
    image = ax.imshow(data[0][1], origin="lower", extent=(0, L, 0, H), cmap="viridis",
                      vmin=0, vmax=vmax)
    fig.colorbar(image, ax=ax, label="rho")
    step = max(1, nx // 16)
    x = (np.arange(nx) + 0.5) * L / nx
    z = (np.arange(nz) + 0.5) * H / nz
    arrows = ax.quiver(x[::step], z[::step], data[0][2][::step, ::step, 0],
                       data[0][2][::step, ::step, 2], color="white", scale=40)
    title = ax.set_title("")
    ax.set_xlabel("x")
    ax.set_ylabel("z")

    def draw(i: int) -> Any:
        t, rho, U = data[i]
        image.set_data(rho)
        arrows.set_UVC(U[::step, ::step, 0], U[::step, ::step, 2])
        title.set_text(f"Gamma = {params.Gamma:g}, phase t/T = {t / period - start:.2f}")
        return image, arrows, title

    FuncAnimation(fig, draw, frames=len(data)).save(out_gif, writer=PillowWriter(fps=8))
    plt.close(fig)
    return out_gif
