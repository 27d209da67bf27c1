"""The speed-accuracy study: what each numerical choice costs and what it gains.

For each of the paper's scenes the study runs one family of cases that differ
only in their numerics (see :func:`study_plan`): a mesh series at fixed
Courant limits (each mesh halves the cell and, through the Courant limits,
the time step: a refinement in space and time together) for the default
numerics and for the first-order Euler step; at a middle mesh the time step
alone refined (both Courant limits divided by 2, 4, 8) for both; the other
time schemes and outer correctors; the Courant limits, the convection scheme
of div(phi,U), the PIMPLE correctors, the face-density scheme of the
transonic pressure equation, the pressure formulation and the solver
tolerance; and the presets of :mod:`pyanalysis.presets`.  Every run
measures, over the same window of drive periods after the same spin-up:

- the centre probe's v_z: amplitude and phase of its drive-frequency tone;
- the mean-flow amplitude A (max |stream function| of the mean mass flux);
- the growth of A from one period's average to the next (per period);
- the largest relative deviation of the total mass;
- the solver's CPU time, the wall time of the whole Allrun (mesh and
  solver), steps and cell-steps per CPU second.

The reference of each output is the Richardson extrapolation of the default
numerics' three finest meshes, refined in space and time together, when they
converge monotonically with an observed order between 0.5 and 4, else the
finest run, which is the finest in both (:func:`pyanalysis.convergence.richardson`);
errors are against it.  The headline error of a run is the largest of the
relative errors of the probe amplitude and of A and the phase error in
radians (for a sine, a phase error d changes the signal by d relative to its
amplitude).  The default window, periods 8-12, measures the drive-locked
state that the scenes settle to (A per window is constant to 1e-6 after
about 10 periods), where a time error does not accumulate from the start.
"""

from __future__ import annotations

import datetime
import json
import logging
import math
import os
import platform
import re
import shutil
import subprocess
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from tqdm import tqdm

from pyanalysis.convergence import (
    observed_order,
    pareto_front,
    phase_difference,
    relative_error,
    richardson,
)
from pyanalysis.errors import ParameterError, check_integer, check_positive
from pyanalysis.foam import CaseFailed, make_case, read_parameters, read_total_mass, run_case
from pyanalysis.foam.environment import PROJECT_DIR
from pyanalysis.presets import PRESETS, preset_parameters

__all__ = [
    "StudyRun",
    "BASE_NUMERICS",
    "EULER_NUMERICS",
    "TIME_REFINEMENT",
    "OUTPUTS",
    "study_plan",
    "run_study",
    "analyse_study",
    "write_study",
    "provenance",
]

logger = logging.getLogger(__name__)

#: The numerics that each variation departs from: the template's (64 x 64,
#: Courant limits 0.5 and 2, backward in time with two outer correctors,
#: linearUpwind, limitedLinear, transonic, two correctors, solver tolerance
#: 1e-10), with the time-step cap loose enough that only the Courant limits
#: set the step.
BASE_NUMERICS: dict[str, Any] = {
    "nx": 64, "nz": 64, "maxCo": 0.5, "maxAcousticCo": 2.0, "samplesPerPeriod": 5,
    "timeScheme": "backward", "nOuterCorrectors": 2,
    "convectionScheme": "linearUpwind", "faceDensityScheme": "limitedLinear",
    "formulation": "transonic", "nCorrectors": 2, "solverTolerance": 1e-10}

#: The first-order time step that the template used before: Euler, one outer
#: corrector.  Its mesh series and time refinement run beside the default's.
EULER_NUMERICS: dict[str, Any] = {"timeScheme": "Euler", "nOuterCorrectors": 1}

#: Courant limits divided by these in the time refinement at a fixed mesh.
TIME_REFINEMENT = (1, 2, 4, 8)

#: Outputs compared against the reference, with the kind of error of each.
OUTPUTS: dict[str, str] = {
    "probe_amplitude": "relative",
    "probe_phase": "radians",
    "A": "relative",
}

_RESULT = "study_run.json"


