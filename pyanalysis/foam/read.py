"""Read what a vibrated-bed case wrote, into numpy arrays.

Two routes, chosen by the precision that the use needs:

- the function-object tables under ``postProcessing/`` (probes, total mass)
  and the ASCII field files are parsed here at full double precision, for
  conservation checks and small growth rates;
- :func:`read_cells` goes through pyvista's OpenFOAM reader, which handles
  serial and decomposed cases and every mesh but returns float32: good for
  plots and for anything that tolerates 1e-7 relative.

The template's mesh is one blockMesh hex block, so its cells are numbered
x fastest, then y, then z; :func:`box_field` uses that to return (nz, nx) arrays.
"""

from __future__ import annotations

import logging
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

__all__ = [
    "TimeSeries",
    "read_probes",
    "read_total_mass",
    "list_times",
    "read_field",
    "box_field",
    "read_cells",
]

logger = logging.getLogger(__name__)

_NUMBER = re.compile(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?")


@dataclass(frozen=True)
class TimeSeries:
    """Values sampled in time.

    Attributes
    ----------
    time : ndarray, shape (n,)
    values : ndarray, shape (n, ...)
        For probes ``(n, probes)`` for a scalar, ``(n, probes, 3)`` for a vector.
    locations : ndarray, shape (probes, 3), or empty
    """

    time: NDArray[np.float64]
    values: NDArray[np.float64]
    locations: NDArray[np.float64]


def _function_object_files(case: Path, name: str, file: str) -> list[Path]:
    """The files of a function object, one per restart, in time order."""
    folder = case / "postProcessing" / name
    files = [d / file for d in folder.iterdir() if (d / file).is_file()] if folder.is_dir() else []
    if not files:
        raise FileNotFoundError(f"no {name}/*/{file} under {case / 'postProcessing'}")
    return sorted(files, key=lambda f: float(f.parent.name))


def _read_table(files: list[Path]) -> tuple[NDArray[np.float64], list[str]]:
    """Rows of numbers of function-object tables; later restarts replace overlaps."""
    blocks: list[NDArray[np.float64]] = []
    header: list[str] = []
    for f in files:
        rows = []
        for line in f.read_text().splitlines():
            if line.startswith("#"):
                header.append(line)
            elif line.strip():
                rows.append([float(x) for x in _NUMBER.findall(line)])
        if rows:
            table = np.array(rows)
            if blocks:
                # A restart rewrites from its start time on.
                blocks[-1] = blocks[-1][blocks[-1][:, 0] < table[0, 0]]
            blocks.append(table)
    if not blocks:
        raise ValueError(f"no data rows in {files}")
    return np.concatenate(blocks), header


def read_probes(case: str | Path, field: str, function_object: str = "probes") -> TimeSeries:
    """The samples of ``field`` by a probes function object.

    Parameters
    ----------
    case : path
        The case (or run) folder.
    field : str
        ``U``, ``rho`` or ``p``.
    function_object : str
        The function object's name: ``probes`` (three fixed points) or
        ``modeProbes`` (the line across the box at mid-height).

    Returns
    -------
    TimeSeries
        ``values`` of shape ``(n, probes)`` for a scalar field and
        ``(n, probes, 3)`` for a vector field.
    """
    table, header = _read_table(_function_object_files(Path(case), function_object, field))
    locations = np.array([[float(x) for x in _NUMBER.findall(line.split("(", 1)[1])]
                          for line in header if line.startswith("# Probe ") and "(" in line])
    n_probes = len({tuple(loc) for loc in locations}) if len(locations) else table.shape[1] - 1
    values = table[:, 1:]
    if values.shape[1] == 3 * n_probes:
        values = values.reshape(len(table), n_probes, 3)
    return TimeSeries(table[:, 0], values, locations[:n_probes])


def read_total_mass(case: str | Path) -> TimeSeries:
    """The integral of rho over the box at every step (``totalMass``), full precision."""
    table, _ = _read_table(_function_object_files(Path(case), "totalMass", "volFieldValue.dat"))
    return TimeSeries(table[:, 0], table[:, 1], np.empty((0, 3)))


def list_times(case: str | Path) -> list[str]:
    """The written time folders of a serial or reconstructed case, in order."""
    names = []
    for d in Path(case).iterdir():
        if d.is_dir():
            try:
                float(d.name)
            except ValueError:
                continue
            names.append(d.name)
    return sorted(names, key=float)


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
        raise ValueError(f"{name} at {time}: no internalField")
    rest = text[match.end():]
    if match.group(1) == "uniform":
        entry = rest.split(";", 1)[0]
        if "$" in entry or "#" in entry:
            raise ValueError(f"{name} at {time}: the value '{entry}' is a macro; read a written time")
        value = np.array([float(x) for x in _NUMBER.findall(entry)])
        cells = _cell_count(Path(case))
        return np.full(cells, value[0]) if value.size == 1 else np.tile(value, (cells, 1))
    head = re.match(r"List<(\w+)>\s*(\d+)\s*\(", rest)
    if head is None:
        raise ValueError(f"{name} at {time}: binary or unknown format (need writeFormat ascii)")
    kind, count = head.group(1), int(head.group(2))
    body = rest[head.end():]
    width = {"scalar": 1, "vector": 3}[kind]
    numbers = np.array(body.replace("(", " ").replace(")", " ").split()[: count * width], dtype=float)
    return numbers if width == 1 else numbers.reshape(count, width)


def _cell_count(case: Path) -> int:
    owner = (case / "constant" / "polyMesh" / "owner").read_text()
    match = re.search(r"nCells:\s*(\d+)", owner)
    if match is None:
        raise ValueError(f"{case}: cannot find nCells in constant/polyMesh/owner")
    return int(match.group(1))


def box_field(values: NDArray[np.float64], nx: int, nz: int, ny: int = 1) -> NDArray[np.float64]:
    """Reshape a cell field of the template's box mesh to ``(nz, nx[, 3])``.

    A 3D box (``ny > 1``) gives ``(nz, ny, nx[, 3])``.
    """
    if values.shape[0] != nx * ny * nz:
        raise ValueError(f"field has {values.shape[0]} cells, box has {nx} x {ny} x {nz}")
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
    cells = {name: np.asarray(mesh.cell_data[name]) for name in mesh.cell_data}
    cells["C"] = np.asarray(mesh.cell_centers().points)
    return cells
