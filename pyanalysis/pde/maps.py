"""Maps of the PDE's growth exponent over the drive and one more parameter.

Each point of a map is a periodic x-uniform state
(:func:`pyanalysis.pde.base.periodic_state`) and the leading Floquet
exponents of its horizontal modes (:func:`pyanalysis.pde.stability.pde_stability`);
the map's answer is where the largest of them is positive, and the drive
Gamma_c(x) at which it first changes sign along each column.  Columns (one
value of the second parameter, the drives in ascending order, each state
marched from the one before) run in parallel worker processes; the table
``map_<axis>.json`` is rewritten atomically after every column, and a
rerun skips the columns already there, unless one of their points failed.
"""

from __future__ import annotations

import json
import logging
import math
import time
from collections.abc import Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import asdict, replace
from pathlib import Path
from typing import Any

import numpy as np

from pyanalysis import jsonout
from pyanalysis.errors import ParameterError, StageFailed, check_choice, check_integer, check_positive
from pyanalysis.pde.params import BedParameters, Grid
from pyanalysis.pde.stability import Sides, pde_stability, settled_state
from pyanalysis.theory.floquet import floquet_peak
from pyanalysis.theory.stability import ModelParameters, growth_rate_averaged, maximise_over_q

__all__ = ["AXES", "LEVELS_FILE", "column", "crossing", "stability_map", "largest_exponent",
           "exponent_grid", "theory_levels", "read_map", "write_levels"]

logger = logging.getLogger(__name__)

#: Parameters a map can run along, besides the drive.
AXES = ("H", "T", "R", "b", "chi")
#: One column of a map beside the paper's theories (:func:`write_levels`).
LEVELS_FILE = "levels.json"

#: Times a column's step is halved where a drive's stages fail: a landing
#: that outpaces the step (at T = 3, Gamma = 2 the state reaches Mach 3.7
#: and 448 cells need 1600 steps a period, not the 400 of the sound speed).
_REFINEMENTS = 2


def column(base: BedParameters, axis: str, value: float, gammas: Sequence[float],
           modes: Sequence[int], L: float, sides: Sides, fineness: float) -> list[dict[str, Any]]:
    """The points of one column: ``axis = value``, every drive of ``gammas`` in order.

    Each state is marched from the one before.  Where the step is too long
    for a drive's landing (a stage that does not converge), that drive and
    the stronger ones are computed again with half the step, up to
    :data:`_REFINEMENTS` times.  A point that grows on a grid coarser than
    the resolving one is computed again on the resolving grid, which decides
    (the coarse exponent is kept as ``coarse_largest``)."""
    points: list[dict[str, Any]] = []
    previous, refinement = None, 1
    for gamma in sorted(gammas):
        params = replace(base, gamma=float(gamma), **{axis: float(value)})
        started = time.perf_counter()
        grid = _grid(params, fineness, refinement)
        try:
            state, refinement = _resolved_state(params, fineness, refinement, previous)
            grid = state.grid
            result = pde_stability(params, modes, L, sides, grid, count=2, base=state)
            coarse = None
            if result.largest.exponent >= 0 and fineness < 1:
                # A growing mode counts only on the resolving grid: at half of it
                # (R = 40, Gamma = 1.6) m = 2 gave +0.0067 where the resolving
                # grid gives -0.036
                coarse = result.largest.exponent
                state, _ = _resolved_state(params, 1.0, refinement, None)
                grid = state.grid
                result = pde_stability(params, modes, L, sides, grid, count=2, base=state)
        except ParameterError as exc:
            if isinstance(exc, StageFailed):
                grid = Grid(exc.nz, exc.steps)
            points.append({axis: value, "gamma": float(gamma), "failed": str(exc),
                           "grid": [grid.nz, grid.steps]})
            previous = None
            continue
        # A state on another grid than the column's cannot start the next drive
        previous = state.states[-1] if coarse is None else None
        top = result.largest
        points.append({
            axis: value, "gamma": float(gamma), "grid": [grid.nz, grid.steps],
            "exponents": {str(e.m): e.exponent for e in result.exponents},
            "kinds": {str(e.m): e.modes[0].kind for e in result.exponents},
            "largest": top.exponent, "mode": top.m, "base": result.base,
            "periods": state.periods_marched, "seconds": time.perf_counter() - started,
        } | ({} if coarse is None else {"coarse_largest": coarse}))
        logger.info("%s = %g, Gamma = %g: largest exponent %.4g (m = %d)", axis, value,
                    gamma, top.exponent, top.m)
    return points


