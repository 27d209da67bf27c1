"""The solver's range checks and pyanalysis' table agree wherever both check.

pyanalysis checks caseParameters (:data:`pyanalysis.foam.parameters.RANGES`);
the solver checks what it reads from constant/granularProperties, which the
template computes from caseParameters.  Here each caseParameters entry that
the solver sees is set by hand, past the checks of pyanalysis: just outside
its range both refuse it, naming it (the solver names nu = 1/R for R), and at
the edge inside both accept it.

Where the two differ they do so on purpose: caseParameters' g and omega also
set the unit of length g/omega^2, so pyanalysis keeps them in [1e-6, 1e6],
while the solver's g is the gravity alone, which the verification runs
switch off (g = 0); a negative g or omega in caseParameters the solver and
blockMesh refuse too.  pyanalysis also bounds what the solver would run but
no scene needs (see RANGES).
"""

from __future__ import annotations

import re
import subprocess
from pathlib import Path

import pytest

from pyanalysis.errors import ParameterError
from pyanalysis.foam import check_parameters, make_case
from pyanalysis.foam.environment import environ_with_foam
from pyanalysis.foam.parameters import GAMMA_LIMIT

#: (entry, a value outside its range, the edge inside it, what the solver names)
SHARED = [
    ("Gamma", -0.5, 0.0, "Gamma"),
    ("Gamma", GAMMA_LIMIT * 1.001, GAMMA_LIMIT, "Gamma"),
    ("T", 0.0, 1e-6, "T"),
    ("R", -1.0, 1e-6, "nu"),
    ("b", -0.1, 0.0, "b"),
    ("chi", -0.1, 0.0, "chi"),
]


def run_by_hand(tmp_path: Path, name: str, value: float) -> tuple[int, str]:
    """blockMesh and the solver on a case whose entry ``name`` was written by hand."""
    case = make_case(tmp_path / f"{name}{value:g}", nx=4, nz=4, periods=0.05,
                     averageFrom=0.01, writeEvery=0.05)
    path = case / "caseParameters"
    path.write_text(re.sub(rf"^{name}\s+[^;]*;", f"{name} {value!r};", path.read_text(),
                           count=1, flags=re.M))
    env = environ_with_foam()
    log = ""
    for command in (["blockMesh"], ["cp", "-r", "0.orig", "0"], ["vibratedBedFoam"]):
        run = subprocess.run(command, cwd=case, env=env, capture_output=True, text=True)
        log += run.stdout + run.stderr
        if run.returncode != 0:
            return run.returncode, log
    return 0, log


@pytest.mark.parametrize(("name", "outside", "inside", "solver_name"), SHARED)
def test_both_refuse_outside_and_accept_the_edge(tmp_path: Path, name: str, outside: float,
                                                 inside: float, solver_name: str) -> None:
    with pytest.raises(ParameterError) as error:
        check_parameters({name: outside})
    assert error.value.name == name
    status, log = run_by_hand(tmp_path, name, outside)
    assert status != 0 and f"parameter {solver_name}" in log and "out of range" in log
    check_parameters({name: inside})
    status, log = run_by_hand(tmp_path, name, inside)
    assert "out of range" not in log


@pytest.mark.parametrize("name", ["g", "omega"])
def test_a_negative_unit_is_refused_by_both(tmp_path: Path, name: str) -> None:
    with pytest.raises(ParameterError):
        check_parameters({name: -1.0})
    status, _ = run_by_hand(tmp_path, name, -1.0)
    assert status != 0
