"""The simulated onset: :class:`pyanalysis.analysis.onset_search.OnsetSearch` driving campaigns.

Each round's drive values run as a campaign in one folder (so the search
resumes like a sweep); the growth exponent of each case is what the search
is told.  An exponent that could not be fitted with an error bar (a failed
case, or a run too short to fit one) is recorded as no result, which ends
the search without a conclusion.  With ``workers`` k > 1 a round runs k
Gamma at once (k-section), e.g. as k jobs of a Slurm executor.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any, TypedDict

from pyanalysis import jsonout
from pyanalysis.analysis.onset_search import OnsetSearch, bifurcation_fit
from pyanalysis.analysis.seeding import Seed
from pyanalysis.campaign.lock import campaign_lock
from pyanalysis.campaign.plan import MAX_CASES, MAX_CELLS, MAX_SAMPLES, MAX_WRITES, plan_cases
from pyanalysis.campaign.run import run_campaign
from pyanalysis.campaign.sweep import DEFAULT_SIDES, check_onset_search
from pyanalysis.errors import ParameterError, check_integer
from pyanalysis.foam.case import check_case_path
from pyanalysis.foam.executors import Executor, LocalExecutor
from pyanalysis.measures.sweep import measure_case

__all__ = ["ONSET_FILE", "INITIAL_POINTS", "OnsetSearchResult", "growth_exponent", "run_onset_search"]

logger = logging.getLogger(__name__)

#: The result of an onset search, in its folder.
ONSET_FILE = "onset.json"
#: Points of the bracketing grid, ends included.
INITIAL_POINTS = 5


class OnsetSearchResult(TypedDict):
    """What :func:`run_onset_search` returns and writes to ``onset.json``."""

    #: The side walls searched, and the settings and seed of every case
    sideWalls: Any
    fixed: dict[str, Any]
    seed: dict[str, Any]
    #: The range of Gamma searched and the half-width asked for
    range: list[float]
    tolerance: float
    interrupted: bool
    #: Whether a sign change was found, and whether the search ended with an answer
    found: bool
    complete: bool
    gamma_c: float | None
    bracket: list[float] | None
    message: str
    #: [Gamma, growth exponent, its standard error] of every case the search used
    samples: list[list[Any]]
    #: Cases run and their cost
    evaluations: int
    cell_steps: float
    #: (Gamma, A) of every finished case, and the bifurcation fitted to them
    amplitudes: list[tuple[float, float]]
    character: str | None


def growth_exponent(row: Mapping[str, Any] | None) -> float:
    """The growth exponent of a case's row, NaN unless it was fitted with an error bar."""
    measures = (row or {}).get("measures") or {}
    exponent, stderr = measures.get("growth_exponent"), measures.get("growth_stderr")
    if (row or {}).get("status") != "done" or exponent is None or stderr is None:
        return math.nan
    return float(exponent)


def run_onset_search(fixed: Mapping[str, Any], seed: Seed | None, low: float, high: float,
                     tolerance: float, out: str | Path, workers: int = 1, processes: int = 1,
                     initial: int = INITIAL_POINTS, progress: bool = False, remeasure: bool = False,
                     max_cases: int = MAX_CASES, max_cells: int = MAX_CELLS,
                     executor: Executor | None = None, max_writes: int = MAX_WRITES,
                     max_samples: int = MAX_SAMPLES) -> OnsetSearchResult:
    """Bracket and bisect the Gamma at which the seeded mode's growth exponent turns positive.

    Writes and returns the content of ``out/onset.json``: the estimate,
    every sample, the runs and cell-steps it cost, and the character of the
    bifurcation fitted to the A of the cases run
    (:func:`pyanalysis.analysis.onset_search.bifurcation_fit`, given four or more).
    ``remeasure`` measures cases run before again (see
    :func:`pyanalysis.campaign.run.run_campaign`).

    Raises
    ------
    ParameterError
        Before anything is written, for a search whose first round alone
        exceeds ``max_cases`` cases, cases that the executor cannot run,
        what :func:`~pyanalysis.campaign.sweep.check_onset_search` refuses, or
        any bad parameter.
    """
    check_onset_search(fixed, [fixed.get("sideWalls", DEFAULT_SIDES)], seed)
    assert seed is not None  # refused above
    initial = check_integer("initial", initial, 2)
    if initial > max_cases:
        raise ParameterError("initial", initial, f"at most max_cases = {max_cases}",
                             "raise the limit on cases to run more")
    fixed = dict(fixed)
    search = OnsetSearch(low, high, tolerance, workers=workers, initial=initial)
    # The first round's plan checks every parameter before the folder is made.
    limits = {"max_cells": max_cells, "max_writes": max_writes, "max_samples": max_samples}
    plan_cases({"Gamma": [low, high]}, fixed, seed, **limits)
    executor = executor or LocalExecutor()
    executor.check(check_integer("processes", processes, 1))
    executor.check_workers(workers)
    out = jsonout.output_folder(check_case_path(out, "out"), "out")
    rows: dict[str, Any] = {}
    interrupted = False
    with campaign_lock(out):
        while not search.done:
            gammas = search.propose()
            specs = plan_cases({"Gamma": gammas}, fixed, seed, max_cases=max_cases, **limits)
            # A queue takes the whole round at once (the first has ``initial`` points).
            summary = run_campaign(specs, out, measure_case,
                                   workers=None if executor.queued else workers,
                                   processes=processes, executor=executor, progress=progress,
                                   description={"onset_search": True, "fixed": fixed,
                                                "seed": seed.as_dict()},
                                   remeasure=remeasure, max_cases=max_cases,
                                   max_cells=max_cells, max_writes=max_writes,
                                   max_samples=max_samples)
            rows |= summary.rows
            if summary.interrupted:
                interrupted = True
                break
            for g, spec in zip(gammas, specs):
                search.record(g, growth_exponent(summary.rows[spec.name]))
        estimate = search.result() if search.done else None
        done = [r["measures"] for r in rows.values() if r and r.get("status") == "done"]
        amplitudes = sorted((m["Gamma"], m["A"]) for m in done)
        character = None
        if len(amplitudes) >= 4 and estimate is not None and estimate.found:
            character = bifurcation_fit([a for a, _ in amplitudes], [b for _, b in amplitudes],
                                        gamma_c=estimate.gamma_c).description
        result: OnsetSearchResult = {
            "sideWalls": fixed.get("sideWalls"), "range": [low, high], "tolerance": tolerance,
            "fixed": fixed, "seed": seed.as_dict(), "interrupted": interrupted,
            "found": bool(estimate and estimate.found),
            "complete": bool(estimate and not search.failed),
            "gamma_c": estimate.gamma_c if estimate else None,
            "bracket": list(estimate.bracket) if estimate else None,
            "message": estimate.message if estimate else "interrupted: run again to resume",
            "samples": [[g, e, next((m["growth_stderr"] for m in done if m["Gamma"] == g), None)]
                        for g, e in (estimate.samples if estimate else ())],
            "evaluations": len(rows),
            "cell_steps": sum(m["cell_steps"] for m in done),
            "amplitudes": amplitudes,
            "character": character,
        }
        jsonout.write(out / ONSET_FILE, result)
    return result
