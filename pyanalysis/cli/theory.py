"""``python -m pyanalysis theory ...``: the command-line face of the linear theory.

The paper's amplitude equation here; the full equations' own stability
(``pde``, ``pde-onset``, ``pde-map``) in :mod:`pyanalysis.cli.theory_pde`.

The computations it calls are pure (:mod:`pyanalysis.theory`), the figures
are :mod:`pyanalysis.reports.theory`'s.  A result that is not finite (an
overflow at extreme parameters) is refused as bad input, never printed.  It
provides :func:`add_parser`, the hook through which :mod:`pyanalysis.cli`
assembles its command groups.
"""

from __future__ import annotations

import argparse
import functools
import logging
import sys
from collections.abc import Callable
from typing import Any

import numpy as np

from pyanalysis.cli import theory_pde
from pyanalysis.cli.options import folder, png_file
from pyanalysis.errors import ParameterError, check_integer, check_nonnegative
from pyanalysis.jsonout import dumps, output_folder
from pyanalysis.jsonout import write as write_json
from pyanalysis.theory.bounce import bounce
from pyanalysis.theory.onset import MAX_M, METHODS, Method, OnsetResult, onset, onset_over_modes
from pyanalysis.theory.stability import ModelParameters, sigma_eff

__all__ = ["MAX_Q", "add_parser"]

logger = logging.getLogger(__name__)

#: Rows of ``theory sigma`` at most (2e9 asked for 14.9 GiB).
MAX_Q = 100_000


