"""The PDE's m = 1 exponent at weak dissipation, with the space and the step refined alone.

Physics: the x-uniform bouncing state of the full equations between slip side
walls (pyanalysis.pde), H = L = T = 10, b = chi = 0, units g = omega = 1, and
the Floquet exponents of its modes m = 1 ... on grids given as cells x steps a
period.  At R = 160 the resolving grid (pyanalysis.pde.params.Grid.resolving)
is 12656 x 12576; the default series goes to 12672 cells at 3152 steps and to
6336 steps at 1584 cells, each direction refined alone, so that an observed
order can be read from three grids that differ in one of them; at R = 320
(resolving grid 25312 x 25152) it goes to 12672 cells at 6304 steps.

Run:  .venv/bin/python benchmarks/weak_dissipation.py [--out runs/weak]
          [--point R,GAMMA,NZ,STEPS[,MODES]] ... [--factor-gb 6]

Each point is written to ``--out`` as ``R<R>_g<GAMMA>_<NZ>x<STEPS>.json`` (the
base state's summary, its periods and seconds, each mode's leading multipliers,
matvecs and seconds, the peak memory) and its state at t = 0 as ``.state.npy``;
a point already there is read, not rerun, and a point starts from the state of
the finest point of its R and drive already there that is no finer in cells
or steps (interpolated in z where the cells differ), which changes the periods marched,
not the state.  Then ``weak.md`` tabulates every point and, for each three
grids that differ in one direction only, the observed order and, where it
is within 0.25 of the scheme's 2, the Richardson estimate of that
direction's limit; ``weak.png`` plots m = 1 against the cells.

The default series takes about 2 hours on one core of the 2-core machine
(docs/pde.md, "Weak dissipation", gives each point's time).
"""

from __future__ import annotations

import argparse
import json
import math
import resource
import time
from pathlib import Path
from typing import Any

import numpy as np

from pyanalysis.analysis.convergence import richardson
from pyanalysis.pde.base import regrid
from pyanalysis.pde.floquet import floquet_modes
from pyanalysis.pde.params import BedParameters, Grid
from pyanalysis.pde.stability import settled_state, wavenumber

#: R, Gamma, cells, steps a period, modes
DEFAULT_POINTS = [
    (160.0, 1.2, 1584, 1584, (1,)), (160.0, 1.2, 1584, 3168, (1,)), (160.0, 1.2, 1584, 6336, (1,)),
    (160.0, 1.2, 3168, 3152, (1, 2, 3, 4)), (160.0, 1.2, 3168, 6304, (1,)),
    (160.0, 1.2, 6336, 3152, (1,)), (160.0, 1.2, 6336, 6304, (1,)),
    (160.0, 1.2, 12672, 3152, (1,)),
    (160.0, 1.6, 3168, 3152, (1, 2)), (160.0, 1.6, 6336, 3152, (1,)),
    (160.0, 2.0, 3168, 6304, (1, 2)),
    (320.0, 1.2, 3168, 3152, (1, 2)), (320.0, 1.2, 3168, 6304, (1,)),
    (320.0, 1.2, 6336, 3152, (1,)), (320.0, 1.2, 6336, 6304, (1,)),
    (320.0, 1.2, 12672, 6304, (1,)), (320.0, 1.6, 6336, 6304, (1,)),
]


#: The scheme's order in space and in time (central differences, TR-BDF2)
SCHEME_ORDER = 2.0
#: How far from it an observed order may be for its Richardson limit to be given
ASYMPTOTIC = 0.25


def point_name(R: float, gamma: float, nz: int, steps: int) -> str:
    return f"R{R:g}_g{gamma:g}_{nz}x{steps}"


def _start(out: Path, R: float, gamma: float, nz: int, steps: int) -> np.ndarray | None:
    """The state of the finest point of this R and drive already in ``out`` that is
    no finer than (``nz``, ``steps``) in either, on ``nz`` cells; None for none."""
    grids = [(r["nz"], r["steps"]) for r in map(json.loads, (p.read_text() for p in
             out.glob(f"R{R:g}_g{gamma:g}_*.json")))]
    coarser = [g for g in grids if g[0] <= nz and g[1] <= steps]
    if not coarser:
        return None
    cells, its_steps = max(coarser)
    y = np.load(out / f"{point_name(R, gamma, cells, its_steps)}.state.npy")
    return y if cells == nz else regrid(y, nz)


