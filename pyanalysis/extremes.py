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
- ``hang``: it did not finish within the timeout and was stopped, a defect.
"""

from __future__ import annotations

import logging
import math
import os
import re
import signal
import subprocess
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from pyanalysis.errors import check_positive
from pyanalysis.foam import make_case, read_total_mass
from pyanalysis.foam import fatal_message
from pyanalysis.foam.environment import environ_with_foam, require_solver

__all__ = [
    "GROWTH_LIMIT",
    "MASS_TOLERANCE",
    "EXTREME_CASES",
    "SLOW_CASES",
    "Outcome",
    "growth_ratio",
    "classify",
    "run_extreme",
]

logger = logging.getLogger(__name__)

#: Largest allowed ratio of the late to the early per-period maximum of |U|.
GROWTH_LIMIT = 1.5
#: Largest allowed relative deviation of the total mass.
MASS_TOLERANCE = 1e-10

# How C++ streams print a non-finite double: nan, -nan, inf, -inf
_NON_FINITE = re.compile(r"(?<![A-Za-z])-?(?:nan|inf)(?![A-Za-z])", re.I)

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
    "Courant 10": {"maxCo": 10.0, "maxAcousticCo": 10.0, "samplesPerPeriod": 1} | _COARSE,
    "500 periods": _COARSE | {"periods": 500, "averageFrom": 400, "writeEvery": 100},
}

#: Cases too long for the default test suite.
SLOW_CASES = ("500 periods",)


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


def _outputs_finite(case: Path) -> bool:
    """No 'nan' or 'inf' in any function-object table or written field."""
    files = [f for f in (case / "postProcessing").rglob("*") if f.is_file()]
    files += [f for d in case.iterdir() if d.is_dir() and d.name.replace(".", "").isdigit()
              for f in d.iterdir() if f.is_file()]
    for f in files:
        if _NON_FINITE.search(f.read_text(errors="replace")):
            logger.warning("non-finite value in %s", f)
            return False
    return True


def _minmax(case: Path) -> np.ndarray:
    files = sorted((case / "postProcessing" / "extrema").glob("*/fieldMinMax.dat"),
                   key=lambda f: float(f.parent.name))
    return np.concatenate([np.atleast_2d(np.loadtxt(f, comments="#")) for f in files])


def run_extreme(name: str, folder: str | Path, timeout: float = 120.0) -> Outcome:
    """Make and run the hard case ``name`` in ``folder/<name>``, within ``timeout`` seconds.

    Returns
    -------
    Outcome
        A run still going at the timeout is stopped (its process group,
        which this function started) and reported as ``hang``.
    """
    require_solver()
    params = EXTREME_CASES[name]
    timeout = check_positive("timeout", timeout)
    case = make_case(Path(folder) / name.replace(" ", "_"), **params)
    period = 2 * math.pi
    started = time.perf_counter()
    process = subprocess.Popen(["./Allrun"], cwd=case, env=environ_with_foam(),
                               stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                               start_new_session=True)
    try:
        _, stderr = process.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        os.killpg(process.pid, signal.SIGTERM)
        process.communicate()
        return Outcome("hang", f"stopped after {timeout:g} s", math.nan,
                       time.perf_counter() - started, {})
    wall = time.perf_counter() - started
    measures: dict[str, float] = {}
    try:
        mass = read_total_mass(case)
        extrema = _minmax(case)
    except (FileNotFoundError, ValueError):
        mass, extrema = None, None
    if extrema is not None:
        measures = {"rho_min": float(extrema[:, 3].min()), "rho_max": float(extrema[:, 4].max()),
                    "U_max": float(extrema[:, 2].max()),
                    "mass_deviation": float(np.max(np.abs(mass.values / mass.values[0] - 1)))}
    simulated = float(mass.time[-1]) / period if mass is not None else 0.0
    if process.returncode != 0:
        reasons = [fatal_message(log) for log in sorted(case.glob("log.*"),
                                                          key=lambda p: p.stat().st_mtime)]
        reason = next((r for r in reversed(reasons) if r), None)
        if reason is None:
            return Outcome("unbounded", f"Allrun failed without a fatal message: "
                           f"{stderr.strip()[-200:]}", simulated, wall, measures)
        return Outcome("named failure", reason, simulated, wall, measures)
    measures["growth"] = growth_ratio(extrema[:, 0], extrema[:, 2], period)
    kind, detail = classify(mass.values, extrema[:, 3], measures["growth"], _outputs_finite(case))
    return Outcome(kind, detail, simulated, wall, measures)
