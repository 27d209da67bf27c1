"""``theory pde``, ``pde-onset``, ``pde-map`` and ``pde-levels`` on a coarse, viscous bed (seconds each)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from pyanalysis.cli import main

COARSE = ["--R", "1", "--fineness", "0.5"]


@pytest.mark.heavy
def test_pde_prints_the_base_state_and_the_modes(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["theory", "pde", "--gamma", "1.2", "--modes", "1,2", "--json", *COARSE]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["grid"] == {"nz": 48, "steps": 208}
    assert report["base_state"]["periodicity"] <= 1e-9
    assert report["base_state"]["density_ratio"] > 1
    assert [m["m"] for m in report["modes"]] == [1, 2]
    for mode in report["modes"]:
        lead = mode["multipliers"][0]
        assert mode["exponent"] == lead["exponent"] < 0
        assert lead["kind"] in ("real positive", "real negative", "complex")


@pytest.mark.heavy
def test_pde_onset_says_when_the_sign_does_not_change(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["theory", "pde-onset", "--range", "1.1:1.3", "--scan", "2", *COARSE]) == 0
    out = capsys.readouterr().out
    assert out.startswith("no sign change for 1.1 <= Gamma <= 1.3: the largest exponent "
                          "stays negative")


@pytest.mark.heavy
def test_pde_map_writes_its_table_and_figure(tmp_path: Path,
                                             capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["theory", "pde-map", "--axis", "H", "--values", "5", "--gamma", "1.2,1.4",
                 "--workers", "1", "--out", str(tmp_path), *COARSE]) == 0
    table = json.loads((tmp_path / "map_H.json").read_text())
    assert len(table["points"]) == 2 and table["columns"][0]["gamma_c"] is None
    assert (tmp_path / "map_H.png").read_bytes()[:4] == b"\x89PNG"
    assert "H = 5: stable (largest" in capsys.readouterr().out

    # The same column beside the paper's theories, which need a flight (Gamma > 1)
    assert main(["theory", "pde-levels", "--map", str(tmp_path / "map_H.json"), "--value", "5",
                 "--modes", "1", "--out", str(tmp_path)]) == 0
    rows = json.loads((tmp_path / "levels.json").read_text())["rows"]
    assert [r["gamma"] for r in rows] == [1.2, 1.4]
    assert [r["1"]["pde"] for r in rows] == [p["exponents"]["1"] for p in table["points"]]
    # R = 1 damps the paper's amplitude equation too, and less at the stronger drive
    assert rows[0]["1"]["eq9"] < rows[1]["1"]["eq9"] < 0
    assert (tmp_path / "levels.png").read_bytes()[:4] == b"\x89PNG"
    assert main(["theory", "pde-levels", "--map", str(tmp_path / "map_H.json"),
                 "--value", "6", "--out", str(tmp_path)]) == 2
    assert "value = 6.0 is out of range" in capsys.readouterr().err


@pytest.mark.parametrize(("args", "named"), [
    (["pde", "--gamma", "1.2", "--modes", "0"], "modes"),
    (["pde", "--gamma", "1.2", "--b", "2"], "b = 2"),
    (["pde", "--gamma", "1.2", "--nz", "100"], "--nz and --steps"),
    (["pde-onset", "--range", "1.3:1.1"], "high"),
    (["pde-map", "--axis", "H", "--values", "", "--gamma", "1.2"], "values"),
])
def test_bad_input_is_one_line_and_exit_2(args: list[str], named: str,
                                          capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["theory", *args]) == 2
    err = capsys.readouterr().err
    assert named in err and len(err.strip().splitlines()) == 1


@pytest.mark.parametrize(("args", "named"), [
    (["pde-onset", "--doubling"], "gamma = None is out of range; allowed: a drive Gamma >= 0 with"),
    (["pde-onset", "--gamma", "1.2"], "gamma = 1.2 is out of range; allowed: --gamma only with"),
    (["pde-onset", "--doubling", "--gamma", "1.2", "--range", "20:10"], "high"),
    (["pde-onset", "--doubling", "--gamma", "1.2", "--range", "10:1e9"], "max_grid"),
    (["pde-onset", "--doubling", "--gamma", "1.2", "--tol", "0"], "tolerance"),
    # Half the resolving grid at R = 160 is 2.4 times max_grid: the refusal says
    # what it would keep (the recorded period's 1.3 GB and 6 GB of factors)
    (["pde", "--gamma", "1.2", "--R", "160", "--fineness", "0.5"], "7.27 GB of memory"),
])
def test_a_doubling_search_and_a_large_grid_are_refused_by_name(
        args: list[str], named: str, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["theory", *args]) == 2
    err = capsys.readouterr().err
    assert named in err and len(err.strip().splitlines()) == 1


def test_a_map_along_R_beyond_80_is_planned_on_grids_within_max_grid() -> None:
    """A map at R = 160 on a quarter of the resolving grid decides a growing
    point on half of it, which is beyond max_grid; an eighth of it, on a
    quarter, is not: the plan refuses the first and accepts the second."""
    from pyanalysis.errors import ParameterError
    from pyanalysis.pde.maps import _plan, decider
    from pyanalysis.pde.params import MAX_GRID, BedParameters

    assert decider(0.25) == 0.5 and decider(0.5) == decider(0.8) == 1.0
    bed = BedParameters(gamma=1.2)
    with pytest.raises(ParameterError, match="fineness = 0.5"):
        _plan("R", [160.0], [1.2], [1], bed, 10.0, "slip", 0.25, 10, MAX_GRID)
    assert _plan("R", [160.0], [1.2], [1], bed, 10.0, "slip", 0.125, 10, MAX_GRID).values == [160.0]