def add_parser(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Register the ``theory`` command group and its subcommands."""
    theory = subparsers.add_parser(
        "theory", help="linear theory of the paper: bouncing ball, sigma_eff, onset, Floquet",
        description="Linear stability of the bouncing state (Hayakawa, Yue & Hong 1995), "
                    "in units g = omega = 1.")
    sub = theory.add_subparsers(dest="theory_command", metavar="COMMAND", required=True)

    model = argparse.ArgumentParser(add_help=False)
    group = model.add_argument_group("model parameters")
    group.add_argument("--L", type=float, default=10.0, help="box width (default 10)")
    group.add_argument("--R", type=float, default=10.0, help="Reynolds number (default 10)")
    group.add_argument("--T", type=float, default=10.0, help="granular temperature (default 10)")
    group.add_argument("--chi", type=float, default=0.0, help="bulk viscosity ratio (default 0)")
    group.add_argument("--m", type=int, default=1, help="horizontal mode number (default 1)")
    as_json = argparse.ArgumentParser(add_help=False)
    as_json.add_argument("--json", action="store_true", help="print machine-readable JSON")

    p = sub.add_parser("bounce", parents=[as_json], help="launch, landing and flight time")
    p.add_argument("--gamma", type=float, required=True, help="drive Gamma = A omega^2 / g")
    p.set_defaults(func=_cmd_bounce)

    p = sub.add_parser("onset", parents=[model, as_json], help="critical Gamma_c and q_c")
    p.add_argument("--M", type=int, default=None,
                   help=f"take the lowest onset over modes m = 1..M (overrides --m; M <= {MAX_M})")
    p.add_argument("--method", choices=METHODS, default="averaged",
                   help="averaged: eq. 11 (paper); rate: mean Re sigma_+; floquet: exact ODE")
    p.add_argument("--xtol", type=float, default=1e-10, help="tolerance on Gamma_c")
    p.set_defaults(func=_checked(_cmd_onset))

    p = sub.add_parser("sigma", parents=[model, as_json], help="table of q and sigma_eff(q)")
    p.add_argument("--gamma", type=float, required=True, help="drive Gamma")
    p.add_argument("--q-min", type=float, default=0.0, help="smallest q (default 0)")
    p.add_argument("--q-max", type=float, default=1.0, help="largest q (default 1)")
    p.add_argument("--n", type=int, default=21,
                   help=f"number of q values (default 21, at most {MAX_Q})")
    p.set_defaults(func=_checked(_cmd_sigma))

    p = sub.add_parser("fig1", parents=[model], help="sigma_eff(q) at 1.05, Gamma_c, 1.2 (Fig. 1)")
    p.add_argument("-o", "--output", type=png_file, required=True, help="output PNG")
    p.set_defaults(func=_checked(_cmd_fig1))

    p = sub.add_parser("map", parents=[model], help="Gamma_c against L, R and T")
    p.add_argument("-o", "--output", type=png_file, required=True, help="output PNG")
    p.add_argument("--methods", default="averaged,floquet",
                   help="comma-separated onset criteria (default averaged,floquet)")
    p.set_defaults(func=_checked(_cmd_map))

    p = sub.add_parser("all", parents=[model], help="fig1.png, stability_map.png, theory.json")
    p.add_argument("--out", type=folder, required=True, help="output directory")
    p.add_argument("--methods", default="averaged,floquet",
                   help="criteria of the stability map (default averaged,floquet)")
    p.set_defaults(func=_checked(_cmd_all))

    theory_pde.add_subcommands(sub, as_json)


def _checked(command: Callable[[argparse.Namespace], int]) -> Callable[[argparse.Namespace], int]:
    """``command`` without numpy's overflow warnings: what it prints is checked instead."""
    @functools.wraps(command)
    def run(args: argparse.Namespace) -> int:
        with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
            return command(args)
    return run


def _params(args: argparse.Namespace) -> ModelParameters:
    return ModelParameters(R=args.R, T=args.T, L=args.L, chi=args.chi, m=args.m)


def _methods(text: str) -> tuple[Method, ...]:
    names = tuple(x.strip() for x in text.split(",") if x.strip())
    if not names:
        # "," drew an empty map
        raise ParameterError("methods", text, "one or more of " + ",".join(METHODS))
    for name in names:
        if name not in METHODS:
            raise ParameterError("methods", text, "comma-separated subset of " + ",".join(METHODS))
    return tuple(METHODS[METHODS.index(name)] for name in names)


def _cmd_bounce(args: argparse.Namespace) -> int:
    b = bounce(args.gamma)
    out = {"gamma": b.gamma, "t0": b.t0, "t1": b.t1, "tau0": b.tau0,
           "landing_velocity": b.landing_velocity}
    if args.json:
        print(dumps(out))
    else:
        for key, value in out.items():
            print(f"{key:17s} {value:.12g}")
    return 0


def _onset_dict(r: OnsetResult) -> dict[str, Any]:
    return {"method": r.method, "m": r.params.m, "found": r.found, "kind": r.kind,
            "gamma_c": r.gamma_c, "q_c": r.q_c, "message": r.message}


def _cmd_onset(args: argparse.Namespace) -> int:
    params = _params(args)
    modes: list[OnsetResult] = []
    if args.M is None:
        best = onset(params, args.method, xtol=args.xtol)
    else:
        best, modes = onset_over_modes(params, check_integer("M", args.M, 1), args.method,
                                       xtol=args.xtol)
    out = {"parameters": {"L": params.L, "R": params.R, "T": params.T, "chi": params.chi},
           **_onset_dict(best)}
    if modes:
        out["modes"] = [_onset_dict(r) for r in modes]
    if args.json:
        print(dumps(out))
    else:
        for r in modes:
            print(r.message)
        print(("lowest: " if modes else "") + best.message)
    return 0


def _cmd_sigma(args: argparse.Namespace) -> int:
    params = _params(args)
    n = check_integer("n", args.n, 1)
    if n > MAX_Q:
        raise ParameterError("n", n, f"1 <= n <= {MAX_Q}", "a table to print, not to fill the memory")
    q_min = float(check_nonnegative("q-min", args.q_min))
    q_max = float(check_nonnegative("q-max", args.q_max))
    if q_max < q_min:
        raise ParameterError("q-max", q_max, f"q-max >= q-min = {q_min:g}")
    q = np.linspace(q_min, q_max, n)
    s = sigma_eff(q, args.gamma, params)
    if not np.all(np.isfinite(s)):
        raise ParameterError("q-max", q_max, "a range of q where sigma_eff is finite",
                             f"it overflows at q = {q[~np.isfinite(s)][0]:.3g}")
    if args.json:
        print(dumps({"gamma": args.gamma, "q": q.tolist(), "sigma_eff": s.tolist()}))
    else:
        print(f"{'q':>12s} {'sigma_eff':>16s}")
        for qi, si in zip(q, s):
            print(f"{qi:12.6f} {si:16.8e}")
    return 0


def _cmd_fig1(args: argparse.Namespace) -> int:
    from pyanalysis.reports.theory import plot_fig1

    params = _params(args)
    output_folder(args.output.parent, "-o")
    print(plot_fig1(args.output, params))
    return 0


def _cmd_map(args: argparse.Namespace) -> int:
    from pyanalysis.reports.theory import plot_stability_map

    params, methods = _params(args), _methods(args.methods)
    output_folder(args.output.parent, "-o")
    print(plot_stability_map(args.output, params, methods, progress=sys.stderr.isatty()))
    return 0


def _cmd_all(args: argparse.Namespace) -> int:
    from pyanalysis.reports.theory import plot_fig1, plot_stability_map
    from pyanalysis.theory.report import reference_report

    params = _params(args)
    methods = _methods(args.methods)
    out = output_folder(args.out, "--out")
    report = reference_report(params)
    write_json(out / "theory.json", report)
    plot_fig1(out / "fig1.png", params)
    plot_stability_map(out / "stability_map.png", params, methods, progress=sys.stderr.isatty())
    onsets = report["onset"]
    print(f"gamma_c = {onsets['averaged']['gamma_c']:.6f} (averaged, paper 1.12), "
          f"{onsets['floquet']['gamma_c']:.6f} (Floquet); wrote {out}/theory.json, "
          "fig1.png, stability_map.png")
    return 0
