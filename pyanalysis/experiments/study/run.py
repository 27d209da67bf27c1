"""Run the study's cases, one campaign per scene, and measure each run.

Each scene's runs are a campaign in ``<out>/<scene>`` (so the study resumes
like a sweep); a run takes the scene's physics, its own numerics and the
study's window of periods.
"""

from __future__ import annotations

import logging
import math
from pathlib import Path
from typing import Any, TypedDict

import numpy as np

from pyanalysis.campaign.plan import MAX_CELLS, CaseSpec
from pyanalysis.campaign.run import run_campaign
from pyanalysis.errors import ParameterError, check_positive
from pyanalysis.experiments.scenes import scene_dir
from pyanalysis.experiments.study.plan import StudyRun
from pyanalysis.foam.case import read_parameters
from pyanalysis.foam.executors import Executor
from pyanalysis.foam.tables import read_total_mass
from pyanalysis.measures.scene import measure_scene

__all__ = ["RunMeasures", "measure_run", "run_study"]

logger = logging.getLogger(__name__)


def _growth_per_period(windows: list[dict[str, Any]]) -> float:
    """Slope of ln A over the per-period averages after the first period."""
    points = [(w["end_period"], w["A"]) for w in windows if w["end_period"] > 1 + 1e-6 and w["A"] > 0]
    if len(points) < 2:
        return math.nan
    t, a = np.array(points).T
    return float(np.polyfit(t, np.log(a), 1)[0])


class RunMeasures(TypedDict):
    """The study's measures of one run: the scene's outputs and the run's cost."""

    probe_amplitude: float
    probe_phase: float
    A: float
    A_growth_per_period: float
    mass_deviation: float
    mach_max: float
    cpu_s: float
    cells: int
    steps: int
    cell_steps_per_cpu_s: float


def measure_run(run_dir: Path, spec: CaseSpec) -> RunMeasures:
    """The study's measures of one finished run (its scene is ``spec.point["scene"]``)."""
    s = measure_scene(run_dir, spec.point["scene"]).summary
    steps = len(read_total_mass(run_dir).time)
    cells = s["mesh"][0] * s["mesh"][1]
    cpu = s["solver_execution_time_s"]
    return {
        "probe_amplitude": s["probe"]["amplitude"],
        "probe_phase": s["probe"]["phase_to_drive"],
        "A": s["mean_flow"]["A"],
        "A_growth_per_period": _growth_per_period(s["settling"]["windows"]),
        "mass_deviation": s["mass"]["max_relative_deviation"],
        "mach_max": s["mach"]["max"],
        "cpu_s": cpu,
        "cells": cells, "steps": steps,
        "cell_steps_per_cpu_s": cells * steps / cpu if cpu > 0 else math.nan,
    }


def run_study(out: str | Path, plan: list[StudyRun], periods: float = 12.0,
              spin_up: float = 8.0, progress: bool = True, workers: int | None = None,
              executor: Executor | None = None,
              max_cells: int = MAX_CELLS,
              remeasure: bool = False) -> tuple[list[dict[str, Any]], bool]:
    """Run (or reuse) every case of ``plan`` under ``out`` and measure it.

    Parameters
    ----------
    out : path
        The study folder; each run is ``out/<scene>/<run name>``, each
        scene's folder a campaign folder, so an interrupted study resumes.
    plan : list of StudyRun
        From :func:`pyanalysis.experiments.study.plan.study_plan`.
    periods, spin_up : float
        Run length and the spin-up before the measured window, in periods;
        the window is at least two periods (for the probe's tone).
    progress : bool
        Show a progress bar.
    workers : int, optional
        Runs at once (:func:`~pyanalysis.campaign.run.run_campaign`'s default).
    executor : Executor, optional
        Where the runs go; this machine by default.
    max_cells : int
        Refuse a run of more cells (:func:`~pyanalysis.campaign.plan.check_size`).
    remeasure : bool
        Measure the runs that finished before again from their files (after a
        change to the measures), instead of reusing their recorded measures.

    Returns
    -------
    records : list of dict
        Per run: scene, name, group, label, numerics, and either its measures
        and wall time or ``failed`` with the reason.
    interrupted : bool
        Whether the study was stopped before the end.
    """
    periods, spin_up = check_positive("periods", periods), check_positive("spin_up", spin_up)
    if periods - spin_up < 2:
        raise ParameterError("periods", periods, f"periods >= spin_up + 2 = {spin_up + 2:g}",
                             "the probe's tone needs two periods after the spin-up")
    window = {"periods": periods, "averageFrom": spin_up, "writeEvery": 1}
    records: list[dict[str, Any]] = []
    for scene in dict.fromkeys(run.scene for run in plan):
        runs = [run for run in plan if run.scene == scene]
        physics = read_parameters(scene_dir(scene)).entries()
        specs = [CaseSpec(run.name, {"scene": scene, "group": run.group, "label": run.label},
                          physics | run.numerics | window) for run in runs]
        summary = run_campaign(specs, Path(out) / scene, measure_run, workers=workers,
                               executor=executor, progress=progress,
                               description={"study": scene}, max_cells=max_cells,
                               remeasure=remeasure)
        for run in runs:
            row = summary.rows[run.name]
            record: dict[str, Any] = {"scene": scene, "name": run.name, "group": run.group,
                                      "label": run.label, "numerics": run.numerics}
            if row is None:
                continue
            if row["status"] == "done":
                record |= row["measures"] | {"wall_s": row["allrun_wall_time_s"]}
            else:
                record["failed"] = row["reason"]
            records.append(record)
        if summary.interrupted:
            return records, True
    return records, False
