"""Maps of the PDE's growth exponent over the drive and one more parameter.

Each point of a map is a periodic x-uniform state
(:func:`pyanalysis.pde.base.periodic_state`) and the leading Floquet
exponents of its horizontal modes (:func:`pyanalysis.pde.stability.pde_stability`);
the map's answer is where the largest of them is positive, and the drive
Gamma_c(x) at which it first changes sign along each column.  Columns (one
value of the second parameter, the drives in ascending order, each state
marched from the one before) run in parallel worker processes.

A map keeps the campaign layer's promises (:mod:`pyanalysis.campaign`):
every point's parameters, the plan's size and the output folder are checked
before the first state; one driver at a time holds the folder
(:func:`~pyanalysis.campaign.lock.campaign_lock`); ``map_<axis>.json`` is
rewritten atomically after every column, and a rerun with the same settings
adds the columns asked for to those already there (computing again only
those with a failed point), while a rerun with other settings is refused.  A
map file that cannot be read is set aside, not fatal.  Killing the driver
(SIGTERM, SIGINT, or SIGKILL) stops its workers; the columns finished are
kept.

The results are typed: :class:`MapPoint`, :class:`MapColumn` and
:class:`StabilityMap`, which reads and writes the JSON table
(:meth:`StabilityMap.as_json`, :func:`read_map`), and :class:`LevelRow` for
one column beside the paper's theories.
"""

from __future__ import annotations

import ctypes
import json
import logging
import math
import signal
import time
from collections.abc import Callable, Sequence
from concurrent.futures import Future, ProcessPoolExecutor, as_completed
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from pyanalysis import jsonout
from pyanalysis.campaign.lock import campaign_lock
from pyanalysis.campaign.signals import interrupt_on_signals
from pyanalysis.errors import (
    CorruptData,
    Interrupted,
    ParameterError,
    StageFailed,
    check_choice,
    check_finite,
    check_integer,
    check_positive,
)
from pyanalysis.pde.params import MAX_GRID, BedParameters, Grid
from pyanalysis.pde.stability import SIDES, Sides, pde_stability, settled_state, wavenumber
from pyanalysis.theory.onset import peak_function
from pyanalysis.theory.stability import ModelParameters

__all__ = ["AXES", "LEVELS_FILE", "MAX_POINTS", "MAX_MODES", "MapPoint", "MapColumn",
           "StabilityMap", "LevelValues", "LevelRow", "ColumnLevels", "column", "compute_columns",
           "crossing", "decider",
           "map_path", "stability_map", "largest_exponent", "exponent_grid", "theory_levels",
           "read_map", "write_levels"]

logger = logging.getLogger(__name__)

#: Parameters a map can run along, besides the drive.
AXES = ("H", "T", "R", "b", "chi")
#: One column of a map beside the paper's theories (:func:`write_levels`).
LEVELS_FILE = "levels.json"
#: Points of a map (columns times drives) above which it is refused unless
#: asked for: each is a base state, seconds to minutes.
MAX_POINTS = 1000
#: Modes of a point at most: each is a Floquet problem about its base state.
MAX_MODES = 64
# The settings of a map that its points depend on: a rerun must repeat them
_SETTINGS = ("gammas", "modes", "base", "L", "sides", "fineness")

#: Times a column's step is halved where a drive's stages fail: a landing
#: that outpaces the step (at T = 3, Gamma = 2 the state reaches Mach 3.7
#: and 448 cells need 1600 steps a period, not the 400 of the sound speed).
_REFINEMENTS = 2


