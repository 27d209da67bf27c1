"""The parameters and the resolution of the x-uniform bouncing state.

Pure: :class:`BedParameters` (the physics, in the paper's units g = omega =
1, checked on construction) and :class:`Grid` (cells over the height, steps
a period, and the grid that resolves the shocks of given parameters), used
by :mod:`pyanalysis.pde.scheme` and the modules built on it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numpy.typing import NDArray

from pyanalysis.continuum import Closure
from pyanalysis.errors import ParameterError, check_in_range, check_integer, check_positive

__all__ = ["FACTOR_BYTES_PER_CELL_STEP", "FACTOR_MEMORY", "MAX_GRID", "STATE_BYTES_PER_CELL_STEP",
           "BedParameters", "Grid", "check_grid", "map_memory"]

#: Cells times steps a period above which a grid is refused unless asked for:
#: a period costs like cells times steps (12672 x 3152, 2.4 times this, marches
#: one in about 34 s, and its exponent takes twice its state: docs/pde.md) and
#: the state is recorded over the period (:data:`STATE_BYTES_PER_CELL_STEP`).
#: A mistyped fineness, height or Reynolds number must not fill the memory or
#: the day.
MAX_GRID = 4096 * 4096
#: Memory of the recorded period per cell and step: the stage and the end
#: state of every step, density and velocity, 8 bytes each.
STATE_BYTES_PER_CELL_STEP = 2 * 2 * 8
#: Memory of the factors of a one-period linear map per cell and step: two
#: stages a step, each an LU factor of 3 nz unknowns in 10 bands of 8 bytes
#: and 4-byte pivots.
FACTOR_BYTES_PER_CELL_STEP = 2 * 3 * (10 * 8 + 4)
#: Memory that the factors of one period map may keep (bytes): the stages
#: beyond it are factorised again in every product of the map, so a larger
#: grid costs time, not memory (docs/pde.md, "Weak dissipation").
FACTOR_MEMORY = 6e9


def map_memory(nz: int, steps: int, factor_memory: float = FACTOR_MEMORY) -> float:
    """Bytes that a period map of ``nz`` cells and ``steps`` steps a period
    keeps: its recorded period and its factors, at most ``factor_memory``."""
    cell_steps = nz * steps
    return cell_steps * STATE_BYTES_PER_CELL_STEP + \
        min(cell_steps * FACTOR_BYTES_PER_CELL_STEP, factor_memory)


Array = NDArray[np.float64]

@dataclass(frozen=True)
class BedParameters:
    """The physics of the x-uniform state, in the paper's units (g = omega = 1).

    Attributes
    ----------
    gamma : float
        Drive, ``Gamma >= 0``.
    H : float
        Height of the box, ``H > 0``.
    R : float
        Reynolds number, ``nu = 1/R``, ``R > 0``.
    T : float
        Granular temperature, ``T > 0``.
    b : float
        Excluded volume, ``0 <= b < 1/rho_mean``.
    chi : float
        Bulk-viscosity ratio, ``chi >= 0``.
    rho_mean : float
        Mean density (the template's ``rho0``), ``rho_mean > 0``.
    g : float
        Gravity: 1 in the paper's units; 0 switches it off (with the drive),
        for checks against the closed forms of sound and shear waves.
    """

    gamma: float
    H: float = 10.0
    R: float = 10.0
    T: float = 10.0
    b: float = 0.0
    chi: float = 0.0
    rho_mean: float = 1.0
    g: float = 1.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "gamma", check_in_range("gamma", self.gamma, 0.0, math.inf,
                                                          low_inclusive=True))
        for name in ("H", "R", "T", "rho_mean"):
            object.__setattr__(self, name, check_positive(name, getattr(self, name)))
        object.__setattr__(self, "chi", check_in_range("chi", self.chi, 0.0, math.inf,
                                                        low_inclusive=True))
        object.__setattr__(self, "b", check_in_range("b", self.b, 0.0, 1.0 / self.rho_mean,
                                                      low_inclusive=True))
        object.__setattr__(self, "g", check_in_range("g", self.g, 0.0, 1.0, low_inclusive=True,
                                                      high_inclusive=True))

    @property
    def nu(self) -> float:
        """Kinematic viscosity 1/R."""
        return 1.0 / self.R

    @cached_property
    def closure(self) -> Closure:
        """The pressure closure of ``T`` and ``b`` (:class:`pyanalysis.continuum.Closure`)."""
        return Closure(self.T, self.b)


@dataclass(frozen=True)
class Grid:
    """The resolution: ``nz`` cells over the height, ``steps`` steps a period.

    Attributes
    ----------
    nz : int
        Cells, ``nz >= 4``.
    steps : int
        Steps per drive period 2 pi, ``steps >= 8``.
    """

    nz: int = 800
    steps: int = 1600

    def __post_init__(self) -> None:
        object.__setattr__(self, "nz", check_integer("nz", self.nz, 4))
        object.__setattr__(self, "steps", check_integer("steps", self.steps, 8))

    @property
    def dt(self) -> float:
        """The time step 2 pi/steps."""
        return 2.0 * math.pi / self.steps

    def spacing(self, H: float) -> float:
        """Cell height H/nz."""
        return H / self.nz

    @classmethod
    def resolving(cls, params: BedParameters, fineness: float = 1.0,
                  max_grid: int = MAX_GRID) -> Grid:
        """The grid that resolves the shocks of ``params``.

        A shock is about nu (1 + chi)/c wide (c at the mean density): the cell
        is 0.4 of that, and the step the time sound takes to cross two cells,
        at least 400 a period; both over ``fineness``, rounded up to multiples
        of 16.  For the paper's scene (nu = 0.1, c = 3.16) that is 800 cells
        and 800 steps a period, where the exponents have converged in the
        step to 6e-4 of their value (docs/pde.md).

        Raises
        ------
        ParameterError
            For a grid of more than ``max_grid`` cells times steps (before it
            is made): a large H, R or fineness.
        """
        fineness = check_positive("fineness", fineness)
        max_grid = check_integer("max_grid", max_grid, 1)
        with np.errstate(all="ignore"):
            c = math.sqrt(float(params.closure.pressure_slope(np.array(params.rho_mean))))
            h = 0.4 * params.nu * (1.0 + params.chi) / c / fineness
            cells = params.H / h
            steps = max(400 * fineness, math.pi * c * cells / params.H)
        if not (math.isfinite(cells) and math.isfinite(steps) and cells * steps <= max_grid):
            raise ParameterError(
                "grid", f"{cells:.3g} cells x {steps:.3g} steps a period",
                f"at most max_grid = {max_grid} cells x steps",
                f"from H = {params.H:g}, R = {params.R:g}, T = {params.T:g}, chi = "
                f"{params.chi:g} and fineness = {fineness:g}: {_memory(cells, steps)}; "
                f"a smaller fineness, or raise --max-grid to run it")
        nz = 16 * math.ceil(cells / 16 - 1e-9)
        steps = 16 * math.ceil(max(400 * fineness, math.pi * c * nz / params.H) / 16 - 1e-9)
        return check_grid(cls(nz, steps), max_grid)


def check_grid(grid: Grid, max_grid: int = MAX_GRID) -> Grid:
    """``grid`` after checking that its cells times steps are at most ``max_grid``."""
    max_grid = check_integer("max_grid", max_grid, 1)
    if grid.nz * grid.steps > max_grid:
        raise ParameterError("grid", f"{grid.nz} cells x {grid.steps} steps a period",
                             f"at most max_grid = {max_grid} cells x steps",
                             f"{_memory(grid.nz, grid.steps)}; raise --max-grid to run it")
    return grid


def _memory(cells: float, steps: float) -> str:
    if not math.isfinite(cells * steps):
        return "an unbounded grid"
    return (f"its period map would keep {map_memory(int(cells), int(steps)) / 1e9:.3g} GB "
            "of memory")
