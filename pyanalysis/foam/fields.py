"""Field files of a case: written times, cell fields, initial fields.

Two routes, chosen by the precision that the use needs:

- the ASCII field files are parsed here at full double precision, for
  conservation checks and small growth rates;
- :func:`read_cells` goes through pyvista's OpenFOAM reader, which handles
  serial and decomposed cases and every mesh but returns float32: good for
  plots and for anything that tolerates 1e-7 relative.

The template's mesh is one blockMesh hex block, so its cells are numbered
x fastest, then y, then z; :func:`box_field` uses that to return (nz, nx)
arrays.  A case that starts from a profile (a hydrostatic bed, a wave, a
seeded perturbation) gets the ``internalField`` of its ``0.orig`` replaced by
:func:`write_internal_field`, its boundary conditions left as they are.
"""

from __future__ import annotations

import logging
import re
import shutil
from pathlib import Path
from typing import TypeVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pyanalysis.errors import CorruptData
from pyanalysis.foam.mesh import cell_count

__all__ = [
    "NUMBER",
    "list_times",
    "time_value",
    "read_field",
    "box_field",
    "read_cells",
    "write_internal_field",
    "is_whole_write",
    "drop_incomplete_write",
    "find_non_finite",
]

logger = logging.getLogger(__name__)