@dataclass(frozen=True)
class StudyRun:
    """One case of the study.

    Attributes
    ----------
    scene : str
        The scene whose physics the case takes (``cases/<scene>``).
    group : str
        What the run varies: mesh (and mesh Euler), time backward and time
        Euler (the step alone refined), time scheme, Courant, convection,
        correctors, face density, formulation, tolerance or preset.
    label : str
        The value varied, for the table.
    numerics : dict
        The case's numerical entries of ``caseParameters``.
    """

    scene: str
    group: str
    label: str
    numerics: dict[str, Any] = field(hash=False)

    @property
    def name(self) -> str:
        """The run's folder name: its group and label, file-safe."""
        return re.sub(r"[^A-Za-z0-9.]+", "_", f"{self.group}-{self.label}").strip("_")


def study_plan(scenes: tuple[str, ...] = ("convection", "bouncing"),
               meshes: tuple[int, ...] = (16, 32, 64, 128),
               middle: int = 64, presets: bool = True) -> list[StudyRun]:
    """The runs of the study, scene by scene.

    Parameters
    ----------
    scenes : tuple of str
        Scenes under ``cases/``.
    meshes : tuple of int
        Cells per side of the mesh series (square box), coarse to fine; at
        least three, each twice the previous, for Richardson extrapolation.
    middle : int
        The mesh on which the other choices are varied.
    presets : bool
        Include a run of each preset of :mod:`pyanalysis.presets`.

    Returns
    -------
    list of StudyRun
        Without duplicates: a variation equal to the base run is run once.
    """
    meshes = tuple(check_integer("meshes", n, 2) for n in meshes)
    if len(meshes) < 3 or any(b != 2 * a for a, b in zip(meshes, meshes[1:])):
        raise ParameterError("meshes", meshes, "three or more sizes, each twice the last")
    middle = check_integer("middle", middle, 2)
    base = dict(BASE_NUMERICS)
    at_middle = base | {"nx": middle, "nz": middle}
    variations: list[tuple[str, str, dict[str, Any]]] = [
        ("mesh", f"{n}x{n}", base | {"nx": n, "nz": n}) for n in meshes]
    variations += [("mesh Euler", f"{n}x{n} Euler", base | EULER_NUMERICS | {"nx": n, "nz": n})
                   for n in meshes]
    # The time step alone refined: the mesh held, both Courant limits divided
    for scheme, numerics in (("backward", at_middle), ("Euler", at_middle | EULER_NUMERICS)):
        for f in TIME_REFINEMENT:
            variations.append((f"time {scheme}", f"{scheme} Co/{f}",
                               numerics | {"maxCo": numerics["maxCo"] / f,
                                           "maxAcousticCo": numerics["maxAcousticCo"] / f}))
    for label, numerics in (("Euler, 2 outer", {"timeScheme": "Euler"}),
                            ("backward, 1 outer", {"nOuterCorrectors": 1}),
                            ("backward, 3 outer", {"nOuterCorrectors": 3}),
                            ("CrankNicolson 0.9", {"timeScheme": "CrankNicolson",
                                                   "crankNicolsonCoeff": 0.9})):
        variations.append(("time scheme", label, at_middle | numerics))
    for co, aco in ((0.2, 0.8), (0.5, 1.0), (1.0, 4.0), (2.0, 8.0), (4.0, 16.0)):
        variations.append(("Courant", f"Co {co:g} acoustic {aco:g}",
                           at_middle | {"maxCo": co, "maxAcousticCo": aco}))
    for scheme in ("upwind", "linear"):
        variations.append(("convection", scheme, at_middle | {"convectionScheme": scheme}))
    for n in (1, 3):
        variations.append(("correctors", f"nCorrectors {n}", at_middle | {"nCorrectors": n}))
    for scheme in ("upwind", "linear"):
        variations.append(("face density", scheme, at_middle | {"faceDensityScheme": scheme}))
    variations.append(("formulation", "subsonic", at_middle | {"formulation": "subsonic"}))
    for tolerance in (1e-8, 1e-6, 1e-4):
        variations.append(("tolerance", f"solverTolerance {tolerance:g}",
                           at_middle | {"solverTolerance": tolerance}))
    for preset in PRESETS if presets else ():
        variations.append(("preset", preset, preset_parameters(preset)))

    runs: list[StudyRun] = []
    for scene in scenes:
        seen: list[dict[str, Any]] = []
        for group, label, numerics in variations:
            if group != "preset" and numerics in seen:
                continue
            seen.append(numerics)
            runs.append(StudyRun(scene, group, label, numerics))
    return runs


