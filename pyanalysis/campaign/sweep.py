"""A sweep of seeded cases and the rules of what it may combine.

:func:`run_sweep` is what ``python -m pyanalysis sweep`` runs: one case per
point of a grid (:func:`~pyanalysis.campaign.plan.plan_cases`), each measured
by :func:`~pyanalysis.measures.sweep.measure_case`.  The rules live here, so
that a script and the command line refuse the same things:
:func:`check_sweep` for a sweep, :func:`check_onset_search` for an onset
search (:func:`~pyanalysis.campaign.onset.run_onset_search`), which is a sweep
whose Gamma the search chooses.
"""

from __future__ import annotations

import logging
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

from pyanalysis.analysis.seeding import Seed
from pyanalysis.campaign.plan import (
    MAX_CASES,
    MAX_CELLS,
    MAX_SAMPLES,
    MAX_WRITES,
    check_seed,
    plan_cases,
)
from pyanalysis.campaign.run import CampaignSummary, run_campaign
from pyanalysis.errors import ParameterError
from pyanalysis.foam.executors import Executor
from pyanalysis.measures.sweep import measure_case

__all__ = ["DEFAULT_SIDES", "check_sweep", "check_onset_search", "run_sweep"]

logger = logging.getLogger(__name__)

#: The side walls of a sweep that names none.
DEFAULT_SIDES = "noSlip"


def check_sweep(fixed: Mapping[str, Any], sides: Iterable[Any], seed: Seed | None,
                boxes: Iterable[Any] = ()) -> None:
    """Refuse what a sweep's measures cannot read or its seed cannot fit.

    Parameters
    ----------
    fixed : mapping
        caseParameters set in every case.
    sides : iterable
        The side walls of its cases.
    seed : Seed or None
        The seed of every case.
    boxes : iterable
        The boxes that the sweep varies, if it varies ``box``.

    Raises
    ------
    ParameterError
        For a box other than 2D (the stream function and the probe line read
        a 2D box), or a mode seed of odd ``m`` with cyclic sides (cos(m pi x/L)
        fits a periodic box only for even m); for a seed that is not a Seed.
    """
    check_seed(seed)
    for box in (fixed.get("box", "twoD"), *boxes):
        if box != "twoD":
            raise ParameterError("box", box, "twoD",
                                 "a sweep's measures (stream function, probe line) read a 2D box")
    if seed is not None and seed.shape == "mode" and seed.m % 2 and "cyclic" in list(sides):
        raise ParameterError("seed m", seed.m, "an even mode with cyclic sides",
                             "cos(m pi x/L) fits a periodic box only for even m")


def check_onset_search(fixed: Mapping[str, Any], sides: Iterable[Any], seed: Seed | None) -> None:
    """A sweep's rules, and an onset search's own: it sets Gamma, and it needs a seed.

    Raises
    ------
    ParameterError
        As :func:`check_sweep`; for a Gamma in ``fixed``; for no seed (the
        onset is found from the growth of a seeded perturbation).
    """
    check_sweep(fixed, sides, seed)
    if "Gamma" in fixed:
        raise ParameterError("Gamma", fixed["Gamma"], "no Gamma in the fixed settings",
                             "the search sets Gamma")
    if seed is None:
        raise ParameterError("seed", None, "a seeded run",
                             "the onset is found from the growth of a seeded perturbation")


def run_sweep(varied: Mapping[str, Sequence[Any]], out: str | Path,
              fixed: Mapping[str, Any] | None = None, seed: Seed | None = Seed(), *,
              workers: int | None = None, processes: int = 1, executor: Executor | None = None,
              progress: bool = False, description: Mapping[str, Any] | None = None,
              remeasure: bool = False, max_cases: int = MAX_CASES,
              max_cells: int = MAX_CELLS, max_writes: int = MAX_WRITES,
              max_samples: int = MAX_SAMPLES) -> CampaignSummary:
    """Run and measure one seeded case per point of a grid, resumably, in ``out``.

    Parameters
    ----------
    varied : mapping of str to sequence
        The swept caseParameters entries and their values (``{"Gamma": [1.0,
        1.1]}``); ``sideWalls`` is :data:`DEFAULT_SIDES` unless varied or fixed.
    out : path
        The sweep folder: its cases and ``results.json``.
    fixed : mapping, optional
        caseParameters set in every case (e.g. from
        :func:`~pyanalysis.campaign.plan.case_settings`).
    seed : Seed or None
        The perturbation every case starts from (:class:`Seed`'s defaults),
        or None for the uniform state.
    workers, processes, executor, progress, remeasure, max_cases, max_cells, max_writes, max_samples
        As :func:`~pyanalysis.campaign.run.run_campaign`.
    description : mapping, optional
        What was asked for, stored in the table; by default the grid, the
        fixed settings and the seed.

    Returns
    -------
    CampaignSummary

    Raises
    ------
    ParameterError
        Before anything is written: :func:`check_sweep`'s refusals, and
        those of :func:`~pyanalysis.campaign.run.run_campaign`.

    Examples
    --------
    >>> summary = run_sweep({"Gamma": [1.1, 1.2]}, "runs/sweep",
    ...                     case_settings(mesh=(16, 16), periods=8))  # doctest: +SKIP
    >>> summary.rows["Gamma1.1_sideWallsnoSlip"]["measures"]["growth_exponent"]  # doctest: +SKIP
    """
    fixed = dict(fixed or {})
    varied = dict(varied)
    if "sideWalls" not in varied:
        varied["sideWalls"] = [fixed.pop("sideWalls", DEFAULT_SIDES)]
    check_sweep(fixed, varied["sideWalls"], seed, varied.get("box", ()))
    specs = plan_cases(varied, fixed, seed, max_cases=max_cases, max_cells=max_cells,
                       max_writes=max_writes, max_samples=max_samples)
    if description is None:
        description = {"varied": varied, "fixed": fixed, "seed": seed.as_dict() if seed else None}
    return run_campaign(specs, out, measure_case, workers=workers, processes=processes,
                        executor=executor, progress=progress, description=description,
                        remeasure=remeasure, max_cases=max_cases, max_cells=max_cells,
                        max_writes=max_writes, max_samples=max_samples)