#: A number as OpenFOAM writes one.
NUMBER = re.compile(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?")
# The closing line of every file that OpenFOAM writes
_TRAILER = b"// ****"
# How C++ streams print a non-finite double: nan, -nan, inf, -inf
_NON_FINITE = re.compile(r"(?<![A-Za-z])-?(?:nan|inf)(?![A-Za-z])", re.I)


#: float64 from the files, float32 through pyvista
Real = TypeVar("Real", np.float32, np.float64)

def list_times(case: str | Path) -> list[str]:
    """The written time folders of a serial or reconstructed case, in order.

    These are names, rounded to the controlDict's ``timePrecision``; the time
    of each is :func:`time_value`.
    """
    names = []
    for d in Path(case).iterdir():
        if d.is_dir():
            try:
                float(d.name)
            except ValueError:
                continue
            names.append(d.name)
    return sorted(names, key=float)


_TIME_VALUE = re.compile(r"^value\s+([^;\s]+)\s*;", re.M)


def time_value(case: str | Path, name: str) -> float:
    """The exact time of the folder ``name``, from its ``uniform/time``.

    A folder's name is the time rounded to the controlDict's
    ``timePrecision`` (six decimals in the template); OpenFOAM writes the time
    itself, to 17 digits, in ``<name>/uniform/time``.  A folder without that
    file (``0``, or a case written by hand) has the time of its name.
    """
    path = Path(case) / name / "uniform" / "time"
    if path.is_file():
        match = _TIME_VALUE.search(path.read_text())
        if match:
            return float(match.group(1))
    return float(name)


def read_field(case: str | Path, time: str, name: str) -> NDArray[np.float64]:
    """A cell field from an ASCII field file, at full precision.

    Returns
    -------
    ndarray
        Shape ``(cells,)`` for a scalar, ``(cells, 3)`` for a vector.  A
        ``uniform`` field is returned with one row per cell of the mesh.
    """
    text = (Path(case) / time / name).read_text()
    match = re.search(r"^internalField\s+(uniform|nonuniform)\s+", text, flags=re.M)
    if match is None:
        raise CorruptData(f"{name} at {time}: no internalField")
    rest = text[match.end():]
    if match.group(1) == "uniform":
        entry = rest.split(";", 1)[0]
        if "$" in entry or "#" in entry:
            raise CorruptData(f"{name} at {time}: the value '{entry}' is a macro; read a written time")
        value = np.array([float(x) for x in NUMBER.findall(entry)])
        cells = cell_count(Path(case))
        return np.full(cells, value[0]) if value.size == 1 else np.tile(value, (cells, 1))
    head = re.match(r"List<(\w+)>\s*(\d+)\s*\(", rest)
    if head is None:
        raise CorruptData(f"{name} at {time}: binary or unknown format (need writeFormat ascii)")
    kind, count = head.group(1), int(head.group(2))
    body = rest[head.end():]
    width = {"scalar": 1, "vector": 3}[kind]
    numbers = np.array(body.replace("(", " ").replace(")", " ").split()[: count * width], dtype=float)
    return numbers if width == 1 else numbers.reshape(count, width)


def box_field(values: NDArray[Real], nx: int, nz: int, ny: int = 1) -> NDArray[Real]:
    """Reshape a cell field of the template's box mesh to ``(nz, nx[, 3])``.

    A 3D box (``ny > 1``) gives ``(nz, ny, nx[, 3])``.
    """
    if values.shape[0] != nx * ny * nz:
        raise CorruptData(f"field has {values.shape[0]} cells, box has {nx} x {ny} x {nz}")
    shape = (nz, nx) if ny == 1 else (nz, ny, nx)
    return values.reshape(shape + values.shape[1:])


def read_cells(case: str | Path, time: float | None = None,
               decomposed: bool = False) -> dict[str, NDArray[np.float32]]:
    """Cell data at a time through pyvista's OpenFOAM reader (float32).

    Parameters
    ----------
    case : path
        The case folder.
    time : float, optional
        The time to read; the latest by default.
    decomposed : bool
        Read the ``processor*`` folders instead of the reconstructed case.

    Returns
    -------
    dict
        Field name to array, plus ``"C"``, the cell centres.
    """
    import pyvista

    case = Path(case)
    marker = case / f"{case.name}.foam"
    marker.touch()
    reader = pyvista.POpenFOAMReader(str(marker))
    reader.case_type = "decomposed" if decomposed else "reconstructed"
    times = reader.time_values
    reader.set_active_time_value(times[-1] if time is None else min(times, key=lambda t: abs(t - time)))
    mesh = reader.read()["internalMesh"]
    if mesh is None:
        raise CorruptData(f"{case}: the reader found no internal mesh")
    cells = {name: np.asarray(mesh.cell_data[name]) for name in mesh.cell_data}
    cells["C"] = np.asarray(mesh.cell_centers().points)
    return cells


def write_internal_field(case: str | Path, name: str, values: ArrayLike) -> None:
    """Replace the ``internalField`` of ``case/0.orig/name`` by ``values``.

    Parameters
    ----------
    case : path
        A case made by :func:`pyanalysis.foam.make_case`, not yet run.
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
        raise CorruptData(f"{path}: no internalField entry to replace")
    path.write_text(new)
    logger.debug("wrote %d %s values into %s", len(arr), kind, path)


def _ends_whole(path: Path) -> bool:
    with path.open("rb") as handle:
        handle.seek(max(0, path.stat().st_size - 200))
        return _TRAILER in handle.read()


def is_whole_write(time_dir: Path, previous: Path | None) -> bool:
    """Whether a written time folder is whole: every file of the previous write, each
    ending with OpenFOAM's closing line (a kill during the write leaves one short)."""
    files = [f for f in time_dir.rglob("*") if f.is_file()]
    if previous is not None:
        names = {f.relative_to(time_dir) for f in files}
        if any(f.relative_to(previous) not in names for f in previous.rglob("*") if f.is_file()):
            return False
    return bool(files) and all(_ends_whole(f) for f in files)


def drop_incomplete_write(case: Path) -> None:
    """Remove the latest time folder (serial, and of each processor) if it is not whole."""
    for folder in [case, *sorted(case.glob("processor*"))]:
        times = [t for t in list_times(folder) if float(t) > 0]
        if not times:
            continue
        latest = folder / times[-1]
        previous = folder / times[-2] if len(times) > 1 else None
        if not is_whole_write(latest, previous):
            logger.warning("%s: removing the half-written time %s", case.name, latest.name)
            shutil.rmtree(latest)


def find_non_finite(case: Path) -> Path | None:
    """The first function-object table or written field holding 'nan' or 'inf', if any."""
    files = [f for f in (case / "postProcessing").rglob("*") if f.is_file()]
    files += [f for t in list_times(case) for f in (case / t).iterdir() if f.is_file()]
    return next((f for f in files if _NON_FINITE.search(f.read_text(errors="replace"))), None)