def _growth_per_period(windows: list[dict[str, Any]]) -> float:
    """Slope of ln A over the per-period averages after the first period."""
    points = [(w["end_period"], w["A"]) for w in windows if w["end_period"] > 1 + 1e-6 and w["A"] > 0]
    if len(points) < 2:
        return math.nan
    t, a = np.array(points).T
    return float(np.polyfit(t, np.log(a), 1)[0])


def _measure(run_dir: Path, run: StudyRun) -> dict[str, Any]:
    from pyanalysis.scenes import measure_scene

    s = measure_scene(run_dir, run.scene).summary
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
              spin_up: float = 8.0, progress: bool = True) -> list[dict[str, Any]]:
    """Run (or reuse) every case of ``plan`` under ``out`` and measure it.

    Parameters
    ----------
    out : path
        The study folder; each run is ``out/<scene>/<run name>``, and keeps
        its measures in ``study_run.json``, so an interrupted study resumes.
    plan : list of StudyRun
        From :func:`study_plan`.
    periods, spin_up : float
        Run length and the spin-up before the measured window, in periods;
        the window is at least two periods (for the probe's tone).
    progress : bool
        Show a progress bar over the runs.

    Returns
    -------
    list of dict
        Per run: scene, name, group, label, numerics, and either its measures or
        ``failed`` with the solver's message.
    """
    from pyanalysis.scenes import scene_dir

    periods, spin_up = check_positive("periods", periods), check_positive("spin_up", spin_up)
    if periods - spin_up < 2:
        raise ParameterError("periods", periods, f"periods >= spin_up + 2 = {spin_up + 2:g}",
                             "the probe's tone needs two periods after the spin-up")
    out = Path(out)
    results: list[dict[str, Any]] = []
    bar = tqdm(plan, desc="study", unit="run", disable=not progress)
    for run in bar:
        bar.set_postfix_str(f"{run.scene} {run.label}")
        case = out / run.scene / run.name
        record: dict[str, Any] = {"scene": run.scene, "name": run.name, "group": run.group,
                                  "label": run.label, "numerics": run.numerics}
        done = case / _RESULT
        if done.is_file():
            previous = json.loads(done.read_text())
            if previous["numerics"] == run.numerics:
                results.append(previous)
                continue
        if case.exists():
            shutil.rmtree(case)  # an unfinished run: start it again
        physics = read_parameters(scene_dir(run.scene))
        make_case(case, **(physics | run.numerics | {
            "periods": periods, "averageFrom": spin_up, "writeEvery": 1}))
        try:
            started = time.perf_counter()
            run_case(case)
            record |= _measure(case, run) | {"wall_s": time.perf_counter() - started}
        except CaseFailed as exc:
            logger.warning("%s %s failed: %s", run.scene, run.label, exc.reason)
            record["failed"] = exc.reason
        except ParameterError as exc:
            # A run too short to measure (e.g. too few steps for the tone)
            logger.warning("%s %s not measurable: %s", run.scene, run.label, exc)
            record["failed"] = f"not measurable: {exc}"
        done.write_text(json.dumps(record, indent=1) + "\n")
        results.append(record)
    return results


def _reference(series: list[dict[str, Any]], key: str) -> dict[str, Any]:
    """Richardson from the three finest of a mesh series, or the finest value."""
    values = [r[key] for r in series[-3:]]
    if key == "probe_phase":
        # Phases compared on the branch of the finest run
        values = [values[-1] + phase_difference(v, values[-1]) for v in values]
    ex = richardson(*values)
    return {"value": ex.value, "order": ex.order, "richardson": ex.monotone and ex.plausible,
            "finest": values[-1]}


def _error(kind: str, value: float, reference: float) -> float:
    if kind == "relative":
        return relative_error(value, reference)
    return abs(phase_difference(value, reference))


