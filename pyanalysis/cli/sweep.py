"""``python -m pyanalysis sweep | onset | report``: Gamma sweeps and what they show.

- ``sweep``: one case per point of a grid of caseParameters (Gamma, side
  walls, mesh, any ``--vary NAME=SPEC``), run ``--workers`` at a time,
  resumable, with a results table in ``--out``.
- ``onset``: the simulated onset Gamma_c by bracketing and bisection on the
  growth exponent of a seeded perturbation, to ``--tol``; its cases go to
  ``--out`` like a sweep's (so it resumes too), and ``onset.json`` holds the
  estimate and the character of the bifurcation.
- ``report RUNDIR``: ``report.md`` and figures for the sweeps and onset
  searches under RUNDIR, against the linear theory.

``sweep`` and ``onset`` run their cases on this machine or, with
``--executor slurm``, as one Slurm job per case (:mod:`pyanalysis.cli.options`);
``--cancel`` stops what a killed driver left going in ``--out``.

The rules (what each option sets, the limits) are :mod:`pyanalysis.campaign`'s;
this module translates arguments.  Provides :func:`add_parser`, the hook of
:mod:`pyanalysis.cli`.
"""

from __future__ import annotations

import argparse
import contextlib
import logging
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Any

from pyanalysis.cli.options import add_executor_options, cancel_folders, executor_from, folder
from pyanalysis.errors import ParameterError

if TYPE_CHECKING:
    from pyanalysis.analysis.seeding import Seed

__all__ = ["add_parser"]

logger = logging.getLogger(__name__)

def _common(parser: argparse.ArgumentParser) -> None:
    """Options shared by sweep and onset: what each case is."""
    from pyanalysis.analysis.seeding import SEED_FIELDS, SEED_SHAPES, Seed
    from pyanalysis.campaign.plan import MAX_CASES, MAX_CELLS, MAX_SAMPLES, MAX_WRITES
    from pyanalysis.campaign.sweep import DEFAULT_SIDES

    seed = Seed()

    parser.add_argument("--sides", default=None,
                        help="side walls, comma-separated: noSlip, slip, cyclic "
                             f"(default {DEFAULT_SIDES})")
    parser.add_argument("--mesh", default=None,
                        help="NXxNZ cells (default: the preset's, else the template's "
                             "64x64; sweep meshes with --vary nx=...)")
    parser.add_argument("--periods", type=float, default=None,
                        help="run length in drive periods (default: the template's 60)")
    parser.add_argument("--preset", default=None,
                        help="numerical preset of pyanalysis.foam.presets (fast | balanced | accurate)")
    parser.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                        help="set a caseParameters entry in every case (repeatable)")
    parser.add_argument("--seed-field", default=seed.field, choices=SEED_FIELDS,
                        help=f"field that carries the initial perturbation (default {seed.field})")
    parser.add_argument("--seed-amplitude", type=float, default=seed.amplitude,
                        help=f"perturbation size (relative for rho; default {seed.amplitude:g}, "
                             "which leaves two decades above the solver's asymmetry floor)")
    parser.add_argument("--seed-shape", default=seed.shape, choices=SEED_SHAPES,
                        help="antisymmetric: random, odd about x = L/2; mode: cos(m pi x/L) "
                             f"times the vertical shape (default {seed.shape})")
    parser.add_argument("--seed-m", type=int, default=seed.m,
                        help="horizontal mode of --seed-shape mode")
    parser.add_argument("--seed-q", type=float, default=seed.q,
                        help="vertical wavenumber of the seed (0: uniform rho, one roll in U)")
    parser.add_argument("--no-seed", action="store_true", help="start from the uniform state")
    parser.add_argument("--workers", type=int, default=None,
                        help="cases run at once: sweep's default 1, with --executor slurm "
                             "every case queued at once; for onset the Gamma per round "
                             "(k-section; default 1, bisection), a round queued at once "
                             "through Slurm")
    parser.add_argument("--np", type=int, default=1, dest="processes",
                        help="MPI ranks per case (default 1)")
    parser.add_argument("--max-cases", type=int, default=MAX_CASES,
                        help=f"refuse a plan of more cases (default {MAX_CASES})")
    parser.add_argument("--max-cells", type=int, default=MAX_CELLS,
                        help=f"refuse a case of more cells (default {MAX_CELLS})")
    parser.add_argument("--max-writes", type=int, default=MAX_WRITES,
                        help="refuse a case of more writes, periods/writeEvery "
                             f"(default {MAX_WRITES})")
    parser.add_argument("--max-samples", type=int, default=MAX_SAMPLES,
                        help="refuse a case of more steps at the longest step, periods x "
                             f"samplesPerPeriod (default {MAX_SAMPLES})")
    parser.add_argument("--out", type=folder, required=True, help="the sweep folder")
    add_executor_options(parser)