def _resolved_state(params: BedParameters, fineness: float, refinement: int,
                    start: Any) -> tuple[Any, int]:
    """The periodic state on :func:`_grid`, its step halved further while its
    stages fail; returns the state and the refinement used."""
    while True:
        try:
            return settled_state(params, _grid(params, fineness, refinement),
                                 start=start), refinement
        except StageFailed as exc:
            if refinement >= 2 ** _REFINEMENTS:
                raise
            logger.info("Gamma = %g: %s; again with half the step", params.gamma, exc)
            start, refinement = None, 2 * refinement


def _grid(params: BedParameters, fineness: float, refinement: int) -> Grid:
    """The resolving grid times ``fineness``, with ``refinement`` times its steps."""
    grid = Grid.resolving(params, fineness)
    return Grid(grid.nz, grid.steps * refinement)


def crossing(points: Sequence[dict[str, Any]]) -> float | None:
    """The first drive where the largest exponent turns non-negative, by linear
    interpolation between the two drives around it; None if it never does."""
    ok = sorted((p for p in points if "largest" in p), key=lambda p: p["gamma"])
    for a, b in zip(ok, ok[1:]):
        if a["largest"] < 0 <= b["largest"]:
            return a["gamma"] + (b["gamma"] - a["gamma"]) * -a["largest"] / (b["largest"]
                                                                           - a["largest"])
    if ok and ok[0]["largest"] >= 0:
        return ok[0]["gamma"]
    return None


def stability_map(out: str | Path, axis: str, values: Sequence[float], gammas: Sequence[float],
                  modes: Sequence[int] = (1, 2, 3, 4), base: BedParameters | None = None,
                  L: float = 10.0, sides: Sides = "slip", fineness: float = 1.0,
                  workers: int = 2) -> dict[str, Any]:
    """Compute (or complete) the map of the largest exponent over ``axis`` and Gamma.

    Parameters
    ----------
    out : path
        Folder of ``map_<axis>.json``.
    axis : str
        One of :data:`AXES`.
    values, gammas : sequence of float
        The columns and the drives of each.
    modes : sequence of int
        Modes over which the largest exponent is taken.
    base : BedParameters, optional
        The other parameters (the paper's scene by default).
    L, sides, fineness
        Box width, ``slip`` or ``cyclic``, and the resolution's factor.
    workers : int
        Columns computed at once.

    Returns
    -------
    dict
        The table: the settings, every point, and per column ``gamma_c``
        (None where the largest exponent keeps its sign) and the largest
        exponent found.
    """
    axis = check_choice("axis", axis, AXES)
    workers = check_integer("workers", workers, 1)
    fineness = check_positive("fineness", fineness)
    if not values or not gammas:
        raise ParameterError("values", f"{len(values)} values, {len(gammas)} drives",
                             "at least one of each")
    base = base or BedParameters(gamma=1.0)
    out = Path(out)
    path = out / f"map_{axis}.json"
    table: dict[str, Any] = {"axis": axis, "values": list(map(float, values)),
                             "gammas": sorted(map(float, gammas)), "modes": list(modes),
                             "base": asdict(base), "L": L, "sides": sides,
                             "fineness": fineness, "points": []}
    if path.is_file():
        settings = ("gammas", "modes", "base", "L", "sides", "fineness")
        old = json.loads(path.read_text())
        if {k: old.get(k) for k in settings} == json.loads(jsonout.dumps(
                {k: table[k] for k in settings})):
            table["points"] = old["points"]
    # A column with a failed point is computed again (with what the code now does)
    failed = {p[axis] for p in table["points"] if "failed" in p}
    table["points"] = [p for p in table["points"] if p[axis] not in failed]
    done = {p[axis] for p in table["points"]}
    todo = [v for v in map(float, values) if v not in done]
    with ProcessPoolExecutor(max_workers=min(workers, max(1, len(todo)))) as pool:
        futures = [pool.submit(column, base, axis, v, table["gammas"], list(modes), L, sides,
                               fineness) for v in todo]
        for future in as_completed(futures):
            table["points"] += future.result()
            table["columns"] = _columns(table, axis)
            jsonout.write(path, table)
    table["columns"] = _columns(table, axis)
    jsonout.write(path, table)
    return table


