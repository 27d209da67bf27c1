"""The function objects' tables under ``postProcessing/``, at full precision.

Each function object writes ``postProcessing/<name>/<start time>/<file>``,
one folder per start of the solver: a run that was continued from a written
time has two or more, which overlap from that time on (a second start from the
same time writes a renamed file in the same folder).  :func:`read_table`
stitches them into one table (the later start replaces the overlap); the
readers of the template's function objects are built on it.
"""

from __future__ import annotations

import logging
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from pyanalysis.errors import TableError
from pyanalysis.foam.fields import NUMBER

__all__ = [
    "TimeSeries",
    "read_table",
    "read_probes",
    "read_total_mass",
    "read_extrema",
    "read_mode_projection",
]

logger = logging.getLogger(__name__)

_PARENTHESES = re.compile(r"[()]")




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

    def nearest(self, x: float, z: float) -> int:
        """The index of the probe nearest to (x, z) in the probes' own y plane."""
        point = np.array([x, self.locations[0, 1], z])
        return int(np.argmin(np.linalg.norm(self.locations - point, axis=1)))


def _files(case: Path, name: str, file: str) -> list[Path]:
    """The files of a function object, one per start of the solver, in time order.

    A start from a time whose folder is there already (a run stopped before
    its first write starts again from 0) finds its file taken, and OpenFOAM
    writes ``<stem>_<time><suffix>`` beside it: that file is the later start.
    """
    folder = case / "postProcessing" / name
    stem, suffix = Path(file).stem, Path(file).suffix
    starts = list(folder.iterdir()) if folder.is_dir() else []
    files = [f for d in starts for f in (d / file, d / f"{stem}_{d.name}{suffix}") if f.is_file()]
    if not files:
        raise FileNotFoundError(f"no {name}/*/{file} under {case / 'postProcessing'}")
    return sorted(files, key=lambda f: (float(f.parent.name), f.name != file))


def _rows(path: Path, header: list[str]) -> NDArray[np.float64] | None:
    """The data rows of one file (vectors flattened); its comment lines go to ``header``."""
    rows: list[list[float]] = []
    for number, line in enumerate(path.read_text().splitlines(), start=1):
        if line.startswith("#"):
            header.append(line)
            continue
        if not line.strip():
            continue
        try:
            row = [float(x) for x in _PARENTHESES.sub(" ", line).split()]
        except ValueError:
            raise TableError(f"{path}: line {number} is not a row of numbers") from None
        if rows and len(row) != len(rows[0]):
            raise TableError(f"{path}: line {number} has {len(row)} numbers, "
                             f"the rows before {len(rows[0])}")
        rows.append(row)
    return np.array(rows) if rows else None


def read_table(case: str | Path, name: str, file: str) -> tuple[NDArray[np.float64], list[str]]:
    """The rows of function object ``name``'s ``file``, over every start of the solver.

    Returns
    -------
    table, header
        One row per sample, time first (a vector's components in line), and
        the comment lines of every file.

    Raises
    ------
    FileNotFoundError
        If the function object wrote no such file.
    TableError
        For a line that is not a row of numbers, or no rows at all.
    """
    files = _files(Path(case), name, file)
    blocks: list[NDArray[np.float64]] = []
    header: list[str] = []
    for f in files:
        table = _rows(f, header)
        if table is None:
            continue
        if blocks:
            # A restart rewrites from its start time on.
            blocks[-1] = blocks[-1][blocks[-1][:, 0] < table[0, 0]]
        blocks.append(table)
    if not blocks:
        raise TableError(f"no data rows in {', '.join(map(str, files))}")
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
        another probes function object of the case.

    Returns
    -------
    TimeSeries
        ``values`` of shape ``(n, probes)`` for a scalar field and
        ``(n, probes, 3)`` for a vector field.

    Raises
    ------
    FileNotFoundError, TableError
        As :func:`read_table`; TableError too for a sample that is not
        finite, with their count and the first row.
    """
    table, header = read_table(case, function_object, field)
    bad = ~np.all(np.isfinite(table), axis=1)
    if np.any(bad):
        # A probe samples a field that the solver keeps finite: the file is not what it was.
        raise TableError(f"{function_object}/*/{field} under {Path(case) / 'postProcessing'}: "
                         f"{int(bad.sum())} of {len(table)} samples are not finite (NaN or inf), "
                         f"the first in row {int(np.argmax(bad)) + 1}")
    locations = np.array([[float(x) for x in NUMBER.findall(line.split("(", 1)[1])]
                          for line in header if line.startswith("# Probe ") and "(" in line])
    n_probes = len({tuple(loc) for loc in locations}) if len(locations) else table.shape[1] - 1
    values = table[:, 1:]
    if values.shape[1] == 3 * n_probes:
        values = values.reshape(len(table), n_probes, 3)
    return TimeSeries(table[:, 0], values, locations[:n_probes])


def read_total_mass(case: str | Path) -> TimeSeries:
    """The integral of rho over the box at every step (``totalMass``), full precision."""
    table, _ = read_table(case, "totalMass", "volFieldValue.dat")
    return TimeSeries(table[:, 0], table[:, 1], np.empty((0, 3)))


def read_extrema(case: str | Path) -> NDArray[np.float64]:
    """Rows (time, min|U|, max|U|, min rho, max rho) of the ``extrema`` function object."""
    table, _ = read_table(case, "extrema", "fieldMinMax.dat")
    return table


def read_mode_projection(case: str | Path) -> tuple[NDArray[np.float64], dict[str, NDArray[np.float64]]]:
    """The ``modeProjection`` function object's columns by name.

    Returns
    -------
    time, columns
        The times, and each projection by its column name, e.g. ``cos1(rho)``,
        ``sin2(U_z)`` (the solver's modeProjection.H gives their meaning).
    """
    table, header = read_table(case, "modeProjection", "modeProjection.dat")
    names = next((line.lstrip("#").split() for line in header if "Time" in line), None)
    if names is None or len(names) != table.shape[1]:
        raise TableError(f"{case}: modeProjection.dat has no header line naming its "
                         f"{table.shape[1]} columns")
    return table[:, 0], {name: table[:, i] for i, name in enumerate(names) if i > 0}
