"""Stability at the extremes: hard cases that must end bounded or stop with a named failure.

Each case of :data:`EXTREME_CASES` departs from the paper's convection scene
(Gamma = 1.2, R = T = 10, 10 x 10 box, no-slip walls) in one parameter pushed
to an extreme, on a coarse mesh.  A run has one of four outcomes
(:func:`classify`):

- ``bounded``: it finished; rho > 0 and finite at every step, the total mass
  conserved to 1e-10 relative, no non-finite value in any output, and no
  secular growth (the largest |U| of the late periods at most
  :data:`GROWTH_LIMIT` times that of the early ones);
- ``named failure``: the solver stopped early with its fatal message (the
  guards of rho <= 0, b rho >= 1 and non-finite values, or a bad input);
- ``unbounded``: it finished but broke one of the bounds above, a defect;
- ``hang``: it did not finish within its CPU limit and was stopped, a defect.

The cases run as one campaign (:func:`run_extremes`), whose measures are
each run's records and, for a finished one, its classification.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, TypedDict

import numpy as np
from numpy.typing import ArrayLike

from pyanalysis.campaign.plan import CaseSpec
from pyanalysis.campaign.run import run_campaign
from pyanalysis.errors import check_choice, check_positive
from pyanalysis.foam.case import read_parameters
from pyanalysis.foam.fields import find_non_finite
from pyanalysis.foam.parameters import VELOCITY_FORM_MAX_CO
from pyanalysis.foam.tables import read_extrema, read_total_mass

__all__ = [
    "GROWTH_LIMIT",
    "MASS_TOLERANCE",
    "EXTREME_CASES",
    "SLOW_CASES",
    "WALL_FACTOR",
    "Outcome",
    "growth_ratio",
    "classify",
    "run_extremes",
    "run_extreme",
]

logger = logging.getLogger(__name__)

#: Largest allowed ratio of the late to the early per-period maximum of |U|.
GROWTH_LIMIT = 1.5
#: Largest allowed relative deviation of the total mass.
MASS_TOLERANCE = 1e-10

# Ten periods: the growth measure compares periods 9-10 with 3-4, after
# the start from a uniform bed at rest has settled (two periods do not tell
# that start-up from growth).
_COARSE = dict(nx=16, nz=16, periods=10, averageFrom=5, writeEvery=5)

#: The hard cases, by name: parameters that differ from the template's
#: (the paper's convection scene), and whether the run is long (``slow``).
EXTREME_CASES: dict[str, dict[str, Any]] = {
    "Gamma 0": {"Gamma": 0.0} | _COARSE,
    "Gamma 0.5": {"Gamma": 0.5} | _COARSE,
    "Gamma 3.3": {"Gamma": 3.3} | _COARSE,
    "Gamma 6": {"Gamma": 6.0} | _COARSE,
    "R 0.1": {"R": 0.1} | _COARSE,
    "R 1000": {"R": 1000.0} | _COARSE,
    "T 0.1": {"T": 0.1} | _COARSE,
    "T 100": {"T": 100.0} | _COARSE,
    "b rho0 0.5": {"b": 0.5} | _COARSE,
    "b rho0 0.9": {"b": 0.9} | _COARSE,
    "b rho0 0.99": {"b": 0.99} | _COARSE,
    "mesh 4x4": _COARSE | {"nx": 4, "nz": 4},
    # The velocity form (the default) takes a flow limit up to 1: its
    # advection is explicit; the momentum form takes 10
    "acoustic Courant 10": {"maxCo": VELOCITY_FORM_MAX_CO, "maxAcousticCo": 10.0,
                            "samplesPerPeriod": 1} | _COARSE,
    "Courant 10 momentum": {"equationForm": "momentum", "maxCo": 10.0, "maxAcousticCo": 10.0,
                                  "samplesPerPeriod": 1} | _COARSE,
    "500 periods": _COARSE | {"periods": 500, "averageFrom": 400, "writeEvery": 100},
}

#: Cases too long for the default test suite.
SLOW_CASES = ("500 periods",)
#: The clock's limit on a case, in units of its CPU limit: a last resort for
#: a run that stops using the CPU (a deadlock), far above any load's slowing.
WALL_FACTOR = 10


@dataclass(frozen=True)
class Outcome:
    """How a hard case ended.

    Attributes
    ----------
    kind : str
        ``bounded``, ``named failure``, ``unbounded`` or ``hang``.
    detail : str
        The solver's fatal message, the bound broken, or a summary of the run.
    periods : float
        Drive periods simulated.
    wall_s : float
        Wall time of the whole Allrun.
    measures : dict
        ``mass_deviation``, ``rho_min``, ``rho_max``, ``U_max``, ``growth``
        (when the run produced them).
    """

    kind: str
    detail: str
    periods: float
    wall_s: float
    measures: dict[str, float]


def growth_ratio(t: ArrayLike, speed: ArrayLike, period: float) -> float:
    """Late against early per-period maximum of a speed: the secular-growth measure.

    Parameters
    ----------
    t, speed : array_like, shape (n,)
        Times and the largest |U| at each.
    period : float
        The drive period.

    Returns
    -------
    float
        With five or more whole periods, the maximum over the last fifth of
        them divided by that over the second fifth (the first fifth is the
        start-up from a uniform bed); with two to four, the last period's
        maximum over the one before; NaN with fewer.
    """
    t, u = np.asarray(t, dtype=float), np.asarray(speed, dtype=float)
    period = check_positive("period", period)
    index = np.floor(t / period + 1e-9).astype(int)
    peaks = np.array([u[index == k].max() for k in np.unique(index) if k < round(t[-1] / period)])
    n = peaks.size
    if n < 2:
        return math.nan
    if n < 5:
        return float(peaks[-1] / peaks[-2])
    fifth = n // 5
    return float(peaks[-fifth:].max() / peaks[fifth:2 * fifth].max())


def classify(mass: ArrayLike, rho_min: ArrayLike, growth: float,
             all_finite: bool) -> tuple[str, str]:
    """The outcome of a finished run from its records.

    Parameters
    ----------
    mass : array_like
        Total mass at every step.
    rho_min : array_like
        The smallest rho at every step.
    growth : float
        From :func:`growth_ratio` (NaN: too short to judge, not held against it).
    all_finite : bool
        Whether every output file was free of non-finite values.

    Returns
    -------
    (kind, detail)
        ``bounded`` or ``unbounded`` with the bound that failed.
    """
    m, r = np.asarray(mass, dtype=float), np.asarray(rho_min, dtype=float)
    if not all_finite or not (np.all(np.isfinite(m)) and np.all(np.isfinite(r))):
        return "unbounded", "a non-finite value in the output"
    if np.any(r <= 0):
        return "unbounded", f"rho min {r.min():.3g} <= 0"
    deviation = float(np.max(np.abs(m / m[0] - 1)))
    if deviation > MASS_TOLERANCE:
        return "unbounded", f"mass deviation {deviation:.2e} > {MASS_TOLERANCE:g}"
    if math.isfinite(growth) and growth > GROWTH_LIMIT:
        return "unbounded", f"secular growth: late/early max|U| = {growth:.2f} > {GROWTH_LIMIT}"
    return "bounded", f"mass deviation {deviation:.1e}, rho min {r.min():.3g}, growth {growth:.2f}"


class Records(TypedDict):
    """The extremes and the mass of a run, and the periods it ran."""

    rho_min: float
    rho_max: float
    U_max: float
    mass_deviation: float
    periods: float


class Measures(Records):
    """A finished run's records, its growth ratio and its classification."""

    growth: float
    kind: str
    detail: str


