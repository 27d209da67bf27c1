"""What a sweep report shows, gathered: the cases, the three theories at their
parameters, and one period of a case as a film.

For every simulated case the three linear theories are evaluated at the
case's own parameters (L, H, R, T, b, chi, rho0, side walls) and for the
wavenumbers its growth signal measures (:func:`pyanalysis.analysis.growth.signal_modes`:
k = m pi/L, m even in a periodic box):

- the paper's averaged theory (eqs. 10-11): ``sigma_eff`` of eq. 11
  maximised over the vertical wavenumber q (a sign criterion, not a rate),
  and the time-weighted mean of Re sigma_+ maximised over q, the averaged
  theory's growth rate in units of omega;
- the Floquet exponent of eq. 9, maximised over q;
- the exponent of the model's own equations (:mod:`pyanalysis.pde`), about
  the x-uniform bouncing state at the same k.  No-slip walls admit no
  x-uniform state; for them the slip box's exponent is the reference.

Each theory's value is the largest over the signal's modes.  The PDE's
exponents cost a base state per drive (a minute or two on the resolving
grid), so they are kept in ``pde_exponents.json`` in the report's folder
and a second report computes none again.  :func:`gather` hands everything
to :func:`pyanalysis.reports.sweep.write_report`, which only draws.
"""

from __future__ import annotations

import json
import logging
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from pyanalysis import jsonout
from pyanalysis.analysis.growth import signal_modes
from pyanalysis.campaign.onset import ONSET_FILE
from pyanalysis.campaign.results import RESULTS, manifest_path, read_results
from pyanalysis.errors import CorruptData, ParameterError, check_integer, check_positive
from pyanalysis.experiments.animation import PeriodFrames, check_frames, run_period
from pyanalysis.jsonout import output_folder
from pyanalysis.pde.maps import MapPoint, compute_columns
from pyanalysis.pde.params import BedParameters
from pyanalysis.theory import ModelParameters, onset
from pyanalysis.theory.onset import METHODS, peak_function

__all__ = ["PDE_CACHE", "TheoryPoint", "SweepReport", "collect", "case_theories",
           "theory_onsets", "modes_of", "simulated_rate", "gather"]

logger = logging.getLogger(__name__)

#: The PDE exponents already computed for a report folder.
PDE_CACHE = "pde_exponents.json"


@dataclass(frozen=True)
class TheoryPoint:
    """The three theories at one drive for one growth signal (rates in units of omega).

    Attributes
    ----------
    gamma : float
        The drive.
    modes : tuple of int
        The signal's modes (wavenumber m pi/L); each value below is the
        largest over them, ``*_m`` the mode that gives it.
    sigma_eff, sigma_eff_m : float or None, int
        Eq. 11's sigma_eff maximised over q (None without a flight, Gamma <= 1;
        inf where it grows without bound in q).
    averaged, averaged_m : float or None, int
        The time-weighted mean of Re sigma_+, maximised over q.
    eq9, eq9_m : float or None, int
        The Floquet exponent of eq. 9, maximised over q.
    pde, pde_m : float or None, int
        The model's own exponent about the x-uniform state (None where its
        state could not be computed).
    pde_kind : str
        Its multiplier's kind (real positive, real negative, complex), or why
        there is none.
    pde_reference : str
        ``slip`` where the case's walls are no-slip (the slip box stands in),
        else the case's own side walls.
    """

    gamma: float
    modes: tuple[int, ...]
    sigma_eff: float | None
    sigma_eff_m: int
    averaged: float | None
    averaged_m: int
    eq9: float | None
    eq9_m: int
    pde: float | None
    pde_m: int
    pde_kind: str
    pde_reference: str


@dataclass(frozen=True)
class SweepReport:
    """Everything a sweep report draws.

    Attributes
    ----------
    params : dict
        The first case's parameters (the model line of the report).
    sides : dict
        Per side-wall choice, the sweep's done cases (measures plus ``case``,
        ``sweep``, ``onset_search``, ``seed``) by ascending Gamma.
    theories : dict
        Per side-wall choice, a :class:`TheoryPoint` for each of its cases, in
        the same order.
    curves : dict
        Per side-wall choice, the averaged and eq. 9 rates on :attr:`gammas`
        (``{"averaged": [...], "eq9": [...]}``, the largest over the side's modes).
    gammas : ndarray
        The drives of the theory curves.
    q_m : list of float
        Eq. 11's most unstable vertical wavenumber on :attr:`gammas` (m = 1,
        the first case's R, T, L, chi).
    onsets : dict
        :func:`theory_onsets` of ``params``.
    failed : list of dict
        Failed cases with ``case``, ``sweep`` and ``reason``.
    onset_runs : list of dict
        Every onset search's ``onset.json``.
    pde_fineness : float
        The PDE grid over the resolving one.
    frames : PeriodFrames or None
        One period of a case, for the film; None without it.
    """

    params: dict[str, Any]
    sides: dict[str, list[dict[str, Any]]]
    theories: dict[str, list[TheoryPoint]]
    curves: dict[str, dict[str, list[float | None]]]
    gammas: np.ndarray
    q_m: list[float]
    onsets: dict[str, dict[str, float]]
    failed: list[dict[str, Any]]
    onset_runs: list[dict[str, Any]]
    pde_fineness: float
    frames: PeriodFrames | None


