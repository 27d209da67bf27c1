"""Order of the time step at a fixed mesh, restart, and runs that die.

A scheme's order in time is measured with the mesh held fixed and a fixed
step halved three times: the spatial error is then the same in every run and
cancels from the difference of two successive runs, which falls as dt^p.
"""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest
from casetools import continue_run, replace_in, switch_off_gravity

from pyanalysis.errors import CaseFailed
from pyanalysis.foam import (
    list_times,
    make_case,
    read_field,
    run_case,
    time_value,
    write_internal_field,
)

H = 10.0
NZ = 32
#: Steps per period, each twice the last.
STEPS = (25, 50, 100, 200)


def cell_heights(nz: int) -> np.ndarray:
    return (np.arange(nz) + 0.5) * H / nz


def time_orders(fields: list[np.ndarray]) -> list[float]:
    """Observed orders from the differences of successive runs."""
    diffs = [float(np.abs(a - b).max()) for a, b in zip(fields, fields[1:])]
    return [math.log2(a / b) for a, b in zip(diffs, diffs[1:])]


def run_wave(tmp_path: Path, kind: str, scheme: str, steps: int) -> np.ndarray:
    """One period of the first vertical sound or shear mode, without gravity,
    in ``steps`` equal steps (the template's first step is a tenth of the cap)."""
    case = make_case(tmp_path / f"{kind}_{scheme}_{steps}", Gamma=0.0, nx=2, nz=NZ, periods=1,
                     averageFrom=0.5, writeEvery=1, sideWalls="cyclic", timeScheme=scheme,
                     samplesPerPeriod=steps / 10)
    switch_off_gravity(case)
    replace_in(case / "system" / "controlDict", "adjustTimeStep  yes;", "adjustTimeStep  no;")
    profile = np.cos(math.pi * cell_heights(NZ) / H)
    if kind == "sound":
        write_internal_field(case, "rho", np.repeat(1 + 1e-3 * profile, 2))
    else:
        velocity = np.zeros((2 * NZ, 3))
        velocity[:, 0] = np.repeat(1e-2 * np.sin(math.pi * cell_heights(NZ) / H), 2)
        write_internal_field(case, "U", velocity)
    run_case(case)
    return read_field(case, list_times(case)[-1], "rho" if kind == "sound" else "U")


@pytest.mark.parametrize("kind", ["sound", "shear"])
def test_backward_is_second_order_in_time_where_euler_is_first(tmp_path: Path,
                                                               kind: str) -> None:
    """Measured in the velocity form: sound 2.20, 2.16 (backward) against
    0.57, 0.78 (Euler, whose damping omega^2 dt/2 is not yet asymptotic);
    shear 2.00, 2.00 against 1.00, 1.00.  (The momentum form: sound 2.11,
    2.09, shear 2.00, 2.00.)"""
    backward = time_orders([run_wave(tmp_path, kind, "backward", n) for n in STEPS])
    euler = time_orders([run_wave(tmp_path, kind, "Euler", n) for n in STEPS])
    assert min(backward) > 1.8
    assert max(euler) < 1.2


def test_a_restart_continues_the_second_order_scheme(tmp_path: Path) -> None:
    """Two periods in one run, and one period, stopped, then continued, agree
    to the written precision: the restart reads the older time level (rho_0,
    U_0, phi_0).  Without it the first step after the restart would take the
    old level for the older one too, an O(1) error in that step's time
    derivative (measured: 1.3% in rho, 3.8% in U after the second period)."""
    settings = dict(nx=16, nz=16, averageFrom=0.5, writeEvery=1, timeScheme="backward")
    straight = make_case(tmp_path / "straight", periods=2, **settings)
    run_case(straight)
    stopped = make_case(tmp_path / "stopped", periods=1, **settings)
    run_case(stopped)
    first = list_times(stopped)[-1]
    assert {"rho_0", "U_0", "phi_0"} <= {f.name for f in (stopped / first).iterdir()}
    continue_run(stopped, periods=2)

    last = list_times(straight)[-1]
    assert list_times(stopped)[-1] == last
    # The restart started from the exact time, not from its folder's six decimals
    assert time_value(stopped, last) == pytest.approx(time_value(straight, last), rel=1e-14)
    for name in ("rho", "U"):
        a, b = read_field(straight, last, name), read_field(stopped, last, name)
        assert np.abs(a - b).max() < 1e-9 * np.abs(a).max()


# --- A run that is dying says so -----------------------------------------------

def test_a_collapsing_time_step_is_a_named_failure(tmp_path: Path) -> None:
    """A central face density at Gamma = 2 with slip sides empties a cell;
    the time step then shrinks without end (to 1e-307 and a floating-point
    trap in the U solve, before this guard)."""
    case = make_case(tmp_path / "case", Gamma=2.0, sideWalls="slip", nx=32, nz=32,
                     faceDensityScheme="linear", periods=10, averageFrom=5, writeEvery=5)
    with pytest.raises(CaseFailed) as failure:
        run_case(case)
    reason = failure.value.reason
    assert "the run is dying: the time step has collapsed" in reason
    assert "cannot be kept under maxCo" in reason
    assert "smallest rho" in reason
    assert failure.value.log.name == "log.vibratedBedFoam"


