"""``python -m pyanalysis theory pde | pde-onset | pde-map | pde-levels``: the PDE's own stability.

The x-uniform bouncing state of the full equations between slip (or
periodic) side walls and the Floquet exponents of its horizontal modes
(:mod:`pyanalysis.pde.stability`), the drive at which the largest
changes sign, and maps of it over the drive and one more parameter
(:mod:`pyanalysis.pde.maps`, figures by :mod:`pyanalysis.reports.pde`).
:func:`add_subcommands` registers them in the ``theory`` group.
"""

from __future__ import annotations

import argparse
import logging
import math
import sys
from pathlib import Path
from typing import Any

from pyanalysis.cli.options import folder
from pyanalysis.errors import (
    ParameterError,
    check_finite,
    check_in_range,
    check_integer,
    check_nonnegative,
    check_positive,
)
from pyanalysis.jsonout import dumps

__all__ = ["MAX_COUNT", "add_subcommands"]

logger = logging.getLogger(__name__)

#: Multipliers of a mode at most (``pde --count``): ARPACK's work grows with them.
MAX_COUNT = 20


def _values(name: str, text: str) -> list[float]:
    """``a,b,c`` or ``start:stop:step`` (stop included) as finite floats."""
    from pyanalysis.campaign.plan import parse_values

    values = parse_values(name, text)
    if not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values):
        raise ParameterError(name, text, "numbers: a,b,c or start:stop:step")
    return [check_finite(name, float(v)) for v in values]


def _modes(text: str) -> list[int]:
    """Distinct mode numbers, each an integer >= 1, at most :data:`~pyanalysis.pde.maps.MAX_MODES`."""
    from pyanalysis.pde.maps import MAX_MODES

    modes = [check_integer("modes", int(v) if v.is_integer() else v, 1)
             for v in _values("modes", text)]
    if len(set(modes)) != len(modes):
        raise ParameterError("modes", text, "distinct mode numbers")
    if len(modes) > MAX_MODES:
        raise ParameterError("modes", text, f"at most {MAX_MODES} modes",
                             "each is a Floquet problem of its own")
    return modes


def add_subcommands(sub: argparse._SubParsersAction[argparse.ArgumentParser],
                    as_json: argparse.ArgumentParser) -> None:
    """Register ``pde``, ``pde-onset``, ``pde-map`` and ``pde-levels`` under ``theory``."""
    from pyanalysis.pde.maps import MAX_POINTS
    from pyanalysis.pde.params import MAX_GRID

    bed = argparse.ArgumentParser(add_help=False)
    group = bed.add_argument_group("the bed and its box")
    group.add_argument("--L", type=float, default=10.0, help="box width (default 10)")
    group.add_argument("--H", type=float, default=10.0, help="box height (default 10)")
    group.add_argument("--R", type=float, default=10.0, help="Reynolds number (default 10)")
    group.add_argument("--T", type=float, default=10.0, help="granular temperature (default 10)")
    group.add_argument("--b", type=float, default=0.0, help="excluded volume (default 0)")
    group.add_argument("--chi", type=float, default=0.0, help="bulk viscosity ratio (default 0)")
    group.add_argument("--sides", choices=("slip", "cyclic"), default="slip",
                       help="side walls: k = m pi/L (slip) or 2 m pi/L (cyclic)")
    group.add_argument("--modes", default="1", metavar="LIST",
                       help="mode numbers m, a,b,c or start:stop:step (default 1)")
    group.add_argument("--fineness", type=float, default=1.0,
                       help="resolution over the one that resolves the shocks (default 1)")
    group.add_argument("--max-grid", type=int, default=MAX_GRID,
                       help=f"refuse a grid of more cells x steps a period (default {MAX_GRID})")

    p = sub.add_parser("pde", parents=[bed, as_json],
                       help="Floquet exponents of the full equations' x-uniform bouncing state")
    p.add_argument("--gamma", type=float, required=True, help="drive Gamma")
    p.add_argument("--m", type=int, default=None, help="one mode (overrides --modes)")
    p.add_argument("--k", type=float, default=None,
                   help="one wavenumber instead of modes (k = 0: the x-uniform perturbations)")
    p.add_argument("--nz", type=int, default=None, help="cells in z (with --steps)")
    p.add_argument("--steps", type=int, default=None, help="steps a period (with --nz)")
    p.add_argument("--count", type=int, default=3,
                   help=f"multipliers per mode (default 3, at most {MAX_COUNT})")
    p.set_defaults(func=_cmd_pde)

    p = sub.add_parser("pde-onset", parents=[bed, as_json],
                       help="Gamma where the largest PDE exponent changes sign, or (--doubling) "
                            "H where the x-uniform state doubles its period")
    p.add_argument("--range", default=None, dest="gamma_range",
                   help="LOW:HIGH of Gamma (default 1.0:3.2), of H with --doubling (default 10:20)")
    p.add_argument("--tol", type=float, default=None,
                   help="width of the final bracket (default 1e-3 in Gamma, 0.1 in H)")
    p.add_argument("--scan", type=int, default=None,
                   help="values of the first pass (default 5 drives, 3 heights)")
    p.add_argument("--doubling", action="store_true",
                   help="bisect H where a k = 0 multiplier crosses -1, at --gamma")
    p.add_argument("--gamma", type=float, default=None, help="the drive of --doubling")
    p.set_defaults(func=_cmd_onset)

    p = sub.add_parser("pde-map", parents=[bed],
                       help="the largest PDE exponent over Gamma and H, T, R, b or chi")
    p.add_argument("--axis", required=True, choices=("H", "T", "R", "b", "chi"))
    p.add_argument("--values", required=True, help="values of the axis: a,b,c or start:stop:step")
    p.add_argument("--gamma", required=True, help="drives: a,b,c or start:stop:step")
    p.add_argument("--workers", type=int, default=2, help="columns at once (default 2)")
    p.add_argument("--out", type=folder, default=Path("results/pde"), help="output folder")
    p.add_argument("--max-points", type=int, default=MAX_POINTS,
                   help=f"refuse a map of more points, values x drives (default {MAX_POINTS})")
    p.set_defaults(func=_cmd_map)

    p = sub.add_parser("pde-levels",
                       help="one column of a PDE map beside the paper's averaged and eq. 9 theories")
    p.add_argument("--map", required=True, type=Path, dest="map_file",
                   help="a map_<axis>.json written by pde-map")
    p.add_argument("--value", required=True, type=float, help="the column: the axis' value")
    p.add_argument("--modes", default="1,2", metavar="LIST", help="mode numbers (default 1,2)")
    p.add_argument("--out", type=folder, default=Path("results/pde"), help="output folder")
    p.set_defaults(func=_cmd_levels)


