"""Cost of the linear theory: sigma_eff, the averaged onset and the Floquet analysis.

Physics: the paper's linear stability of the bouncing state (Hayakawa, Yue & Hong
1995), units g = omega = 1, parameters L = 10, R = T = 10, chi = 0, m = 1.

Run:  .venv/bin/python benchmarks/bench_theory.py

Each entry is the best of several repeats (time.perf_counter) and is set beside
a baseline computed in the same run, so the ratios do not depend on the machine.
Goals from the issue: sigma_eff on 1e4 wavenumbers < 10 ms, Gamma_c to 1e-8
(averaged) < 0.2 s.  Takes about half a minute.
"""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np

from pyanalysis.theory.floquet import floquet_exponent, floquet_peak
from pyanalysis.theory.onset import onset
from pyanalysis.theory.stability import ModelParameters, maximise_over_q, sigma_eff

PARAMS = ModelParameters(R=10.0, T=10.0, L=10.0)


def best_of(fun: Callable[[], object], repeats: int) -> float:
    """Smallest wall time of ``repeats`` calls, in seconds."""
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        fun()
        times.append(time.perf_counter() - start)
    return min(times)


def grid_onset(xtol: float) -> float:
    """Baseline: the averaged onset with sigma_m found by grid + Brent instead of the cubic."""
    from scipy.optimize import brentq

    def peak(gamma: float) -> float:
        return maximise_over_q(lambda q: sigma_eff(q, gamma, PARAMS), 3.0, 64).value

    return brentq(peak, 1.02, 1.2, xtol=xtol)


def main() -> None:
    q = np.linspace(0.0, 3.0, 10_000)
    q_loop = q[::10]
    rows: list[tuple[str, float, str]] = []

    t = best_of(lambda: sigma_eff(q, 1.2, PARAMS), 50)
    t_loop = best_of(lambda: [sigma_eff(x, 1.2, PARAMS) for x in q_loop], 3) * 10
    rows.append(("sigma_eff, 1e4 q (vectorised)", t, f"goal < 10 ms; {t_loop / t:.0f}x faster "
                 "than a Python loop over q"))

    t = best_of(lambda: onset(PARAMS, "averaged", xtol=1e-8), 10)
    t_grid = best_of(lambda: grid_onset(1e-8), 3)
    rows.append(("Gamma_c to 1e-8, averaged", t, f"goal < 0.2 s; grid+Brent sigma_m instead of "
                 f"the closed-form cubic: {t_grid / t:.1f}x slower (even with a pre-set bracket)"))

    t = best_of(lambda: floquet_exponent(0.3, 1.2, PARAMS), 20)
    t64 = best_of(lambda: floquet_exponent(np.linspace(0.0, 3.0, 64), 1.2, PARAMS), 10)
    rows.append(("Floquet exponent, one q", t, f"64 q at once: {t64 * 1e3:.1f} ms "
                 f"({64 * t / t64:.0f}x per q)"))
    t_peak = best_of(lambda: floquet_peak(1.2, PARAMS), 5)
    rows.append(("Floquet max over q", t_peak, "64-point grid + bounded Brent"))
    t_fo = best_of(lambda: onset(PARAMS, "floquet", xtol=1e-8), 2)
    t_avg = rows[1][1]
    rows.append(("Gamma_c to 1e-8, Floquet", t_fo, f"{t_fo / t_avg:.0f}x the averaged onset"))

    width = max(len(r[0]) for r in rows)
    print(f"{'benchmark':{width}s}  {'best time':>11s}  notes")
    for name, seconds, note in rows:
        shown = f"{seconds * 1e3:8.2f} ms" if seconds < 1.0 else f"{seconds:8.3f} s "
        print(f"{name:{width}s}  {shown:>11s}  {note}")
    r_avg, r_flo = onset(PARAMS, "averaged"), onset(PARAMS, "floquet")
    print(f"\nonset: averaged {r_avg.gamma_c:.8f} (q_c {r_avg.q_c:.5f}), Floquet {r_flo.gamma_c:.8f} "
          f"(q_c {r_flo.q_c:.5f}); shift {r_flo.gamma_c - r_avg.gamma_c:+.5f}")


if __name__ == "__main__":
    main()
