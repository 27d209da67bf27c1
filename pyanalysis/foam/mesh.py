"""The mesh that blockMesh wrote, from ``constant/polyMesh`` (ASCII).

Only what the measures need: the number of cells, the face addressing
(owner, neighbour) and the extent of the points, all at full precision.
"""

from __future__ import annotations

import logging
import re
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from pyanalysis.errors import CorruptData

__all__ = ["cell_count", "read_labels", "mesh_depth"]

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


def mesh_depth(case: str | Path) -> float:
    """The extent of the mesh in y: the depth of a 2D box, one cell deep."""
    path = _mesh(Path(case)) / "points"
    text = path.read_text()
    head = _LIST_HEAD.search(text)
    if head is None:
        raise CorruptData(f"{path}: no ASCII points")
    body = text[head.end():].replace("(", " ").replace(")", " ").split()
    y = np.array(body[: 3 * int(head.group(1))], dtype=float)[1::3]
    return float(np.ptp(y))