def _cmd_levels(args: argparse.Namespace) -> int:
    from pyanalysis.jsonout import output_folder
    from pyanalysis.pde.maps import LEVELS_FILE, read_map, write_levels
    from pyanalysis.reports.pde import plot_levels

    modes = _modes(args.modes)
    value = check_finite("value", args.value)
    out = output_folder(args.out, "out")
    rows = write_levels(out, read_map(args.map_file), value, modes).rows
    figure = plot_levels(rows, out / "levels.png")

    def cell(v: float | None) -> str:
        return "-" if v is None else f"{v:+.4f}"

    print("Gamma  " + "  ".join(f"m={m}: averaged   eq. 9      PDE    " for m in modes))
    for r in rows:
        print(f"{r.gamma:<6g} " + "  ".join(
            f"{cell(v.averaged):>9} {cell(v.eq9):>9} {cell(v.pde):>9}    "
            for v in r.modes.values()))
    print(f"wrote {out / LEVELS_FILE} and {figure}")
    return 0


def _bed(args: argparse.Namespace, gamma: float = 1.0) -> Any:
    from pyanalysis.pde.params import BedParameters

    check_positive("L", args.L)
    return BedParameters(gamma=gamma, H=args.H, R=args.R, T=args.T, b=args.b, chi=args.chi)


def _mode_dict(e: Any) -> dict[str, Any]:
    return {"m": e.m, "k": e.k, "exponent": e.exponent,
            "multipliers": [{"abs": abs(m.multiplier), "arg": math.atan2(m.multiplier.imag,
                                                                       m.multiplier.real),
                             "exponent": m.exponent, "kind": m.kind} for m in e.modes]}