def test_a_runaway_speed_is_a_named_failure(tmp_path: Path) -> None:
    case = make_case(tmp_path / "case", nx=8, nz=8, periods=1, averageFrom=0.5, writeEvery=1)
    velocity = np.zeros((64, 3))
    velocity[27, 2] = 1e3  # far beyond sound (3.2), the plate (1.2) and a fall (4.5)
    write_internal_field(case, "U", velocity)
    with pytest.raises(CaseFailed) as failure:
        run_case(case)
    reason = failure.value.reason
    assert "the run is dying: a speed |U| = 1000 exceeds 10 times" in reason
    assert "in cell 27" in reason
    assert list_times(case) == ["0"]


# --- The bouncing scene under time refinement alone ---------------------------

def bouncing_outputs(tmp_path: Path, scheme: str, outer: int, steps: int) -> tuple[float, float]:
    """Probe amplitude and A of the bouncing scene on 16 x 16, periods 8-12,
    in ``steps`` steps a period (the Courant limits do not bind), in the
    momentum form, where the numbers below were measured.  The velocity
    form's backward (100, 200, 400, 800 steps): amplitude 2.9382, 2.9356,
    2.9326, 2.9315, A 0.3080, 0.3056, 0.3043, 0.3037; its amplitude's first
    halving moves it less than the second (not yet asymptotic)."""
    from pyanalysis.experiments.scenes import scene_dir
    from pyanalysis.foam import read_parameters
    from pyanalysis.measures.scene import measure_scene

    case = make_case(tmp_path / f"bouncing_{scheme}{outer}_{steps}",
                     **(read_parameters(scene_dir("bouncing")).entries() | dict(
                         nx=16, nz=16, periods=12, averageFrom=8, writeEvery=4,
                         timeScheme=scheme, nOuterCorrectors=outer, samplesPerPeriod=steps,
                         equationForm="momentum", maxCo=100, maxAcousticCo=100)))
    run_case(case)
    summary = measure_scene(case, "bouncing").summary
    return summary["probe"]["amplitude"], summary["mean_flow"]["A"]


def test_the_bouncing_scene_converges_faster_in_time_with_backward(tmp_path: Path) -> None:
    """Measured (100 ... 1600 steps a period): the backward amplitude 2.954,
    2.969, 2.978, 2.983, 2.985 (observed order 0.83-0.87: the captured shocks
    are not smooth in time), A 0.2183 ... 0.2135; Euler 2.881 ... 2.964 and
    0.241 ... 0.214, three to ten times further from their common limit."""
    differences = {}
    for scheme, outer in (("backward", 2), ("Euler", 1)):
        outputs = np.array([bouncing_outputs(tmp_path, scheme, outer, n) for n in (100, 200, 400)])
        differences[scheme] = np.abs(np.diff(outputs, axis=0))
    backward, euler = differences["backward"], differences["Euler"]
    # Each halving of the step moves both outputs less than the last ...
    assert np.all(backward[1] < backward[0])
    # ... and backward's steps move them less than Euler's, by at least 1.5
    assert np.all(backward < euler / 1.5)


def test_a_restart_in_flight_keeps_the_plate_contact_state(tmp_path: Path) -> None:
    """With plateContact, a run stopped while the bed flies (0.3 of a period
    after the start of the second, Gamma = 1.2: launched at 0.157 of a period,
    landing later) and continued agrees with the run that was never stopped:
    the block's state is read back from <time>/uniform/plateContact.  Without
    it the block restarted as resting and launched again at once."""
    settings = dict(Gamma=1.2, plateContact=True, nx=16, nz=16, averageFrom=0.5,
                    writeEvery=1.3, timeScheme="backward")
    straight = make_case(tmp_path / "straight", periods=2.6, **settings)
    run_case(straight)
    stopped = make_case(tmp_path / "stopped", periods=1.3, **settings)
    run_case(stopped)
    first = list_times(stopped)[-1]
    state = (stopped / first / "uniform" / "plateContact").read_text()
    assert re.search(r"^resting\s+(0|false|no);", state, flags=re.M), state
    continue_run(stopped, periods=2.6)

    # The same end: the same name, and the exact times (uniform/time) agree
    last, end = list_times(straight)[-1], list_times(stopped)[-1]
    assert end == last
    assert time_value(stopped, end) == pytest.approx(time_value(straight, last), rel=1e-14)
    for name in ("rho", "U"):
        a, b = read_field(straight, last, name), read_field(stopped, end, name)
        assert np.abs(a - b).max() < 1e-9 * np.abs(a).max()
