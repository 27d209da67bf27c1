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

Provides :func:`add_parser`, the hook of :mod:`pyanalysis.cli`.
"""

from __future__ import annotations

import argparse
import logging
import sys
from pathlib import Path
from typing import Any

from pyanalysis.errors import ParameterError, check_positive

__all__ = ["add_parser", "case_settings", "seed_from_args", "run_onset"]

logger = logging.getLogger(__name__)

def _common(parser: argparse.ArgumentParser) -> None:
    """Options shared by sweep and onset: what each case is."""
    from pyanalysis.seeding import SEED_FIELDS, SEED_SHAPES

    parser.add_argument("--sides", default="noSlip",
                        help="side walls, comma-separated: noSlip, slip, cyclic (default noSlip)")
    parser.add_argument("--mesh", default=None,
                        help="NXxNZ cells (default: the preset's, else the template's "
                             "64x64; sweep meshes with --vary nx=...)")
    parser.add_argument("--periods", type=float, default=None,
                        help="run length in drive periods (default: the template's 60)")
    parser.add_argument("--preset", default=None,
                        help="numerical preset of pyanalysis.presets (fast | balanced | accurate)")
    parser.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                        help="set a caseParameters entry in every case (repeatable)")
    parser.add_argument("--seed-field", default="rho", choices=SEED_FIELDS,
                        help="field that carries the initial perturbation (default rho)")
    parser.add_argument("--seed-amplitude", type=float, default=1e-2,
                        help="perturbation size (relative for rho; default 1e-2, which "
                             "leaves two decades above the solver's asymmetry floor)")
    parser.add_argument("--seed-shape", default="antisymmetric", choices=SEED_SHAPES,
                        help="antisymmetric: random, odd about x = L/2 (default); "
                             "mode: cos(m pi x/L) times the vertical shape")
    parser.add_argument("--seed-m", type=int, default=1, help="horizontal mode of --seed-shape mode")
    parser.add_argument("--seed-q", type=float, default=0.0,
                        help="vertical wavenumber of the seed (0: uniform rho, one roll in U)")
    parser.add_argument("--no-seed", action="store_true", help="start from the uniform state")
    parser.add_argument("--workers", type=int, default=1, help="cases run at once (default 1)")
    parser.add_argument("--np", type=int, default=1, dest="processes",
                        help="MPI ranks per case (default 1)")
    parser.add_argument("--out", type=Path, required=True, help="the sweep folder")


def add_parser(subparsers: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Register the ``sweep``, ``onset`` and ``report`` commands."""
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
    p.add_argument("--initial", type=int, default=5,
                   help="points of the bracketing grid, ends included (default 5)")
    _common(p)
    p.set_defaults(func=_cmd_onset)

    p = subparsers.add_parser("report", help="report.md and figures for a sweep folder")
    p.add_argument("rundir", type=Path, metavar="RUNDIR",
                   help="a folder holding sweeps (results.json) and onset searches (onset.json)")
    p.add_argument("--animate", default=None, metavar="CASE",
                   help="case to animate over one period (default: the sweep's highest Gamma)")
    p.add_argument("--frames", type=int, default=16, help="frames of the animation (default 16)")
    p.set_defaults(func=_cmd_report)


def seed_from_args(args: argparse.Namespace) -> Any:
    """The :class:`pyanalysis.seeding.Seed` the options ask for, or None."""
    from pyanalysis.seeding import Seed

    if args.no_seed:
        return None
    return Seed(field=args.seed_field, amplitude=args.seed_amplitude, shape=args.seed_shape,
                m=args.seed_m, q=args.seed_q)


def case_settings(args: argparse.Namespace) -> dict[str, Any]:
    """caseParameters set in every case: the preset, then --mesh/--periods, then --set.

    The spin-up and write interval follow the run length unless set: about a
    third of the run before the period average, and about eight write windows
    for the history of A.
    """
    from pyanalysis.foam import read_parameters
    from pyanalysis.foam.environment import TEMPLATE_DIR
    from pyanalysis.sweep import parse_value

    settings: dict[str, Any] = {}
    explicit: dict[str, Any] = {}
    for item in args.set:
        name, sep, value = item.partition("=")
        if not sep or not name:
            raise ParameterError("--set", item, "NAME=VALUE")
        explicit[name.strip()] = parse_value(value)
    if args.preset:
        from pyanalysis.presets import preset_parameters

        template = read_parameters(TEMPLATE_DIR)
        L = float(explicit.get("L", template["L"]))
        H = float(explicit.get("H", template["H"]))
        settings |= preset_parameters(args.preset, L=L, H=H)
    if args.periods is not None:
        periods = check_positive("periods", args.periods)
        settings["periods"] = int(periods) if periods == int(periods) else periods
        write_every = max(1, round(periods / 8))
        settings["writeEvery"] = write_every
        settings["averageFrom"] = write_every * max(1, round(periods / (3 * write_every)))
    settings |= explicit
    return settings