def collect(rundir: Path) -> tuple[list[dict[str, Any]], list[dict[str, Any]],
                                   list[dict[str, Any]]]:
    """The done and the failed cases of every sweep under ``rundir``, and every onset search.

    Returns
    -------
    cases : list of dict
        Each done case's measures plus ``case`` (its folder), ``sweep`` (the
        sweep folder, relative), ``onset_search`` (whether an onset search
        made it), ``parameters`` and ``seed`` (from its manifest).
    failed : list of dict
        Each failed case's ``case``, ``sweep`` and ``reason``.
    onsets : list of dict
        The contents of each ``onset.json``.

    Raises
    ------
    ParameterError
        For a table or an ``onset.json`` that is not whole JSON.
    """
    cases, failed, onsets = [], [], []
    for path in sorted(rundir.rglob(RESULTS)):
        table = read_results(path.parent)
        campaign = table.get("campaign", {})
        if "study" in campaign or "extremes" in campaign:
            continue  # campaigns of other measures
        where = {"sweep": str(path.parent.relative_to(rundir)),
                 "onset_search": bool(campaign.get("onset_search"))}
        for name, row in table["cases"].items():
            if row and row.get("status") == "done":
                manifest = _manifest(path.parent, name)
                cases.append(row["measures"] | {"case": str(path.parent / name)} | where
                             | {"parameters": manifest["parameters"], "seed": manifest["seed"]})
            elif row:
                failed.append({"case": name, "reason": row.get("reason", "")} | where)
    for path in sorted(rundir.rglob(ONSET_FILE)):
        try:
            onsets.append(json.loads(path.read_text()) | {"folder": str(path.parent)})
        except json.JSONDecodeError as exc:
            raise ParameterError("onset", str(path), "a whole onset.json",
                                 f"it is not valid JSON ({exc}); run the search again") from None
    return cases, failed, onsets


def _manifest(out: Path, name: str) -> dict[str, Any]:
    path = manifest_path(out, name)
    try:
        manifest: dict[str, Any] = json.loads(path.read_text())
    except (OSError, ValueError) as exc:
        raise ParameterError("manifest", str(path), "the manifest the sweep wrote beside its case",
                             str(exc)) from None
    return manifest


def _model(params: dict[str, Any], m: int) -> ModelParameters:
    return ModelParameters(R=float(params["R"]), T=float(params["T"]), L=float(params["L"]),
                           chi=float(params["chi"]), m=m)


def _bed(params: dict[str, Any]) -> BedParameters:
    return BedParameters(gamma=float(params["Gamma"]), H=float(params["H"]),
                         R=float(params["R"]), T=float(params["T"]), b=float(params["b"]),
                         chi=float(params["chi"]), rho_mean=float(params["rho0"]))


def theory_onsets(params: dict[str, Any]) -> dict[str, dict[str, float]]:
    """Averaged and Floquet Gamma_c and q_c for m = 1 and m = 2 (the lowest periodic mode)."""
    result: dict[str, dict[str, float]] = {}
    for m in (1, 2):
        for method in ("averaged", "floquet"):
            r = onset(_model(params, m), method=method)
            result[f"{method} m={m}"] = {"gamma_c": r.gamma_c, "q_c": r.q_c}
    return result


def modes_of(case: dict[str, Any]) -> tuple[int, ...]:
    """The modes (wavenumber m pi/L) that a case's growth signal measures."""
    seed = case.get("seed") or {}
    m = seed.get("m") if seed.get("shape") == "mode" else None
    return signal_modes(m, case["parameters"]["sideWalls"] == "cyclic")


def simulated_rate(case: dict[str, Any]) -> tuple[float | None, float | None]:
    """A case's leading multiplier's exponent (linear prediction,
    :func:`pyanalysis.measures.sweep.growth_multiplier`) and its standard
    error, in units of omega (the fit is per unit of the case's time); None
    without one (and for rows measured before the fit was recorded)."""
    omega = float(case["parameters"]["omega"])
    fit = case.get("multiplier") or {}
    value, err = fit.get("exponent"), fit.get("stderr")
    return (None if value is None else value / omega, None if err is None else err / omega)


