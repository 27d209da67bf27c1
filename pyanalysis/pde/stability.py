"""The model's own linear stability: growth exponents and onset of the x-uniform state.

Pure numpy/scipy, no I/O.  Builds on :mod:`pyanalysis.pde.base` (the
periodic bouncing state of the full equations) and
:mod:`pyanalysis.pde.floquet` (its Floquet multipliers): the growth
exponent of each horizontal mode, its maximum over the modes that fit the
box, and the drive Gamma_c at which that maximum changes sign.

Side walls decide the wavenumbers: slip walls take k = m pi/L (m >= 1), a
periodic box k = 2 m pi/L.  Each drive needs its own base state, the
expensive part; the exponents of several modes share it.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, replace
from typing import Literal, get_args

import numpy as np
from numpy.typing import NDArray

from pyanalysis.errors import (
    ParameterError,
    check_choice,
    check_in_range,
    check_integer,
    check_positive,
)
from pyanalysis.pde.base import SETTLED, BaseState, periodic_state
from pyanalysis.pde.floquet import FloquetMode, floquet_modes, newton_step
from pyanalysis.pde.params import MAX_GRID, BedParameters, Grid

__all__ = [
    "Sides",
    "SIDES",
    "wavenumber",
    "settled_state",
    "ModeExponent",
    "PdeStability",
    "pde_stability",
    "PdeOnset",
    "pde_onset",
]

logger = logging.getLogger(__name__)

#: Side walls, and the wavenumbers that fit them.
Sides = Literal["slip", "cyclic"]
SIDES: tuple[Sides, ...] = get_args(Sides)
#: Drives of an onset's first pass at most (each costs a base state, seconds to minutes).
MAX_SCAN = 100



def wavenumber(m: int, L: float, sides: Sides = "slip") -> float:
    """k of horizontal mode ``m``: m pi/L between slip walls, 2 m pi/L in a periodic box."""
    m = check_integer("m", m, 1)
    L = check_positive("L", L)
    sides = check_choice("sides", sides, SIDES)
    return (1 if sides == "slip" else 2) * m * math.pi / L


def settled_state(params: BedParameters, grid: Grid, start: NDArray[np.float64] | None = None,
                  tolerance: float = SETTLED, max_periods: int = 400) -> BaseState:
    """The periodic state, marched, and finished by Newton steps on the period
    map where marching settles slowly: a hot bed (T = 30) would not reach
    1e-9 in 400 periods of marching alone; with Newton it does in 119."""
    return periodic_state(params, grid, start=start, tolerance=tolerance,
                          max_periods=max_periods, newton=newton_step)


@dataclass(frozen=True)
class ModeExponent:
    """The leading Floquet multipliers of one mode.

    Attributes
    ----------
    m : int
        Mode number.
    k : float
        Its wavenumber.
    modes : tuple of FloquetMode
        By decreasing |mu|.
    """

    m: int
    k: float
    modes: tuple[FloquetMode, ...]

    @property
    def exponent(self) -> float:
        """The leading growth exponent, ln|mu|/(2 pi)."""
        return self.modes[0].exponent


@dataclass(frozen=True)
class PdeStability:
    """The stability of the x-uniform state at one drive.

    Attributes
    ----------
    params : BedParameters
    L : float
        Box width.
    sides : str
        ``slip`` or ``cyclic``.
    base : dict
        The base state's outputs (:meth:`BaseState.summary`).
    exponents : tuple of ModeExponent
        One per mode asked for.
    """

    params: BedParameters
    L: float
    sides: Sides
    base: dict[str, float]
    exponents: tuple[ModeExponent, ...]

    @property
    def largest(self) -> ModeExponent:
        """The mode with the largest leading exponent."""
        return max(self.exponents, key=lambda e: e.exponent)


def pde_stability(params: BedParameters, modes: Sequence[int], L: float = 10.0,
                  sides: Sides = "slip", grid: Grid | None = None, count: int = 3,
                  base: BaseState | None = None, tolerance: float = SETTLED) -> PdeStability:
    """Leading Floquet multipliers of the modes ``modes`` about the periodic state.

    Parameters
    ----------
    params : BedParameters
    modes : sequence of int
        Mode numbers m >= 1.
    L : float
        Box width.
    sides : {"slip", "cyclic"}
    grid : Grid, optional
        Resolution of the base state and of the perturbations;
        :meth:`Grid.resolving` ``params`` by default.
    count : int
        Multipliers per mode.
    base : BaseState, optional
        A periodic state of these parameters and grid, to reuse.
    tolerance : float
        Periodicity of a base state computed here.
    """
    if not isinstance(params, BedParameters):
        raise ParameterError("params", params, "a BedParameters (pyanalysis.pde.params)")
    if isinstance(modes, (str, bytes)) or not isinstance(modes, Iterable):
        raise ParameterError("modes", modes, "a sequence of mode numbers m >= 1, e.g. [1, 2]")
    modes = list(modes)
    if not modes:
        raise ParameterError("modes", modes, "one or more mode numbers")
    ks = [(check_integer("m", m, 1), wavenumber(m, L, sides)) for m in modes]
    grid = grid or Grid.resolving(params)
    if base is None:
        base = settled_state(params, grid, tolerance=tolerance)
    elif base.params != params or base.grid != grid:
        raise ParameterError("base", "another state", "the base state of these parameters")
    exponents = tuple(ModeExponent(m, k, floquet_modes(base, k, count=count).modes)
                      for m, k in ks)
    return PdeStability(params, L, sides, base.summary(), exponents)


@dataclass(frozen=True)
class PdeOnset:
    """Where the largest exponent over the modes changes sign as Gamma rises.

    Attributes
    ----------
    found : bool
        Whether it changes sign within the range searched.
    gamma_c : float
        The drive at which it does (NaN if not found), to ``tolerance``.
    bracket : tuple of float
        Drives on either side of the sign change, or the range searched.
    samples : tuple of (float, float, int)
        Every drive evaluated, with the largest exponent and its mode.
    message : str
        One line: the onset, or the sign kept and the largest exponent found.
    """

    found: bool
    gamma_c: float
    bracket: tuple[float, float]
    samples: tuple[tuple[float, float, int], ...]
    message: str


def pde_onset(params: BedParameters, modes: Sequence[int], low: float, high: float,
              tolerance: float = 1e-3, scan: int = 5, L: float = 10.0, sides: Sides = "slip",
              fineness: float = 1.0,
              progress: Callable[[float, float, int], None] | None = None,
              max_grid: int = MAX_GRID) -> PdeOnset:
    """Scan Gamma over [low, high], then bisect the first sign change of the largest exponent.

    Parameters
    ----------
    params : BedParameters
        Every parameter but the drive (its ``gamma`` is replaced).
    modes : sequence of int
        Mode numbers over which the largest exponent is taken.
    low, high : float
        The range of Gamma, ``0 <= low < high``.
    tolerance : float
        Width of the final bracket.
    scan : int
        Evenly spaced drives of the first pass, ``scan >= 2``; a band of
        instability narrower than their spacing can be missed.
    fineness : float
        Of :meth:`Grid.resolving`, at each drive.
    progress : callable, optional
        Called with each drive, its largest exponent and mode.
    max_grid : int
        The largest grid (cells times steps) allowed (:meth:`Grid.resolving`).

    Raises
    ------
    ParameterError
        Before any state is computed: for a range, modes, box or grid out of
        range.
    """
    low = check_positive("low", low) if low != 0 else 0.0
    high = check_positive("high", high)
    if high <= low:
        raise ParameterError("high", high, f"high > low = {low:g}")
    tolerance = check_in_range("tolerance", tolerance, 1e-9, math.inf, low_inclusive=True,
                               reason="each halving of the bracket costs a base state")
    scan = check_integer("scan", scan, 2)
    if scan > MAX_SCAN:
        raise ParameterError("scan", scan, f"2 <= scan <= {MAX_SCAN}",
                             "each drive of the scan costs a base state")
    if not isinstance(params, BedParameters):
        raise ParameterError("params", params, "a BedParameters (pyanalysis.pde.params)")
    if not modes:
        raise ParameterError("modes", list(modes), "one or more mode numbers")
    for m in modes:
        wavenumber(m, L, sides)
    # The grid does not depend on the drive: one check before the first state
    Grid.resolving(replace(params, gamma=high), fineness, max_grid)
    samples: list[tuple[float, float, int]] = []

    def largest(gamma: float) -> float:
        at = replace(params, gamma=gamma)
        result = pde_stability(at, modes, L, sides, Grid.resolving(at, fineness), count=1)
        top = result.largest
        if not math.isfinite(top.exponent):
            raise ParameterError("gamma", gamma, "a drive with a finite exponent",
                                 f"the exponent of mode {top.m} is {top.exponent}")
        samples.append((gamma, top.exponent, top.m))
        if progress is not None:
            progress(gamma, top.exponent, top.m)
        return top.exponent

    drives = [low + (high - low) * i / (scan - 1) for i in range(scan)]
    values = [largest(g) for g in drives]
    crossing = next((i for i in range(1, scan) if (values[i - 1] < 0) != (values[i] < 0)), None)
    if crossing is None:
        sign = "negative" if values[0] < 0 else "non-negative"
        best = max(samples, key=lambda s: s[1])
        return PdeOnset(False, math.nan, (low, high), tuple(samples),
                        f"no sign change for {low:g} <= Gamma <= {high:g}: the largest "
                        f"exponent stays {sign} (largest {best[1]:.4g}, mode {best[2]}, "
                        f"at Gamma = {best[0]:.4g})")
    lo, hi = drives[crossing - 1], drives[crossing]
    v_lo = values[crossing - 1]
    while hi - lo > tolerance:
        mid = 0.5 * (lo + hi)
        v = largest(mid)
        if (v < 0) == (v_lo < 0):
            lo, v_lo = mid, v
        else:
            hi = mid
    gamma_c = 0.5 * (lo + hi)
    direction = "unstable above" if v_lo < 0 else "stable above"
    return PdeOnset(True, gamma_c, (lo, hi), tuple(samples),
                    f"Gamma_c = {gamma_c:.4g} +- {0.5 * (hi - lo):.1g} ({direction})")