@dataclass
class MapPoint:
    """One point of a map: the drive ``gamma`` at ``value`` of the map's axis.

    Attributes
    ----------
    value, gamma : float
        Where it is.
    grid : (int, int)
        Cells and steps a period of its base state.
    exponents, kinds : dict
        By mode number (as text, the JSON's key): the leading exponent and
        its kind (empty for a failed point).
    largest : float or None
        The largest exponent, None for a failed point.
    mode : int or None
        Its mode.
    base : dict
        The base state's summary (:meth:`~pyanalysis.pde.base.BaseState.summary`).
    periods : int
        Periods marched to the periodic state.
    seconds : float
        Wall time of the point.
    coarse_largest : float or None
        The largest exponent on the coarse grid, where it grew there and
        the grid of :func:`decider` decided.
    failed : str or None
        Why the point could not be computed.
    """

    value: float
    gamma: float
    grid: tuple[int, int]
    exponents: dict[str, float] = field(default_factory=dict)
    kinds: dict[str, str] = field(default_factory=dict)
    largest: float | None = None
    mode: int | None = None
    base: dict[str, float] = field(default_factory=dict)
    periods: int = 0
    seconds: float = 0.0
    coarse_largest: float | None = None
    failed: str | None = None

    def as_json(self, axis: str) -> dict[str, Any]:
        """The point as the map file holds it: its value under the axis' name."""
        if self.failed is not None:
            return {axis: self.value, "gamma": self.gamma, "failed": self.failed,
                    "grid": list(self.grid)}
        return {axis: self.value, "gamma": self.gamma, "grid": list(self.grid),
                "exponents": self.exponents, "kinds": self.kinds, "largest": self.largest,
                "mode": self.mode, "base": self.base, "periods": self.periods,
                "seconds": self.seconds} | ({} if self.coarse_largest is None
                                            else {"coarse_largest": self.coarse_largest})

    @classmethod
    def from_json(cls, axis: str, obj: Any) -> MapPoint:
        """The point of a map file's entry (KeyError, TypeError or ValueError if it is not one)."""
        grid = (int(obj["grid"][0]), int(obj["grid"][1]))
        if "failed" in obj:
            return cls(float(obj[axis]), float(obj["gamma"]), grid, failed=str(obj["failed"]))
        largest = obj["largest"]
        return cls(float(obj[axis]), float(obj["gamma"]), grid,
                   {str(k): v for k, v in dict(obj["exponents"]).items()},
                   {str(k): str(v) for k, v in dict(obj.get("kinds", {})).items()},
                   None if largest is None else float(largest), int(obj["mode"]),
                   dict(obj.get("base", {})), int(obj.get("periods", 0)),
                   float(obj.get("seconds", 0.0)), obj.get("coarse_largest"))


@dataclass(frozen=True)
class MapColumn:
    """What one column of a map shows.

    Attributes
    ----------
    value : float
        The axis' value.
    gamma_c : float or None
        The first drive where the largest exponent turns non-negative
        (:func:`crossing`), None where it keeps its sign.
    largest, at_gamma : float
        The largest exponent of the column and its drive.
    mode : int
        Its mode.
    failed : int
        Points of the column that failed.
    """

    value: float
    gamma_c: float | None
    largest: float
    at_gamma: float
    mode: int
    failed: int