def _columns(table: dict[str, Any], axis: str) -> list[dict[str, Any]]:
    columns = []
    for value in table["values"]:
        points = [p for p in table["points"] if p[axis] == value and "largest" in p]
        if not points:
            continue
        top = max(points, key=lambda p: p["largest"])
        columns.append({axis: value, "gamma_c": crossing(points),
                        "largest": top["largest"], "at_gamma": top["gamma"],
                        "mode": top["mode"],
                        "failed": sum(1 for p in table["points"]
                                      if p[axis] == value and "failed" in p)})
    return sorted(columns, key=lambda c: c[axis])


def largest_exponent(table: dict[str, Any]) -> float:
    """The largest exponent anywhere on a map (NaN for an empty one)."""
    values = [p["largest"] for p in table["points"] if "largest" in p]
    return max(values) if values else math.nan


def exponent_grid(table: dict[str, Any]) -> np.ndarray:
    """The largest exponent as an array (values x gammas), NaN where missing."""
    axis = table["axis"]
    grid = np.full((len(table["values"]), len(table["gammas"])), math.nan)
    for p in table["points"]:
        if "largest" in p:
            grid[table["values"].index(p[axis]), table["gammas"].index(p["gamma"])] = p["largest"]
    return grid


def theory_levels(table: dict[str, Any], value: float,
                  modes: Sequence[int] = (1, 2)) -> list[dict[str, Any]]:
    """The PDE's exponents along one column of a map beside the paper's two theories.

    Per drive and mode: ``averaged`` (the growth rate of the averaged
    coefficients, maximised over the vertical wavenumber q), ``eq9`` (the
    Floquet exponent of eq. 9, maximised over q) and ``pde`` (the map's).  The
    paper's layer has no top wall and no excluded volume, so H and b enter only
    the PDE; both theories need a flight (Gamma > 1) and are None below it.
    """
    axis = table["axis"]
    value = float(value)
    points = sorted((p for p in table["points"] if p[axis] == value and "exponents" in p),
                    key=lambda p: p["gamma"])
    if not points:
        raise ParameterError("value", value, f"a column of the map: {axis} in {table['values']}")
    missing = [m for m in modes if str(m) not in points[0]["exponents"]]
    if missing:
        raise ParameterError("modes", list(modes), f"modes of the map: {table['modes']}")
    bed = table["base"] | {axis: value}
    rows = []
    for p in points:
        row: dict[str, Any] = {"gamma": p["gamma"]}
        for m in modes:
            theory = ModelParameters(R=bed["R"], T=bed["T"], L=table["L"], chi=bed["chi"], m=m)
            flight = p["gamma"] > 1.0
            row[str(m)] = {
                "averaged": maximise_over_q(lambda q: growth_rate_averaged(q, p["gamma"], theory),
                                            3.0).value if flight else None,
                "eq9": floquet_peak(p["gamma"], theory).value if flight else None,
                "pde": p["exponents"][str(m)]}
        rows.append(row)
    return rows


def read_map(path: str | Path) -> dict[str, Any]:
    """The table that :func:`stability_map` wrote to ``path`` (a ``map_<axis>.json``).

    Raises
    ------
    ParameterError
        For a file that cannot be read as JSON.
    """
    try:
        table: dict[str, Any] = json.loads(Path(path).read_text())
    except (OSError, ValueError) as exc:
        raise ParameterError("map", str(path), "a map_<axis>.json written by pde-map",
                             str(exc)) from None
    return table


def write_levels(out: str | Path, table: dict[str, Any], value: float,
                 modes: Sequence[int] = (1, 2)) -> dict[str, Any]:
    """:func:`theory_levels` of one column of a map, written to ``out/levels.json``.

    Returns
    -------
    dict
        What the file holds: the map's axis and base, the column's value and
        its rows.
    """
    rows = theory_levels(table, value, modes)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    levels = {"axis": table["axis"], "value": value, "base": table["base"],
              "fineness": table["fineness"], "rows": rows}
    jsonout.write(out / LEVELS_FILE, levels)
    return levels
