"""The mesh that blockMesh wrote, from ``constant/polyMesh`` (ASCII).

Only what the measures need: the number of cells, the face addressing
(owner, neighbour) and the extent of the points, all at full precision; and
the faces along x that blockMesh makes of ``sideWallGrading``.
"""

from __future__ import annotations

import logging
import re
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from pyanalysis.errors import CorruptData

__all__ = ["cell_count", "read_labels", "read_points", "mesh_depth", "graded_faces"]

logger = logging.getLogger(__name__)

_LIST_HEAD = re.compile(r"^(\d+)\s*\(", flags=re.M)


def _mesh(case: Path) -> Path:
    return Path(case) / "constant" / "polyMesh"


def cell_count(case: str | Path) -> int:
    """The number of cells, from the note that blockMesh leaves in ``owner``."""
    owner = (_mesh(Path(case)) / "owner").read_text()
    match = re.search(r"nCells:\s*(\d+)", owner)
    if match is None:
        raise CorruptData(f"{case}: cannot find nCells in constant/polyMesh/owner")
    return int(match.group(1))


def read_labels(case: str | Path, name: str) -> NDArray[np.int64]:
    """An ASCII labelList of the mesh: ``owner`` or ``neighbour``."""
    path = _mesh(Path(case)) / name
    text = path.read_text()
    head = _LIST_HEAD.search(text)
    if head is None:
        raise CorruptData(f"{path}: no ASCII label list")
    count = int(head.group(1))
    return np.array(text[head.end():].split(")", 1)[0].split()[:count], dtype=np.int64)


def read_points(case: str | Path) -> NDArray[np.float64]:
    """The mesh's points, shape (points, 3), from the ASCII ``points``."""
    path = _mesh(Path(case)) / "points"
    text = path.read_text()
    head = _LIST_HEAD.search(text)
    if head is None:
        raise CorruptData(f"{path}: no ASCII points")
    count = int(head.group(1))
    body = text[head.end():].replace("(", " ").replace(")", " ").split()
    return np.array(body[: 3 * count], dtype=float).reshape(count, 3)


def mesh_depth(case: str | Path) -> float:
    """The extent of the mesh in y: the depth of a 2D box, one cell deep."""
    return float(np.ptp(read_points(case)[:, 1]))


def graded_faces(length: float, cells: int, grading: float) -> NDArray[np.float64]:
    """The face positions across a box graded toward both walls, as blockMesh makes them.

    Each half of ``cells`` (an even number when ``grading`` > 1) expands
    geometrically from its wall to the centre, the centre cell ``grading``
    times as wide as the wall cell (system/blockMeshDict's two-section
    ``simpleGrading``); ``grading`` 1 gives uniform cells.

    Returns
    -------
    ndarray, shape (cells + 1,)
        From 0 to ``length``, mirror-symmetric about ``length/2``.
    """
    if grading == 1:
        return np.linspace(0.0, length, cells + 1)
    half = cells // 2
    if half < 2:
        widths = np.ones(half)
    else:
        widths = grading ** (np.arange(half) / (half - 1))
    left = np.concatenate([[0.0], np.cumsum(widths)]) / widths.sum() * (length / 2)
    return np.concatenate([left, length - left[-2::-1]])