@dataclass
class StabilityMap:
    """A map of the largest exponent over one axis and the drive, as :func:`stability_map` makes it.

    Attributes
    ----------
    axis : str
        One of :data:`AXES`.
    values, gammas : list of float
        The columns and the drives (ascending).
    modes : list of int
        The modes over which the largest exponent is taken.
    base : dict
        The other parameters (a :class:`~pyanalysis.pde.params.BedParameters` as a dict).
    L : float
        The box width.
    sides : str
        ``slip`` or ``cyclic``.
    fineness : float
        The resolution's factor.
    points : list of MapPoint
        Every point computed.
    """

    axis: str
    values: list[float]
    gammas: list[float]
    modes: list[int]
    base: dict[str, float]
    L: float
    sides: str
    fineness: float
    points: list[MapPoint] = field(default_factory=list)

    @property
    def columns(self) -> list[MapColumn]:
        """Per value with a computed point, in ascending order: what its column shows."""
        columns = []
        for value in sorted(self.values):
            points = [p for p in self.points if p.value == value and p.largest is not None]
            if not points:
                continue
            top = max(points, key=lambda p: p.largest or 0.0)
            assert top.largest is not None and top.mode is not None
            columns.append(MapColumn(value, crossing(points), top.largest, top.gamma, top.mode,
                                     sum(1 for p in self.points
                                         if p.value == value and p.failed is not None)))
        return columns

    def settings(self) -> dict[str, Any]:
        """What its points depend on, as JSON values: a rerun must repeat it."""
        obj: dict[str, Any] = json.loads(jsonout.dumps({k: getattr(self, k)
                                                        for k in _SETTINGS}))
        return obj

    def as_json(self) -> dict[str, Any]:
        """The table as ``map_<axis>.json`` holds it."""
        return {"axis": self.axis, "values": self.values, "gammas": self.gammas,
                "modes": self.modes, "base": self.base, "L": self.L, "sides": self.sides,
                "fineness": self.fineness,
                "points": [p.as_json(self.axis) for p in self.points],
                "columns": [{self.axis: c.value} | {k: v for k, v in asdict(c).items()
                                                    if k != "value"} for c in self.columns]}

    @classmethod
    def from_json(cls, obj: Any) -> StabilityMap:
        """The map of a file's JSON (KeyError, TypeError or ValueError if it is not one)."""
        if not isinstance(obj, dict):
            raise TypeError(f"a JSON {type(obj).__name__}, not an object")
        axis = check_choice("axis", obj["axis"], AXES)
        if not isinstance(obj["points"], list):
            raise TypeError("its points are not a list")
        return cls(axis, [float(v) for v in obj["values"]], [float(g) for g in obj["gammas"]],
                   [int(m) for m in obj["modes"]], dict(obj["base"]), float(obj["L"]),
                   str(obj["sides"]), float(obj["fineness"]),
                   [MapPoint.from_json(axis, p) for p in obj["points"]])


@dataclass(frozen=True)
class LevelValues:
    """One mode at one drive: the averaged theory's, eq. 9's and the PDE's exponents.

    The two theories need a flight (Gamma > 1) and are None below it.
    """

    averaged: float | None
    eq9: float | None
    pde: float


@dataclass(frozen=True)
class LevelRow:
    """One drive of a column: :class:`LevelValues` by mode number."""

    gamma: float
    modes: dict[int, LevelValues]

    def as_json(self) -> dict[str, Any]:
        """The row as ``levels.json`` holds it: ``gamma`` and one object per mode."""
        return {"gamma": self.gamma} | {str(m): asdict(v) for m, v in self.modes.items()}


@dataclass(frozen=True)
class ColumnLevels:
    """What ``levels.json`` holds: the map's axis, base and fineness, the column's rows."""

    axis: str
    value: float
    base: dict[str, float]
    fineness: float
    rows: list[LevelRow]

    def as_json(self) -> dict[str, Any]:
        """The file's JSON."""
        return {"axis": self.axis, "value": self.value, "base": self.base,
                "fineness": self.fineness, "rows": [r.as_json() for r in self.rows]}


