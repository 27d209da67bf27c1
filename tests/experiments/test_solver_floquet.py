"""The solver's Floquet multipliers against its own seeded growth, two independent measures.

Arnoldi on the one-period map (:mod:`pyanalysis.experiments.solver_floquet`) and the fit
of a seeded run's decay (:mod:`pyanalysis.analysis.growth`) share only the solver: if
either the linearisation, the symmetry restriction or the fit window were
wrong, the two exponents would part.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import pytest

import pyanalysis.experiments.solver_floquet as module
from pyanalysis.analysis.seeding import Seed
from pyanalysis.campaign import plan_cases, run_campaign
from pyanalysis.errors import ParameterError
from pyanalysis.experiments.solver_floquet import ordered_multipliers, solver_floquet
from pyanalysis.measures.sweep import measure_case

#: No-slip walls at Gamma = 2: at 16 x 16 the odd mode decays slowly
#: (about -0.006 per unit time), a real multiplier just inside the unit circle.
#: The momentum form: there the seeded mode decays on one exponential down to
#: its floor.  In the velocity form (docs/sweeps.md) Arnoldi gives -0.0111,
#: the seeded run's per-period rate is -0.011 over periods 8-16 and then
#: slows as the odd part nears its floor (1e-5), so a fit from period 11 on
#: (-0.0101) measures the floor as much as the mode.
BOX = {"Gamma": 2.0, "sideWalls": "noSlip", "nx": 16, "nz": 16, "equationForm": "momentum"}


@pytest.mark.solver
def test_leading_odd_multiplier_matches_the_seeded_decay(tmp_path: Path) -> None:
    floquet = solver_floquet(tmp_path / "floquet", BOX, settle_periods=20, count=3,
                             symmetry="odd")
    leading = floquet.multipliers[0]
    assert floquet.kinds[0] == "real positive" and abs(leading) < 1
    # The next mode is well separated, so the leading one is not a mixture
    assert abs(floquet.multipliers[1]) < abs(leading) - 0.1

    specs = plan_cases({"Gamma": [BOX["Gamma"]]},
                       {k: v for k, v in BOX.items() if k != "Gamma"}
                       | {"periods": 40, "writeEvery": 5, "averageFrom": 15}, Seed(amplitude=1e-3))
    row = run_campaign(specs, tmp_path / "seeded", measure_case, progress=False).rows[specs[0].name]
    seeded = row["measures"]
    assert seeded["growth_stderr"] < 1e-3
    # Measured: -0.00666 (Arnoldi) against -0.00647 +- 0.00003 (seeded, periods 11-40)
    assert abs(floquet.exponents[0] - seeded["growth_exponent"]) < 1e-3


@pytest.mark.parametrize(("kwargs", "name"), [
    ({"out": ""}, "out"),
    ({"out": "file"}, "out"),
    ({"count": 10**6}, "count"),
    ({"tolerance": math.nan}, "tolerance"),
    ({"settle_periods": -1}, "settle_periods"),
], ids=["empty out", "out a file", "count", "tolerance nan", "settle_periods"])
def test_bad_input_is_refused_before_any_run(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                             kwargs: dict[str, Any], name: str) -> None:
    """Before: out="" wrote into the working folder, a file out raised NotADirectoryError,
    count=10**6 failed in scipy after the settling runs, a NaN tolerance went through."""
    def no_run(*args: Any, **kw: Any) -> None:
        raise AssertionError("a run started")

    monkeypatch.setattr(module, "run_case", no_run)
    monkeypatch.chdir(tmp_path)
    (tmp_path / "file").write_text("")
    arguments = {"out": str(tmp_path / "f"), "parameters": {"nx": 8, "nz": 8}} | kwargs
    with pytest.raises(ParameterError) as error:
        solver_floquet(**arguments)
    assert error.value.name == name
    assert sorted(p.name for p in tmp_path.iterdir()) == ["file"]


def test_a_call_again_after_ctrl_c_continues_the_settling_run(tmp_path: Path,
                                                             monkeypatch: pytest.MonkeyPatch
                                                             ) -> None:
    """Before: the second call raised FileExistsError on the settled case."""
    calls: list[tuple[Path, dict[str, Any]]] = []

    def interrupted(case: Path, **kwargs: Any) -> None:
        calls.append((Path(case), kwargs))
        raise KeyboardInterrupt

    monkeypatch.setattr(module, "run_case", interrupted)
    box = {"nx": 8, "nz": 8}
    for _ in range(2):
        with pytest.raises(KeyboardInterrupt):
            solver_floquet(tmp_path, box, settle_periods=2)
    assert [(case.name, kwargs) for case, kwargs in calls] == [("settled", {"resume": True})] * 2
    # A folder of other parameters is refused, not taken for this call's.
    with pytest.raises(ParameterError, match="out"):
        solver_floquet(tmp_path, box | {"Gamma": 1.5}, settle_periods=2)


def test_a_complex_pair_is_given_once_with_positive_imaginary_part() -> None:
    """Before: ARPACK's lower member of a pair came back as 0.8625-0.179j."""
    assert ordered_multipliers([0.5, 0.8625 - 0.179j]) == (0.8625 + 0.179j, 0.5)
    assert ordered_multipliers([0.9 + 0.1j, 0.9 - 0.1j, -0.3]) == (0.9 + 0.1j, -0.3)
