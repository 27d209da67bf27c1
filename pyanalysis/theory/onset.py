"""Onset of convection: the smallest Gamma at which the bouncing state turns unstable.

Pure mathematics, no I/O.  Three criteria share one root-finding procedure:

``"averaged"``
    the paper's ``sigma_m(Gamma) = max_q sigma_eff = 0`` (eq. 11);
``"rate"``
    the time-weighted mean of ``Re sigma_+`` (eq. 10 in flight, contact rate
    otherwise) maximised over ``q``, the literal "average of Re sigma";
``"floquet"``
    the largest Floquet exponent of eq. (9) maximised over ``q``.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import Any, Literal, get_args

import numpy as np
from scipy.optimize import brentq

from pyanalysis.errors import ParameterError, check_choice, check_integer, check_positive
from pyanalysis.theory.bounce import GAMMA_MAX
from pyanalysis.theory.floquet import DEFAULT_STEPS, floquet_peak
from pyanalysis.theory.stability import (
    ModelParameters,
    Peak,
    growth_rate_averaged,
    maximise_over_q,
    sigma_m,
)

__all__ = ["MAX_M", "Method", "METHODS", "OnsetResult", "peak_function", "onset",
           "onset_over_modes"]

#: Modes of :func:`onset_over_modes` at most: each is an onset search of its
#: own (0.1 s to seconds; 1000 took more than two minutes).
MAX_M = 100

logger = logging.getLogger(__name__)

Method = Literal["averaged", "rate", "floquet"]
METHODS: tuple[Method, ...] = get_args(Method)

# First scan point above 1 and margin below GAMMA_MAX, both inside the valid range.
_GAMMA_FIRST = 1.0 + 1e-6
_GAMMA_LAST = GAMMA_MAX * (1.0 - 1e-9)


@dataclass(frozen=True)
class OnsetResult:
    """Where the bouncing state first becomes unstable as Gamma rises.

    Attributes
    ----------
    method : str
        One of :data:`METHODS`.
    params : ModelParameters
        The parameters, including the mode number ``m``.
    found : bool
        Whether an onset exists in ``1 < Gamma < sqrt(1 + pi^2)``.
    gamma_c : float
        Critical drive (NaN if not found).
    q_c : float
        Wavenumber of the maximum at ``gamma_c`` (``inf`` for a short-wave onset).
    kind : str
        ``"crossing"`` (the maximum crosses zero), ``"short-wave"`` (the averaged
        criterion becomes unbounded in ``q`` while still negative at finite ``q``),
        ``"bound"`` (unstable already at the lowest Gamma scanned, which
        ``gamma_c`` then is: an upper bound), or ``"none"``.
    message : str
        One-line human-readable summary.
    """

    method: Method
    params: ModelParameters
    found: bool
    gamma_c: float
    q_c: float
    kind: str
    message: str


def peak_function(
    method: Method, params: ModelParameters, *, q_max: float = 3.0, n_steps: int = DEFAULT_STEPS
) -> Callable[[float], Peak]:
    """The map ``Gamma -> max over q`` of the chosen criterion.

    Parameters
    ----------
    method : {"averaged", "rate", "floquet"}
    params : ModelParameters
    q_max : float
        Search range in ``q`` for the grid-based methods ("rate", "floquet").
    n_steps : int
        Magnus steps for "floquet".
    """
    check_choice("method", method, METHODS)
    if method == "averaged":
        return lambda gamma: sigma_m(gamma, params)
    if method == "rate":
        return lambda gamma: maximise_over_q(lambda q: growth_rate_averaged(q, gamma, params), q_max)
    return lambda gamma: floquet_peak(gamma, params, q_max=q_max, n_steps=n_steps)


def onset(
    params: ModelParameters,
    method: Method = "averaged",
    *,
    xtol: float = 1e-10,
    scan_step: float = 0.02,
    q_max: float = 3.0,
    n_steps: int = DEFAULT_STEPS,
) -> OnsetResult:
    """Critical drive ``Gamma_c`` and wavenumber ``q_c`` for one mode ``params.m``.

    Parameters
    ----------
    params : ModelParameters
    method : {"averaged", "rate", "floquet"}
    xtol : float
        Absolute tolerance on ``Gamma_c``.
    scan_step : float
        Spacing of the upward scan in Gamma that brackets the first sign change;
        an unstable window narrower than this could be missed.
    q_max, n_steps
        Passed to :func:`peak_function`.

    Returns
    -------
    OnsetResult
        ``found = False`` (and a message saying so) if the maximum stays negative
        over the whole range ``1 < Gamma < sqrt(1 + pi^2)``.

    Raises
    ------
    ParameterError
        If the criterion is NaN at a scanned Gamma (an overflow at extreme
        parameters), of which no sign and so no onset follows.

    Notes
    -----
    The maximum over ``q``, :math:`\\sigma_m(\\Gamma)`, is evaluated upward from
    :math:`\\Gamma = 1 + 10^{-6}` in steps of ``scan_step`` until it is first
    non-negative; Brent's method then solves :math:`\\sigma_m(\\Gamma_c) = 0` in
    that last step.  For ``"averaged"``, if :math:`\\sigma_\\mathrm{eff}` first
    becomes unbounded in ``q`` there, the boundary of unboundedness is located by
    bisection, and the onset is either a crossing below it or, if the bounded
    maximum is still negative there, a short-wave onset at that boundary.
    """
    method = check_choice("method", method, METHODS)
    xtol = check_positive("xtol", xtol)
    step = check_positive("scan_step", scan_step)
    peak = peak_function(method, params, q_max=q_max, n_steps=n_steps)

    def value(gamma: float) -> float:
        v = peak(gamma).value
        if math.isnan(v):
            # An overflow at extreme parameters: no sign, so no conclusion.
            raise ParameterError("model", _describe(params), f"parameters at which the {method} "
                                 "criterion can be computed",
                                 f"it is NaN (an overflow) at gamma = {gamma:.7g}")
        return v

    gammas = np.append(np.arange(_GAMMA_FIRST, _GAMMA_LAST, step), _GAMMA_LAST)
    lo, v_lo = gammas[0], value(gammas[0])
    hi = math.nan
    v_best = v_lo
    for g in gammas:
        v = value(float(g))
        v_best = max(v_best, v)
        if v >= 0.0:
            hi = float(g)
            v_hi = v
            break
        lo, v_lo = float(g), v
    if math.isnan(hi):
        return OnsetResult(method, params, False, math.nan, math.nan, "none",
                           f"no onset for m = {params.m}: the maximum over q stays negative "
                           f"(at most {v_best:.3g}) for 1 < gamma < {GAMMA_MAX:.6f}")
    if v_lo >= 0.0:
        # Unstable already at the first scan point: an upper bound, not a crossing.
        return OnsetResult(method, params, True, float(lo), peak(float(lo)).q, "bound",
                           f"m = {params.m}: unstable already at gamma = {lo:.7g}, the lowest "
                           f"scanned: gamma_c <= {lo:.7g} ({method})")
    if not math.isfinite(v_hi):
        edge_lo, edge_hi = lo, hi
        while edge_hi - edge_lo > xtol:
            mid = 0.5 * (edge_lo + edge_hi)
            if math.isfinite(value(mid)):
                edge_lo = mid
            else:
                edge_hi = mid
        if value(edge_lo) < 0.0:
            return OnsetResult(method, params, True, edge_hi, math.inf, "short-wave",
                               f"m = {params.m}: sigma_eff becomes unbounded in q at gamma = "
                               f"{edge_hi:.10g} while its finite-q maximum is still negative "
                               "(short-wave onset of the averaged theory)")
        hi = edge_lo
    gamma_c = brentq(value, lo, hi, xtol=xtol)
    return _result(method, params, gamma_c, peak(gamma_c), "crossing")


def _describe(p: ModelParameters) -> str:
    return f"R = {p.R:g}, T = {p.T:g}, L = {p.L:g}, chi = {p.chi:g}, m = {p.m}"


def _result(method: Method, params: ModelParameters, gamma_c: float, pk: Peak, kind: str) -> OnsetResult:
    logger.info("onset (%s, m = %d): gamma_c = %.10g, q_c = %.6g", method, params.m, gamma_c, pk.q)
    return OnsetResult(method, params, True, gamma_c, pk.q, kind,
                       f"m = {params.m}: gamma_c = {gamma_c:.10g}, q_c = {pk.q:.6g} ({method})")


def onset_over_modes(
    params: ModelParameters, M: int, method: Method = "averaged", **kwargs: Any
) -> tuple[OnsetResult, list[OnsetResult]]:
    """Onset for each mode ``m = 1..M`` and the lowest of them.

    Parameters
    ----------
    params : ModelParameters
        ``params.m`` is ignored; every ``m`` from 1 to ``M`` is tried.
    M : int
        Largest mode number, ``M >= 1``.
    method : str
    **kwargs
        Passed to :func:`onset`.

    Returns
    -------
    (OnsetResult, list of OnsetResult)
        The mode with the smallest ``gamma_c`` (or the ``m = 1`` result, not found,
        if no mode has an onset), and all per-mode results.
    """
    M = check_integer("M", M, 1)
    if M > MAX_M:
        raise ParameterError("M", M, f"1 <= M <= {MAX_M}", "each mode is an onset search")
    results = [onset(replace(params, m=m), method, **kwargs) for m in range(1, M + 1)]
    found = [r for r in results if r.found]
    best = min(found, key=lambda r: r.gamma_c) if found else results[0]
    return best, results
