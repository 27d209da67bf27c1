"""The PDE's exponents at weak dissipation, with the space and the step refined alone.

Physics: the x-uniform bouncing state of the full equations between slip side
walls (pyanalysis.pde), H = L = T = 10, b = chi = 0, units g = omega = 1, and
the Floquet exponents of its modes m = 1 ... on grids given as cells x steps a
period.  At R = 160 the resolving grid (pyanalysis.pde.params.Grid.resolving)
is 12656 x 12576; the default series goes to 12672 cells at 3152 steps and to
6336 steps at 1584 cells, each direction refined alone, so that an observed
order can be read from three grids that differ in one of them; at R = 320
(resolving grid 25312 x 25152) and at R = 200 it goes to 12672 cells at 6304
steps.  At R = 240 and 280 and at Gamma = 1.02-1.1, 1.6 and 2.0 it runs pairs,
3168 and 6336 cells at one step, and a halving of the step, for the limit bands
that place R_c.

Run:  .venv/bin/python benchmarks/weak_dissipation.py [--out runs/weak]
          [--records docs/data/weak_dissipation.json]
          [--point R,GAMMA,NZ,STEPS[,MODES]] ... [--factor-gb 6] [--tolerance 1e-9]
          [--docs [docs/pde.md]]

Each point's record (the base state's summary, its periods and seconds, each
mode's leading multipliers, matvecs and seconds, the peak memory) goes into
``--records``, which the repository keeps, as soon as the point is done; its
state at t = 0 goes to ``--out`` as ``R<R>_g<GAMMA>_<NZ>x<STEPS>.state.npy``,
which it does not (a state is megabytes).  A point already recorded is read,
not rerun; one recorded without some of the modes asked gets them, on its
state settled again (a period, where its state was saved); and a point starts
from the state of the finest point of its R and drive in ``--out`` that is no
finer in cells or steps (interpolated in z where the cells differ; from the
hydrostatic bed where there is none, or where that start fails its first
steps), which changes the periods marched, not the state.
Each record keeps the tolerance its state was settled to (``--tolerance``; the
table gives it where it is not the default).  The records marked ``recovered``
were run on 2026-12-21 to 24 on a machine whose run folder was lost with it:
they hold the digits docs/pde.md printed (no multipliers, matvecs or summary; a
kind only where the docs gave it).
Then ``weak.md`` tabulates every point recorded; for each three grids that
differ in one direction only, the observed order and, where it is within 0.25
of the scheme's 2, the Richardson estimate of that direction's limit; for each R
and drive, the limit of its two finest grids in the cells over those orders
(m = 1's, and any other mode's that a pair of grids ran),
widened by the step's bound where a halving of the step was measured; and for
each drive, R_c of the largest exponent over those modes, between the largest R
that decays and the smallest that grows, beside the paper's two theories' R_c.
``weak.png`` plots m = 1 against the cells, its limits against R, and the
(R, Gamma) plane: the signs, R_c and the theories' R_c.
``--docs`` pastes the four tables into docs/pde.md, whose "Weak dissipation"
section prints them (a test keeps the two equal).

The default series costs its records' seconds (the first table of docs/pde.md,
"Weak dissipation", gives each point's; they were run on two machines, the later
1.9-2.7 times slower); it runs one point at a time, so two runs with disjoint ``--point``
lists use both cores.
"""

from __future__ import annotations

import argparse
import fcntl
import functools
import json
import math
import re
import resource
import time
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np
from scipy.optimize import brentq

from pyanalysis.analysis.convergence import limit_band, richardson
from pyanalysis.errors import ParameterError, StageFailed
from pyanalysis.pde.base import SETTLED, regrid
from pyanalysis.pde.floquet import floquet_modes
from pyanalysis.pde.params import BedParameters, Grid
from pyanalysis.pde.stability import settled_state, wavenumber
from pyanalysis.theory.bounce import check_gamma
from pyanalysis.theory.onset import Method, peak_function
from pyanalysis.theory.stability import ModelParameters

