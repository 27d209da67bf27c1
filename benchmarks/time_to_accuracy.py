"""CPU time to a given accuracy, first-order (Euler) against second-order (backward) time.

Cost per step says little when one scheme needs ten times the steps; what a
user pays is the CPU time to reach an accuracy.  This reads a finished study
(``python -m pyanalysis study run``; its runs are all on this machine, side
by side) and, per scene and per time scheme, finds the cheapest run whose
probe amplitude is within ``--amplitude`` and whose A is within ``--A`` of the
study's reference and stays so in every costlier run of its series: the mesh
series and the time refinement of that scheme.

The reference is the study's: the Richardson limit of the default's mesh
series (mesh and step refined together at fixed Courant numbers, so the
limit is in space and time), or its finest run where the series does not
converge (then the errors are lower bounds).

Run:  .venv/bin/python benchmarks/time_to_accuracy.py [runs/study/study.json]
Goal (issue 9): the default at least 3 times cheaper than Euler for 1% on the
amplitude and 5% on A (convection scene); what was measured: docs/study.md.
Writes time_to_accuracy.png (error against CPU time, both schemes) beside the
study.
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path
from typing import Any

from pyanalysis.experiments.study.plan import TIME_SERIES

#: The groups of the study that vary only the mesh or the step, per scheme.
FAMILIES = {"backward (default)": ("mesh", TIME_SERIES["backward"]),
            "Euler": ("mesh Euler", TIME_SERIES["Euler"])}


def within(run: dict[str, Any], amplitude: float, a: float) -> bool:
    return (run["errors"].get("probe_amplitude", math.inf) <= amplitude
            and run["errors"].get("A", math.inf) <= a)


def cheapest(series: list[list[dict[str, Any]]], amplitude: float,
             a: float) -> dict[str, Any] | None:
    """The run of least CPU time that is within both tolerances and stays so.

    A run counts only if every costlier run of its series (finer mesh, or
    smaller step) is within them too: an error that crosses zero between two
    meshes is luck, not accuracy reached."""
    reached = []
    for runs in series:
        runs = sorted(runs, key=lambda r: r["cpu_s"])
        for i, run in enumerate(runs):
            if all(within(r, amplitude, a) for r in runs[i:]):
                reached.append(run)
                break
    return min(reached, key=lambda r: r["cpu_s"]) if reached else None


def plot(path: Path, scenes: dict[str, Any]) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    for ax, key in zip(axes, ("probe_amplitude", "A")):
        for scene, analysis in scenes.items():
            for (family, groups), marker in zip(FAMILIES.items(), ("o", "s")):
                runs = sorted((r for r in analysis["runs"] if r["group"] in groups
                               and "failed" not in r and r["errors"][key] > 0),
                              key=lambda r: r["cpu_s"])
                ax.loglog([r["cpu_s"] for r in runs], [r["errors"][key] for r in runs],
                          marker, ls="", ms=4, label=f"{scene}, {family}")
        ax.set_xlabel("CPU s (12 periods)")
        ax.set_ylabel(f"relative error of {key}")
        ax.grid(alpha=0.3, which="both")
    axes[0].axhline(0.01, color="k", lw=0.8)
    axes[1].axhline(0.05, color="k", lw=0.8)
    axes[0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("study", nargs="?", type=Path, default=Path("runs/study/study.json"))
    parser.add_argument("--amplitude", type=float, default=0.01)
    parser.add_argument("--A", type=float, default=0.05, dest="a")
    args = parser.parse_args()
    scenes = json.loads(args.study.read_text())["scenes"]
    print(f"cheapest run within {args.amplitude:.0%} on the probe amplitude and "
          f"{args.a:.0%} on A ({args.study})")
    for scene, analysis in scenes.items():
        best = {}
        for family, groups in FAMILIES.items():
            series = [[r for r in analysis["runs"] if r["group"] == g and "failed" not in r]
                      for g in groups]
            best[family] = cheapest(series, args.amplitude, args.a)
            r = best[family]
            print(f"  {scene:10s} {family:18s} " + (
                f"{r['label']:16s} CPU {r['cpu_s']:7.1f} s  amplitude {r['errors']['probe_amplitude']:.2%}"
                f"  A {r['errors']['A']:.2%}" if r else "no run reaches both"))
        fast, slow = best["backward (default)"], best["Euler"]
        if fast and slow:
            print(f"  {scene:10s} Euler / default CPU: {slow['cpu_s'] / fast['cpu_s']:.1f}")
    figure = args.study.parent / "time_to_accuracy.png"
    plot(figure, scenes)
    print(f"wrote {figure}")


if __name__ == "__main__":
    main()
