"""The paper's reference numbers beside the computed ones, as a plain dictionary.

Pure computation (no files): the command line writes the result as JSON.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Callable
from typing import Any, TypeVar

from pyanalysis.theory.bounce import GAMMA_MAX, bounce
from pyanalysis.theory.floquet import floquet_exponent, floquet_peak
from pyanalysis.theory.onset import onset
from pyanalysis.theory.stability import ModelParameters, sigma_eff, sigma_eff_zero, sigma_m

__all__ = ["PAPER", "reference_report"]

logger = logging.getLogger(__name__)

#: Numbers printed in Hayakawa, Yue & Hong (1995) for L = 10, R = T = 10, m = 1.
PAPER: dict[str, float] = {
    "t0(gamma=1.1)": 1.181,   # misprint: arcsin(1/1.1) = 1.1411
    "t1(gamma=1.1)": 2.88225,
    "t0(gamma=2.0)": 0.524,
    "t1(gamma=2.0)": 5.18,
    "gamma_c": 1.12,
    "q_c": 0.22,
    "q_m(gamma=1.2)": 0.4,
}

_T = TypeVar("_T")


def _timed(fun: Callable[[], _T]) -> tuple[_T, float]:
    start = time.perf_counter()
    out = fun()
    return out, time.perf_counter() - start


def reference_report(params: ModelParameters | None = None) -> dict[str, Any]:
    """Compute every reference quantity of the paper and pair it with the paper's value.

    Parameters
    ----------
    params : ModelParameters, optional
        Defaults to the paper's ``L = 10, R = T = 10, chi = 0, m = 1``; the paper's
        values only apply to those.

    Returns
    -------
    dict
        JSON-ready: ``bounce``, ``onset`` (averaged, rate and Floquet),
        ``q_m``, ``sigma_eff_zero`` and ``cost_seconds`` (wall time of this run).
    """
    p = params if params is not None else ModelParameters()
    b11, b20 = bounce(1.1), bounce(2.0)
    averaged, t_avg = _timed(lambda: onset(p, "averaged"))
    rate, t_rate = _timed(lambda: onset(p, "rate"))
    floquet, t_floq = _timed(lambda: onset(p, "floquet"))
    _, t_exp = _timed(lambda: floquet_exponent(0.3, 1.2, p))
    peak12 = sigma_m(1.2, p)
    floquet12 = floquet_peak(1.2, p)
    report: dict[str, Any] = {
        "parameters": {"L": p.L, "R": p.R, "T": p.T, "chi": p.chi, "m": p.m, "Rh": p.Rh},
        "gamma_max": {"value": GAMMA_MAX, "formula": "sqrt(1 + pi^2)",
                      "meaning": "tau0 = 2 pi: one flight per period up to here"},
        "bounce": {
            "gamma=1.1": {"t0": b11.t0, "t1": b11.t1, "tau0": b11.tau0,
                          "paper_t0": PAPER["t0(gamma=1.1)"], "paper_t1": PAPER["t1(gamma=1.1)"],
                          "note": "paper's t0 = 1.181 is a misprint: arcsin(1/1.1) = 1.1411; "
                                  "its t1 agrees"},
            "gamma=2.0": {"t0": b20.t0, "t1": b20.t1, "tau0": b20.tau0,
                          "paper_t0": PAPER["t0(gamma=2.0)"], "paper_t1": PAPER["t1(gamma=2.0)"]},
        },
        "onset": {
            method: {"gamma_c": r.gamma_c, "q_c": r.q_c, "found": r.found, "kind": r.kind}
            for method, r in (("averaged", averaged), ("rate", rate), ("floquet", floquet))
        },
        "onset_paper": {"gamma_c": PAPER["gamma_c"], "q_c": PAPER["q_c"]},
        "onset_shift_floquet_minus_averaged": floquet.gamma_c - averaged.gamma_c,
        "q_m(gamma=1.2)": {"computed": peak12.q, "sigma_m": peak12.value,
                           "paper": PAPER["q_m(gamma=1.2)"],
                           "floquet": floquet12.q, "floquet_exponent": floquet12.value},
        "sigma_eff_zero": {"closed_form": sigma_eff_zero(p),
                           "computed_gamma=1.2": float(sigma_eff(0.0, 1.2, p)),
                           "formula": "-2 pi^7 T / (Rh^2 L^6) for m = 1"},
        "cost_seconds": {"onset_averaged": t_avg, "onset_rate": t_rate,
                         "onset_floquet": t_floq, "floquet_exponent_one_q": t_exp},
    }
    return report