def add_parser(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Register the ``sweep``, ``onset`` and ``report`` commands."""
    from pyanalysis.campaign.onset import INITIAL_POINTS

    p = subparsers.add_parser("sweep", help="run a grid of cases (Gamma, side walls, mesh, ...)",
                              description="Make and run one case per point of the grid, "
                                          "resumably; results table in --out.")
    p.add_argument("--gamma", default=None, help="Gamma values, start:stop:step or a,b,c")
    p.add_argument("--vary", action="append", default=[], metavar="NAME=SPEC",
                   help="sweep any caseParameters entry too (repeatable)")
    p.add_argument("--remeasure", action="store_true",
                   help="measure the finished cases again from their files")
    _common(p)
    p.set_defaults(func=_cmd_sweep)

    p = subparsers.add_parser("onset", help="simulated onset Gamma_c by bisection on the "
                                            "growth exponent")
    p.add_argument("--range", default="0.8:1.6", dest="gamma_range",
                   help="Gamma range searched, LOW:HIGH (default 0.8:1.6)")
    p.add_argument("--tol", type=float, default=0.01, help="half-width of the answer (default 0.01)")
    p.add_argument("--remeasure", action="store_true",
                   help="measure the cases run before again from their files")
    p.add_argument("--initial", type=int, default=INITIAL_POINTS,
                   help=f"points of the bracketing grid, ends included (default {INITIAL_POINTS})")
    _common(p)
    p.set_defaults(func=_cmd_onset)

    p = subparsers.add_parser("report", help="report.md and figures for a sweep folder")
    p.add_argument("rundir", type=folder, metavar="RUNDIR",
                   help="a folder holding sweeps (results.json) and onset searches (onset.json)")
    p.add_argument("--animate", default=None, metavar="CASE",
                   help="case to animate over one period (default: the sweep's highest Gamma)")
    p.add_argument("--frames", type=int, default=16, help="frames of the animation (default 16)")
    p.add_argument("--pde-fineness", type=float, default=1.0, metavar="F",
                   help="grid of the PDE exponents over the resolving one (default 1; they are "
                        "kept in RUNDIR/pde_exponents.json for the next report)")
    p.add_argument("--workers", type=int, default=2,
                   help="processes for the PDE exponents (default 2)")
    p.set_defaults(func=_cmd_report)


def _seed(args: argparse.Namespace) -> Seed | None:
    """The :class:`pyanalysis.analysis.seeding.Seed` the options ask for, or None."""
    from pyanalysis.analysis.seeding import Seed

    if args.no_seed:
        return None
    return Seed(field=args.seed_field, amplitude=args.seed_amplitude, shape=args.seed_shape,
                m=args.seed_m, q=args.seed_q)


def _pairs(option: str, items: list[str], allowed: str) -> dict[str, str]:
    """``NAME=VALUE`` options by name; a name given twice is refused."""
    pairs: dict[str, str] = {}
    for item in items:
        name, sep, value = item.partition("=")
        name = name.strip()
        if not sep or not name:
            raise ParameterError(option, item, allowed)
        if name in pairs:
            raise ParameterError(option, item, "each name once", f"{name} is given twice")
        pairs[name] = value
    return pairs


def _settings(args: argparse.Namespace) -> dict[str, Any]:
    """caseParameters set in every case: the preset, --mesh, --periods and --set."""
    from pyanalysis.campaign.plan import case_settings, parse_mesh, parse_value

    explicit = {n: parse_value(v) for n, v in _pairs("--set", args.set, "NAME=VALUE").items()}
    return case_settings(preset=args.preset, periods=args.periods,
                         mesh=parse_mesh(args.mesh) if args.mesh else None, settings=explicit)


def _sides(args: argparse.Namespace, fixed: dict[str, Any]) -> list[Any]:
    """The side walls that --sides (or a --set sideWalls) asks for."""
    from pyanalysis.campaign.plan import parse_values
    from pyanalysis.campaign.sweep import DEFAULT_SIDES

    if args.sides is not None and "sideWalls" in fixed:
        raise ParameterError("--set sideWalls", fixed["sideWalls"], "either --sides or --set",
                             "both name the side walls")
    if args.sides is None:
        return [fixed.pop("sideWalls", DEFAULT_SIDES)]
    return parse_values("--sides", args.sides)


def _cmd_sweep(args: argparse.Namespace) -> int:
    from pyanalysis.campaign.onset import ONSET_FILE
    from pyanalysis.campaign.plan import parse_values
    from pyanalysis.campaign.sweep import run_sweep

    executor = executor_from(args)
    if args.cancel:
        return cancel_folders([args.out], executor)
    if any(Path(args.out).glob(f"*/{ONSET_FILE}")):
        raise ParameterError("--out", str(args.out), "a sweep folder",
                             "it holds onset searches; use another --out")
    fixed = _settings(args)
    varied: dict[str, list[Any]] = {}
    if args.gamma is not None:
        varied["Gamma"] = parse_values("Gamma", args.gamma, args.max_cases)
    for name, spec in _pairs("--vary", args.vary, "NAME=SPEC (start:stop:step or a,b,c)").items():
        if name in varied:
            raise ParameterError("--vary", name, "a name that --gamma does not sweep")
        varied[name] = parse_values(name, spec, args.max_cases)
    if "sideWalls" in varied:
        if args.sides is not None:
            raise ParameterError("--sides", args.sides, "either --sides or --vary sideWalls")
    else:
        varied["sideWalls"] = _sides(args, fixed)
    seed = _seed(args)
    summary = run_sweep(varied, args.out, fixed, seed, workers=args.workers,
                        processes=args.processes, executor=executor, progress=sys.stderr.isatty(),
                        description={"varied": varied, "fixed": fixed,
                                     "seed": seed.as_dict() if seed else None,
                                     "preset": args.preset},
                        remeasure=args.remeasure, max_cases=args.max_cases,
                        max_cells=args.max_cells, max_writes=args.max_writes,
                        max_samples=args.max_samples)
    for name in summary.failed:
        print(f"failed: {name}: {summary.rows[name].get('reason')}")
    print(f"sweep {summary.line}")
    if summary.interrupted:
        return 130
    return 1 if summary.failed else 0


def _cmd_onset(args: argparse.Namespace) -> int:
    from pyanalysis.campaign.lock import campaign_lock
    from pyanalysis.campaign.plan import parse_range
    from pyanalysis.campaign.results import RESULTS
    from pyanalysis.campaign.sweep import check_onset_search
    from pyanalysis.jsonout import output_folder

    executor = executor_from(args)
    fixed = _settings(args)
    sides = _sides(args, fixed)
    if args.cancel:
        return cancel_folders([Path(args.out) / str(side) for side in sides], executor)
    low, high = parse_range("--range", args.gamma_range)
    seed = _seed(args)
    # Every side's search is refused before the first one runs.
    check_onset_search(fixed, sides, seed)
    if (Path(args.out) / RESULTS).is_file():
        # Its searches go to --out/<side>: the sweep's table would not see them
        raise ParameterError("--out", str(args.out), "a folder of onset searches",
                             f"it holds a sweep ({RESULTS}); use another --out")
    workers = 1 if args.workers is None else args.workers
    # A sweep running in --out holds it: not made here, so that a refusal
    # of the search's plan leaves nothing behind
    held = (campaign_lock(output_folder(args.out, "--out")) if Path(args.out).is_dir()
            else contextlib.nullcontext())
    with held:
        return _onsets(args, fixed, sides, seed, low, high, workers, executor)


def _onsets(args: argparse.Namespace, fixed: dict[str, Any], sides: list[Any],
            seed: Seed | None, low: float, high: float, workers: int, executor: Any) -> int:
    """Each side's onset search in turn, in ``--out/<side>``; the exit status."""
    from pyanalysis.campaign.onset import run_onset_search

    status = 0
    for side in sides:
        result = run_onset_search(fixed | {"sideWalls": side}, seed, low, high, args.tol,
                                  Path(args.out) / str(side), workers=workers,
                                  processes=args.processes, initial=args.initial,
                                  progress=sys.stderr.isatty(), remeasure=args.remeasure,
                                  max_cases=args.max_cases, max_cells=args.max_cells,
                                  executor=executor, max_writes=args.max_writes,
                                  max_samples=args.max_samples)
        print(f"{side}: {result['message']}")
        if result["character"]:
            print(f"{side}: {result['character']}")
        if result["interrupted"]:
            return 130
        if not result["complete"]:
            status = 1
    return status


def _cmd_report(args: argparse.Namespace) -> int:
    from pyanalysis.experiments.sweep_report import gather
    from pyanalysis.reports.sweep import write_report

    # gather checks every option and the folder before the work
    report = gather(args.rundir, animate=args.animate, frames=args.frames,
                    pde_fineness=args.pde_fineness, workers=args.workers)
    path = write_report(report, args.rundir)
    print(f"wrote {path}")
    return 0
