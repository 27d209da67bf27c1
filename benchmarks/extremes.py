"""Stability at the extremes: run every hard case and tabulate how each ended.

Physics: the paper's convection scene (Gamma = 1.2, R = T = 10, L = H = 10,
no-slip walls, units g = omega = 1), with one parameter pushed to an extreme
per case (see :data:`pyanalysis.experiments.extremes.EXTREME_CASES`): the drive Gamma,
the Reynolds number R, the temperature T, the packing b rho0, a 4 x 4 mesh, a
Courant limit of 10 and a 500-period run.  Each must end bounded (rho > 0,
mass conserved to 1e-10, no secular growth) or as a named failure (the
solver's fatal message); an unbounded run or a hang is a defect.

Run:  .venv/bin/python benchmarks/extremes.py [--out runs/extremes] [--cpu-limit 300]

Writes ``extremes.md`` (the outcome table) and ``extremes.json`` into the
output folder; exits 1 if any case ended unbounded or hung.  One core; about
two minutes, most of it the 500-period run.
"""

from __future__ import annotations

import argparse
import math
import shutil
import sys
from pathlib import Path

from pyanalysis import jsonout
from pyanalysis.campaign.provenance import provenance
from pyanalysis.experiments.extremes import EXTREME_CASES, run_extremes


def _fmt(x: float | None, spec: str) -> str:
    return "-" if x is None or not math.isfinite(x) else format(x, spec)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("runs/extremes"))
    parser.add_argument("--cpu-limit", type=float, default=300.0, help="CPU seconds per case")
    args = parser.parse_args()
    cases = args.out / "cases"
    if cases.exists():
        shutil.rmtree(cases)
    rows = run_extremes(list(EXTREME_CASES), cases, cpu_limit=args.cpu_limit,
                        progress=sys.stderr.isatty())
    meta = provenance()
    lines = ["| case | changed from the convection scene | outcome | periods run | wall s | "
             "rho min | rho max | max abs U | mass deviation | growth | detail |",
             "|" + "---|" * 11]
    for name, o in rows.items():
        m = o.measures
        changed = ", ".join(f"{k} = {v:g}" if isinstance(v, float | int) else f"{k} = {v}"
                            for k, v in EXTREME_CASES[name].items())
        lines.append(f"| {name} | {changed} | **{o.kind}** | {_fmt(o.periods, '.2f')} | "
                     f"{o.wall_s:.1f} | {_fmt(m.get('rho_min'), '.3g')} | "
                     f"{_fmt(m.get('rho_max'), '.3g')} | {_fmt(m.get('U_max'), '.3g')} | "
                     f"{_fmt(m.get('mass_deviation'), '.1e')} | {_fmt(m.get('growth'), '.2f')} | "
                     f"{o.detail[:160]} |")
    header = (f"# Stability at the extremes\n\n{meta['date']}, {meta['machine']}, commit "
              f"{meta['commit']}; at most {args.cpu_limit:g} CPU s per case.\n\n")
    jsonout.write_text(args.out / "extremes.md", header + "\n".join(lines) + "\n")
    jsonout.write(args.out / "extremes.json",
                  {"meta": meta, "cases": {n: {"kind": o.kind, "detail": o.detail,
                                               "periods": o.periods, "wall_s": o.wall_s,
                                               **o.measures} for n, o in rows.items()}})
    print(header + "\n".join(lines))
    return int(any(o.kind in ("unbounded", "hang") for o in rows.values()))


if __name__ == "__main__":
    raise SystemExit(main())
