"""Making cases and reading their files (no solver needed)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from pyanalysis.campaign.plan import CaseSpec
from pyanalysis.campaign.results import check_manifest, manifest_path
from pyanalysis.errors import ParameterError
from pyanalysis.foam import (
    box_field,
    check_parameters,
    make_case,
    read_field,
    read_parameters,
    write_internal_field,
)
from pyanalysis.foam.environment import TEMPLATE_DIR
from pyanalysis.foam.parameters import LATER_ENTRIES


def test_make_case_sets_parameters_through_the_dictionary(tmp_path: Path) -> None:
    case = make_case(tmp_path / "c", Gamma=0.9, nx=32, sideWalls="cyclic", plateContact=True)
    params = read_parameters(case).entries()
    template = read_parameters(TEMPLATE_DIR).entries()
    assert (params["Gamma"], params["nx"], params["sideWalls"]) == (0.9, 32, "cyclic")
    assert params["plateContact"] is True
    untouched = set(template) - {"Gamma", "nx", "sideWalls", "plateContact"}
    assert {k: params[k] for k in untouched} == {k: template[k] for k in untouched}
    for folder in ("system", "constant", "0.orig"):
        assert (case / folder).is_dir()
    assert (case / "Allrun").stat().st_mode & 0o111


@pytest.mark.parametrize(
    ("params", "named"),
    [
        (dict(b=1.0), "b"),          # b rho0 = 1: the pressure diverges
        (dict(b=0.5, rho0=2.5), "b"),
        (dict(T=0), "T"),
        (dict(T=-1), "T"),
        (dict(R=0), "R"),
        (dict(Gamma=-0.5), "Gamma"),
        (dict(Gamma=float("nan")), "Gamma"),
        (dict(nx=64.5), "nx"),
        (dict(nz=0), "nz"),
        (dict(sideWalls="periodic"), "sideWalls"),
        (dict(periods=10, averageFrom=10), "averageFrom"),
        (dict(solverTolerance=0), "solverTolerance"),
        (dict(solverTolerance=0.1), "solverTolerance"),  # looser than the first corrector's
        (dict(gamma=1.2), "gamma"),  # unknown name: the spelling is Gamma
        # The velocity form (the default): explicit advection, one or two old levels
        (dict(maxCo=1.5), "maxCo"),
        (dict(timeScheme="CrankNicolson"), "timeScheme"),
        # Side walls graded: each half toward its wall
        (dict(sideWallGrading=0.5), "sideWallGrading"),
        (dict(sideWallGrading=1000), "sideWallGrading"),
        (dict(sideWallGrading=4, sideWalls="cyclic"), "sideWallGrading"),
        (dict(sideWallGrading=4, nx=15), "nx"),
    ],
)
def test_bad_parameters_fail_before_anything_is_written(tmp_path: Path, params: dict,
                                                      named: str) -> None:
    with pytest.raises(ParameterError) as error:
        make_case(tmp_path / "c", **params)
    assert error.value.name == named
    assert named in str(error.value)
    assert not (tmp_path / "c").exists()


@pytest.mark.parametrize("dest", [None, 123, "/etc/passwd/x"], ids=["None", "int", "under a file"])
def test_a_case_path_that_is_not_one_is_named(dest: object) -> None:
    """Before: TypeError for None and 123, NotADirectoryError under a file."""
    with pytest.raises(ParameterError, match="case = ") as error:
        make_case(dest)  # type: ignore[arg-type]
    assert error.value.name == "case" and error.value.value in (dest, str(dest))


def test_existing_case_is_not_overwritten(tmp_path: Path) -> None:
    make_case(tmp_path / "c")
    with pytest.raises(FileExistsError):
        make_case(tmp_path / "c", Gamma=0.5)
    assert read_parameters(tmp_path / "c").Gamma == read_parameters(TEMPLATE_DIR).Gamma


def test_check_parameters_converts_types() -> None:
    assert check_parameters({"nx": 16, "Gamma": 1, "sideWalls": "slip"}) == \
        {"nx": 16, "Gamma": 1.0, "sideWalls": "slip"}


def test_initial_fields_round_trip_at_full_precision(tmp_path: Path) -> None:
    case = make_case(tmp_path / "c", nx=3, nz=2)
    rho = 1 + np.arange(6) * 1e-13 + np.pi
    velocity = np.column_stack([np.linspace(-1, 1, 6), np.zeros(6), np.sqrt(np.arange(6))])
    write_internal_field(case, "rho", rho)
    write_internal_field(case, "U", velocity)
    assert np.array_equal(read_field(case, "0.orig", "rho"), rho)
    assert np.array_equal(read_field(case, "0.orig", "U"), velocity)
    assert box_field(rho, 3, 2)[1, 0] == rho[3]  # x runs fastest
    with pytest.raises(ValueError, match="neither scalars nor vectors"):
        write_internal_field(case, "U", np.zeros((6, 2)))


def test_a_case_made_before_an_entry_existed_still_reads_and_resumes(tmp_path: Path) -> None:
    """sideWallGrading came later: a case and manifest without it mean uniform cells."""
    case = make_case(tmp_path / "old", nx=8, nz=8)
    path = case / "caseParameters"
    path.write_text("\n".join(line for line in path.read_text().splitlines()
                              if not line.startswith("sideWallGrading")))
    assert read_parameters(case).sideWallGrading == LATER_ENTRIES["sideWallGrading"] == 1
    spec = CaseSpec("old", {}, {"nx": 8, "sideWallGrading": 1.0})
    manifest_path(tmp_path, "old").write_text(json.dumps({"set": {"nx": 8}, "seed": None}))
    check_manifest(tmp_path, spec)
    with pytest.raises(ParameterError, match="other parameters"):
        check_manifest(tmp_path, CaseSpec("old", {}, {"nx": 8, "sideWallGrading": 4.0}))