def _records(case: Path, spec: CaseSpec) -> Records:
    """The extremes and the mass of a run, finished or not, and the periods it ran."""
    mass, extrema = read_total_mass(case), read_extrema(case)
    period = read_parameters(case).period
    return {"rho_min": float(extrema[:, 3].min()), "rho_max": float(extrema[:, 4].max()),
            "U_max": float(extrema[:, 2].max()),
            "mass_deviation": float(np.max(np.abs(mass.values / mass.values[0] - 1))),
            "periods": float(mass.time[-1]) / period}


def _measure(case: Path, spec: CaseSpec) -> Measures:
    """A finished run's records, its growth ratio and its classification."""
    mass, extrema = read_total_mass(case), read_extrema(case)
    growth = growth_ratio(extrema[:, 0], extrema[:, 2], read_parameters(case).period)
    kind, detail = classify(mass.values, extrema[:, 3], growth, find_non_finite(case) is None)
    return Measures(**_records(case, spec), growth=growth, kind=kind, detail=detail)


def _outcome(row: dict[str, Any]) -> Outcome:
    measures = dict(row.get("measures") or {})
    periods = measures.pop("periods", math.nan if row.get("failure") == "timeout" else 0.0)
    wall = row.get("allrun_wall_time_s", math.nan)
    if row["status"] == "done":
        kind, detail = measures.pop("kind"), measures.pop("detail")
    elif row.get("failure") == "timeout":
        kind, detail, measures = "hang", row["reason"], {}
    elif row.get("failure") == "fatal error":
        kind, detail = "named failure", row["reason"]
    else:
        kind, detail = "unbounded", f"Allrun failed without a fatal message: {row['reason'][-200:]}"
    return Outcome(kind, detail, periods, wall, measures)


def _case_name(name: str) -> str:
    return name.replace(" ", "_")


def run_extremes(names: Sequence[str], folder: str | Path, cpu_limit: float = 120.0,
                 workers: int = 1, progress: bool = False) -> dict[str, Outcome]:
    """Make and run the hard cases ``names`` in ``folder`` (a campaign folder), each
    within ``cpu_limit`` seconds of CPU.

    Returns
    -------
    dict
        Each case's :class:`Outcome`, by name.  A run that has used
        ``cpu_limit`` CPU seconds without an end is stopped (its process
        group) and reported as ``hang``: a bound on the work, which a busy
        machine does not bring closer.  The clock stops a run only at
        :data:`WALL_FACTOR` times that, should it stop using the CPU.
    """
    cpu_limit = check_positive("cpu_limit", cpu_limit)
    specs = [CaseSpec(_case_name(check_choice("case", n, tuple(EXTREME_CASES))), {"case": n},
                      EXTREME_CASES[n]) for n in names]
    summary = run_campaign(specs, folder, _measure, workers=workers,
                           timeout=WALL_FACTOR * cpu_limit, cpu_limit=cpu_limit,
                           progress=progress, measure_failed=_records,
                           description={"extremes": list(names), "cpu_limit": cpu_limit})
    return {n: _outcome(summary.rows[_case_name(n)]) for n in names
            if summary.rows[_case_name(n)] is not None}


def run_extreme(name: str, folder: str | Path, cpu_limit: float = 120.0) -> Outcome:
    """Make and run the hard case ``name`` in ``folder``, within ``cpu_limit`` CPU seconds."""
    return run_extremes([name], folder, cpu_limit)[name]