def _cmd_pde(args: argparse.Namespace) -> int:
    from pyanalysis.pde.floquet import floquet_modes, linear_size
    from pyanalysis.pde.params import Grid, check_grid
    from pyanalysis.pde.stability import ModeExponent, pde_stability, settled_state, wavenumber

    # Everything checked before the base state, which takes seconds to minutes
    params = _bed(args, args.gamma)
    if (args.nz is None) != (args.steps is None):
        raise ParameterError("nz", args.nz, "--nz and --steps together, or neither")
    grid = check_grid(Grid(args.nz, args.steps), args.max_grid) if args.nz else \
        Grid.resolving(params, args.fineness, args.max_grid)
    count = check_integer("count", args.count, 1)
    # ARPACK needs count + 1 < its Krylov space < the unknowns
    most = min(MAX_COUNT, linear_size(grid.nz) - 4)
    check_in_range("count", count, 1, most, low_inclusive=True, high_inclusive=True,
                   reason=f"multipliers per mode on {grid.nz} cells")
    modes = [check_integer("m", args.m, 1)] if args.m is not None else _modes(args.modes)
    if args.k is not None:
        check_nonnegative("k", args.k)
    else:
        for m in modes:
            wavenumber(m, args.L, args.sides)
    base = settled_state(params, grid)
    if args.k is not None:
        result = floquet_modes(base, args.k, count=count)
        exponents = [ModeExponent(0, args.k, result.modes)]
    else:
        exponents = list(pde_stability(params, modes, args.L, args.sides, grid, count,
                                       base=base).exponents)
    report: dict[str, Any] = {"parameters": {"gamma": args.gamma, "L": args.L, "H": args.H, "R": args.R,
                             "T": args.T, "b": args.b, "chi": args.chi, "sides": args.sides},
              "grid": {"nz": grid.nz, "steps": grid.steps},
              "base_state": base.summary() | {"periods_marched": base.periods_marched},
              "modes": [_mode_dict(e) for e in exponents]}
    if args.json:
        print(dumps(report))
        return 0
    s = report["base_state"]
    doubled = ", its period doubled: two drive periods" if s["periods"] == 2 else ""
    print(f"x-uniform bouncing state at Gamma = {args.gamma:g} ({grid.nz} cells, "
          f"{grid.steps} steps a period, periodic to {s['periodicity']:.1e} after "
          f"{s['periods_marched']} periods{doubled})")
    print(f"  density max/min {s['density_ratio']:.4g}, Mach {s['mach']:.4g}, centre probe "
          f"amplitude {s['probe_amplitude']:.4g} (phase {s['probe_phase']:+.4f} rad)")
    for e in report["modes"]:
        lead = e["multipliers"][0]
        print(f"  m = {e['m']} (k = {e['k']:.5g}): exponent {e['exponent']:+.5f} "
              f"(|mu| = {lead['abs']:.6f}, {lead['kind']})"
              + "".join(f"; next {m['exponent']:+.5f} ({m['kind']})"
                        for m in e["multipliers"][1:]))
    return 0


def _cmd_onset(args: argparse.Namespace) -> int:
    from pyanalysis.campaign.plan import parse_range
    from pyanalysis.pde.stability import pde_onset

    if args.doubling:
        return _doubling(args)
    if args.gamma is not None:
        raise ParameterError("gamma", args.gamma, "--gamma only with --doubling",
                             "pde-onset searches the drive over --range")
    low, high = parse_range("range", args.gamma_range or "1.0:3.2")
    result = pde_onset(_bed(args), _modes(args.modes), low, high,
                       1e-3 if args.tol is None else args.tol,
                       5 if args.scan is None else args.scan, args.L,
                       args.sides, args.fineness,
                       progress=lambda g, e, m: logger.info("Gamma %.4g: %.5f (m = %d)", g, e, m),
                       max_grid=args.max_grid)
    if args.json:
        print(dumps({"found": result.found, "gamma_c": result.gamma_c,
                     "bracket": result.bracket, "message": result.message,
                     "samples": [{"gamma": g, "exponent": e, "m": m}
                                 for g, e, m in result.samples]}))
    else:
        print(result.message)
    return 0


def _doubling(args: argparse.Namespace) -> int:
    """``pde-onset --doubling``: H_pd at one drive."""
    from pyanalysis.campaign.plan import parse_range
    from pyanalysis.pde.doubling import pde_doubling

    if args.gamma is None:
        raise ParameterError("gamma", None, "a drive Gamma >= 0 with --doubling")
    low, high = parse_range("range", args.gamma_range or "10:20")
    result = pde_doubling(_bed(args, args.gamma), low, high,
                          0.1 if args.tol is None else args.tol,
                          3 if args.scan is None else args.scan, args.fineness,
                          progress=lambda s: logger.info("H %.4g: %s", s.H, s),
                          max_grid=args.max_grid)

    def number(mu: complex | None) -> list[float] | None:
        return None if mu is None else [mu.real, mu.imag]

    if args.json:
        print(dumps({"found": result.found, "H_pd": result.H_pd, "bracket": result.bracket,
                     "message": result.message,
                     "samples": [{"H": s.H, "grid": s.grid, "periods": s.periods,
                                  "leading": number(s.leading), "kind": s.kind,
                                  "margin": s.margin, "flip": number(s.flip)}
                                 for s in result.samples]}))
    else:
        print(result.message)
    return 0


def _cmd_map(args: argparse.Namespace) -> int:
    from pyanalysis.pde.maps import map_path, stability_map
    from pyanalysis.reports.pde import plot_map

    table = stability_map(args.out, args.axis, _values("values", args.values),
                          _values("gamma", args.gamma), _modes(args.modes), _bed(args), args.L,
                          args.sides, args.fineness, args.workers, max_points=args.max_points,
                          max_grid=args.max_grid)
    figure = plot_map(table, Path(args.out) / f"map_{args.axis}.png")
    for c in table.columns:
        where = (f"Gamma_c = {c.gamma_c:.3f}" if c.gamma_c is not None else
                 f"stable (largest {c.largest:+.4f}, m = {c.mode}, at Gamma = {c.at_gamma:g})")
        print(f"{args.axis} = {c.value:g}: {where}", file=sys.stdout)
    print(f"wrote {map_path(args.out, args.axis)} and {figure}")
    return 0
