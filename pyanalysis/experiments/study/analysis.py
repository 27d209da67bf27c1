"""Errors of the study's runs against the mesh limit, observed orders, Pareto fronts.

Pure: the runs' records in, a dictionary out (:mod:`pyanalysis.analysis.convergence`
does the arithmetic).
"""

from __future__ import annotations

import logging
import math
from typing import Any, TypedDict

from pyanalysis.analysis.convergence import (
    observed_order,
    pareto_front,
    phase_difference,
    relative_error,
    richardson,
)
from pyanalysis.errors import ParameterError
from pyanalysis.experiments.study.plan import TIME_SERIES

__all__ = ["OUTPUTS", "analyse_study"]

logger = logging.getLogger(__name__)

#: Outputs compared against the reference, with the kind of error of each.
OUTPUTS: dict[str, str] = {
    "probe_amplitude": "relative",
    "probe_phase": "radians",
    "A": "relative",
}


class Reference(TypedDict):
    """An output's reference from a mesh series: the Richardson value, its
    observed order, whether Richardson applied, and the finest run's value;
    with a fourth mesh, the order of the three coarser ones and the error bar:
    how far the extrapolation moved when the finest mesh was added (NaN unless
    both triples extrapolate)."""

    value: float
    order: float
    richardson: bool
    finest: float
    previous_order: float
    error_bar: float


def _reference(series: list[dict[str, Any]], key: str) -> Reference:
    """Richardson from the three finest of a mesh series, or the finest value."""
    values = [r[key] for r in series]
    if key == "probe_phase":
        # Phases compared on the branch of the finest run
        values = [values[-1] + phase_difference(v, values[-1]) for v in values]
    ex = richardson(*values[-3:])
    previous_order = error_bar = math.nan
    if len(values) >= 4:
        previous = richardson(*values[-4:-1])
        previous_order = previous.order
        if previous.plausible and ex.plausible:
            error_bar = abs(ex.value - previous.value)
    return {"value": ex.value, "order": ex.order, "richardson": ex.monotone and ex.plausible,
            "finest": values[-1], "previous_order": previous_order, "error_bar": error_bar}


def _error(kind: str, value: float, reference: float) -> float:
    if kind == "relative":
        return relative_error(value, reference)
    return abs(phase_difference(value, reference))


def _time_orders(runs: list[dict[str, Any]]) -> dict[str, dict[str, float]]:
    """Observed order in time of each output, per time-refinement series.

    From the three smallest steps of a series at a fixed mesh: the mesh's
    error is the same in each and cancels from their differences."""
    orders: dict[str, dict[str, float]] = {}
    for group in TIME_SERIES.values():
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


