"""Report on the sweeps and onset searches in a folder: report.md and figures.

Draws what :func:`pyanalysis.experiments.sweep_report.gather` hands it (the
cases, the three linear theories at each case's own parameters and mode, one
period as a film); nothing here runs or reads a case:

- ``amplitude.png``: the circulation amplitude A against Gamma per side-wall
  choice, with the averaged and eq. 9 Gamma_c marked (and the paper's);
- ``growth.png``: per side-wall choice, the growth exponents fitted to the
  seeded runs beside the averaged theory, eq. 9 and the PDE of this model at
  the same wavenumbers;
- ``wavenumber.png``: the rolls' wavenumber against the most unstable q_m;
- ``animation.gif``: one period of one case (density and velocity);
- ``report.md``: the method (from the measures' own settings), the Gamma_c
  table, a table of each simulated exponent beside the three theories, the
  acoustic frequencies of the box beside the drive's, every disagreement
  with its numbers, and the cases that failed with their reasons.

The figures are :mod:`pyanalysis.reports.sweep_figures`'s, the animation
:mod:`pyanalysis.reports.animation`'s.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from pyanalysis.analysis.growth import MULTIPLIER_PHASES
from pyanalysis.analysis.onset_search import bifurcation_fit
from pyanalysis.continuum import sound_speed
from pyanalysis.errors import check_integer
from pyanalysis.experiments.sweep_report import SweepReport, TheoryPoint, simulated_rate
from pyanalysis.jsonout import write_text
from pyanalysis.measures.sweep import SKIP_PERIODS
from pyanalysis.reports.animation import draw_period
from pyanalysis.reports.sweep_figures import (
    PAPER_GAMMA_C,
    plot_amplitude,
    plot_growth,
    plot_wavenumber,
)

__all__ = ["acoustic_frequencies", "write_report"]


def acoustic_frequencies(params: dict[str, Any], count: int = 3) -> dict[str, list[float]]:
    """The box's first sound frequencies (angular, units of the drive's) at rho0.

    Vertical ``n pi c/H``; horizontal ``m pi c/L`` between walls, ``2 m pi c/L``
    for cyclic sides; ``c`` from the closure at the mean density.
    """
    count = check_integer("count", count, 1)
    c = float(sound_speed(float(params["rho0"]), float(params["T"]), float(params["b"])))
    L, H = float(params["L"]), float(params["H"])
    horizontal = 2 if str(params["sideWalls"]) == "cyclic" else 1
    n = np.arange(1, count + 1)
    return {"vertical": (n * math.pi * c / H).tolist(),
            "horizontal": (horizontal * n * math.pi * c / L).tolist(),
            "sound_speed": [c]}


#: A fitted exponent counts towards a sign change only with a residual of
#: ln(rms) below this (a clean exponential) ...
MAX_FIT_RESIDUAL = 0.2
#: ... and this many standard errors away from zero.
SIGNIFICANCE = 2.0


def _clean(row: dict[str, Any]) -> bool:
    s, err, res = row["growth_exponent"], row["growth_stderr"], row["growth_residual"]
    return (s is not None and err is not None and res is not None
            and res <= MAX_FIT_RESIDUAL and abs(s) > SIGNIFICANCE * err)


def _sign_change(rows: list[dict[str, Any]]) -> float | None:
    """Where the sweep's clean growth exponents first turn from < 0 to >= 0 (interpolated)."""
    pts = [(r["Gamma"], r["growth_exponent"]) for r in rows if _clean(r)]
    for (g0, s0), (g1, s1) in zip(pts, pts[1:]):
        if s0 < 0 <= s1:
            return g0 + (g1 - g0) * (-s0) / (s1 - s0)
    return None


def _fmt(value: Any, spec: str = ".3g") -> str:
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "-"
    return format(value, spec) if isinstance(value, (int, float)) else str(value)


def _sweep_table(rows: list[dict[str, Any]]) -> list[str]:
    lines = ["| Gamma | A | A trend | rolls | q rolls | growth exponent | +- | fit residual | "
             "fit periods | probe omega/drive | Mach max | rho max/min | mass drift |",
             "|" + "---|" * 13]
    for r in rows:
        fit = r["growth"]
        periods = (f"{fit['first_period']}-{fit['last_period']}"
                   if fit.get("first_period") is not None else "-")
        lines.append("| " + " | ".join([
            _fmt(r["Gamma"], ".3f"), _fmt(r["A"]), r["A_trend"], _fmt(r["rolls"]),
            _fmt(r["q_rolls"]), _fmt(r["growth_exponent"], ".2e"), _fmt(r["growth_stderr"], ".1e"),
            _fmt(r["growth_residual"], ".2f"), periods, _fmt(r["probe_omega"], ".4f"),
            _fmt(r["mach_max"], ".2f"), _fmt(r["density_ratio"], ".1f"),
            _fmt(r["mass_drift"], ".1e")]) + " |")
    return lines


