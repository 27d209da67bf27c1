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
  the box beside the drive's, and every disagreement with its numbers.
"""

from __future__ import annotations

import json
import logging
import math
import shutil
from pathlib import Path
from typing import Any

import numpy as np

from pyanalysis.errors import ParameterError, check_integer

__all__ = ["PAPER_GAMMA_C", "collect", "theory_onsets", "acoustic_frequencies",
           "animate_case", "write_report"]

logger = logging.getLogger(__name__)

#: The paper's onset for L = 10, R = T = 10, m = 1.
PAPER_GAMMA_C = 1.12


def collect(rundir: Path) -> tuple[list[dict[str, Any]], list[dict[str, Any]]]:
    """The done cases of every sweep under ``rundir``, and every onset search.

    Returns
    -------
    cases : list of dict
        Each case's measures plus ``case`` (its folder), ``sweep`` (the
        sweep folder, relative) and ``onset_search`` (whether an onset search
        made it).
    onsets : list of dict
        The contents of each ``onset.json``.
    """
    from pyanalysis.sweep import ONSET_FILE, RESULTS

    cases, onsets = [], []
    for path in sorted(rundir.rglob(RESULTS)):
        table = json.loads(path.read_text())
        search = bool(table.get("sweep", {}).get("onset_search"))
        for name, row in table["cases"].items():
            if row and row.get("status") == "done":
                cases.append(row["measures"] | {"case": str(path.parent / name),
                                                "sweep": str(path.parent.relative_to(rundir)),
                                                "onset_search": search})
    for path in sorted(rundir.rglob(ONSET_FILE)):
        onsets.append(json.loads(path.read_text()) | {"folder": str(path.parent)})
    return cases, onsets


def _model(manifest_params: dict[str, Any], m: int) -> Any:
    from pyanalysis.theory import ModelParameters

    p = manifest_params
    return ModelParameters(R=float(p["R"]), T=float(p["T"]), L=float(p["L"]),
                           chi=float(p["chi"]), m=m)


def theory_onsets(params: dict[str, Any]) -> dict[str, dict[str, float]]:
    """Averaged and Floquet Gamma_c and q_c for m = 1 and m = 2 (the lowest periodic mode)."""
    from pyanalysis.theory import onset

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
    from pyanalysis.theory.continuum import sound_speed

    count = check_integer("count", count, 1)
    c = float(sound_speed(float(params["rho0"]), float(params["T"]), float(params["b"])))
    L, H = float(params["L"]), float(params["H"])
    horizontal = 2 if str(params["sideWalls"]) == "cyclic" else 1
    n = np.arange(1, count + 1)
    return {"vertical": (n * math.pi * c / H).tolist(),
            "horizontal": (horizontal * n * math.pi * c / L).tolist(),
            "sound_speed": [c]}


def _params_of(case: str) -> dict[str, Any]:
    return json.loads(Path(case + ".json").read_text())["parameters"]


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


def animate_case(case: Path, out_gif: Path, frames: int = 16) -> Path:
    """A GIF of one more period of a finished case: density and velocity.

    The case's last written state is copied to ``<out_gif's folder>/animation/``
    and run for one period with a write every ``1/frames`` of it; the frames
    are read through pyvista (float32 is enough for a picture).
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.animation import FuncAnimation, PillowWriter
    from PyFoam.RunDictionary.ParsedParameterFile import ParsedParameterFile

    from pyanalysis.foam import box_field, list_times, read_cells, read_parameters, run_case

    frames = check_integer("frames", frames, 2)
    work = out_gif.parent / "animation" / case.name
    if work.exists():
        shutil.rmtree(work)
    work.mkdir(parents=True)
    for name in ("Allrun", "caseParameters", "system", "constant", "0.orig"):
        source = case / name
        (shutil.copytree if source.is_dir() else shutil.copy2)(source, work / name)
    shutil.rmtree(work / "constant" / "polyMesh", ignore_errors=True)
    last = list_times(case)[-1]
    shutil.copytree(case / last, work / last)
    params = read_parameters(case)
    period = 2 * math.pi / float(params["omega"])
    start = float(last) / period
    parsed = ParsedParameterFile(str(work / "caseParameters"), noHeader=True,
                                 preserveComments=False)
    parsed["periods"] = round(start) + 1
    parsed["writeEvery"] = 1.0 / frames
    parsed.writeFile()
    run_case(work)
    nx, nz = int(params["nx"]), int(params["nz"])
    L, H = float(params["L"]), float(params["H"])
    times = [float(t) for t in list_times(work) if float(t) > float(last) + 1e-9]
    data = []
    for t in times:
        cells = read_cells(work, t)
        data.append((t, box_field(cells["rho"], nx, nz), box_field(cells["U"], nx, nz)))
    fig, ax = plt.subplots(figsize=(5, 4.6))
    vmax = max(float(d[1].max()) for d in data)
    image = ax.imshow(data[0][1], origin="lower", extent=(0, L, 0, H), cmap="viridis",
                      vmin=0, vmax=vmax)
    fig.colorbar(image, ax=ax, label="rho")
    step = max(1, nx // 16)
    x = (np.arange(nx) + 0.5) * L / nx
    z = (np.arange(nz) + 0.5) * H / nz
    arrows = ax.quiver(x[::step], z[::step], data[0][2][::step, ::step, 0],
                       data[0][2][::step, ::step, 2], color="white", scale=40)
    title = ax.set_title("")
    ax.set_xlabel("x")
    ax.set_ylabel("z")

    def draw(i: int) -> Any:
        t, rho, U = data[i]
        image.set_data(rho)
        arrows.set_UVC(U[::step, ::step, 0], U[::step, ::step, 2])
        title.set_text(f"Gamma = {float(params['Gamma']):g}, phase t/T = {t / period - start:.2f}")
        return image, arrows, title

    FuncAnimation(fig, draw, frames=len(data)).save(out_gif, writer=PillowWriter(fps=8))
    plt.close(fig)
    return out_gif


def _plot_amplitude(path: Path, sides: dict[str, list[dict[str, Any]]],
                    onsets: dict[str, dict[str, float]]) -> None:
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 4))
    for side, rows in sides.items():
        ax.semilogy([r["Gamma"] for r in rows], [r["A"] for r in rows], "o-", label=side)
    styles = {"averaged m=1": ("C2", "--"), "floquet m=1": ("C3", "--"),
              "averaged m=2": ("C2", ":"), "floquet m=2": ("C3", ":")}
    for key, (color, style) in styles.items():
        ax.axvline(onsets[key]["gamma_c"], color=color, ls=style,
                   label=f"{key}: {onsets[key]['gamma_c']:.3f}")
    ax.axvline(PAPER_GAMMA_C, color="k", lw=0.8, label=f"paper {PAPER_GAMMA_C}")
    ax.set_xlabel("Gamma")
    ax.set_ylabel("A = max |psi| of the mean mass flux")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def _floquet_curves(params: dict[str, Any], gammas: np.ndarray) -> dict[int, np.ndarray]:
    from pyanalysis.theory import floquet_peak

    return {m: np.array([floquet_peak(float(g), _model(params, m)).value for g in gammas])
            for m in (1, 2)}