def _time_orders(runs: list[dict[str, Any]]) -> dict[str, dict[str, float]]:
    """Observed order in time of each output, per time-refinement series.

    From the three smallest steps of a series at a fixed mesh: the mesh's
    error is the same in each and cancels from their differences."""
    orders: dict[str, dict[str, float]] = {}
    for group in dict.fromkeys(r["group"] for r in runs if r["group"].startswith("time ")):
        series = sorted((r for r in runs if r["group"] == group and "failed" not in r),
                        key=lambda r: r["steps"])
        if len(series) < 3:
            continue
        orders[group] = {}
        for key in OUTPUTS:
            values = [r[key] for r in series[-3:]]
            if key == "probe_phase":
                values = [values[-1] + phase_difference(v, values[-1]) for v in values]
            orders[group][key] = richardson(*values).order
    return orders


def analyse_study(results: list[dict[str, Any]]) -> dict[str, Any]:
    """Errors of every run against its scene's reference, orders and Pareto fronts.

    Returns
    -------
    dict
        Per scene: ``reference`` (per output: value, observed order, whether
        Richardson applied), ``mesh_order`` (per output: the fitted slope of
        the mesh series' errors against the reference, over the meshes
        coarser than the finest), ``runs`` (the results with ``errors`` and
        ``error``, the headline) and ``pareto`` (names of the non-dominated
        runs by CPU time per period against the headline error).
    """
    analysis: dict[str, Any] = {}
    for scene in dict.fromkeys(r["scene"] for r in results):
        runs = [dict(r) for r in results if r["scene"] == scene]
        mesh = sorted((r for r in runs if r["group"] == "mesh" and "failed" not in r),
                      key=lambda r: r["cells"])
        if len(mesh) < 3:
            raise ParameterError("results", f"{len(mesh)} finished mesh runs for {scene}",
                                 "at least three, for the reference")
        reference = {key: _reference(mesh, key) for key in OUTPUTS}
        for r in runs:
            if "failed" in r:
                r["errors"], r["error"] = {}, math.nan
                continue
            r["errors"] = {key: _error(kind, r[key], reference[key]["value"])
                           for key, kind in OUTPUTS.items()}
            r["error"] = max(r["errors"].values())
        mesh_order = {}
        for key in OUTPUTS:
            coarse = [r for r in mesh[:-1] if r["errors"][key] > 0]
            mesh_order[key] = (observed_order([1 / math.sqrt(r["cells"]) for r in coarse],
                                              [r["errors"][key] for r in coarse])
                               if len(coarse) >= 2 else math.nan)
        cost = [r.get("cpu_s", math.nan) for r in runs]
        front = pareto_front(cost, [r["error"] for r in runs])
        analysis[scene] = {"reference": reference, "mesh_order": mesh_order,
                           "time_order": _time_orders(runs),
                           "runs": runs,
                           "pareto": [runs[i]["name"] for i in front]}
    return analysis


def _fmt(x: Any, spec: str = ".2e") -> str:
    return "-" if x is None or (isinstance(x, float) and not math.isfinite(x)) else format(x, spec)


def _markdown(analysis: dict[str, Any], meta: dict[str, Any]) -> str:
    lines = ["# Speed-accuracy study", "",
             f"{meta['periods']:g} periods per run, outputs measured after {meta['spin_up']:g} "
             f"periods of spin-up; {meta['date']}, {meta['machine']}, commit {meta['commit']}.",
             "Errors against the reference (Richardson extrapolation of the three finest meshes "
             "where they converge monotonically with an observed order in [0.5, 4], else the "
             "finest run); phase error in radians; "
             "'error' is the largest of the three. Where the finest run is the reference, its "
             "own error there is zero by construction and the true error of every run is larger "
             "by about the finest run's distance from the limit. CPU is the solver's execution "
             "time.", ""]
    for scene, a in analysis.items():
        lines += [f"## {scene}", "", "| output | reference | finest | Richardson | observed order "
                  "(3 finest) | fitted order (mesh errors) |", "|---|---|---|---|---|---|"]
        for key, ref in a["reference"].items():
            lines.append(f"| {key} | {ref['value']:.5g} | {ref['finest']:.5g} | "
                         f"{'yes' if ref['richardson'] else 'no'} | {_fmt(ref['order'], '.2f')} | "
                         f"{_fmt(a['mesh_order'][key], '.2f')} |")
        if a["time_order"]:
            lines += ["", "Observed order in time at a fixed mesh (three smallest steps of each "
                      "series):", "", "| series | " + " | ".join(OUTPUTS) + " |",
                      "|---|" + "---|" * len(OUTPUTS)]
            for group, order in a["time_order"].items():
                lines.append(f"| {group} | " + " | ".join(_fmt(order[k], '.2f') for k in OUTPUTS)
                             + " |")
        lines += ["", "| group | run | cells | steps | CPU s | wall s | cell-steps/CPU s | "
                  "amplitude err | phase err | A err | error | A growth/period | mass dev | "
                  "Mach max | Pareto |", "|" + "---|" * 15]
        for r in a["runs"]:
            on_front = "yes" if r["name"] in a["pareto"] else ""
            if "failed" in r:
                lines.append(f"| {r['group']} | {r['label']} | | | | | | failed: {r['failed'][:80]} "
                             "| | | | | | | |")
                continue
            e = r["errors"]
            lines.append(
                f"| {r['group']} | {r['label']} | {r['cells']} | {r['steps']} | {r['cpu_s']:.1f} | "
                f"{r['wall_s']:.1f} | {r['cell_steps_per_cpu_s']:.3g} | "
                f"{_fmt(e['probe_amplitude'])} | {_fmt(e['probe_phase'])} | {_fmt(e['A'])} | "
                f"{_fmt(r['error'])} | {_fmt(r['A_growth_per_period'], '.3f')} | "
                f"{_fmt(r['mass_deviation'], '.1e')} | {r['mach_max']:.2f} | {on_front} |")
        lines.append("")
    return "\n".join(lines) + "\n"


