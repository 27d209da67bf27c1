"""Report on the sweeps and onset searches in a folder: report.md and figures.

Reads every ``results.json`` (a sweep) and ``onset.json`` (an onset search)
under the folder and sets them against the linear theory of
:mod:`pyanalysis.theory` for the same R, T, L and chi:

- ``amplitude.png``: the circulation amplitude A against Gamma per side-wall
  choice, with the averaged and Floquet Gamma_c marked (and the paper's);
- ``growth.png``: the growth exponents fitted to the seeded runs beside the
  largest Floquet exponents of the modes the box allows;
- ``wavenumber.png``: the rolls' wavenumber against the most unstable q_m;
- ``animation.gif``: one period of one case (density and velocity);
- ``report.md``: the tables, the Gamma_c table, the acoustic frequencies of
  the box beside the drive's, every disagreement with its numbers, and the
  cases that failed with their reasons.

The figures are :mod:`pyanalysis.reports.sweep_figures`'s, the animation
:mod:`pyanalysis.reports.animation`'s.
"""

from __future__ import annotations

import json
import logging
import math
from pathlib import Path
from typing import Any

import numpy as np

from pyanalysis.analysis.onset_search import bifurcation_fit
from pyanalysis.campaign.onset import ONSET_FILE
from pyanalysis.campaign.results import RESULTS, manifest_path, read_results
from pyanalysis.continuum import sound_speed
from pyanalysis.errors import ParameterError, check_integer
from pyanalysis.experiments.animation import run_period
from pyanalysis.jsonout import write_text
from pyanalysis.reports.animation import draw_period
from pyanalysis.reports.sweep_figures import (
    PAPER_GAMMA_C,
    plot_amplitude,
    plot_growth,
    plot_wavenumber,
)
from pyanalysis.theory import ModelParameters, floquet_peak, onset

__all__ = ["collect", "theory_onsets", "acoustic_frequencies", "write_report"]

logger = logging.getLogger(__name__)


def collect(rundir: Path) -> tuple[list[dict[str, Any]], list[dict[str, Any]],
                                   list[dict[str, Any]]]:
    """The done and the failed cases of every sweep under ``rundir``, and every onset search.

    Returns
    -------
    cases : list of dict
        Each done case's measures plus ``case`` (its folder), ``sweep`` (the
        sweep folder, relative) and ``onset_search`` (whether an onset search
        made it).
    failed : list of dict
        Each failed case's ``case``, ``sweep`` and ``reason``.
    onsets : list of dict
        The contents of each ``onset.json``.

    Raises
    ------
    ParameterError
        For a table or an ``onset.json`` that is not whole JSON.
    """
    cases, failed, onsets = [], [], []
    for path in sorted(rundir.rglob(RESULTS)):
        table = read_results(path.parent)
        campaign = table.get("campaign", {})
        if "study" in campaign or "extremes" in campaign:
            continue  # campaigns of other measures
        where = {"sweep": str(path.parent.relative_to(rundir)),
                 "onset_search": bool(campaign.get("onset_search"))}
        for name, row in table["cases"].items():
            if row and row.get("status") == "done":
                cases.append(row["measures"] | {"case": str(path.parent / name)} | where)
            elif row:
                failed.append({"case": name, "reason": row.get("reason", "")} | where)
    for path in sorted(rundir.rglob(ONSET_FILE)):
        try:
            onsets.append(json.loads(path.read_text()) | {"folder": str(path.parent)})
        except json.JSONDecodeError as exc:
            raise ParameterError("onset", str(path), "a whole onset.json",
                                 f"it is not valid JSON ({exc}); run the search again") from None
    return cases, failed, onsets


def _model(manifest_params: dict[str, Any], m: int) -> ModelParameters:
    p = manifest_params
    return ModelParameters(R=float(p["R"]), T=float(p["T"]), L=float(p["L"]),
                           chi=float(p["chi"]), m=m)


def theory_onsets(params: dict[str, Any]) -> dict[str, dict[str, float]]:
    """Averaged and Floquet Gamma_c and q_c for m = 1 and m = 2 (the lowest periodic mode)."""
    result: dict[str, dict[str, float]] = {}
    for m in (1, 2):
        for method in ("averaged", "floquet"):
            r = onset(_model(params, m), method=method)
            result[f"{method} m={m}"] = {"gamma_c": r.gamma_c, "q_c": r.q_c}
    return result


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