def _plot_growth(path: Path, sides: dict[str, list[dict[str, Any]]], gammas: np.ndarray,
                 floquet: dict[int, np.ndarray]) -> None:
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 4))
    for side, rows in sides.items():
        ok = [r for r in rows if r["growth_exponent"] is not None]
        ax.errorbar([r["Gamma"] for r in ok], [r["growth_exponent"] for r in ok],
                    yerr=[r["growth_stderr"] or 0 for r in ok], fmt="o", capsize=2,
                    label=f"simulation, {side}")
    for m, values in floquet.items():
        ax.plot(gammas, values, "-" if m == 1 else ":", label=f"Floquet, m = {m} (max over q)")
    ax.axhline(0, color="k", lw=0.6)
    ax.set_xlabel("Gamma")
    ax.set_ylabel("growth exponent per unit time")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def _plot_wavenumber(path: Path, sides: dict[str, list[dict[str, Any]]], params: dict[str, Any],
                     gammas: np.ndarray) -> None:
    import matplotlib.pyplot as plt

    from pyanalysis.theory import sigma_m

    fig, ax = plt.subplots(figsize=(6, 4))
    for side, rows in sides.items():
        ok = [r for r in rows if r["q_rolls"] is not None]
        ax.plot([r["Gamma"] for r in ok], [r["q_rolls"] for r in ok], "o", label=f"rolls, {side}")
    qm = [sigma_m(float(g), _model(params, 1)).q for g in gammas]
    ax.plot(gammas, qm, "-", label="q_m (averaged theory, m = 1)")
    ax.axhline(2 * math.pi / float(params["L"]), color="k", lw=0.6, ls="--", label="2 pi/L")
    ax.set_xlabel("Gamma")
    ax.set_ylabel("wavenumber")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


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
    from pyanalysis.onset_search import bifurcation_fit

    rundir = Path(rundir)
    cases, onset_runs = collect(rundir)
    if not cases:
        raise ParameterError("RUNDIR", str(rundir), "a folder with finished sweep cases")
    params = _params_of(cases[0]["case"])
    sides = _by_side(cases) or _by_side([c | {"onset_search": False} for c in cases])
    theory = theory_onsets(params)
    all_g = [c["Gamma"] for c in cases]
    gammas = np.linspace(max(1.01, min(all_g)), min(3.2, max(all_g)), 41)
    floquet = _floquet_curves(params, gammas)
    _plot_amplitude(rundir / "amplitude.png", sides, theory)
    _plot_growth(rundir / "growth.png", sides, gammas, floquet)
    _plot_wavenumber(rundir / "wavenumber.png", sides, params, gammas)
    gif = None
    if animate != "":
        first = next(iter(sides.values()))
        chosen = rundir / animate if animate else Path(first[-1]["case"])
        try:
            gif = animate_case(chosen, rundir / "animation.gif", frames)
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
    path = rundir / "report.md"
    path.write_text("\n".join(md) + "\n")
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
                         f"largest {best['growth_exponent']:.2e} +- {best['growth_stderr']:.1e} "
                         f"at Gamma = {best['Gamma']:.2f}; no onset from the sweep.")
        elif crossing is not None:
            lines.append(f"- {side}: the exponent changes sign at Gamma = {crossing:.3f}, "
                         f"against Floquet {gc:.3f} (m = {m}): a difference of "
                         f"{crossing - gc:+.3f}.")
        top = rows[-1]
        fq = float(np.interp(top["Gamma"], gammas, floquet[m]))
        if top["growth_exponent"] is not None:
            lines.append(f"- {side}: at Gamma = {top['Gamma']:.2f} the simulated exponent is "
                         f"{top['growth_exponent']:.2e} +- {top['growth_stderr']:.1e}, Floquet "
                         f"(m = {m}, max over q) {fq:.2e}.")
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
