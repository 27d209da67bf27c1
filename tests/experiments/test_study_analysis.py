"""The study's reference and plan without the solver: synthetic mesh series."""

from __future__ import annotations

import math

import pytest

from pyanalysis.experiments.study import analyse_study, study_plan


def _series(values: dict[int, float]) -> list[dict]:
    return [{"scene": "convection", "name": f"mesh_{n}", "group": "mesh", "label": f"{n}x{n}",
             "cells": n * n, "cpu_s": n**3 / 1e3, "steps": n,
             "probe_amplitude": v, "probe_phase": -0.3 + (v - 3.0), "A": v / 10}
            for n, v in values.items()]


def test_error_bar_is_the_move_of_the_extrapolation() -> None:
    # f = 3 + h^2 + h^3: each triple extrapolates; the finer one lands closer to 3.
    f = {n: 3 + (1 / n) ** 2 + (1 / n) ** 3 for n in (4, 8, 16, 32)}
    reference = analyse_study(_series(f))["convection"]["reference"]["probe_amplitude"]
    assert reference["richardson"]
    assert abs(reference["value"] - 3) < abs(f[32] - 3) / 10
    assert 1.9 < reference["order"] < reference["previous_order"] < 2.6
    # The bar is the extrapolations' difference, and it covers the true error.
    assert reference["error_bar"] > abs(reference["value"] - 3)
    assert reference["error_bar"] < abs(f[32] - 3)


def test_no_error_bar_from_three_meshes_or_a_non_monotone_triple() -> None:
    three = analyse_study(_series({8: 3.1, 16: 3.05, 32: 3.03}))["convection"]["reference"]
    assert math.isnan(three["probe_amplitude"]["error_bar"])
    turning = analyse_study(_series({4: 3.0, 8: 3.2, 16: 3.1, 32: 3.05}))["convection"]
    assert math.isnan(turning["reference"]["probe_amplitude"]["error_bar"])
    assert turning["reference"]["probe_amplitude"]["richardson"]


@pytest.mark.parametrize("compared", [None, (16, 32)])
def test_compared_series_stop_where_asked(compared: tuple | None) -> None:
    plan = study_plan(("convection",), meshes=(16, 32, 64), compared_meshes=compared,
                      presets=False)
    meshes = {g: [r.numerics["nx"] for r in plan if r.group == g]
              for g in ("mesh", "mesh momentum", "mesh Euler", "mesh graded")}
    assert meshes["mesh"] == [16, 32, 64]
    assert (meshes["mesh momentum"] == meshes["mesh Euler"] == meshes["mesh graded"]
            == list(compared or (16, 32, 64)))
    # The scene's side walls are no-slip: its graded series is graded toward them
    assert {r.numerics.get("sideWallGrading", 1) for r in plan if r.group == "mesh graded"} == {4}