def _paper_rates(gamma: float, params: dict[str, Any],
                 modes: tuple[int, ...]) -> dict[str, tuple[float | None, int]]:
    """Per criterion of :func:`pyanalysis.theory.onset.peak_function` (eq. 11's
    sigma_eff, the averaged rate, eq. 9's exponent, each maximised over q), the
    largest value over ``modes`` and its mode; None without a flight."""
    values: dict[str, dict[int, float | None]] = {method: {} for method in METHODS}
    for m in modes:
        for method in METHODS:
            values[method][m] = (peak_function(method, _model(params, m))(gamma).value
                                 if gamma > 1.0 else None)
    return {method: _largest(by_mode) for method, by_mode in values.items()}


def _largest(values: dict[int, float | None]) -> tuple[float | None, int]:
    known = {m: v for m, v in values.items() if v is not None}
    if not known:
        return None, min(values)
    m = max(known, key=lambda k: known[k])
    return known[m], m


class _PdeCache:
    """The PDE exponents of a report folder: computed once, kept in :data:`PDE_CACHE`.

    A point is the drive, the x-uniform state's parameters, the box width and
    the grid's fineness; it holds the exponent of each mode asked for."""

    def __init__(self, folder: Path, fineness: float, workers: int) -> None:
        self.path = folder / PDE_CACHE
        self.fineness = fineness
        self.workers = workers
        self.points: list[dict[str, Any]] = []
        if self.path.is_file():
            try:
                self.points = json.loads(self.path.read_text())["points"]
            except (ValueError, KeyError, TypeError) as exc:
                raise CorruptData(f"{self.path} is not the {PDE_CACHE} a report writes ({exc}); "
                                  "remove it to compute the exponents again") from None

    def _key(self, bed: BedParameters, L: float) -> dict[str, Any]:
        return asdict(replace(bed, gamma=0.0)) | {"L": L, "fineness": self.fineness}

    def _find(self, key: dict[str, Any], gamma: float) -> dict[str, Any] | None:
        return next((p for p in self.points if p["key"] == key and p["gamma"] == gamma), None)

    def exponents(self, bed: BedParameters, L: float, gammas: list[float],
                  modes: tuple[int, ...]) -> dict[float, dict[str, Any]]:
        """The point of every drive of ``gammas``; the missing ones are computed in
        up to ``workers`` columns of neighbouring drives, each state marched from
        the one before, and kept as each column ends."""
        key = self._key(bed, L)
        missing = sorted({g for g in gammas if not self._has(key, g, modes)})
        if missing:
            logger.info("PDE exponents at %d drives (fineness %g)", len(missing), self.fineness)
            chunks = [[float(g) for g in c]
                      for c in np.array_split(missing, min(self.workers, len(missing)))]

            def done(points: list[MapPoint]) -> None:
                for point in points:
                    old = self._find(key, point.gamma)
                    if old is not None:
                        self.points.remove(old)
                    self.points.append({"key": key} | point.as_json("H"))
                jsonout.write(self.path, {"points": self.points})

            compute_columns([(bed, "H", bed.H, chunk, modes, L, "slip", self.fineness)
                             for chunk in chunks], self.workers, done,
                            lambda: f"the drives computed so far kept in {self.path}")
        found = {g: self._find(key, g) for g in gammas}
        return {g: p for g, p in found.items() if p is not None}

    def _has(self, key: dict[str, Any], gamma: float, modes: tuple[int, ...]) -> bool:
        point = self._find(key, gamma)
        return point is not None and all(str(m) in point.get("exponents", {}) for m in modes)


def case_theories(cases: list[dict[str, Any]], folder: Path, pde_fineness: float = 1.0,
                  workers: int = 2) -> list[TheoryPoint]:
    """A :class:`TheoryPoint` for each case, at its own parameters and modes.

    The PDE's exponents are computed where ``folder``'s cache lacks them,
    one column (each drive's state marched from the one before) per set of
    parameters other than the drive.
    """
    pde_fineness = check_positive("PDE fineness", pde_fineness)
    cache = _PdeCache(folder, pde_fineness, check_integer("workers", workers, 1))
    groups: dict[str, list[dict[str, Any]]] = {}
    for case in cases:
        bed = _bed(case["parameters"])
        groups.setdefault(json.dumps([asdict(replace(bed, gamma=0.0)),
                                      case["parameters"]["L"]]), []).append(case)
    pde: dict[int, dict[str, Any]] = {}
    for group in groups.values():
        params = group[0]["parameters"]
        modes = tuple(sorted({m for c in group for m in modes_of(c)}))
        points = cache.exponents(_bed(params), float(params["L"]),
                                 [float(c["parameters"]["Gamma"]) for c in group], modes)
        for case in group:
            pde[id(case)] = points.get(float(case["parameters"]["Gamma"]), {})
    return [_theory_point(case, pde[id(case)]) for case in cases]


