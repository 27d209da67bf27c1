"""Write initial fields that are not uniform, for seeded and verification runs.

The template's ``0.orig`` files give uniform values; a case that starts from a
profile (a hydrostatic bed, a standing wave, a seeded perturbation) gets its
``internalField`` replaced here, in the case's own ``0.orig`` before it runs.
Only the internal field changes: the boundary conditions stay the template's.
"""

from __future__ import annotations

import logging
import re
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike

__all__ = ["write_internal_field"]

logger = logging.getLogger(__name__)


def write_internal_field(case: str | Path, name: str, values: ArrayLike) -> None:
    """Replace the ``internalField`` of ``case/0.orig/name`` by ``values``.

    Parameters
    ----------
    case : path
        A case made by :func:`pyanalysis.foam.case.make_case`, not yet run.
    name : str
        ``rho`` or ``U``.
    values : array_like
        One value per cell (shape ``(cells,)``) or one vector per cell
        (``(cells, 3)``), in the mesh's cell order.
    """
    path = Path(case) / "0.orig" / name
    arr = np.asarray(values, dtype=float)
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name}: initial values must be finite")
    if arr.ndim == 1:
        kind, rows = "scalar", "\n".join(f"{v:.17g}" for v in arr)
    elif arr.ndim == 2 and arr.shape[1] == 3:
        kind, rows = "vector", "\n".join(f"({a:.17g} {b:.17g} {c:.17g})" for a, b, c in arr)
    else:
        raise ValueError(f"{name}: values of shape {arr.shape} are neither scalars nor vectors")
    text = path.read_text()
    new, count = re.subn(r"^internalField\s+[^;]*;",
                         f"internalField   nonuniform List<{kind}>\n{len(arr)}\n(\n{rows}\n)\n;",
                         text, count=1, flags=re.M)
    if count != 1:
        raise ValueError(f"{path}: no internalField entry to replace")
    path.write_text(new)
    logger.debug("wrote %d %s values into %s", len(arr), kind, path)