def column(base: BedParameters, axis: str, value: float, gammas: Sequence[float],
           modes: Sequence[int], L: float, sides: Sides, fineness: float,
           max_grid: int = MAX_GRID) -> list[MapPoint]:
    """The points of one column: ``axis = value``, every drive of ``gammas`` in order.

    Each state is marched from the one before.  Where the step is too long
    for a drive's landing (a stage that does not converge), that drive and
    the stronger ones are computed again with half the step, up to
    :data:`_REFINEMENTS` times.  A point that grows on a grid coarser than
    the resolving one is computed again on twice its cells (the fineness of
    :func:`decider`), which decides (the coarse exponent is kept as
    ``coarse_largest``)."""
    points: list[MapPoint] = []
    previous, refinement = None, 1
    for gamma in sorted(gammas):
        params = replace(base, gamma=float(gamma), **{axis: float(value)})
        started = time.perf_counter()
        grid = _grid(params, fineness, refinement, max_grid)
        try:
            state, refinement = _resolved_state(params, fineness, refinement, previous, max_grid)
            grid = state.grid
            result = pde_stability(params, modes, L, sides, grid, count=2, base=state)
            coarse = None
            if result.largest.exponent >= 0 and fineness < 1:
                # A growing mode counts only on a finer grid: at half the
                # resolving one (R = 40, Gamma = 1.6) m = 2 gave +0.0067 where
                # the resolving grid gives -0.036
                coarse = result.largest.exponent
                state, _ = _resolved_state(params, decider(fineness), refinement, None,
                                           max_grid)
                grid = state.grid
                result = pde_stability(params, modes, L, sides, grid, count=2, base=state)
        except ParameterError as exc:
            if isinstance(exc, StageFailed):
                grid = Grid(exc.nz, exc.steps)
            points.append(MapPoint(float(value), float(gamma), (grid.nz, grid.steps),
                                   failed=str(exc)))
            previous = None
            continue
        # A state on another grid than the column's cannot start the next drive
        previous = state.states[-1] if coarse is None else None
        top = result.largest
        points.append(MapPoint(
            float(value), float(gamma), (grid.nz, grid.steps),
            {str(e.m): e.exponent for e in result.exponents},
            {str(e.m): e.modes[0].kind for e in result.exponents},
            top.exponent, top.m, result.base, state.periods_marched,
            time.perf_counter() - started, coarse))
        logger.info("%s = %g, Gamma = %g: largest exponent %.4g (m = %d)", axis, value,
                    gamma, top.exponent, top.m)
    return points


def _resolved_state(params: BedParameters, fineness: float, refinement: int,
                    start: Any, max_grid: int = MAX_GRID) -> tuple[Any, int]:
    """The periodic state on :func:`_grid`, its step halved further while its
    stages fail; returns the state and the refinement used."""
    while True:
        try:
            return settled_state(params, _grid(params, fineness, refinement, max_grid),
                                 start=start), refinement
        except StageFailed as exc:
            if refinement >= 2 ** _REFINEMENTS:
                raise
            logger.info("Gamma = %g: %s; again with half the step", params.gamma, exc)
            start, refinement = None, 2 * refinement


def decider(fineness: float) -> float:
    """The fineness that decides a point growing at ``fineness``: twice it, at
    most the resolving grid's (beyond R = 80 the resolving grid is beyond
    max_grid, twice a coarse one need not be)."""
    return min(1.0, 2.0 * fineness)


def _grid(params: BedParameters, fineness: float, refinement: int,
          max_grid: int = MAX_GRID) -> Grid:
    """The resolving grid times ``fineness``, with ``refinement`` times its steps."""
    grid = Grid.resolving(params, fineness, max_grid)
    return Grid(grid.nz, grid.steps * refinement)


def crossing(points: Sequence[MapPoint]) -> float | None:
    """The first drive where the largest exponent turns non-negative, by linear
    interpolation between the two drives around it; None if it never does."""
    ok = sorted((p for p in points if p.largest is not None), key=lambda p: p.gamma)
    for a, b in zip(ok, ok[1:]):
        assert a.largest is not None and b.largest is not None
        if a.largest < 0 <= b.largest:
            return a.gamma + (b.gamma - a.gamma) * -a.largest / (b.largest - a.largest)
    if ok and (ok[0].largest or 0.0) >= 0:
        return ok[0].gamma
    return None


def map_path(out: str | Path, axis: str) -> Path:
    """The map file of ``axis`` in folder ``out``."""
    return Path(out) / f"map_{axis}.json"