def _theory_point(case: dict[str, Any], point: dict[str, Any]) -> TheoryPoint:
    params, modes = case["parameters"], modes_of(case)
    gamma = float(params["Gamma"])
    rates = _paper_rates(gamma, params, modes)
    (sigma, sigma_mode), (averaged, averaged_mode), (eq9, eq9_mode) = (
        rates[method] for method in METHODS)
    exponents = point.get("exponents", {})
    pde, pde_mode = _largest({m: exponents.get(str(m)) for m in modes})
    kind = (point["kinds"][str(pde_mode)] if pde is not None
            else f"no PDE state: {point.get('failed', 'not computed')}")
    return TheoryPoint(
        gamma=gamma, modes=modes, sigma_eff=sigma, sigma_eff_m=sigma_mode,
        averaged=averaged, averaged_m=averaged_mode, eq9=eq9, eq9_m=eq9_mode,
        pde=pde, pde_m=pde_mode, pde_kind=kind,
        pde_reference="slip" if params["sideWalls"] == "noSlip" else params["sideWalls"])


def _curves(rows: list[dict[str, Any]], gammas: np.ndarray) -> dict[str, list[float | None]]:
    """The averaged and eq. 9 rates on ``gammas``, the largest over the side's modes."""
    params, modes = rows[0]["parameters"], modes_of(rows[0])
    curves: dict[str, list[float | None]] = {"averaged": [], "eq9": []}
    for g in gammas:
        rates = _paper_rates(float(g), params, modes)
        curves["averaged"].append(rates["rate"][0])
        curves["eq9"].append(rates["floquet"][0])
    return curves


def _by_side(cases: list[dict[str, Any]]) -> dict[str, list[dict[str, Any]]]:
    sides: dict[str, list[dict[str, Any]]] = {}
    for c in cases:
        if not c["onset_search"]:
            sides.setdefault(c["sideWalls"], []).append(c)
    for rows in sides.values():
        rows.sort(key=lambda c: c["Gamma"])
    return sides


def gather(rundir: str | Path, animate: str | None = None, frames: int = 16,
           pde_fineness: float = 1.0, workers: int = 2) -> SweepReport:
    """Collect the sweeps under ``rundir`` and compute what their report draws.

    Parameters
    ----------
    rundir : path
        A folder with sweeps and/or onset searches (searched recursively).
    animate : str, optional
        The case folder (relative to ``rundir``) to film; by default the
        highest-Gamma case of the first sweep.  ``""``: no film.
    frames : int
        Frames of the film.
    pde_fineness : float
        The PDE's grid over the resolving one (1: the resolving grid).
    workers : int
        Processes for the PDE's exponents.

    Raises
    ------
    ParameterError
        For a folder that is not there, cannot be written or holds no
        finished sweep case, a bad ``frames``, ``pde_fineness`` or
        ``workers``, or an ``animate`` that names no case, before any work.
    """
    if not Path(rundir).is_dir():
        raise ParameterError("RUNDIR", str(rundir), "an existing sweep folder")
    # The report, its figures and the PDE's cache are written here
    rundir = output_folder(rundir, "RUNDIR")
    frames = check_frames(frames)
    pde_fineness = check_positive("PDE fineness", pde_fineness)
    workers = check_integer("workers", workers, 1)
    if animate and not (rundir / animate / "caseParameters").is_file():
        raise ParameterError("--animate", animate, f"a case folder under {rundir}, or '' for none")
    cases, failed, onset_runs = collect(rundir)
    if not cases:
        raise ParameterError("RUNDIR", str(rundir), "a folder with finished sweep cases")
    sides = _by_side(cases) or _by_side([c | {"onset_search": False} for c in cases])
    all_g = [c["Gamma"] for c in cases]
    gammas = np.linspace(max(1.01, min(all_g)), min(3.2, max(all_g)), 41)
    # One call for all sides: their cases share the drives' base states
    points = iter(case_theories([c for rows in sides.values() for c in rows], rundir,
                                pde_fineness, workers))
    theories = {side: [next(points) for _ in rows] for side, rows in sides.items()}
    curves = {side: _curves(rows, gammas) for side, rows in sides.items()}
    film = None
    if animate != "":
        first = next(iter(sides.values()))
        chosen = rundir / animate if animate else Path(first[-1]["case"])
        try:
            film = run_period(chosen, rundir / "animation", frames)
        except Exception as exc:  # the report is still worth writing without it
            logger.warning("no animation of %s: %s", chosen, exc)
    params = cases[0]["parameters"]
    q_m = [peak_function("averaged", _model(params, 1))(float(g)).q for g in gammas]
    return SweepReport(params=params, sides=sides, theories=theories, curves=curves,
                       gammas=gammas, q_m=q_m, onsets=theory_onsets(params), failed=failed,
                       onset_runs=onset_runs, pde_fineness=pde_fineness, frames=film)
