"""The function objects' tables stitched over the starts of the solver."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from pyanalysis.foam.tables import read_table


def _write(path: Path, times: np.ndarray, value: float) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    rows = "\n".join(f"{t:.6f}\t{value:.6e}" for t in times)
    path.write_text(f"# Time\tvalue\n{rows}\n")


def test_a_restart_from_a_written_time_replaces_the_overlap(tmp_path: Path) -> None:
    folder = tmp_path / "postProcessing" / "totalMass"
    _write(folder / "0.000000" / "volFieldValue.dat", np.arange(0.1, 3.05, 0.1), 1.0)
    _write(folder / "2.000000" / "volFieldValue.dat", np.arange(2.1, 4.05, 0.1), 2.0)
    table, _ = read_table(tmp_path, "totalMass", "volFieldValue.dat")
    assert np.all(np.diff(table[:, 0]) > 0)
    assert np.all(table[table[:, 0] > 2.05, 1] == 2.0)
    assert np.all(table[table[:, 0] < 1.95, 1] == 1.0)


def test_a_second_start_from_the_same_time_is_the_renamed_file(tmp_path: Path) -> None:
    """Before: a sweep case stopped before its first write ran again from 0, OpenFOAM
    wrote the new start as modeProjection_0.000000.dat beside the old file, and the
    growth fit read the two stale periods of the stopped run."""
    folder = tmp_path / "postProcessing" / "modeProjection" / "0.000000"
    _write(folder / "modeProjection.dat", np.arange(0.1, 2.05, 0.1), 1.0)
    _write(folder / "modeProjection_0.000000.dat", np.arange(0.1, 5.05, 0.1), 2.0)
    table, _ = read_table(tmp_path, "modeProjection", "modeProjection.dat")
    assert table[-1, 0] == 5.0
    assert np.all(table[:, 1] == 2.0)
