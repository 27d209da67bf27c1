"""The numerical presets: valid case parameters, ordered from cheap to accurate."""

from __future__ import annotations

import pytest

from pyanalysis.cli import main
from pyanalysis.errors import ParameterError
from pyanalysis.foam import check_parameters
from pyanalysis.foam.presets import PRESETS, preset_parameters


@pytest.mark.parametrize("name", list(PRESETS))
def test_every_preset_is_a_valid_set_of_case_parameters(name: str) -> None:
    params = preset_parameters(name)
    assert check_parameters(params) == params
    # Numerics only: nothing of the physics or the run length
    assert not {"Gamma", "R", "T", "b", "L", "H", "periods"} & set(params)


def test_the_mesh_follows_the_box() -> None:
    resolution = PRESETS["balanced"].cells_per_length
    params = preset_parameters("balanced", L=10, H=10)
    assert (params["nx"], params["nz"]) == (round(10 * resolution), round(10 * resolution))
    wide = preset_parameters("balanced", L=20, H=5, W=2.5)
    assert (wide["nx"], wide["nz"], wide["ny"]) == (2 * params["nx"], params["nz"] // 2,
                                                   params["nz"] // 4)


def test_presets_go_from_cheap_to_accurate() -> None:
    fast, balanced, accurate = (PRESETS[n] for n in ("fast", "balanced", "accurate"))
    assert fast.cells_per_length <= balanced.cells_per_length <= accurate.cells_per_length
    assert fast.maxCo >= balanced.maxCo >= accurate.maxCo
    assert fast.maxAcousticCo >= balanced.maxAcousticCo >= accurate.maxAcousticCo


@pytest.mark.parametrize(("args", "name"), [(("turbo",), "preset"), (("fast", -1.0), "L")])
def test_bad_preset_input_names_the_parameter(args: tuple, name: str) -> None:
    with pytest.raises(ParameterError) as error:
        preset_parameters(*args)
    assert error.value.name == name


def test_scene_cli_refuses_an_unknown_preset(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as status:
        main(["scene", "run", "convection", "--preset", "turbo"])
    assert status.value.code == 2
    assert "--preset" in capsys.readouterr().err