def _method(report: SweepReport) -> list[str]:
    """The report's method text, from the measures' own records and settings."""
    p = report.params
    signals = sorted({c["growth"]["signal"] for rows in report.sides.values() for c in rows})
    return [f"Model: R = {p['R']}, T = {p['T']}, L = {p['L']}, H = {p['H']}, b = {p['b']}, "
            f"chi = {p['chi']}, rho0 = {p['rho0']}; mesh and run length per sweep below. "
            "A is max |psi| of the period-averaged mass flux. The growth exponent is fitted "
            "to the root mean square, period by period, of the seeded density mode projected "
            f"over the whole box ({'; '.join(signals)}), over the longest run of whole periods "
            f"after period {SKIP_PERIODS} that lies on an exponential "
            "(`pyanalysis.analysis.growth.fit_growth`); the periods of each fit are in the "
            "sweep tables. Set against the theories is the leading multiplier of the same "
            "modes' signed projections, each mode alone, sampled at "
            f"{MULTIPLIER_PHASES} phases of every period after period {SKIP_PERIODS} down to "
            "the solver's floor, by linear prediction with one or two multipliers, so that a "
            "complex pair is measured and not beaten "
            "(`pyanalysis.analysis.growth.fit_multiplier`; its error is the jackknife's over "
            "the periods). Exponents are per unit time, in units of omega.", "",
            "The theories are evaluated at each case's own parameters and for the "
            "wavenumbers its signal measures (k = m pi/L; the largest over them): the averaged "
            "theory's sigma_eff (eq. 11, a sign criterion, not a rate) and its rate (the "
            "time-weighted mean of Re sigma_+), and the Floquet exponent of eq. 9, each "
            "maximised over the vertical wavenumber q; and the exponent of this model's own "
            "equations about the x-uniform bouncing state at the same k "
            f"(`theory pde`, {report.pde_fineness:g} times the resolving grid). No-slip walls "
            "have no x-uniform state: for them the PDE column is the slip box's, a reference "
            "and not the same problem.", ""]


def _theory_table(rows: list[dict[str, Any]], theories: list[TheoryPoint]) -> list[str]:
    """Each simulated exponent beside the three theories at its own parameters."""
    def mode(value: float | None, m: int, modes: tuple[int, ...]) -> str:
        return _fmt(value, ".4f") + (f" (m = {m})" if len(modes) > 1 and value is not None
                                     else "")

    lines = ["| Gamma | simulated | +- | simulated multiplier | eq. 11 sigma_eff (max over q) "
             "| averaged rate | eq. 9 | PDE of this model | PDE multiplier | simulated - PDE |",
             "|" + "---|" * 10]
    for row, t in zip(rows, theories):
        rate, err = simulated_rate(row)
        diff = rate - t.pde if rate is not None and t.pde is not None else None
        fit = row.get("multiplier") or {}
        lines.append("| " + " | ".join([
            _fmt(row["Gamma"], ".3f"), _fmt(rate, ".4f"), _fmt(err, ".1e"), fit.get("kind") or "-",
            mode(t.sigma_eff, t.sigma_eff_m, t.modes), mode(t.averaged, t.averaged_m, t.modes),
            mode(t.eq9, t.eq9_m, t.modes), mode(t.pde, t.pde_m, t.modes), t.pde_kind,
            _fmt(diff, "+.4f")]) + " |")
    return lines