def _params_of(case: str) -> dict[str, Any]:
    """A case's parameters, from its manifest beside it."""
    path = manifest_path(Path(case).parent, Path(case).name)
    return json.loads(path.read_text())["parameters"]


def _by_side(cases: list[dict[str, Any]]) -> dict[str, list[dict[str, Any]]]:
    sides: dict[str, list[dict[str, Any]]] = {}
    for c in cases:
        if not c["onset_search"]:
            sides.setdefault(c["sideWalls"], []).append(c)
    for rows in sides.values():
        rows.sort(key=lambda c: c["Gamma"])
    return sides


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


def _floquet_curves(params: dict[str, Any], gammas: np.ndarray) -> dict[int, np.ndarray]:
    return {m: np.array([floquet_peak(float(g), _model(params, m)).value for g in gammas])
            for m in (1, 2)}


def _fmt(value: Any, spec: str = ".3g") -> str:
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "-"
    return format(value, spec) if isinstance(value, (int, float)) else str(value)


def _sweep_table(rows: list[dict[str, Any]]) -> list[str]:
    lines = ["| Gamma | A | A trend | rolls | q rolls | growth exponent | +- | fit residual | "
             "probe omega/drive | Mach max | rho max/min | mass drift |",
             "|" + "---|" * 12]
    for r in rows:
        lines.append("| " + " | ".join([
            _fmt(r["Gamma"], ".3f"), _fmt(r["A"]), r["A_trend"], _fmt(r["rolls"]),
            _fmt(r["q_rolls"]), _fmt(r["growth_exponent"], ".2e"), _fmt(r["growth_stderr"], ".1e"),
            _fmt(r["growth_residual"], ".2f"), _fmt(r["probe_omega"], ".4f"),
            _fmt(r["mach_max"], ".2f"), _fmt(r["density_ratio"], ".1f"),
            _fmt(r["mass_drift"], ".1e")]) + " |")
    return lines


def write_report(rundir: str | Path, animate: str | None = None, frames: int = 16) -> Path:
    """Write ``report.md`` and its figures into ``rundir``.

    Parameters
    ----------
    rundir : path
        A folder with sweeps and/or onset searches (searched recursively).
    animate : str, optional
        The case folder (relative to ``rundir``) to animate; by default the
        highest-Gamma case of the first sweep.  ``""`` skips the animation.
    frames : int
        Frames of the animation.

    Returns
    -------
    Path
        The report.
    """
    rundir = Path(rundir)
    cases, failed, onset_runs = collect(rundir)
    if not cases:
        raise ParameterError("RUNDIR", str(rundir), "a folder with finished sweep cases")
    params = _params_of(cases[0]["case"])
    sides = _by_side(cases) or _by_side([c | {"onset_search": False} for c in cases])
    theory = theory_onsets(params)
    all_g = [c["Gamma"] for c in cases]
    gammas = np.linspace(max(1.01, min(all_g)), min(3.2, max(all_g)), 41)
    floquet = _floquet_curves(params, gammas)
    plot_amplitude(rundir / "amplitude.png", sides, theory)
    plot_growth(rundir / "growth.png", sides, gammas, floquet)
    plot_wavenumber(rundir / "wavenumber.png", sides, float(params["L"]),
                    lambda m: _model(params, m), gammas)
    gif = None
    if animate != "":
        first = next(iter(sides.values()))
        chosen = rundir / animate if animate else Path(first[-1]["case"])
        try:
            gif = draw_period(run_period(chosen, rundir / "animation", frames),
                              rundir / "animation.gif")
        except Exception as exc:  # the report is still worth writing without it
            logger.warning("no animation of %s: %s", chosen, exc)

    md = ["# Gamma sweeps of the vibrated-bed model against the linear theory", ""]
    md += [f"Model: R = {params['R']}, T = {params['T']}, L = {params['L']}, H = {params['H']}, "
           f"b = {params['b']}, chi = {params['chi']}; mesh and run length per sweep below. "
           "A is max |psi| of the period-averaged mass flux; the growth exponent is fitted "
           "period by period to the part of v_z on the mid-height probe line that the seed "
           "excited (odd about x = L/2, or mode m), over the later half of the run.", ""]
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
    for o in onset_runs:
        mesh = f"{o['fixed'].get('nx', '?')}x{o['fixed'].get('nz', '?')}"
        md.append(f"| simulation bisection, {o['sideWalls']}, {mesh} | {_fmt(o['gamma_c'], '.3f')} | "
                  f"{o['message']}; {o['evaluations']} runs, {o['cell_steps']:.3g} cell-steps |")
    md += ["", "## Character of the bifurcation (A^2 against Gamma)", ""]
    md += [f"- {side}: {text}" for side, text in character.items()]
    md += ["", "![A against Gamma](amplitude.png)", "", "![growth exponents](growth.png)", "",
           "![wavenumber](wavenumber.png)", ""]
    if gif is not None:
        md += [f"![one period]({gif.name})", ""]

    md += ["## Acoustic frequencies of the box and the drive", ""]
    for side, rows in sides.items():
        f = acoustic_frequencies(_params_of(rows[0]["case"]))
        md.append(f"- {side}: drive 1; vertical n pi c/H = "
                  + ", ".join(f"{v:.3f}" for v in f["vertical"]) + "; horizontal = "
                  + ", ".join(f"{v:.3f}" for v in f["horizontal"])
                  + f" (c = {f['sound_speed'][0]:.3f}). Nearest to the drive: "
                  + f"{min(f['vertical'] + f['horizontal'], key=lambda v: abs(v - 1)):.3f}; "
                  + "to twice the drive (parametric resonance): "
                  + f"{min(f['vertical'] + f['horizontal'], key=lambda v: abs(v - 2)):.3f}.")
    md += ["", "## Comparison with the theory", ""]
    md += _comparison(sides, theory, gammas, floquet, onset_runs)
    for side, rows in sides.items():
        md += ["", f"## Sweep, side walls {side}", ""] + _sweep_table(rows)
    if failed:
        md += ["", "## Failed cases", "", f"{len(failed)} case(s) failed and are left out above:",
               "", "| sweep | case | reason |", "|---|---|---|"]
        md += [f"| {f['sweep']} | {f['case']} | {f['reason']} |" for f in failed]
    path = rundir / "report.md"
    write_text(path, "\n".join(md) + "\n")
    return path


