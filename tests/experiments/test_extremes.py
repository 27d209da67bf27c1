"""Hard cases end bounded or stop early with a named failure: never NaN, never a hang."""

from __future__ import annotations

import math
import os
import signal
import threading
import time
from pathlib import Path

import numpy as np
import pytest

from pyanalysis.experiments.extremes import (
    EXTREME_CASES,
    GROWTH_LIMIT,
    MASS_TOLERANCE,
    SLOW_CASES,
    classify,
    growth_ratio,
    run_extreme,
)
from pyanalysis.foam.case import make_case
from pyanalysis.foam.executors import PID_FILE
from pyanalysis.foam.fields import list_times
from pyanalysis.foam.runner import run_case

pytestmark = pytest.mark.solver

#: How each case ends on this solver (benchmarks/extremes.py tabulates the
#: numbers).  T = 0.1 empties the top of the box (scale height T/g = 0.1 in a
#: box 10 high) until a cell's rho goes negative.  b rho0 up to 0.99 stays
#: below b rho = 1 since the pressure equation linearises the closure with
#: its slope drho/dP (with rho/P instead it overshot 1/b in the first fall).
EXPECTED = {
    "Gamma 0": "bounded",
    "Gamma 0.5": "bounded",
    "Gamma 3.3": "bounded",
    "Gamma 6": "bounded",
    "R 0.1": "bounded",
    "R 1000": "bounded",
    "T 0.1": "named failure",
    "T 100": "bounded",
    "b rho0 0.5": "bounded",
    "b rho0 0.9": "bounded",
    "b rho0 0.99": "bounded",
    "mesh 4x4": "bounded",
    "acoustic Courant 10": "bounded",
    "Courant 10 momentum": "bounded",
    "500 periods": "bounded",
}


#: CPU limits above the default 120 s: 10 times the case's CPU time
#: measured here (b rho0 0.99: 123 s; every other fast case: 0.6-11 s)
CPU_LIMITS = {"500 periods": 600, "b rho0 0.99": 1250}


def _case(name: str) -> pytest.param:
    marks = [pytest.mark.slow] if name in SLOW_CASES else []
    return pytest.param(name, marks=marks, id=name.replace(" ", "_"))


@pytest.mark.parametrize("name", [_case(n) for n in EXTREME_CASES])
def test_hard_case_ends_bounded_or_named(tmp_path: Path, name: str) -> None:
    # A limit on the CPU time, not the clock: a run slowed by a busy machine
    # is not a hang (10 times each case's measured CPU time, and at least 120 s).
    outcome = run_extreme(name, tmp_path, cpu_limit=CPU_LIMITS.get(name, 120))
    assert outcome.kind == EXPECTED[name], outcome.detail
    if outcome.kind == "bounded":
        m = outcome.measures
        assert m["rho_min"] > 0 and math.isfinite(m["U_max"])
        assert m["mass_deviation"] <= MASS_TOLERANCE
        assert outcome.periods == pytest.approx(EXTREME_CASES[name]["periods"], rel=1e-6)
    else:
        # The solver's guard, naming what went wrong and when
        assert "stopping at time" in outcome.detail


def test_a_hang_is_stopped_at_the_timeout(tmp_path: Path) -> None:
    # The longest case (about a minute) cannot end within the timeout; a
    # 10-period case could, on a fast enough solver.
    outcome = run_extreme("500 periods", tmp_path, cpu_limit=1.0)
    assert outcome.kind == "hang"
    assert outcome.wall_s < 30


def test_growth_ratio_and_classify_on_synthetic_records() -> None:
    period = 2 * math.pi
    t = np.linspace(0, 20 * period, 4001)
    steady = 1 + 0.5 * np.sin(t) ** 2
    assert growth_ratio(t, steady, period) == pytest.approx(1.0, abs=1e-3)
    growing = steady * np.exp(0.05 * t)
    assert growth_ratio(t, growing, period) > GROWTH_LIMIT
    mass = np.ones(10)
    assert classify(mass, np.ones(10), 1.0, True)[0] == "bounded"
    assert classify(mass * (1 + 1e-8 * np.arange(10)), np.ones(10), 1.0, True)[0] == "unbounded"
    assert classify(mass, np.full(10, -1e-3), 1.0, True)[0] == "unbounded"
    assert classify(mass, np.ones(10), 1.0, False)[0] == "unbounded"
    assert classify(mass, np.ones(10), 2.0, True)[0] == "unbounded"


def test_a_run_slowed_by_a_busy_machine_is_not_a_hang(tmp_path: Path) -> None:
    """The verdict counts the run's CPU time: held off the CPU for longer than its
    limit (as a loaded machine would), a run that needs less still ends."""
    case = make_case(tmp_path / "slowed", nx=16, nz=16, periods=2, averageFrom=1, writeEvery=1)
    pid_file = case / PID_FILE
    held = threading.Event()

    def hold_off_the_cpu() -> None:
        while not pid_file.is_file():
            time.sleep(0.05)
        group = int(pid_file.read_text())
        os.killpg(group, signal.SIGSTOP)
        time.sleep(6.0)
        os.killpg(group, signal.SIGCONT)
        held.set()

    holder = threading.Thread(target=hold_off_the_cpu)
    holder.start()
    run = run_case(case, cpu_limit=5.0)
    holder.join()
    assert held.is_set() and run.wall_s > 6.0
    assert (case / list_times(case)[-1] / "rho").is_file()
