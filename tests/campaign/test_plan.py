"""Sweep plans and seeds: parsing, validation, shapes (no solver)."""

from __future__ import annotations

import numpy as np
import pytest

from pyanalysis.analysis.seeding import Seed, seed_values
from pyanalysis.campaign.plan import case_name, parse_mesh, parse_values, plan_cases
from pyanalysis.cli import main
from pyanalysis.errors import ParameterError
from pyanalysis.foam.mesh import graded_faces


def test_ranges_include_the_stop_and_keep_round_values() -> None:
    assert parse_values("Gamma", "0.8:1.6:0.05")[7] == 1.15
    assert len(parse_values("Gamma", "0.8:1.6:0.05")) == 17
    assert parse_values("sideWalls", "noSlip,cyclic") == ["noSlip", "cyclic"]
    assert parse_values("nx", "16,32") == [16, 32]
    assert parse_mesh("64x32") == (64, 32)


@pytest.mark.parametrize("text", ["1:0.5:0.1", "1:2:0", "1:2"])
def test_bad_ranges_name_the_parameter(text: str) -> None:
    with pytest.raises(ParameterError, match="Gamma"):
        parse_values("Gamma", text)


def test_plan_is_a_product_checked_before_anything_runs() -> None:
    specs = plan_cases({"Gamma": [1.0, 1.2], "sideWalls": ["noSlip", "cyclic"]}, {"nx": 16})
    assert [s.name for s in specs][:2] == ["Gamma1_sideWallsnoSlip", "Gamma1_sideWallscyclic"]
    assert all(s.params["nx"] == 16 for s in specs)
    with pytest.raises(ParameterError, match="R"):
        plan_cases({"R": [1.0, -1.0]})
    with pytest.raises(ParameterError, match="bogus"):
        plan_cases({"bogus": [1]})
    assert case_name({"Gamma": 1.15, "plateContact": True}) == "Gamma1.15_plateContacttrue"


def test_cli_bad_input_is_one_line_and_status_2(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["sweep", "--gamma", "1:0:0.1", "--out", "/tmp/never"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "Gamma" in err[0]
    assert main(["sweep", "--gamma", "1.0", "--set", "T=-1", "--out", "/tmp/never"]) == 2
    assert "T = -1" in capsys.readouterr().err


def test_density_seed_is_odd_and_positive() -> None:
    rho = seed_values(Seed(amplitude=0.01), 8, 6, 10.0, 5.0, rho0=2.0).reshape(6, 8)
    assert np.allclose(rho - 2.0, -(rho[:, ::-1] - 2.0), atol=1e-15)
    assert np.max(np.abs(rho - 2.0)) == pytest.approx(0.02)


def test_seeds_sit_on_the_cells_of_a_graded_mesh() -> None:
    faces = graded_faces(10.0, 8, 4.0)
    centres = 0.5 * (faces[1:] + faces[:-1])
    rho = seed_values(Seed(amplitude=0.01, shape="mode", m=1), 8, 6, 10.0, 5.0,
                      x_faces=faces).reshape(6, 8)
    assert np.allclose(rho[0], 1 + 0.01 * np.cos(np.pi * centres / 10.0))
    odd = seed_values(Seed(amplitude=0.01), 8, 6, 10.0, 5.0, x_faces=faces).reshape(6, 8)
    assert np.allclose(odd - 1, -(odd[:, ::-1] - 1), atol=1e-15)
    with pytest.raises(ParameterError, match="x_faces"):
        seed_values(Seed(amplitude=0.01), 8, 6, 10.0, 5.0, x_faces=faces[:-1])


def test_velocity_mode_seed_is_divergence_free() -> None:
    nx = nz = 64
    L = H = 10.0
    u = seed_values(Seed(field="U", shape="mode", m=2, amplitude=0.01), nx, nz, L, H)
    ux, uz = u[:, 0].reshape(nz, nx), u[:, 2].reshape(nz, nx)
    div = np.gradient(ux, L / nx, axis=1) + np.gradient(uz, H / nz, axis=0)
    assert np.max(np.abs(div[1:-1, 1:-1])) < 1e-3 * np.max(np.abs(ux)) * nx / L
    with pytest.raises(ParameterError, match="seed amplitude"):
        Seed(field="rho", amplitude=1.5)


def test_resume_drops_a_half_written_time_only(tmp_path) -> None:
    from pyanalysis.foam.fields import drop_incomplete_write as _drop_incomplete_write

    trailer = "\n// ************************************************************************* //\n"
    for time, files in (("0", {"U": trailer}), ("1", {"U": trailer, "rho": trailer}),
                        ("2", {"U": trailer, "rho": trailer}), ("3", {"U": trailer, "rho": "(1 2"})):
        (tmp_path / time).mkdir()
        for name, text in files.items():
            (tmp_path / time / name).write_text("internalField" + text)
    _drop_incomplete_write(tmp_path)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["0", "1", "2"]
    # A whole latest write stays; one missing a field of the write before goes.
    _drop_incomplete_write(tmp_path)
    assert (tmp_path / "2").is_dir()
    (tmp_path / "2" / "rho").unlink()
    _drop_incomplete_write(tmp_path)
    assert not (tmp_path / "2").exists() and (tmp_path / "1").is_dir()
