"""Bad input and diverging runs stop at once, naming what is wrong."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from casetools import replace_in

from pyanalysis.errors import CaseFailed
from pyanalysis.foam import list_times, make_case, run_case, write_internal_field

SMALL = dict(nx=8, nz=8, periods=1, averageFrom=0.5, writeEvery=0.5)


@pytest.mark.parametrize(
    ("entry", "bad", "named"),
    [
        ("T           #eval{ $T*sqr($g/$omega) };", "T -1;", "T > 0"),
        ("nu          #eval{ sqr($g)/(pow($omega, 3)*$R) };", "nu 0;", "nu = 1/R > 0"),
        ("b           $b;", "b -0.5;", "b >= 0"),
    ],
)
def test_solver_refuses_parameters_out_of_range(tmp_path: Path, entry: str, bad: str,
                                               named: str) -> None:
    # pyanalysis refuses these before writing a case; the solver checks its
    # own input too, for cases written by hand.
    case = make_case(tmp_path / "case", **SMALL)
    replace_in(case / "constant" / "granularProperties", entry, bad)
    with pytest.raises(CaseFailed) as failure:
        run_case(case)
    assert named in failure.value.reason
    assert failure.value.log.name == "log.vibratedBedFoam"
    assert list_times(case) == ["0"]


@pytest.mark.parametrize(("b", "bad_density", "named"),
                         [(0.0, -0.1, "rho <= 0"), (0.5, 2.5, "b rho >= 1")])
def test_solver_stops_on_an_unphysical_initial_density(tmp_path: Path, b: float,
                                                       bad_density: float, named: str) -> None:
    case = make_case(tmp_path / "case", b=b, **SMALL)
    density = np.ones(8 * 8)
    density[37] = bad_density
    write_internal_field(case, "rho", density)
    with pytest.raises(CaseFailed) as failure:
        run_case(case)
    assert named in failure.value.reason
    assert "in cell 37" in failure.value.reason
    assert list_times(case) == ["0"]


def test_diverging_run_stops_with_a_named_failure(tmp_path: Path) -> None:
    """A time step far past any stability limit ends in a fatal error, never in NaNs."""
    case = make_case(tmp_path / "case", Gamma=3.0, equationForm="momentum", maxCo=50, maxAcousticCo=500,
                     samplesPerPeriod=2, nx=16, nz=16, periods=2, averageFrom=1, writeEvery=1)
    with pytest.raises(CaseFailed) as failure:
        run_case(case)
    assert "stopping at time" in failure.value.reason
    assert "rho <= 0" in failure.value.reason or "not finite" in failure.value.reason