def write_report(report: SweepReport, rundir: str | Path) -> Path:
    """Write ``report.md`` and its figures into ``rundir``.

    Parameters
    ----------
    report : SweepReport
        What :func:`pyanalysis.experiments.sweep_report.gather` collected.
    rundir : path
        The folder to write into.

    Returns
    -------
    Path
        The report.
    """
    rundir = Path(rundir)
    sides, theory, params = report.sides, report.onsets, report.params
    plot_amplitude(rundir / "amplitude.png", sides, theory)
    plot_growth(rundir / "growth.png", report)
    plot_wavenumber(rundir / "wavenumber.png", sides, float(params["L"]), report.gammas,
                    report.q_m)
    gif = None if report.frames is None else draw_period(report.frames, rundir / "animation.gif")

    md = ["# Gamma sweeps of the vibrated-bed model against its linear theories", ""]
    md += _method(report)
    md += ["## Onset Gamma_c", "",
           "| source | Gamma_c | note |", "|---|---|---|",
           f"| paper (averaged, m = 1) | {PAPER_GAMMA_C} | L = 10, Rh = T = 10 |"]
    for key, v in theory.items():
        md.append(f"| {key.replace('m=', 'theory, m = ')} | {v['gamma_c']:.3f} | q_c = {v['q_c']:.3f} |")
    character: dict[str, str] = {}
    for side, rows in sides.items():
        crossing = _sign_change(rows)
        md.append(f"| simulation sweep, {side} (sign change of the exponent) | "
                  f"{_fmt(crossing, '.3f')} | {len(rows)} cases, "
                  f"{rows[0]['mesh']}, {rows[0]['periods']:g} periods |")
        if len(rows) >= 4:
            character[side] = bifurcation_fit([r["Gamma"] for r in rows],
                                              [r["A"] for r in rows]).description
    for o in report.onset_runs:
        mesh = f"{o['fixed'].get('nx', '?')}x{o['fixed'].get('nz', '?')}"
        md.append(f"| simulation bisection, {o['sideWalls']}, {mesh} | {_fmt(o['gamma_c'], '.3f')} | "
                  f"{o['message']}; {o['evaluations']} runs, {o['cell_steps']:.3g} cell-steps |")
    md += ["", "## Character of the bifurcation (A^2 against Gamma)", ""]
    md += [f"- {side}: {text}" for side, text in character.items()]
    md += ["", "![A against Gamma](amplitude.png)", "", "![growth exponents](growth.png)", "",
           "![wavenumber](wavenumber.png)", ""]
    if gif is not None:
        md += [f"![one period]({gif.name})", ""]
    md += ["## Growth exponents against the three theories", ""]
    for side, rows in sides.items():
        md += [f"Side walls {side}, {rows[0]['mesh']}, {rows[0]['periods']:g} periods:", ""]
        md += _theory_table(rows, report.theories[side]) + [""]

    md += ["## Acoustic frequencies of the box and the drive", ""]
    for side, rows in sides.items():
        f = acoustic_frequencies(rows[0]["parameters"])
        md.append(f"- {side}: drive 1; vertical n pi c/H = "
                  + ", ".join(f"{v:.3f}" for v in f["vertical"]) + "; horizontal = "
                  + ", ".join(f"{v:.3f}" for v in f["horizontal"])
                  + f" (c = {f['sound_speed'][0]:.3f}). Nearest to the drive: "
                  + f"{min(f['vertical'] + f['horizontal'], key=lambda v: abs(v - 1)):.3f}; "
                  + "to twice the drive (parametric resonance): "
                  + f"{min(f['vertical'] + f['horizontal'], key=lambda v: abs(v - 2)):.3f}.")
    md += ["", "## Comparison with the theory", ""]
    md += _comparison(report)
    for side, rows in sides.items():
        md += ["", f"## Sweep, side walls {side}", ""] + _sweep_table(rows)
    if report.failed:
        md += ["", "## Failed cases", "",
               f"{len(report.failed)} case(s) failed and are left out above:",
               "", "| sweep | case | reason |", "|---|---|---|"]
        md += [f"| {f['sweep']} | {f['case']} | {f['reason']} |" for f in report.failed]
    path = rundir / "report.md"
    write_text(path, "\n".join(md) + "\n")
    return path