#: R, Gamma, cells, steps a period, modes
DEFAULT_POINTS = [
    (160.0, 1.1, 3168, 3152, (1, 2)), (160.0, 1.1, 3168, 6304, (1,)), (160.0, 1.1, 6336, 3152, (1,)),
    (160.0, 1.1, 6336, 6304, (1,)),
    (160.0, 1.2, 1584, 1584, (1,)), (160.0, 1.2, 1584, 3168, (1,)), (160.0, 1.2, 1584, 6336, (1,)),
    (160.0, 1.2, 3168, 3152, (1, 2, 3, 4)), (160.0, 1.2, 3168, 6304, (1,)),
    (160.0, 1.2, 6336, 3152, (1,)), (160.0, 1.2, 6336, 6304, (1,)),
    (160.0, 1.2, 12672, 3152, (1,)),
    (160.0, 1.6, 3168, 3152, (1, 2)), (160.0, 1.6, 3168, 6304, (1,)), (160.0, 1.6, 6336, 3152, (1,)),
    (160.0, 2.0, 3168, 6304, (1, 2)), (160.0, 2.0, 3168, 12608, (1,)),
    (160.0, 2.0, 6336, 6304, (1,)),
    (200.0, 1.2, 3168, 3152, (1,)), (200.0, 1.2, 3168, 6304, (1,)),
    (200.0, 1.2, 6336, 3152, (1,)), (200.0, 1.2, 6336, 6304, (1,)), (200.0, 1.2, 12672, 6304, (1,)),
    (240.0, 0.9, 3168, 6304, (1,)), (240.0, 0.9, 6336, 3152, (1,)), (240.0, 0.9, 6336, 6304, (1,)),
    (240.0, 0.9, 12672, 3152, (1,)),
    (240.0, 1.0, 3168, 6304, (1,)), (240.0, 1.0, 6336, 3152, (1,)), (240.0, 1.0, 6336, 6304, (1,)),
    (240.0, 1.0, 12672, 6304, (1,)),
    (240.0, 1.02, 3168, 6304, (1,)), (240.0, 1.02, 6336, 3152, (1,)), (240.0, 1.02, 6336, 6304, (1,)),
    (240.0, 1.02, 12672, 6304, (1,)),
    (240.0, 1.05, 3168, 6304, (1,)), (240.0, 1.05, 6336, 3152, (1,)), (240.0, 1.05, 6336, 6304, (1,)),
    (240.0, 1.1, 3168, 6304, (1, 2)), (240.0, 1.1, 6336, 3152, (1,)), (240.0, 1.1, 6336, 6304, (1, 2)),
    (240.0, 1.2, 3168, 6304, (1, 2)), (240.0, 1.2, 6336, 3152, (1, 2)), (240.0, 1.2, 6336, 6304, (1, 2)),
    (240.0, 1.6, 3168, 6304, (1,)), (240.0, 1.6, 3168, 12608, (1,)),
    (240.0, 1.6, 6336, 6304, (1,)), (240.0, 1.6, 12672, 6304, (1,)),
    (280.0, 1.6, 3168, 6304, (1,)), (280.0, 1.6, 6336, 6304, (1,)), (280.0, 1.6, 12672, 6304, (1,)),
    (320.0, 1.2, 3168, 3152, (1, 2, 3, 4)), (320.0, 1.2, 3168, 6304, (1,)),
    (320.0, 1.2, 6336, 3152, (1,)), (320.0, 1.2, 6336, 6304, (1,)),
    (320.0, 1.2, 12672, 6304, (1,)),
    (320.0, 1.6, 3168, 6304, (1,)), (320.0, 1.6, 3168, 12608, (1,)), (320.0, 1.6, 6336, 6304, (1,)),
    (320.0, 2.0, 3168, 6304, (1, 2, 3, 4)), (320.0, 2.0, 3168, 12608, (1,)),
    (320.0, 2.0, 3168, 25216, (1, 2, 3, 4)), (320.0, 2.0, 6336, 12608, (1, 2, 3, 4)),
    (320.0, 2.0, 6336, 25216, (1, 2, 3, 4)),
]


#: Where the points' records are kept
RECORDS = Path(__file__).parents[1] / "docs" / "data" / "weak_dissipation.json"

#: The section of the docs that prints the report's tables, and the section after it
DOCS = Path(__file__).parents[1] / "docs" / "pde.md"
DOCS_SECTION = ("## Weak dissipation", "## Tall boxes")

#: The box's width; its height and temperature are BedParameters' defaults (10)
WIDTH = 10.0

#: The largest R searched for the paper's theories' R_c
THEORY_R_MAX = 1e4

#: The paper's two theories the report sets beside the PDE's R_c, and their names
THEORIES: tuple[tuple[Method, str], ...] = (("averaged", "averaged"), ("floquet", "eq. 9"))