def _plot_pareto(path: Path, analysis: dict[str, Any]) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(analysis), figsize=(6 * len(analysis), 4.5), squeeze=False)
    for ax, (scene, a) in zip(axes[0], analysis.items()):
        runs = [r for r in a["runs"] if "failed" not in r]
        for group in dict.fromkeys(r["group"] for r in runs):
            pts = [(r["cpu_s"], r["error"]) for r in runs if r["group"] == group]
            ax.loglog(*zip(*pts), "o" if group != "preset" else "*",
                      ms=6 if group != "preset" else 13, label=group)
        front = sorted((r["cpu_s"], r["error"]) for r in runs if r["name"] in a["pareto"])
        ax.loglog(*zip(*front), "k--", lw=1, label="Pareto front")
        for r in runs:
            if r["group"] == "preset":
                ax.annotate(r["label"], (r["cpu_s"], r["error"]), xytext=(5, 5),
                            textcoords="offset points")
        ax.set_xlabel("solver CPU time per run [s]")
        ax.set_ylabel("error (max of amplitude, A, phase)")
        ax.set_title(scene)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def _jsonable(obj: Any) -> Any:
    if isinstance(obj, dict):
        return {k: _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    return obj


def write_study(out: str | Path, analysis: dict[str, Any], meta: dict[str, Any]) -> list[Path]:
    """Write ``study.md``, ``study.json`` and ``pareto.png`` into ``out``.

    Parameters
    ----------
    out : path
        The study folder.
    analysis : dict
        From :func:`analyse_study`.
    meta : dict
        ``periods``, ``spin_up``, ``date``, ``machine`` and ``commit``, for the table's header.

    Returns
    -------
    list of Path
        The files written.
    """
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    files = [out / "study.md", out / "study.json", out / "pareto.png"]
    files[0].write_text(_markdown(analysis, meta))
    files[1].write_text(json.dumps(_jsonable({"meta": meta, "scenes": analysis}), indent=1,
                                   allow_nan=False) + "\n")
    _plot_pareto(files[2], analysis)
    return files


def provenance() -> dict[str, str]:
    """Date, machine (cores, CPU model) and git commit, for the header of a results table."""
    cpu = platform.processor() or "unknown CPU"
    try:
        with open("/proc/cpuinfo") as f:
            cpu = next(line.split(":", 1)[1].strip() for line in f if line.startswith("model name"))
    except (OSError, StopIteration):
        pass
    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=PROJECT_DIR,
                            capture_output=True, text=True).stdout.strip() or "unknown"
    dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"],
                           cwd=PROJECT_DIR, capture_output=True, text=True).stdout.strip()
    return {"date": datetime.date.today().isoformat(),
            "machine": f"{os.cpu_count()} cores, {cpu}",
            "commit": commit + ("+modified" if dirty else "")}