def run_point(out: Path, R: float, gamma: float, nz: int, steps: int, modes: tuple[int, ...],
              factor_memory: float) -> dict[str, Any]:
    """One point, run and written, or read if it is there."""
    path = out / f"{point_name(R, gamma, nz, steps)}.json"
    if path.exists():
        record: dict[str, Any] = json.loads(path.read_text())
        if [m["m"] for m in record["modes"]] == list(modes):
            return record
    params, grid = BedParameters(gamma=gamma, R=R), Grid(nz, steps)
    started = time.perf_counter()
    base = settled_state(params, grid, start=_start(out, R, gamma, nz, steps))
    record = {"R": R, "gamma": gamma, "nz": nz, "steps": steps,
              "state_s": time.perf_counter() - started, "periods": base.periods_marched,
              "summary": base.summary(), "modes": []}
    np.save(out / f"{point_name(R, gamma, nz, steps)}.state.npy", base.states[0])
    for m in modes:
        started = time.perf_counter()
        result = floquet_modes(base, wavenumber(m, 10.0), count=2, factor_memory=factor_memory)
        record["modes"].append({
            "m": m, "s": time.perf_counter() - started, "matvecs": result.matvecs,
            "multipliers": [[mode.multiplier.real, mode.multiplier.imag] for mode in result.modes],
            "exponents": [mode.exponent for mode in result.modes],
            "kinds": [mode.kind for mode in result.modes]})
    record["maxrss_GB"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1e6
    path.write_text(json.dumps(record, indent=1))
    return record


def _m1(record: dict[str, Any]) -> float:
    return float(next(m for m in record["modes"] if m["m"] == 1)["exponents"][0])


def _near(records: list[dict[str, Any]], R: float, gamma: float, nz: int,
          steps: int) -> dict[str, Any] | None:
    """The point of this R, drive and cells whose steps are within 1% of ``steps``
    (a grid's steps are rounded to 16 from its cells: 3152 beside 3168)."""
    return next((r for r in records if (r["R"], r["gamma"], r["nz"]) == (R, gamma, nz)
                 and abs(r["steps"] - steps) <= 0.01 * steps), None)


def refinements(records: list[dict[str, Any]]) -> list[str]:
    """Each three points of one R and drive that double one direction, the other
    fixed (to 1%): the observed order and, where it is within ASYMPTOTIC of the
    scheme's, the Richardson limit of that direction."""
    lines = []
    for r in sorted(records, key=lambda r: (r["R"], r["gamma"], r["nz"], r["steps"])):
        for name in ("cells", "steps"):
            grids = [(r["nz"] * 2**j, r["steps"]) if name == "cells" else
                     (r["nz"], r["steps"] * 2**j) for j in range(3)]
            found = [_near(records, r["R"], r["gamma"], *g) for g in grids]
            if any(f is None for f in found):
                continue
            values = [_m1(f) for f in found if f is not None]
            label = " → ".join(f"{f['nz']}×{f['steps']}" for f in found if f is not None)
            d1, d2 = values[1] - values[0], values[2] - values[1]
            # A limit only from a sequence near the scheme's order: the others
            # are not yet asymptotic, and extrapolating them is not a result
            fit = richardson(*values, order_range=(SCHEME_ORDER - ASYMPTOTIC,
                                                   SCHEME_ORDER + ASYMPTOTIC))
            if not fit.monotone:
                lines.append(f"| {r['R']:g} | {r['gamma']:g} | {name} | {label} | "
                             f"increments {d1:+.6f}, {d2:+.6f}: not monotone | |")
                continue
            limit = f"{fit.value:+.6f}" if fit.plausible else "none: not asymptotic"
            lines.append(f"| {r['R']:g} | {r['gamma']:g} | {name} | {label} | increments "
                         f"{d1:+.6f}, {d2:+.6f}: order {fit.order:.2f} | {limit} |")
    return lines


def _octave(steps: int) -> int:
    """The power of two nearest ``steps``: 3152 and 3168 steps plot on one line."""
    return round(math.log2(steps))


def write_report(out: Path, records: list[dict[str, Any]]) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = ["| R | Γ | cells × steps | m = 1 | other modes | state s (periods) | "
            "modes s | peak GB |", "| --- | --- | --- | --- | --- | --- | --- | --- |"]
    for r in sorted(records, key=lambda r: (r["R"], r["gamma"], r["nz"], r["steps"])):
        others = ", ".join(f"m = {m['m']}: {m['exponents'][0]:+.6f}" for m in r["modes"][1:])
        rows.append(f"| {r['R']:g} | {r['gamma']:g} | {r['nz']} × {r['steps']} | {_m1(r):+.6f} | "
                    f"{others} | {r['state_s']:.0f} ({r['periods']}) | "
                    f"{sum(m['s'] for m in r['modes']):.0f} | {r['maxrss_GB']:.1f} |")
    orders = ["| R | Γ | refined | grids | increments, observed order | its limit |",
              "| --- | --- | --- | --- | --- | --- |", *refinements(records)]
    (out / "weak.md").write_text("\n".join(rows) + "\n\n" + "\n".join(orders) + "\n")

    figure, axes = plt.subplots(figsize=(6.4, 4.2))
    for key in sorted({(r["R"], r["gamma"], _octave(r["steps"])) for r in records}):
        R, gamma, _ = key
        group = [r for r in records if (r["R"], r["gamma"], _octave(r["steps"])) == key]
        line = sorted((r["nz"], _m1(r)) for r in group)
        axes.plot(*zip(*line), "o-", label=f"R = {R:g}, Γ = {gamma:g}, "
                  f"{'/'.join(str(s) for s in sorted({r['steps'] for r in group}))} steps")
    axes.axhline(0.0, color="k", lw=0.8)
    axes.set_xscale("log", base=2)
    axes.set_xlabel("cells in z")
    axes.set_ylabel("m = 1 exponent")
    axes.legend(fontsize=7)
    figure.tight_layout()
    figure.savefig(out / "weak.png", dpi=120)


def _point(text: str) -> tuple[float, float, int, int, tuple[int, ...]]:
    parts = text.split(",")
    modes = tuple(int(m) for m in parts[4:]) or (1,)
    return float(parts[0]), float(parts[1]), int(parts[2]), int(parts[3]), modes


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="runs/weak", help="folder of the points (default runs/weak)")
    parser.add_argument("--point", type=_point, action="append",
                        help="R,GAMMA,NZ,STEPS[,MODES...] (default: the series above)")
    parser.add_argument("--factor-gb", type=float, default=6.0,
                        help="stage factors each map keeps, GB (default 6)")
    args = parser.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    records = []
    for R, gamma, nz, steps, modes in args.point or DEFAULT_POINTS:
        records.append(run_point(out, R, gamma, nz, steps, modes, args.factor_gb * 1e9))
        print(f"R = {R:g}, Gamma = {gamma:g}, {nz} x {steps}: m = 1 {_m1(records[-1]):+.6f}",
              flush=True)
    write_report(out, records)
    print(f"wrote {out / 'weak.md'} and {out / 'weak.png'}")


if __name__ == "__main__":
    main()
