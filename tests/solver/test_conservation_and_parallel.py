"""Mass is conserved to round-off, and 2 MPI ranks give the serial answer."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from casetools import replace_in

from pyanalysis.foam import list_times, make_case, read_cells, read_field, read_total_mass, run_case

# The paper's convection scene, coarse and short
SCENE = dict(Gamma=1.2, nx=16, nz=16, periods=2, averageFrom=1, writeEvery=1)


def test_mass_is_conserved_to_round_off(tmp_path: Path) -> None:
    case = make_case(tmp_path / "scene", **SCENE)
    run_case(case)
    mass = read_total_mass(case)
    # Every step is recorded, and the flow is vigorous (Mach ~ 1), so the
    # check is not of a bed that does nothing.
    assert len(mass.time) > 100
    assert np.abs(read_field(case, list_times(case)[-1], "U")).max() > 1.0
    drift = np.abs(mass.values / mass.values[0] - 1).max()
    assert drift < 1e-10


def test_two_ranks_agree_with_the_serial_run(tmp_path: Path) -> None:
    results = {}
    for ranks in (1, 2):
        case = make_case(tmp_path / f"np{ranks}", **SCENE)
        # Converge every pressure solve: otherwise the first corrector's 1%
        # residual, which depends on the decomposition, enters the answer.
        replace_in(case / "system" / "fvSolution", "relTol          0.01;", "relTol          0;")
        run_case(case, processes=ranks)
        last = list_times(case)[-1]
        results[ranks] = {name: read_field(case, last, name) for name in ("U", "rho")}
        assert (case / "processor1").is_dir() == (ranks == 2)
    scale = np.abs(results[1]["U"]).max()
    assert np.abs(results[2]["U"] - results[1]["U"]).max() < 1e-6 * scale
    assert np.abs(results[2]["rho"] / results[1]["rho"] - 1).max() < 1e-6


def test_pyvista_reads_serial_and_decomposed_cases_alike(tmp_path: Path) -> None:
    """pyvista's reader (float32) gives the full-precision fields, decomposed or not."""
    case = make_case(tmp_path / "np2", **SCENE)
    run_case(case, processes=2)
    last = list_times(case)[-1]
    exact = read_field(case, last, "U")
    scale = np.abs(exact).max()
    for decomposed in (False, True):
        cells = read_cells(case, float(last), decomposed=decomposed)
        # Match cells by their centres: a decomposed case orders them by rank.
        order = np.lexsort((cells["C"][:, 0], cells["C"][:, 2]))
        assert cells["U"].dtype == np.float32
        assert np.abs(cells["U"][order] - exact).max() < 1e-6 * scale