def _comparison(report: SweepReport) -> list[str]:
    """Statements with numbers: where simulation and theory agree and where not."""
    sides, theory = report.sides, report.onsets
    lines = []
    for side, rows in sides.items():
        m = 2 if side == "cyclic" else 1
        key = f"floquet m={m}"
        gc = theory[key]["gamma_c"]
        below = [r for r in rows if r["Gamma"] < gc]
        above = [r for r in rows if r["Gamma"] > gc]
        if below and above:
            lines.append(f"- {side}: A = {below[0]['A']:.3g} at Gamma = {below[0]['Gamma']:.2f} "
                         f"(below the eq. 9 Gamma_c = {gc:.3f} for m = {m}) and "
                         f"{above[-1]['A']:.3g} at Gamma = {above[-1]['Gamma']:.2f} (above): "
                         f"a ratio of {above[-1]['A'] / below[0]['A']:.3g}.")
        crossing = _sign_change(rows)
        exps = [r["growth_exponent"] for r in rows if r["growth_exponent"] is not None]
        unclear = [r["Gamma"] for r in rows if not _clean(r)]
        if unclear:
            lines.append(f"- {side}: exponents left out of the sign test (fit residual > "
                         f"{MAX_FIT_RESIDUAL} or within {SIGNIFICANCE:g} standard errors of 0) "
                         f"at Gamma = {', '.join(f'{g:.2f}' for g in unclear)}.")
        if crossing is None and exps:
            best = max((r for r in rows if r["growth_exponent"] is not None),
                       key=lambda r: r["growth_exponent"])
            sign = "negative" if best["growth_exponent"] < 0 else "non-negative"
            lines.append(f"- {side}: the growth exponent keeps one sign ({sign}) over the sweep; "
                         f"largest {best['growth_exponent']:.2e} +- "
                         f"{_fmt(best['growth_stderr'], '.1e')} "
                         f"at Gamma = {best['Gamma']:.2f}; no onset from the sweep.")
        elif crossing is not None:
            lines.append(f"- {side}: the exponent changes sign at Gamma = {crossing:.3f}, "
                         f"against eq. 9 {gc:.3f} (m = {m}): a difference of "
                         f"{crossing - gc:+.3f}.")
        lines += _against_pde(side, rows, report.theories[side])
        rolls = [r for r in rows if r["q_rolls"]]
        largest = max(max(r["A"] for r in other) for other in sides.values())
        if max(r["A"] for r in rows) < 1e-2 * largest:
            lines.append(f"- {side}: the mean flow is at most {max(r['A'] for r in rows):.2g}, "
                         f"{largest / max(r['A'] for r in rows):.0f} times below the largest "
                         "A of the other side walls: no circulation to speak of, and its "
                         "roll count is that of a residue.")
        elif rolls:
            qs = sorted({round(r["q_rolls"], 3) for r in rolls})
            lines.append(f"- {side}: roll wavenumbers pi rolls/L seen: {qs}; the theory's q_m is a "
                         f"vertical wavenumber (0.4 at Gamma = 1.2 for m = 1), as the paper compares.")
    for o in report.onset_runs:
        m = 2 if o["sideWalls"] == "cyclic" else 1
        gc = theory[f"floquet m={m}"]["gamma_c"]
        if o["found"]:
            lines.append(f"- bisection, {o['sideWalls']}: Gamma_c = {o['gamma_c']:.3f} against "
                         f"eq. 9 {gc:.3f} and averaged "
                         f"{theory[f'averaged m={m}']['gamma_c']:.3f} (m = {m}).")
        else:
            lines.append(f"- bisection, {o['sideWalls']}, {o['fixed'].get('nx')}x"
                         f"{o['fixed'].get('nz')}: {o['message']}.")
    return lines


def _against_pde(side: str, rows: list[dict[str, Any]],
                 theories: list[TheoryPoint]) -> list[str]:
    """How far the clean simulated exponents lie from the PDE's, and from eq. 9's."""
    pairs = [(simulated_rate(r)[0], t) for r, t in zip(rows, theories)]
    pde = [(s, t.pde) for s, t in pairs if s is not None and t.pde is not None]
    if not pde:
        return [f"- {side}: no simulated multiplier to set against the PDE."]
    diff = np.array([s - p for s, p in pde])
    what = ("the slip box's PDE exponent (no-slip walls have no x-uniform state)"
            if side == "noSlip" else "the PDE exponent at the same k")
    lines = [f"- {side}: over {len(pde)} simulated multipliers, simulated minus {what} is "
             f"{diff.min():+.4f} to {diff.max():+.4f} (median {np.median(diff):+.4f})."]
    eq9 = [(s, t.eq9) for s, t in pairs if s is not None and t.eq9 is not None]
    if eq9:
        d9 = np.array([s - e for s, e in eq9])
        lines.append(f"- {side}: simulated minus eq. 9 is {d9.min():+.4f} to {d9.max():+.4f} "
                     f"over the {len(eq9)} of them with a flight (Gamma > 1).")
    return lines