def _plan(axis: str, values: Sequence[float], gammas: Sequence[float], modes: Sequence[int],
          base: BedParameters, L: float, sides: str, fineness: float, max_points: int,
          max_grid: int) -> StabilityMap:
    """The map asked for, every point checked, or the first refusal (nothing computed yet)."""
    axis = check_choice("axis", axis, AXES)
    sides = check_choice("sides", sides, SIDES)
    if not isinstance(base, BedParameters):
        raise ParameterError("base", base, "a BedParameters")
    fineness = check_positive("fineness", fineness)
    L = check_positive("L", L)
    max_points = check_integer("max_points", max_points, 1)
    if not values or not gammas:
        raise ParameterError("values", f"{len(values)} values, {len(gammas)} drives",
                             "at least one of each")
    values = sorted(dict.fromkeys(check_finite(axis, v) for v in values))
    gammas = sorted(dict.fromkeys(check_finite("gamma", g) for g in gammas))
    if len(values) * len(gammas) > max_points:
        raise ParameterError("points", f"{len(values)} values x {len(gammas)} drives",
                             f"at most max_points = {max_points}",
                             "each is a base state; raise --max-points to run more")
    modes = [check_integer("modes", m, 1) for m in modes]
    if not modes or len(modes) > MAX_MODES or len(set(modes)) != len(modes):
        raise ParameterError("modes", modes, f"1 to {MAX_MODES} distinct mode numbers")
    for m in modes:
        wavenumber(m, L, sides)
    # Every point's parameters and grid, as the workers will make them
    for value in values:
        for gamma in gammas:
            params = replace(base, gamma=gamma, **{axis: value})
            Grid.resolving(params, fineness, max_grid)
            if fineness < 1:
                Grid.resolving(params, decider(fineness), max_grid)
    return StabilityMap(axis, values, gammas, modes, asdict(base), L, sides, fineness)


def _merge(path: Path, table: StabilityMap) -> StabilityMap:
    """``table`` with the points of the map already at ``path``, if its settings are the same.

    A file that cannot be read as a map is set aside (renamed) and the map
    starts afresh; one of other settings is refused, naming the first that
    differs.
    """
    if not path.is_file():
        return table
    try:
        old = StabilityMap.from_json(json.loads(path.read_bytes()))
    except (ValueError, KeyError, TypeError, IndexError) as exc:
        jsonout.set_aside(path, f"not a map: {exc!r}")
        return table
    if old.axis != table.axis:
        jsonout.set_aside(path, f"a map of {old.axis}, not {table.axis}")
        return table
    mine, theirs = table.settings(), old.settings()
    for name in _SETTINGS:
        if mine[name] != theirs[name]:
            raise ParameterError(name, mine[name], f"{theirs[name]!r}, as in {path}",
                                 "a rerun adds columns to a map of the same settings; "
                                 "use another --out for another map")
    # Every column kept, the new ones among them; a column with a failed
    # point is computed again (with what the code now does)
    table.values = sorted(dict.fromkeys(old.values + table.values))
    failed = {p.value for p in old.points if p.failed is not None}
    table.points = [p for p in old.points if p.value not in failed]
    return table


def _die_with_parent() -> None:
    """Pool initializer: the kernel kills this worker when its driver ends, even by SIGKILL."""
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        pr_set_pdeathsig = 1
        libc.prctl(pr_set_pdeathsig, signal.SIGKILL, 0, 0, 0)
    except (OSError, AttributeError):  # not Linux: SIGTERM and SIGINT still stop them
        logger.debug("no prctl: workers do not die with a killed driver")
    # The driver handles Ctrl-C; a worker ends when the driver ends it
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _kill_workers(pool: ProcessPoolExecutor) -> None:
    """Stop a pool now: its running columns are lost, the finished ones are written."""
    # Taken first: shutdown forgets them
    processes = list((getattr(pool, "_processes", None) or {}).values())
    for process in processes:
        process.kill()
    for process in processes:
        process.join(5)
    pool.shutdown(wait=True, cancel_futures=True)