def _varied(args: argparse.Namespace, gammas: list[Any] | None) -> dict[str, list[Any]]:
    from pyanalysis.sweep import parse_values

    varied: dict[str, list[Any]] = {}
    if gammas is not None:
        varied["Gamma"] = gammas
    for item in getattr(args, "vary", []):
        name, sep, spec = item.partition("=")
        if not sep or not name:
            raise ParameterError("--vary", item, "NAME=SPEC (start:stop:step or a,b,c)")
        varied[name.strip()] = parse_values(name.strip(), spec)
    sides = [s for s in args.sides.split(",") if s]
    if len(sides) > 1 or "sideWalls" not in varied:
        varied["sideWalls"] = sides
    return varied


def _mesh_settings(args: argparse.Namespace) -> dict[str, Any]:
    from pyanalysis.sweep import parse_mesh

    if not args.mesh:
        return {}
    nx, nz = parse_mesh(args.mesh)
    return {"nx": nx, "nz": nz}


def _check_seed_sides(seed: Any, sides: list[str]) -> None:
    if seed is not None and seed.shape == "mode" and seed.m % 2 and "cyclic" in sides:
        raise ParameterError("--seed-m", seed.m, "an even mode with cyclic sides",
                             "cos(m pi x/L) fits a periodic box only for even m")


def _exit_status(summary: Any) -> int:
    print(summary.line)
    if summary.interrupted:
        return 130
    return 1 if summary.failed else 0


def _cmd_sweep(args: argparse.Namespace) -> int:
    from pyanalysis.foam import FoamNotBuilt
    from pyanalysis.sweep import parse_values, plan_cases, run_sweep

    gammas = parse_values("Gamma", args.gamma) if args.gamma else None
    varied = _varied(args, gammas)
    fixed = case_settings(args) | _mesh_settings(args)
    fixed = {k: v for k, v in fixed.items() if k not in varied}
    seed = seed_from_args(args)
    _check_seed_sides(seed, [str(s) for s in varied.get("sideWalls", [])])
    specs = plan_cases(varied, fixed, seed)
    try:
        summary = run_sweep(specs, args.out, workers=args.workers, processes=args.processes,
                            progress=sys.stderr.isatty(),
                            description={"varied": varied, "fixed": fixed,
                                         "seed": seed.as_dict() if seed else None,
                                         "preset": args.preset},
                            remeasure=args.remeasure)
    except FoamNotBuilt as exc:
        print(f"pyanalysis: {exc}", file=sys.stderr)
        return 1
    for name in summary.failed:
        print(f"failed: {name}: {summary.rows[name].get('reason')}")
    return _exit_status(summary)


def run_onset(args: argparse.Namespace, side: str) -> dict[str, Any]:
    """The onset search that the options ask for, for one side-wall choice."""
    from pyanalysis.sweep import run_onset_search

    try:
        low, high = (float(v) for v in args.gamma_range.split(":"))
    except ValueError:
        raise ParameterError("--range", args.gamma_range, "LOW:HIGH, two numbers") from None
    fixed = case_settings(args) | _mesh_settings(args) | {"sideWalls": side}
    seed = seed_from_args(args)
    if seed is None:
        raise ParameterError("--no-seed", True, "a seeded run",
                             "the onset is found from the growth of a seeded perturbation")
    _check_seed_sides(seed, [side])
    return run_onset_search(fixed, seed, low, high, args.tol, Path(args.out) / side,
                            workers=args.workers, processes=args.processes,
                            initial=args.initial, progress=sys.stderr.isatty(),
                            remeasure=args.remeasure)


def _cmd_onset(args: argparse.Namespace) -> int:
    from pyanalysis.foam import FoamNotBuilt

    status = 0
    for side in [s for s in args.sides.split(",") if s]:
        try:
            result = run_onset(args, side)
        except FoamNotBuilt as exc:
            print(f"pyanalysis: {exc}", file=sys.stderr)
            return 1
        print(f"{side}: {result['message']}")
        if result["character"]:
            print(f"{side}: {result['character']}")
        if result["interrupted"]:
            return 130
        if not result["found"] and "failed" in result["message"]:
            status = 1
    return status


def _cmd_report(args: argparse.Namespace) -> int:
    from pyanalysis.sweep_report import write_report

    if not args.rundir.is_dir():
        raise ParameterError("RUNDIR", str(args.rundir), "an existing sweep folder")
    path = write_report(args.rundir, animate=args.animate, frames=args.frames)
    print(f"wrote {path}")
    return 0
