"""``python -m pyanalysis scene ...``: run the paper's scenes and report on them.

``scene run NAME [--test | --preset P] [--np N]`` runs ``cases/NAME`` through
its Allrun, or with a preset's numerics in ``cases/NAME/P``;
``scene report --out DIR [--test | --preset P] [NAME ...]`` measures the finished runs and
writes, per scene, the probe figure and the mean-flow figure, and one
``summary.json`` for all (:mod:`pyanalysis.reports.scene`).  Provides
:func:`add_parser`, the hook through which :mod:`pyanalysis.cli` assembles
its command groups.
"""

from __future__ import annotations

import argparse
import logging
import sys

from pyanalysis.cli.options import folder
from pyanalysis.errors import Interrupted, ParameterError

__all__ = ["add_parser"]

logger = logging.getLogger(__name__)


def add_parser(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Register the ``scene`` command group and its subcommands."""
    from pyanalysis.experiments.scenes import SCENES
    from pyanalysis.foam.presets import PRESETS

    scene = subparsers.add_parser(
        "scene", help="the paper's Fig. 2 scenes: run them, report on them",
        description="Scenes of the paper's Fig. 2: bouncing (Gamma = 0.9) and "
                    "convection (Gamma = 1.2), in cases/.")
    sub = scene.add_subparsers(dest="scene_command", metavar="COMMAND", required=True)
    quick = argparse.ArgumentParser(add_help=False)
    quick.add_argument("--test", action="store_true",
                       help="the short -test run (16 x 16, 2 periods) in cases/NAME/test")
    quick.add_argument("--preset", choices=tuple(PRESETS),
                       help="the scene with a preset's numerics (mesh, Courant limits, "
                            "schemes), in cases/NAME/PRESET")

    p = sub.add_parser("run", parents=[quick], help="run a scene from scratch through its Allrun")
    p.add_argument("name", metavar="NAME", help="one of " + ", ".join(SCENES))
    p.add_argument("--np", type=int, default=1, dest="processes", help="MPI ranks (default 1)")
    p.set_defaults(func=_cmd_run)

    p = sub.add_parser("report", parents=[quick],
                       help="figures and summary.json of finished scene runs")
    p.add_argument("--out", type=folder, required=True, help="output directory")
    p.add_argument("names", metavar="NAME", nargs="*",
                   help="scenes to report (default: all, " + ", ".join(SCENES) + ")")
    p.set_defaults(func=_cmd_report)


def _cmd_run(args: argparse.Namespace) -> int:
    from pyanalysis.experiments.scenes import run_preset_scene, run_scene

    if args.test and args.preset:
        raise ParameterError("--preset", args.preset, "either --test or --preset, not both")
    try:
        if args.preset:
            run = run_preset_scene(args.name, args.preset, processes=args.processes)
        else:
            run = run_scene(args.name, test=args.test, processes=args.processes,
                            progress=sys.stderr.isatty())
    except Interrupted:
        # As a study's: the solver is stopped; a scene run starts afresh.
        print(f"scene {args.name} interrupted: its solver is stopped; run again to start it afresh")
        return Interrupted.exit_status
    print(run.run_dir)
    return 0


def _cmd_report(args: argparse.Namespace) -> int:
    from pyanalysis.experiments.scenes import SCENES
    from pyanalysis.reports.scene import write_report

    if args.test and args.preset:
        raise ParameterError("--preset", args.preset, "either --test or --preset, not both")
    summary = write_report(args.out, args.names or list(SCENES), test=args.test,
                           preset=args.preset)
    for name, s in summary.items():
        probe, flow = s["probe"], s["mean_flow"]
        print(f"{name}: Gamma = {s['Gamma']:g}, probe omega/omega_d = "
              f"{probe['omega_over_drive']:.4f}, amplitude {probe['amplitude']:.3g}; "
              f"A = {flow['A']:.3g}, {flow['rolls']} roll(s); Mach max "
              f"{s['mach']['max']:.2f}; rho max/min {s['density_ratio']['max']:.1f}; "
              f"mass drift {s['mass']['relative_drift']:.1e}")
    print(f"wrote {args.out}/summary.json and the figures")
    return 0
