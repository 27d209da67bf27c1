"""A picture of a case's fields as ParaView shows them: through VTK's OpenFOAM reader.

:func:`render_snapshot` opens ``<case>/<case>.foam`` with
:class:`pyvista.OpenFOAMReader`, the reader that ParaView uses, and renders
one field of one written time off screen, with the velocity as arrows of a
stated scale.  It is the scripted twin of opening the case in ParaView; the
test that calls it checks that the reader reads every field without an error.
"""

from __future__ import annotations

import logging
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from pyanalysis.errors import CorruptData
from pyanalysis.foam.case import read_parameters

if TYPE_CHECKING:
    import pyvista

__all__ = ["open_case", "render_snapshot"]

logger = logging.getLogger(__name__)


def open_case(case: str | Path) -> pyvista.OpenFOAMReader:
    """VTK's OpenFOAM reader on ``case``, through its ``<case>.foam`` (made if missing).

    Returns
    -------
    pyvista.OpenFOAMReader
        With cell data only (no point interpolation), as the fields are stored.
    """
    import pyvista

    case = Path(case)
    marker = case / f"{case.name}.foam"
    marker.touch()
    reader = pyvista.OpenFOAMReader(str(marker))
    reader.cell_to_point_creation = False
    return reader


def render_snapshot(case: str | Path, path: str | Path, field: str = "rho",
                    time: float | None = None, arrows: int = 16,
                    size: tuple[int, int] = (900, 800)) -> Path:
    """Render ``field`` at ``time`` (the latest by default) with velocity arrows, to a PNG.

    Parameters
    ----------
    case : path
        A case with written times.
    path : path
        The PNG to write.
    field : str
        A cell field to colour by (``rho``, ``p``, ``rhoMean`` ...).
    time : float, optional
        The written time nearest to this one; the latest by default.
    arrows : int
        Arrows along the box's width (every n-th cell carries one).
    size : (int, int)
        The picture in pixels.

    Returns
    -------
    Path
        ``path``.
    """
    import pyvista

    nx = read_parameters(case).nx
    reader = open_case(case)
    times = reader.time_values
    chosen = times[-1] if time is None else min(times, key=lambda t: abs(t - time))
    reader.set_active_time_value(chosen)
    mesh = reader.read()["internalMesh"]
    if not isinstance(mesh, pyvista.UnstructuredGrid):
        raise CorruptData(f"{case}: the reader found no internal mesh")
    centres = mesh.cell_centers()
    velocity = np.asarray(mesh.cell_data["U"])
    speed = np.linalg.norm(velocity, axis=1)
    width = float(mesh.bounds[1] - mesh.bounds[0])
    step = max(1, round(nx / arrows))
    index = np.arange(mesh.n_cells)
    every = index[(index % nx % step == step // 2) & (index // nx % step == step // 2)]
    # An arrow of a tenth of the width stands for the largest speed
    scale = 0.1 * width / max(float(speed.max()), 1e-30)
    # In front of the one-cell-deep slab on both faces, which would hide them
    where = np.asarray(centres.points)[every]
    front, back = where.copy(), where.copy()
    front[:, 1] = mesh.bounds[2] - 0.01 * width
    back[:, 1] = mesh.bounds[3] + 0.01 * width
    points = pyvista.PolyData(np.vstack([front, back]))
    every = np.concatenate([every, every])
    points["U"] = velocity[every]
    arrows_mesh = points.glyph(orient="U", scale="U", factor=scale)

    plotter = pyvista.Plotter(off_screen=True, window_size=list(size))
    plotter.add_mesh(mesh, scalars=field, cmap="viridis",
                     scalar_bar_args={"title": field, "vertical": True})
    plotter.add_mesh(arrows_mesh, color="white")
    plotter.add_text(f"{Path(case).name}: {field}, and U as arrows, at t = {chosen:.6g}\n"
                     f"an arrow {0.1 * width:.3g} long is a speed of {float(speed.max()):.3g}",
                     font_size=10)
    plotter.camera_position = "xz"
    plotter.camera.parallel_projection = True
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    plotter.screenshot(str(path))
    plotter.close()
    logger.info("rendered %s of %s at t = %g to %s", field, case, chosen, path)
    return path