#: The scheme's order in space and in time (central differences, TR-BDF2)
SCHEME_ORDER = 2.0
#: How far from it an observed order may be for its Richardson limit to be given
ASYMPTOTIC = 0.25
ASYMPTOTIC_ORDERS = (SCHEME_ORDER - ASYMPTOTIC, SCHEME_ORDER + ASYMPTOTIC)
#: The least a halving of the step has shrunk the next halving's effect: order 0.58, on
#: 1584 cells at R = 160, the lowest the step showed; so where only one halving was
#: measured, the step beyond it moves the exponent by at most d/(STEP_SHRINK - 1)
STEP_SHRINK = 2.0**0.58


def point_name(R: float, gamma: float, nz: int, steps: int) -> str:
    return f"R{R:g}_g{gamma:g}_{nz}x{steps}"


def _series(record: dict[str, Any]) -> tuple[float, float]:
    """The R and drive of a point."""
    return record["R"], record["gamma"]


def _grid(record: dict[str, Any]) -> tuple[float, float, int, int]:
    """What names a point: its R, drive, cells and steps."""
    return *_series(record), record["nz"], record["steps"]


def _start(out: Path, records: list[dict[str, Any]], R: float, gamma: float, nz: int,
           steps: int) -> np.ndarray | None:
    """The state of the finest point of this R and drive whose state is in ``out``
    and that is no finer than (``nz``, ``steps``) in either, on ``nz`` cells; None
    for none."""
    coarser = [(r["nz"], r["steps"]) for r in records
               if _series(r) == (R, gamma) and r["nz"] <= nz and r["steps"] <= steps
               and (out / f"{point_name(R, gamma, r['nz'], r['steps'])}.state.npy").exists()]
    if not coarser:
        return None
    cells, its_steps = max(coarser)
    y = np.load(out / f"{point_name(R, gamma, cells, its_steps)}.state.npy")
    return y if cells == nz else regrid(y, nz)


def read_records(path: Path) -> list[dict[str, Any]]:
    records: list[dict[str, Any]] = json.loads(path.read_text()) if path.exists() else []
    return records