def stability_map(out: str | Path, axis: str, values: Sequence[float], gammas: Sequence[float],
                  modes: Sequence[int] = (1, 2, 3, 4), base: BedParameters | None = None,
                  L: float = 10.0, sides: Sides = "slip", fineness: float = 1.0,
                  workers: int = 2, *, max_points: int = MAX_POINTS,
                  max_grid: int = MAX_GRID) -> StabilityMap:
    """Compute (or complete) the map of the largest exponent over ``axis`` and Gamma.

    Parameters
    ----------
    out : path
        Folder of ``map_<axis>.json`` (made if missing).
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
    max_points, max_grid : int
        Limits: points of the map, cells times steps of a point's grid.

    Returns
    -------
    StabilityMap
        Every point of the folder's map (the columns of earlier runs with
        the same settings too).

    Raises
    ------
    ParameterError
        Before anything is computed: for a value, drive or mode out of
        range, a map over the limits, an ``out`` that cannot be written, or
        a map already in ``out`` with other settings.
    FolderBusy
        If another driver is computing a map in ``out``.
    Interrupted
        On SIGINT or SIGTERM, once the workers are stopped and the finished
        columns written.
    WriteFailed
        If the map cannot be written (a full disk); the last whole map stays.
    """
    workers = check_integer("workers", workers, 1)
    table = _plan(axis, values, gammas, modes, base or BedParameters(gamma=1.0), L, sides,
                  fineness, max_points, max_grid)
    out = jsonout.output_folder(out, "out")
    path = map_path(out, table.axis)
    if path.is_dir():
        raise ParameterError("out", str(out), "a folder where a map file can be written",
                             f"{path.name} is a folder")
    with campaign_lock(out):
        table = _merge(path, table)
        done = {p.value for p in table.points}
        todo = [v for v in table.values if v not in done]
        bed = BedParameters(**table.base)
        jsonout.write(path, table.as_json())
        if todo:
            _compute(table, bed, todo, workers, max_grid, path)
    return table


def _compute(table: StabilityMap, bed: BedParameters, todo: list[float], workers: int,
             max_grid: int, path: Path) -> None:
    """The columns ``todo`` of ``table``, in workers, each written to ``path`` as it ends."""
    def done(points: list[MapPoint]) -> None:
        table.points += points
        jsonout.write(path, table.as_json())

    def kept() -> str:
        return f"{len({p.value for p in table.points})} of {len(table.values)} columns kept in {path}"

    compute_columns([(bed, table.axis, v, table.gammas, table.modes, table.L, table.sides,
                      table.fineness, max_grid) for v in todo], workers, done, kept)


def compute_columns(columns: Sequence[tuple[Any, ...]], workers: int,
                    done: Callable[[list[MapPoint]], None], kept: Callable[[], str]) -> None:
    """:func:`column` of each argument tuple of ``columns``, in up to ``workers``
    processes that die with this one; ``done`` takes each column's points as it
    ends.  SIGTERM and Ctrl-C stop the workers and raise :class:`Interrupted`,
    saying what ``kept()`` says was kept."""
    pool = ProcessPoolExecutor(max_workers=min(workers, len(columns)),
                               initializer=_die_with_parent)
    try:
        with interrupt_on_signals():
            futures: list[Future[list[MapPoint]]] = [pool.submit(column, *args)
                                                     for args in columns]
            for future in as_completed(futures):
                done(future.result())
    except (Interrupted, KeyboardInterrupt) as exc:
        _kill_workers(pool)
        raise Interrupted(f"{exc or 'SIGINT'}: workers stopped; {kept()}; run again to "
                          "continue") from None
    except BaseException:
        _kill_workers(pool)
        raise
    pool.shutdown(wait=True)


def largest_exponent(table: StabilityMap) -> float:
    """The largest exponent anywhere on a map (NaN for an empty one)."""
    values = [p.largest for p in table.points if p.largest is not None]
    return max(values) if values else math.nan


