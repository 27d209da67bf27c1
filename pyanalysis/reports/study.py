"""The study's table and figure: ``study.md``, ``study.json`` and ``pareto.png``.

Every number comes from :func:`pyanalysis.experiments.study.analysis.analyse_study`.
"""

from __future__ import annotations

import logging
import math
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")  # before pyplot is imported: no display is needed
import matplotlib.pyplot as plt

from pyanalysis import jsonout
from pyanalysis.experiments.study.analysis import OUTPUTS
from pyanalysis.jsonout import save_figure

__all__ = ["write_study"]

logger = logging.getLogger(__name__)


def _fmt(x: Any, spec: str = ".2e") -> str:
    return "-" if x is None or (isinstance(x, float) and not math.isfinite(x)) else format(x, spec)


def _markdown(analysis: dict[str, Any], meta: dict[str, Any]) -> str:
    lines = ["# Speed-accuracy study", "",
             f"{meta['periods']:g} periods per run, outputs measured after {meta['spin_up']:g} "
             f"periods of spin-up; {meta['date']}, {meta['machine']}, commit {meta['commit']}.",
             "Errors against the reference (Richardson extrapolation of the three finest meshes "
             "where they converge monotonically with an observed order in [0.5, 4], else the "
             "finest run; its error bar is how far the extrapolation moved when the finest mesh "
             "was added, given where both it and the three coarser meshes extrapolate); phase "
             "error in radians; "
             "'error' is the largest of the three. Where the finest run is the reference, its "
             "own error there is zero by construction and the true error of every run is larger "
             "by about the finest run's distance from the limit. CPU is the solver's execution "
             "time.", ""]
    for scene, a in analysis.items():
        lines += [f"## {scene}", "", "| output | reference | error bar | finest | Richardson | "
                  "observed order (3 finest) | (3 before) | fitted order (mesh errors) |",
                  "|---|---|---|---|---|---|---|---|"]
        for key, ref in a["reference"].items():
            lines.append(f"| {key} | {ref['value']:.5g} | {_fmt(ref['error_bar'], '.1e')} | "
                         f"{ref['finest']:.5g} | {'yes' if ref['richardson'] else 'no'} | "
                         f"{_fmt(ref['order'], '.2f')} | {_fmt(ref['previous_order'], '.2f')} | "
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
    save_figure(fig, path, dpi=120)
    plt.close(fig)


def write_study(out: str | Path, analysis: dict[str, Any], meta: dict[str, Any]) -> list[Path]:
    """Write ``study.md``, ``study.json`` and ``pareto.png`` into ``out``.

    Parameters
    ----------
    out : path
        The study folder.
    analysis : dict
        From :func:`pyanalysis.experiments.study.analysis.analyse_study`.
    meta : dict
        ``periods``, ``spin_up``, ``date``, ``machine`` and ``commit``, for the table's header.

    Returns
    -------
    list of Path
        The files written.
    """
    out = jsonout.output_folder(out, "out")
    files = [out / "study.md", out / "study.json", out / "pareto.png"]
    jsonout.write_text(files[0], _markdown(analysis, meta))
    jsonout.write(files[1], {"meta": meta, "scenes": analysis})
    _plot_pareto(files[2], analysis)
    return files