def save_record(path: Path, record: dict[str, Any]) -> None:
    """Put ``record`` into the file, in place of one of the same grid; under a lock,
    since two runs (one a core) share the file."""
    with open(path.with_suffix(".lock"), "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        records = [r for r in read_records(path) if _grid(r) != _grid(record)] + [record]
        records.sort(key=_grid)
        path.write_text(json.dumps(records, indent=1, ensure_ascii=False) + "\n")


def run_point(out: Path, records: list[dict[str, Any]], R: float, gamma: float, nz: int,
              steps: int, modes: tuple[int, ...], factor_memory: float,
              tolerance: float = SETTLED) -> dict[str, Any]:
    """One point's record: the one in ``records``, with the modes it lacks added
    (on its state settled again from ``out``, a period where it was saved), or run."""
    done = next((r for r in records if _grid(r) == (R, gamma, nz, steps)), None)
    missing = [m for m in modes if done is None or not _ran(done, m)]
    if done is not None and not missing:
        return done
    started = time.perf_counter()
    start = _start(out, records, R, gamma, nz, steps)
    params = BedParameters(gamma=gamma, R=R)
    try:
        base = settled_state(params, Grid(nz, steps), start=start, tolerance=tolerance)
    except StageFailed:
        if start is None:
            raise
        # An interpolated shock can be too steep for the first steps' stages
        # where the bed's own evolution on this grid is not (R = 320, Gamma = 2)
        print(f"{point_name(R, gamma, nz, steps)}: the interpolated start failed; "
              "starting from the hydrostatic bed", flush=True)
        start = None
        base = settled_state(params, Grid(nz, steps), tolerance=tolerance)
    record: dict[str, Any] = done or {
        "R": R, "gamma": gamma, "nz": nz, "steps": steps,
        "state_s": time.perf_counter() - started, "periods": base.periods_marched,
        "tolerance": tolerance, "interpolated_start": start is not None,
        "summary": base.summary(), "modes": []}
    np.save(out / f"{point_name(R, gamma, nz, steps)}.state.npy", base.states[0])
    for m in missing:
        started = time.perf_counter()
        result = floquet_modes(base, wavenumber(m, WIDTH), count=2, factor_memory=factor_memory)
        seconds = time.perf_counter() - started
        record["modes"].append({
            "m": m, "s": seconds, "matvecs": result.matvecs,
            "multipliers": [[mode.multiplier.real, mode.multiplier.imag] for mode in result.modes],
            "exponents": [mode.exponent for mode in result.modes],
            "kinds": [mode.kind for mode in result.modes]})
        record["modes_s"] = record.get("modes_s", 0.0) + seconds
    record["modes"].sort(key=lambda d: d["m"])
    record["maxrss_GB"] = max(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1e6,
                              record.get("maxrss_GB", 0.0))
    return record


def _ran(record: dict[str, Any], m: int) -> bool:
    return any(d["m"] == m for d in record["modes"])


def _mode(record: dict[str, Any], m: int) -> dict[str, Any]:
    mode: dict[str, Any] = next(d for d in record["modes"] if d["m"] == m)
    return mode


def _exponent(record: dict[str, Any], m: int) -> float:
    return float(_mode(record, m)["exponents"][0])


def _m1(record: dict[str, Any]) -> float:
    return _exponent(record, 1)


def _near(records: list[dict[str, Any]], R: float, gamma: float, nz: int,
          steps: int) -> dict[str, Any] | None:
    """The point of this R, drive and cells whose steps are within 1% of ``steps``
    (a grid's steps are rounded to 16 from its cells: 3152 beside 3168)."""
    return next((r for r in records if _series(r) == (R, gamma) and r["nz"] == nz
                 and abs(r["steps"] - steps) <= 0.01 * steps), None)


def refinements(records: list[dict[str, Any]]) -> list[str]:
    """Each three points of one R and drive that double one direction, the other
    fixed (to 1%): the observed order and, where it is within ASYMPTOTIC of the
    scheme's, the Richardson limit of that direction."""
    lines = []
    for r in sorted(records, key=_grid):
        for name in ("cells", "steps"):
            grids = [(r["nz"] * 2**j, r["steps"]) if name == "cells" else
                     (r["nz"], r["steps"] * 2**j) for j in range(3)]
            found = [_near(records, *_series(r), *g) for g in grids]
            if any(f is None for f in found):
                continue
            values = [_m1(f) for f in found if f is not None]
            label = " → ".join(f"{f['nz']}×{f['steps']}" for f in found if f is not None)
            d1, d2 = values[1] - values[0], values[2] - values[1]
            # A limit only from a sequence near the scheme's order: the others
            # are not yet asymptotic, and extrapolating them is not a result
            fit = richardson(values[0], values[1], values[2], order_range=ASYMPTOTIC_ORDERS)
            if not fit.monotone:
                lines.append(f"| {r['R']:g} | {r['gamma']:g} | {name} | {label} | "
                             f"increments {d1:+.6f}, {d2:+.6f}: not monotone | |")
                continue
            limit = f"{fit.value:+.6f}" if fit.plausible else "none: not asymptotic"
            lines.append(f"| {r['R']:g} | {r['gamma']:g} | {name} | {label} | increments "
                         f"{d1:+.6f}, {d2:+.6f}: order {fit.order:.2f} | {limit} |")
    return lines


@dataclass(frozen=True)
class CellsLimit:
    """The exponent of mode ``m``'s limit at one R and drive, as a band.

    ``low``/``high`` bound the limit in the cells from the two finest grids that
    double them at one step (orders within ASYMPTOTIC of the scheme's: every
    three-grid sequence measured 1.90-1.98), widened by the most the step can
    still move it, where a halving of the step was measured on no finer cells.
    """

    R: float
    gamma: float
    grids: tuple[tuple[int, int], tuple[int, int]]
    low: float
    high: float
    step_checked: bool
    kind: str
    m: int = 1

    @property
    def mid(self) -> float:
        return 0.5 * (self.low + self.high)

    @property
    def sign(self) -> str:
        if self.low > 0:
            return "grows" if self.step_checked else "grows in the cells, step unchecked"
        if self.high < 0:
            return "decays" if self.step_checked else "decays in the cells, step unchecked"
        return "undecided"


def _step_shift(records: list[dict[str, Any]], R: float, gamma: float, nz: int,
                steps: int, m: int = 1) -> float | None:
    """The most the step beyond ``steps`` can move the exponent, from the halvings
    measured about ``steps`` on the finest cells up to ``nz`` (the effect shrinks
    as the cells refine: 4–6 times a doubling); None where none was measured.

    Beyond the last measured halving d the rest is d/(shrink - 1), with the shrink
    that two successive halvings there show, else STEP_SHRINK; a halving that does
    not shrink the next bounds nothing (infinite).
    """
    for cells in sorted({r["nz"] for r in records if r["nz"] <= nz}, reverse=True):
        here = _near(records, R, gamma, cells, steps)
        if here is None:
            continue
        # the points at N/2, N, 2N, 4N steps that were run, unbroken
        coarser = _near(records, R, gamma, cells, steps // 2)
        run = ([coarser] if coarser else []) + [here]
        for finer in (_near(records, R, gamma, cells, s) for s in (2 * steps, 4 * steps)):
            if finer is None:
                break
            run.append(finer)
        halvings = np.diff([_exponent(p, m) for p in run])
        if not halvings.size:
            continue
        shrink = STEP_SHRINK
        if halvings.size > 1:
            shrink = halvings[-2] / halvings[-1] if halvings[-2] * halvings[-1] > 0 else 0.0
        if shrink <= 1:
            return math.copysign(math.inf, halvings[-1])
        beyond = (halvings[1:] if coarser else halvings).sum()  # the halvings past N
        return float(beyond + halvings[-1] / (shrink - 1))
    return None


def cells_limits(records: list[dict[str, Any]], m: int = 1) -> list[CellsLimit]:
    """Per R and drive, mode ``m``'s limit from its finest pair of grids that ran
    it and double the cells at one step (the most cells, then the most steps)."""
    records = [r for r in records if _ran(r, m)]
    limits = []
    for R, gamma in sorted({_series(r) for r in records}):
        pairs = []
        for fine in (r for r in records if _series(r) == (R, gamma)):
            coarse = _near(records, R, gamma, fine["nz"] // 2, fine["steps"])
            if coarse is not None:
                pairs.append((coarse, fine))
        if not pairs:
            continue
        coarse, fine = max(pairs, key=lambda p: (p[1]["nz"], p[1]["steps"]))
        low, high = limit_band(_exponent(coarse, m), _exponent(fine, m), ASYMPTOTIC_ORDERS)
        shift = _step_shift(records, R, gamma, fine["nz"], fine["steps"], m)
        if shift is not None:
            low, high = low + min(shift, 0.0), high + max(shift, 0.0)
        kind = _mode(fine, m)["kinds"][0]
        limits.append(CellsLimit(R, gamma, ((coarse["nz"], coarse["steps"]),
                                            (fine["nz"], fine["steps"])),
                                 low, high, shift is not None, kind, m))
    return limits


def _zero_in_log_r(points: list[tuple[float, float]]) -> float:
    """Where the broken line through (ln R, value), which starts below zero and
    ends above it, first crosses zero upwards."""
    for (r0, v0), (r1, v1) in zip(points, points[1:]):
        if v0 < 0 <= v1:
            return math.exp(math.log(r0) + (math.log(r1) - math.log(r0)) * -v0 / (v1 - v0))
    raise ValueError(f"the line through {points} does not cross zero upwards")


@functools.cache  # the table and the figure both ask, a brentq over the theory each
def _theory_onset_r(method: Method, gamma: float) -> float:
    """R where the paper's theory (m = 1, maximised over q) changes sign at
    ``gamma``; NaN outside the drives its flight exists for (Gamma <= 1: no launch)."""
    try:
        check_gamma(gamma)
    except ParameterError:
        return math.nan
    temperature = BedParameters(gamma=gamma).T

    def peak(R: float) -> float:
        return peak_function(method, ModelParameters(R=R, T=temperature, L=WIDTH, m=1))(gamma).value
    # R_c grows without bound as Gamma falls to 1 (eq. 9's is 243 at Gamma = 1.02)
    return float(brentq(peak, 0.5, THEORY_R_MAX, xtol=1e-3)) if peak(THEORY_R_MAX) > 0 else math.inf


def _theory_text(R_c: float) -> str:
    """A theory's R_c as the table prints it, saying so where there is none."""
    if math.isnan(R_c):
        return "no flight"
    return f"> {THEORY_R_MAX:g}" if math.isinf(R_c) else f"{R_c:.2f}"


def leading(limits: list[CellsLimit]) -> list[tuple[CellsLimit, tuple[int, ...]]]:
    """Per R and drive, the band of the largest exponent over the modes that have
    a limit there, and those modes.

    The largest exponent lies between the modes' largest low and largest high
    ends.  It grows as its growing mode does (that mode's step decides), and it
    decays only as all of them do (every step decides); the band is named by the
    mode whose end decides: the largest low where it grows, else the largest high.
    """
    combined = []
    for R, gamma in sorted({(c.R, c.gamma) for c in limits}):
        here = [c for c in limits if (c.R, c.gamma) == (R, gamma)]
        low = max(here, key=lambda c: c.low)
        named = low if low.low > 0 else max(here, key=lambda c: c.high)
        checked = low.step_checked if low.low > 0 else all(c.step_checked for c in here)
        combined.append((replace(named, low=low.low, high=max(c.high for c in here),
                                 step_checked=checked),
                         tuple(sorted(c.m for c in here))))
    return combined


@dataclass(frozen=True)
class Onset:
    """One drive's R_c: the bracket between the largest R that decays and the
    smallest that grows (``decays``, ``grows``), and where the lines through the
    bands' middles, high and low ends cross zero in ln R between them (``R_c``,
    ``low``, ``high``: a higher exponent crosses at a lower R); ``mode`` is the
    band that grows at ``grows``."""

    gamma: float
    decays: float
    grows: float
    R_c: float
    low: float
    high: float
    mode: CellsLimit


def onset(column: list[CellsLimit]) -> Onset | None:
    """R_c from one drive's bands of its largest exponent, sorted by R; None where
    no R is decided to grow above one decided to decay."""
    grows = [c.R for c in column if c.sign == "grows"]
    decays = [c.R for c in column if c.sign == "decays" and (not grows or c.R < grows[0])]
    if not grows or not decays:
        return None
    inside = [c for c in column if decays[-1] <= c.R <= grows[0]]
    # every line starts below zero (decays[-1]'s band) and ends above it (grows[0]'s)
    low, middle, high = (_zero_in_log_r([(c.R, getattr(c, end)) for c in inside])
                         for end in ("high", "mid", "low"))
    return Onset(column[0].gamma, decays[-1], grows[0], middle, low, high,
                 next(c for c in inside if c.R == grows[0]))


def _columns(limits: list[CellsLimit]) -> list[list[tuple[CellsLimit, tuple[int, ...]]]]:
    """The bands of the largest exponent (with their modes), a drive at a time, by R."""
    largest = leading(limits)
    return [sorted((c for c in largest if c[0].gamma == gamma), key=lambda c: c[0].R)
            for gamma in sorted({c.gamma for c in limits})]


def neutral_curve(limits: list[CellsLimit]) -> list[str]:
    """Per drive, R_c of the largest exponent over the modes with limits (onset),
    beside the paper's two theories' R_c at that drive."""
    lines = []
    for column in _columns(limits):
        gamma = column[0][0].gamma
        theories = " | ".join(_theory_text(_theory_onset_r(method, gamma)) for method, _ in THEORIES)
        found = onset([c for c, _ in column])
        if found is None:
            signs = "; ".join(f"{c.R:g}: {c.sign} (m = {', '.join(map(str, modes))})"
                              for c, modes in column)
            lines.append(f"| {gamma:g} | no crossing decided (R {signs}) | | | {theories} |")
            continue
        lines.append(f"| {gamma:g} | {found.decays:g}–{found.grows:g} | {found.R_c:.0f} "
                     f"({found.low:.0f}–{found.high:.0f}) | m = {found.mode.m}, "
                     f"{found.mode.kind} | {theories} |")
    return lines


def _looser(record: dict[str, Any]) -> str:
    """The state's tolerance, where it was not the default."""
    tolerance = record.get("tolerance", SETTLED)  # the default, before it was recorded
    return "" if tolerance == SETTLED else f", to {tolerance:g}"


def _octave(steps: int) -> int:
    """The power of two nearest ``steps``: 3152 and 3168 steps plot on one line."""
    return round(math.log2(steps))


def _typeset(table: str) -> str:
    """The table with its negative numbers' hyphens set as minus signs, as the docs print them."""
    return re.sub(r"(?<![\w.])-(?=[\d.])", "\u2212", table)


def every_limit(records: list[dict[str, Any]]) -> list[CellsLimit]:
    """The limit bands of every mode that a pair of grids ran, mode by mode."""
    modes = sorted({d["m"] for r in records for d in r["modes"]})
    return [c for m in modes for c in cells_limits(records, m)]


def report_tables(records: list[dict[str, Any]]) -> list[str]:
    """The report's four tables: the points, the observed orders, the limit
    bands and the neutral curve."""
    rows = ["| R | Γ | cells × steps | m = 1 | other modes | state s (periods) | "
            "modes s | peak GB |", "| --- | --- | --- | --- | --- | --- | --- | --- |"]
    for r in sorted(records, key=_grid):
        others = ", ".join(f"m = {m['m']}: {m['exponents'][0]:+.6f}" for m in r["modes"][1:])
        rows.append(f"| {r['R']:g} | {r['gamma']:g} | {r['nz']} × {r['steps']} | {_m1(r):+.6f} | "
                    f"{others} | {r['state_s']:.0f} ({r['periods']}{_looser(r)}) | "
                    f"{r['modes_s']:.0f} | {r['maxrss_GB']:.1f} |")
    orders = ["| R | Γ | refined | grids | increments, observed order | its limit |",
              "| --- | --- | --- | --- | --- | --- |", *refinements(records)]
    limits = every_limit(records)
    bands = ["| R | Γ | m | grids | limit (cells, step) | sign | leading multiplier |",
             "| --- | --- | --- | --- | --- | --- | --- |"]
    for c in limits:
        bands.append(f"| {c.R:g} | {c.gamma:g} | {c.m} | "
                     f"{' → '.join(f'{nz}×{steps}' for nz, steps in c.grids)} | "
                     f"{c.low:+.6f} to {c.high:+.6f} | {c.sign} | {c.kind} |")
    theories = " | ".join(f"{name} R_c" for _, name in THEORIES)
    curve = [f"| Γ | R_c bracket | R_c (range) | at onset | {theories} |",
             "| --- | --- | --- | --- | --- | --- |", *neutral_curve(limits)]
    return [_typeset("\n".join(t)) for t in (rows, orders, bands, curve)]


def paste_tables(doc: str, tables: list[str]) -> str:
    """``doc`` with each table of its weak-dissipation section whose header is
    one of ``tables``' replaced by that table; the section's other tables (the
    tolerance's) are its own.  Every one of ``tables`` must be found once."""
    head, tail = doc.index(DOCS_SECTION[0]), doc.index(DOCS_SECTION[1])
    by_header = {t.split("\n", 1)[0]: t for t in tables}
    lines = doc[head:tail].split("\n")
    out: list[str] = []
    pasted: list[str] = []
    first = 0
    while first < len(lines):
        end = first
        while end < len(lines) and lines[end].startswith("|"):
            end += 1
        if end == first:
            out.append(lines[first])
            first += 1
            continue
        table = by_header.get(lines[first])
        if table is None:
            out.extend(lines[first:end])
        else:
            pasted.append(lines[first])
            out.append(table)
        first = end
    if sorted(pasted) != sorted(by_header):
        raise ValueError(f"{DOCS_SECTION[0]!r} holds the report's tables "
                         f"{sorted(pasted)}, not each of {sorted(by_header)} once")
    return doc[:head] + "\n".join(out) + doc[tail:]


def write_report(out: Path, records: list[dict[str, Any]]) -> list[str]:
    """Write weak.md and weak.png; returns weak.md's tables."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    tables = report_tables(records)
    (out / "weak.md").write_text("\n\n".join(tables) + "\n")
    limits = every_limit(records)
    m1 = [c for c in limits if c.m == 1]

    figure, (axes, onset_axes, plane) = plt.subplots(1, 3, figsize=(18, 7), layout="constrained")
    for key in sorted({(*_series(r), _octave(r["steps"])) for r in records}):
        R, gamma, _ = key
        group = [r for r in records if (*_series(r), _octave(r["steps"])) == key]
        line = sorted((r["nz"], _m1(r)) for r in group)
        axes.plot(*zip(*line), "o-", label=f"R = {R:g}, Γ = {gamma:g}, "
                  f"{'/'.join(str(s) for s in sorted({r['steps'] for r in group}))} steps")
    axes.axhline(0.0, color="k", lw=0.8)
    axes.set_xscale("log", base=2)
    axes.set_xlabel("cells in z")
    axes.set_ylabel("m = 1 exponent")
    axes.legend(fontsize=6, ncol=2, loc="upper center", bbox_to_anchor=(0.5, -0.12))
    for gamma in sorted({c.gamma for c in m1}):
        column = sorted((c for c in m1 if c.gamma == gamma), key=lambda c: c.R)
        onset_axes.errorbar([c.R for c in column], [c.mid for c in column],
                            yerr=[[c.mid - c.low for c in column],
                                  [c.high - c.mid for c in column]],
                            fmt="o-", capsize=3, label=f"Γ = {gamma:g}")
    onset_axes.axhline(0.0, color="k", lw=0.8)
    onset_axes.set_xscale("log", base=2)
    computed = sorted({c.R for c in m1})
    onset_axes.set_xticks(computed, [f"{R:g}" for R in computed])
    onset_axes.set_xlabel("R")
    onset_axes.set_ylabel("m = 1 exponent, limit of the cells")
    if m1:
        onset_axes.legend(fontsize=7)
    _plot_plane(plane, limits)
    figure.savefig(out / "weak.png", dpi=120)
    return tables


#: How the (R, Gamma) plane marks each sign of the largest exponent
SIGN_MARKS: dict[str, dict[str, Any]] = {
    "grows": {"marker": "o", "color": "C3"},
    "grows in the cells, step unchecked": {"marker": "o", "color": "C3", "fillstyle": "none"},
    "decays": {"marker": "o", "color": "C0"},
    "decays in the cells, step unchecked": {"marker": "o", "color": "C0", "fillstyle": "none"},
    "undecided": {"marker": "x", "color": "0.4"}}


def _plot_plane(plane: Any, limits: list[CellsLimit]) -> None:
    """The (R, Gamma) plane: the sign of the largest exponent at each point, R_c
    with its range at each drive where one is located, and the paper's theories'
    R_c at the same drives."""
    columns = _columns(limits)
    labelled: set[str] = set()

    def once(label: str) -> str | None:
        """The legend's label the first time it is drawn."""
        first = label not in labelled
        labelled.add(label)
        return label if first else None

    for column in columns:
        for c, _ in column:
            plane.plot(c.R, c.gamma, linestyle="none", label=once(c.sign), **SIGN_MARKS[c.sign])
        found = onset([c for c, _ in column])
        if found is not None:
            plane.errorbar(found.R_c, found.gamma, fmt="s", color="k", capsize=3,
                           xerr=[[found.R_c - found.low], [found.high - found.R_c]],
                           label=once("R_c (range)"))
    gammas = [column[0][0].gamma for column in columns]
    for method, name in THEORIES:
        plane.plot([_theory_onset_r(method, g) for g in gammas], gammas, "--", label=f"{name} R_c")
    plane.set_xscale("log")
    plane.set_xlabel("R")
    plane.set_ylabel("Γ")
    plane.set_title("largest exponent over the modes run", fontsize=9)
    if columns:
        plane.legend(fontsize=7)


def _point(text: str) -> tuple[float, float, int, int, tuple[int, ...]]:
    parts = text.split(",")
    modes = tuple(int(m) for m in parts[4:]) or (1,)
    return float(parts[0]), float(parts[1]), int(parts[2]), int(parts[3]), modes


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="runs/weak",
                        help="folder of the states and the report (default runs/weak)")
    parser.add_argument("--records", type=Path, default=RECORDS,
                        help="the points' records (default docs/data/weak_dissipation.json)")
    parser.add_argument("--point", type=_point, action="append",
                        help="R,GAMMA,NZ,STEPS[,MODES...] (default: the series above)")
    parser.add_argument("--factor-gb", type=float, default=6.0,
                        help="stage factors each map keeps, GB (default 6)")
    parser.add_argument("--tolerance", type=float, default=SETTLED,
                        help=f"the state's settle tolerance (default {SETTLED:g})")
    parser.add_argument("--docs", type=Path, nargs="?", const=DOCS,
                        help="also paste the report's tables into this file's weak-dissipation "
                             "section (default docs/pde.md)")
    args = parser.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    for R, gamma, nz, steps, modes in args.point or DEFAULT_POINTS:
        # Read again for each point: a run on the other core may have added a start
        record = run_point(out, read_records(args.records), R, gamma, nz, steps, modes,
                           args.factor_gb * 1e9, args.tolerance)
        save_record(args.records, record)
        print(f"R = {R:g}, Gamma = {gamma:g}, {nz} x {steps}: m = 1 {_m1(record):+.6f}",
              flush=True)
    tables = write_report(out, read_records(args.records))
    print(f"wrote {out / 'weak.md'} and {out / 'weak.png'}")
    if args.docs is not None:
        args.docs.write_text(paste_tables(args.docs.read_text(), tables))
        print(f"pasted its tables into {args.docs}")


if __name__ == "__main__":
    main()