def exponent_grid(table: StabilityMap) -> np.ndarray:
    """The largest exponent as an array (values x gammas), NaN where missing."""
    grid = np.full((len(table.values), len(table.gammas)), math.nan)
    rows = {v: i for i, v in enumerate(table.values)}
    cols = {g: j for j, g in enumerate(table.gammas)}
    for p in table.points:
        if p.largest is not None and p.value in rows and p.gamma in cols:
            grid[rows[p.value], cols[p.gamma]] = p.largest
    return grid


def theory_levels(table: StabilityMap, value: float,
                  modes: Sequence[int] = (1, 2)) -> list[LevelRow]:
    """The PDE's exponents along one column of a map beside the paper's two theories.

    Per drive and mode: ``averaged`` (the growth rate of the averaged
    coefficients, maximised over the vertical wavenumber q), ``eq9`` (the
    Floquet exponent of eq. 9, maximised over q) and ``pde`` (the map's).  The
    paper's layer has no top wall and no excluded volume, so H and b enter only
    the PDE; both theories need a flight (Gamma > 1) and are None below it.
    """
    value = check_finite("value", value)
    modes = [check_integer("modes", m, 1) for m in modes]
    if not modes or len(set(modes)) != len(modes):
        raise ParameterError("modes", modes, "distinct mode numbers, one or more")
    points = sorted((p for p in table.points if p.value == value and p.largest is not None),
                    key=lambda p: p.gamma)
    if not points:
        raise ParameterError("value", value,
                             f"a column of the map: {table.axis} in {table.values}")
    missing = [m for m in modes if str(m) not in points[0].exponents]
    if missing:
        raise ParameterError("modes", list(modes), f"modes of the map: {table.modes}")
    bed = table.base | {table.axis: value}
    rows = []
    for p in points:
        levels = {}
        for m in modes:
            theory = ModelParameters(R=bed["R"], T=bed["T"], L=table.L, chi=bed["chi"], m=m)
            flight = p.gamma > 1.0
            levels[m] = LevelValues(
                peak_function("rate", theory)(p.gamma).value if flight else None,
                peak_function("floquet", theory)(p.gamma).value if flight else None,
                p.exponents[str(m)])
        rows.append(LevelRow(p.gamma, levels))
    return rows


def read_map(path: str | Path) -> StabilityMap:
    """The map that :func:`stability_map` wrote to ``path`` (a ``map_<axis>.json``).

    Raises
    ------
    ParameterError
        For a path that cannot be read (missing, a folder, no permission).
    CorruptData
        For a file that is not a map (not JSON, not UTF-8, not an object, no
        points), named with what is wrong.
    """
    path = Path(path)
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise ParameterError("map", str(path), "a map_<axis>.json written by pde-map",
                             exc.strerror or str(exc)) from None
    try:
        table = StabilityMap.from_json(json.loads(data))
    except (ValueError, KeyError, TypeError, IndexError) as exc:
        raise CorruptData(f"map {path} is not a map written by pde-map: "
                          f"{type(exc).__name__}: {exc}") from None
    if not table.points:
        raise CorruptData(f"map {path} holds no points")
    return table


def write_levels(out: str | Path, table: StabilityMap, value: float,
                 modes: Sequence[int] = (1, 2)) -> ColumnLevels:
    """:func:`theory_levels` of one column of a map, written to ``out/levels.json``.

    Returns
    -------
    ColumnLevels
        What the file holds: the map's axis and base, the column's value and
        its rows.

    Raises
    ------
    ParameterError
        For an ``out`` that cannot be written (checked first), a value or
        modes not in the map.
    """
    out = jsonout.output_folder(out, "out")
    levels = ColumnLevels(table.axis, float(value), table.base, table.fineness,
                          theory_levels(table, value, modes))
    jsonout.write(out / LEVELS_FILE, levels.as_json())
    return levels
