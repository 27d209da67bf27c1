"""The three theories of the sweep report, at a case's own parameters and mode (no solver)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest

from pyanalysis.cli import main
from pyanalysis.experiments.sweep_report import PDE_CACHE, case_theories, modes_of, simulated_rate

#: A viscous bed (R = 1), whose PDE grid at half the resolving one takes seconds
BED = {"Gamma": 1.3, "H": 10.0, "R": 1.0, "T": 10.0, "b": 0.0, "chi": 0.0, "rho0": 1.0,
       "L": 10.0, "sideWalls": "noSlip", "omega": 1.0}


def case(seed: dict[str, Any] | None = None, **changes: Any) -> dict[str, Any]:
    return {"parameters": BED | changes, "seed": seed, "growth_exponent": -0.2,
            "growth_stderr": 0.02, "multiplier": {"exponent": -0.1, "stderr": 0.01}}


def test_the_modes_are_those_the_growth_signal_measures() -> None:
    assert modes_of(case()) == (1, 3)                               # odd about x = L/2
    assert modes_of(case(sideWalls="cyclic")) == (2, 4)             # sin(2 pi x/L), sin(4 pi x/L)
    assert modes_of(case({"shape": "mode", "m": 2}, sideWalls="cyclic")) == (2,)
    assert modes_of(case({"shape": "antisymmetric", "m": 1})) == (1, 3)


def test_a_rate_is_in_units_of_omega_whatever_the_case_time_unit() -> None:
    """The report's simulated rate is the multiplier fit's, not the RMS fit's."""
    assert simulated_rate(case()) == (-0.1, 0.01)
    assert simulated_rate(case(omega=2.0)) == (-0.05, 0.005)
    assert simulated_rate(case() | {"multiplier": None}) == (None, None)


def run(capsys: pytest.CaptureFixture[str], *args: str) -> Any:
    assert main([*args, "--json"]) == 0
    return json.loads(capsys.readouterr().out)


@pytest.mark.heavy
def test_the_theories_equal_the_theory_commands(tmp_path: Path,
                                                 capsys: pytest.CaptureFixture[str]) -> None:
    (point,) = case_theories([case()], tmp_path, pde_fineness=0.5)
    # No-slip walls have no x-uniform state: the slip box's PDE stands in
    assert point.pde_reference == "slip" and point.modes == (1, 3)
    pde = run(capsys, "theory", "pde", "--gamma", "1.3", "--R", "1", "--fineness", "0.5",
              "--modes", "1,3")
    exponents = {m["m"]: m["exponent"] for m in pde["modes"]}
    assert point.pde_m == max(exponents, key=lambda m: exponents[m])
    assert point.pde == pytest.approx(exponents[point.pde_m], rel=1e-6)
    # sigma_eff maximised over q is at least every tabulated value, and the
    # fine table's best comes within its spacing's reach of it
    best = max(max(run(capsys, "theory", "sigma", "--gamma", "1.3", "--R", "1", "--m", str(m),
                       "--q-max", "1", "--n", "401")["sigma_eff"]) for m in (1, 3))
    assert point.sigma_eff is not None
    assert best <= point.sigma_eff + 1e-12
    assert point.sigma_eff - best <= 1e-6 * abs(best)
    # The PDE point is kept for the next report; a second call computes nothing
    cached = (tmp_path / PDE_CACHE).read_bytes()
    assert case_theories([case()], tmp_path, pde_fineness=0.5) == [point]
    assert (tmp_path / PDE_CACHE).read_bytes() == cached


@pytest.mark.heavy
def test_below_a_flight_the_paper_s_theories_have_no_value(tmp_path: Path) -> None:
    (point,) = case_theories([case(Gamma=0.9)], tmp_path, pde_fineness=0.5)
    assert point.sigma_eff is None and point.averaged is None and point.eq9 is None
    assert point.pde is not None and point.pde < 0