def _comparison(sides: dict[str, list[dict[str, Any]]], theory: dict[str, dict[str, float]],
                gammas: np.ndarray, floquet: dict[int, np.ndarray],
                onset_runs: list[dict[str, Any]]) -> list[str]:
    """Statements with numbers: where simulation and theory agree and where not."""
    lines = []
    for side, rows in sides.items():
        m = 2 if side == "cyclic" else 1
        key = f"floquet m={m}"
        gc = theory[key]["gamma_c"]
        below = [r for r in rows if r["Gamma"] < gc]
        above = [r for r in rows if r["Gamma"] > gc]
        if below and above:
            lines.append(f"- {side}: A = {below[0]['A']:.3g} at Gamma = {below[0]['Gamma']:.2f} "
                         f"(below the Floquet Gamma_c = {gc:.3f} for m = {m}) and "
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
                         f"against Floquet {gc:.3f} (m = {m}): a difference of "
                         f"{crossing - gc:+.3f}.")
        top = rows[-1]
        fq = float(np.interp(top["Gamma"], gammas, floquet[m]))
        if top["growth_exponent"] is not None:
            lines.append(f"- {side}: at Gamma = {top['Gamma']:.2f} the simulated exponent is "
                         f"{top['growth_exponent']:.2e} +- {_fmt(top['growth_stderr'], '.1e')}, "
                         f"Floquet (m = {m}, max over q) {fq:.2e}.")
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
    for o in onset_runs:
        m = 2 if o["sideWalls"] == "cyclic" else 1
        gc = theory[f"floquet m={m}"]["gamma_c"]
        if o["found"]:
            lines.append(f"- bisection, {o['sideWalls']}: Gamma_c = {o['gamma_c']:.3f} against "
                         f"Floquet {gc:.3f} and averaged "
                         f"{theory[f'averaged m={m}']['gamma_c']:.3f} (m = {m}).")
        else:
            lines.append(f"- bisection, {o['sideWalls']}, {o['fixed'].get('nx')}x"
                         f"{o['fixed'].get('nz')}: {o['message']}.")
    return lines
