"""A finished case as ParaView, pyvista and OpenFOAM's utilities see it.

VTK's OpenFOAM reader (ParaView's and pyvista's) expands neither
``#include "$FOAM_CASE/..."`` nor a ``$variable`` taken from an include, so
``0/`` holds plain values; every case has its ``<case>.foam``; time folders
have six decimals and the exact time in ``<time>/uniform/time``, so that no
utility lengthens the names ("Increasing the timePrecision").
"""

from __future__ import annotations

import math
import subprocess
from pathlib import Path

import numpy as np
import pytest

from pyanalysis.foam import (
    list_times,
    make_case,
    read_field,
    run_case,
    time_value,
    write_internal_field,
)
from pyanalysis.foam.environment import environ_with_foam

pytestmark = pytest.mark.solver


@pytest.fixture(scope="module")
def finished(tmp_path_factory: pytest.TempPathFactory) -> Path:
    case = make_case(tmp_path_factory.mktemp("paraview") / "bed", nx=16, nz=16, periods=1,
                     averageFrom=0.5, writeEvery=0.5)
    run_case(case)
    return case


def test_a_made_case_has_its_foam_file_and_keeps_the_template_comments(tmp_path: Path) -> None:
    case = make_case(tmp_path / "made", Gamma=0.9, nx=32)
    assert (case / "made.foam").is_file()
    text = (case / "caseParameters").read_text()
    assert "Gamma       0.9;        // A omega^2/g, the plate acceleration in units of g" in text
    assert "nx          32;" in text


def test_pyvista_reads_rho_u_and_p_at_the_first_and_last_time_without_errors(
        finished: Path) -> None:
    import pyvista

    with pyvista.VtkErrorCatcher() as errors:
        reader = pyvista.OpenFOAMReader(str(finished / "bed.foam"))
        times = reader.time_values
        fields = {}
        for t in (times[0], times[-1]):
            reader.set_active_time_value(t)
            mesh = reader.read()["internalMesh"]
            fields[t] = {name: np.asarray(mesh.cell_data[name]) for name in ("rho", "U", "p")}
    assert not errors.events, errors.events
    assert times[0] == 0 and times[-1] == pytest.approx(2 * math.pi, abs=1e-6)
    # The reader's values are the solver's, in float32
    last = list_times(finished)[-1]
    assert np.allclose(fields[times[-1]]["rho"], read_field(finished, last, "rho"), rtol=1e-6)
    assert np.allclose(fields[times[0]]["rho"], 1.0)
    assert fields[times[0]]["U"].shape == (256, 3)


def test_the_plain_initial_fields_keep_every_digit(tmp_path: Path) -> None:
    """0/ is 0.orig/ expanded: the same values to the last bit, and no macro left."""
    case = make_case(tmp_path / "digits", nx=4, nz=4, periods=0.1, averageFrom=0.05,
                     writeEvery=0.1)
    rho = 1 + np.pi * 1e-3 * np.random.default_rng(1).random(16)
    write_internal_field(case, "rho", rho)
    run_case(case)
    assert np.array_equal(read_field(case, "0", "rho"), rho)
    for name in ("rho", "U", "p"):
        text = (case / "0" / name).read_text()
        assert "#include" not in text and "$" not in text and "Gamma" not in text


def test_time_names_are_short_and_the_exact_time_is_in_uniform(finished: Path) -> None:
    names = list_times(finished)
    assert names == ["0", "3.141593", "6.283185"]
    assert time_value(finished, names[-1]) == 2 * math.pi
    assert time_value(finished, names[1]) == math.pi


@pytest.mark.parametrize("utility", [["checkMesh", "-latestTime"],
                                     ["postProcess", "-func", "mag(U)", "-latestTime"],
                                     ["foamDictionary", "-entry", "value", "TIME/uniform/time"]])
def test_utilities_read_the_times_without_lengthening_their_names(
        finished: Path, utility: list[str]) -> None:
    last = list_times(finished)[-1]
    command = [part.replace("TIME", last) for part in utility]
    result = subprocess.run(command, cwd=finished, env=environ_with_foam() | {"PWD": str(finished)},
                            capture_output=True, text=True, check=True)
    output = result.stdout + result.stderr
    assert "timePrecision" not in output
    assert "Warning" not in output, output


def test_render_snapshot_draws_the_case_through_the_reader(finished: Path, tmp_path: Path) -> None:
    import matplotlib.image

    from pyanalysis.reports.snapshot import render_snapshot

    picture = matplotlib.image.imread(render_snapshot(finished, tmp_path / "rho.png",
                                                      size=(400, 360)))
    assert picture.shape[:2] == (360, 400)
    # Not blank: the colour map spans the stratified bed
    assert picture[..., :3].std() > 0.05
