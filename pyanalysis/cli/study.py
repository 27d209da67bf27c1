"""``python -m pyanalysis study``: the speed-accuracy study of the solver's numerics.

``study run --out DIR`` runs the study's cases (resuming those already done)
and writes ``study.md``, ``study.json`` and ``pareto.png``, and exits 1 if a
run failed; ``--finest 256`` extends the default's mesh series (with
``--max-cells`` for meshes over the limit; ``--finest-compared`` the momentum
form's and Euler's), ``--scenes`` and ``--periods`` size it; the runs go
to this machine or, with ``--executor slurm``, one Slurm job each.  Provides
:func:`add_parser`, the hook through which :mod:`pyanalysis.cli` assembles
its command groups.
"""

from __future__ import annotations

import argparse
import logging
import sys
from pathlib import Path

from pyanalysis.cli.options import add_executor_options, cancel_folders, executor_from, folder

__all__ = ["add_parser"]

logger = logging.getLogger(__name__)


def add_parser(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Register the ``study`` command group and its subcommands."""
    from pyanalysis.campaign.plan import MAX_CELLS

    study = subparsers.add_parser(
        "study",
        help="speed against accuracy: meshes, Courant limits, schemes, correctors, tolerance",
        description="Short runs of the paper's scenes that differ only in their numerics; "
                    "errors against the Richardson-extrapolated mesh limit, cost, Pareto front.")
    sub = study.add_subparsers(dest="study_command", metavar="COMMAND", required=True)
    p = sub.add_parser("run", help="run the study (resumes) and write its table and plot")
    p.add_argument("--out", type=folder, default=Path("runs/study"), help="study folder")
    p.add_argument("--scenes", nargs="+", default=["convection", "bouncing"],
                   help="scenes (default: convection bouncing)")
    p.add_argument("--coarsest", type=int, default=16, help="coarsest mesh per side (default 16)")
    p.add_argument("--finest", type=int, default=128, help="finest mesh per side (default 128)")
    p.add_argument("--finest-compared", type=int, default=128, dest="finest_compared",
                   help="finest mesh of the momentum form's and Euler's series, which are "
                        "compared, not extrapolated (default 128, at most --finest)")
    p.add_argument("--middle", type=int, default=64,
                   help="mesh on which the other choices vary (default 64)")
    p.add_argument("--periods", type=float, default=12.0, help="periods per run (default 12)")
    p.add_argument("--spin-up", type=float, default=8.0, dest="spin_up",
                   help="periods before the measured window (default 8)")
    p.add_argument("--workers", type=int, default=None,
                   help="runs at once (default 1; with --executor slurm every run queued "
                        "at once)")
    p.add_argument("--max-cells", type=int, default=MAX_CELLS,
                   help=f"refuse a run of more cells (default {MAX_CELLS})")
    p.add_argument("--remeasure", action="store_true",
                   help="measure the finished runs again from their files")
    add_executor_options(p)
    p.set_defaults(func=_cmd_run)


def _cmd_run(args: argparse.Namespace) -> int:
    from pyanalysis.campaign.provenance import provenance
    from pyanalysis.experiments.study import analyse_study, mesh_series, run_study, study_plan
    from pyanalysis.reports.study import write_study

    executor = executor_from(args)
    if args.cancel:
        return cancel_folders([args.out / scene for scene in args.scenes], executor)
    meshes = mesh_series(args.coarsest, args.finest)
    compared = tuple(n for n in meshes if n <= args.finest_compared)
    plan = study_plan(tuple(args.scenes), meshes, args.middle, compared_meshes=compared)
    results, interrupted = run_study(args.out, plan, periods=args.periods,
                                     spin_up=args.spin_up, progress=sys.stderr.isatty(),
                                     workers=args.workers, executor=executor,
                                     max_cells=args.max_cells, remeasure=args.remeasure)
    if interrupted:
        print("study interrupted: run again to resume")
        return 130
    analysis = analyse_study(results)
    meta = provenance() | {"periods": args.periods, "spin_up": args.spin_up}
    for path in write_study(args.out, analysis, meta):
        print(path)
    failed = sum("failed" in r for r in results)
    print(f"{len(results)} runs, {failed} failed; Pareto front: "
          + "; ".join(f"{s}: {', '.join(a['pareto'])}" for s, a in analysis.items()))
    # As a sweep's: a failed run is not a finished study.
    return 1 if failed else 0
