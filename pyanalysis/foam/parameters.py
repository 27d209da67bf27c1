"""The parameters of a case: its ``caseParameters``, typed and checked once.

:data:`RANGES` is the one table of what each entry may be; a
:class:`CaseParameters` is built only from values inside it, so everything
that holds one can trust it, and it derives what the dictionaries derive
(the drive period, the end time, the last write, the number of cells and
their centres, the units of length, time and velocity).  Pure: no files here;
:mod:`pyanalysis.foam.case` reads and writes the file.

The solver checks the quantities it reads itself (constant/granularProperties,
in the units of the case); ``tests/solver/test_parameter_ranges.py`` shows
that the two agree wherever both check.
"""

from __future__ import annotations

import dataclasses
import logging
import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, Literal, get_args

import numpy as np
from numpy.typing import NDArray

from pyanalysis.errors import ParameterError, check_choice, check_in_range, check_integer
from pyanalysis.foam.mesh import graded_faces
from pyanalysis.units import Scales, scales

__all__ = [
    "SideWalls",
    "Box",
    "ConvectionScheme",
    "FaceDensityScheme",
    "Formulation",
    "TimeScheme",
    "SIDE_WALLS",
    "BOXES",
    "CONVECTION_SCHEMES",
    "FACE_DENSITY_SCHEMES",
    "FORMULATIONS",
    "TIME_SCHEMES",
    "VELOCITY_FORM_MAX_CO",
    "MAX_SIDE_WALL_GRADING",
    "LATER_ENTRIES",
    "LARGE",
    "GAMMA_LIMIT",
    "MAX_LABEL",
    "Range",
    "RANGES",
    "CaseParameters",
    "check_parameters",
]

logger = logging.getLogger(__name__)

# Each choice entry is a Literal, for the type checker, and the tuple of its words
SideWalls = Literal["noSlip", "slip", "cyclic"]
SIDE_WALLS: tuple[SideWalls, ...] = get_args(SideWalls)
Box = Literal["twoD", "threeD"]
BOXES: tuple[Box, ...] = get_args(Box)
#: Schemes for div(phi,U) and for the transonic face density div(phid,p):
#: the files of the template's system/convection and system/faceDensity.
ConvectionScheme = Literal["upwind", "linearUpwind", "linear"]
CONVECTION_SCHEMES: tuple[ConvectionScheme, ...] = get_args(ConvectionScheme)
FaceDensityScheme = Literal["limitedLinear", "upwind", "linear"]
FACE_DENSITY_SCHEMES: tuple[FaceDensityScheme, ...] = get_args(FaceDensityScheme)
#: Pressure (enthalpy) equations: the template's system/formulation files.
Formulation = Literal["transonic", "subsonic"]
FORMULATIONS: tuple[Formulation, ...] = get_args(Formulation)
#: Forms of the velocity equation: rho U conserved, or per unit mass as the
#: paper writes it (its shocks keep the model's jumps): system/equationForm.
EquationForm = Literal["momentum", "velocity"]
EQUATION_FORMS: tuple[EquationForm, ...] = get_args(EquationForm)
#: The largest flow Courant limit of the velocity form, whose advection is
#: explicit: the Courant extreme (16 x 16, maxAcousticCo 10) stays bounded at
#: maxCo 1 and 2 and empties a cell at 4.  The solver refuses the same.
VELOCITY_FORM_MAX_CO = 1.0
#: Time schemes (ddtSchemes default): the template's system/timeScheme files.
TimeScheme = Literal["Euler", "backward", "CrankNicolson"]
TIME_SCHEMES: tuple[TimeScheme, ...] = get_args(TimeScheme)

#: Bound of the scales that no scene comes near.  The dictionaries and the
#: solver multiply them together, and OpenFOAM reads no number above 1e300.
LARGE = 1e6
#: Largest drive.  The bouncing ball has one flight per period up to
#: Gamma = 3.3 and the extremes run to 6; at 1e3 a run dies within a period
#: with a named failure, at 1e100 the products of the drive's speeds
#: overflow in the linear solvers (a floating-point trap).  The solver checks
#: the same bound.
GAMMA_LIMIT = 1e3
#: Largest ratio of the centre cell's width to the wall cell's along x
#: (``sideWallGrading``); beyond it the wall cell, not the physics, would set
#: the time step.
MAX_SIDE_WALL_GRADING = 100.0
#: OpenFOAM's labels have 32 bits here (WM_LABEL_SIZE): no more cells.
MAX_LABEL = 2**31 - 1


@dataclass(frozen=True)
class Range:
    """The values one entry of ``caseParameters`` may take.

    Attributes
    ----------
    kind : str
        ``real``, ``integer``, ``choice`` or ``switch``.
    low, high : float
        Bounds of a real or an integer.
    low_inclusive, high_inclusive : bool
        Whether a real's bounds are allowed themselves (an integer's are).
    choices : tuple of str
        The words of a choice.
    """

    kind: str
    low: float = -math.inf
    high: float = math.inf
    low_inclusive: bool = True
    high_inclusive: bool = True
    choices: tuple[str, ...] = ()

    def check(self, name: str, value: Any) -> Any:
        """``value`` as the entry's type, or a :class:`ParameterError` naming ``name``."""
        if self.kind == "real":
            return check_in_range(name, value, self.low, self.high,
                                  low_inclusive=self.low_inclusive,
                                  high_inclusive=self.high_inclusive)
        if self.kind == "integer":
            n = check_integer(name, value, int(self.low))
            if n > self.high:
                raise ParameterError(name, value, f"integer {self.low:g} <= {name} <= {self.high:g}")
            return n
        if self.kind == "choice":
            return check_choice(name, value, self.choices)
        if not isinstance(value, bool):
            raise ParameterError(name, value, "true or false")
        return value


def _real(low: float, high: float = LARGE, *, open_low: bool = False) -> Range:
    return Range("real", low, high, low_inclusive=not open_low)


def _positive(high: float = LARGE) -> Range:
    return _real(0.0, high, open_low=True)


_COUNT = Range("integer", 1, MAX_LABEL)

#: The range of every entry, in the template's order; the template's
#: caseParameters gives each one's meaning.
RANGES: dict[str, Range] = {
    "Gamma": _real(0.0, GAMMA_LIMIT),
    # Beyond 1e12 the viscous term is far below the solver's tolerance.
    "R": _positive(1e12),
    "T": _positive(),
    "b": _real(0.0),
    "chi": _real(0.0),
    "rho0": _positive(),
    "plateContact": Range("switch"),
    "L": _positive(),
    "H": _positive(),
    "nx": _COUNT,
    "nz": _COUNT,
    "sideWalls": Range("choice", choices=SIDE_WALLS),
    "sideWallGrading": _real(1.0, MAX_SIDE_WALL_GRADING),
    "box": Range("choice", choices=BOXES),
    "W": _positive(),
    "ny": _COUNT,
    "periods": _positive(),
    "averageFrom": _real(0.0),
    "writeEvery": _positive(),
    "samplesPerPeriod": _positive(),
    "maxCo": _positive(),
    "maxAcousticCo": _positive(),
    "timeScheme": Range("choice", choices=TIME_SCHEMES),
    "crankNicolsonCoeff": _real(0.0, 1.0),
    "convectionScheme": Range("choice", choices=CONVECTION_SCHEMES),
    "faceDensityScheme": Range("choice", choices=FACE_DENSITY_SCHEMES),
    "formulation": Range("choice", choices=FORMULATIONS),
    "equationForm": Range("choice", choices=EQUATION_FORMS),
    "nOuterCorrectors": _COUNT,
    "nCorrectors": _COUNT,
    # No looser than the first corrector's relative tolerance
    "solverTolerance": Range("real", 0.0, 0.01, low_inclusive=False),
    # g and omega set the unit of length g/omega^2 too: it stays in 1e-18..1e18.
    "g": _real(1e-6, LARGE),
    "omega": _real(1e-6, LARGE),
}


#: Entries added to the template after cases were first made, each with the
#: value that makes what a case without it made (uniform cells before
#: sideWallGrading): such cases, their manifests and their runs still read.
LATER_ENTRIES: dict[str, Any] = {"sideWallGrading": 1.0}


def _refuse_unknown(entries: Mapping[str, Any]) -> None:
    for name, value in entries.items():
        if name not in RANGES:
            raise ParameterError(name, value, "one of " + ", ".join(RANGES),
                                 "not a case parameter")


def _check_entry(name: str, value: Any) -> Any:
    _refuse_unknown({name: value})
    return RANGES[name].check(name, value)


def _check_combinations(p: Mapping[str, Any]) -> None:
    """The ranges that tie entries together, for those present in ``p``."""
    b, rho0 = p.get("b"), p.get("rho0")
    if b is not None and rho0 is not None and b * rho0 >= 1:
        raise ParameterError("b", b, f"b < 1/rho0 = {1 / rho0:.6g}",
                             "the pressure T rho/(1 - b rho) diverges at b rho = 1")
    form, scheme = p.get("equationForm"), p.get("timeScheme")
    if form == "velocity" and scheme is not None and scheme not in ("Euler", "backward"):
        raise ParameterError("timeScheme", scheme, "Euler | backward with equationForm velocity",
                             "its face velocities keep a history of one or two old levels")
    max_co = p.get("maxCo")
    if form == "velocity" and max_co is not None and max_co > VELOCITY_FORM_MAX_CO:
        raise ParameterError("maxCo", max_co, f"0 < maxCo <= {VELOCITY_FORM_MAX_CO:g} with equationForm"
                             " velocity", "its advection is explicit (the acoustic limit maxAcousticCo"
                             " is not bound by this)")
    grading, sides, nx = p.get("sideWallGrading"), p.get("sideWalls"), p.get("nx")
    if grading is not None and grading > 1 and sides == "cyclic":
        raise ParameterError("sideWallGrading", grading, "1 with sideWalls cyclic",
                             "periodic sides have no wall layer to resolve")
    if grading is not None and grading > 1 and nx is not None and nx % 2:
        raise ParameterError("nx", nx, "an even number with sideWallGrading > 1",
                             "each half of the box is graded toward its wall")
    periods, start = p.get("periods"), p.get("averageFrom")
    if periods is not None and start is not None and start >= periods:
        raise ParameterError("averageFrom", start, f"0 <= averageFrom < periods = {periods}")
    if all(p.get(n) is not None for n in ("nx", "nz", "box", "ny")):
        cells = p["nx"] * p["nz"] * (p["ny"] if p["box"] == "threeD" else 1)
        if cells > MAX_LABEL:
            raise ParameterError("nx", p["nx"], f"nx nz{' ny' if p['box'] == 'threeD' else ''}"
                                 f" <= {MAX_LABEL}", f"{cells} cells exceed OpenFOAM's 32-bit labels")


def check_parameters(params: Mapping[str, Any]) -> dict[str, Any]:
    """Check a complete or partial set of case parameters.

    Parameters
    ----------
    params : mapping
        Entries of ``caseParameters`` by name.

    Returns
    -------
    dict
        The parameters, each converted to its type.

    Raises
    ------
    ParameterError
        For an unknown name, a value out of its range, or a combination that
        the model does not allow (``b rho0 >= 1``, ``averageFrom >= periods``,
        ``timeScheme CrankNicolson`` or ``maxCo`` above
        :data:`VELOCITY_FORM_MAX_CO` with ``equationForm velocity``,
        ``sideWallGrading`` > 1 with cyclic sides or an odd ``nx``).
    """
    checked = {name: _check_entry(name, value) for name, value in params.items()}
    _check_combinations(checked)
    return checked


@dataclass(frozen=True)
class CaseParameters:
    """Every entry of a case's ``caseParameters``, checked against :data:`RANGES`.

    The attributes are the entries, named as in the file (the template's
    caseParameters explains each); construction checks them all, so an
    instance always describes a case that the model and the mesh allow.

    Raises
    ------
    ParameterError
        On construction, naming the first entry out of range.
    """

    Gamma: float
    R: float
    T: float
    b: float
    chi: float
    rho0: float
    plateContact: bool
    L: float
    H: float
    nx: int
    nz: int
    sideWalls: SideWalls
    sideWallGrading: float
    box: Box
    W: float
    ny: int
    periods: float
    averageFrom: float
    writeEvery: float
    samplesPerPeriod: float
    maxCo: float
    maxAcousticCo: float
    timeScheme: TimeScheme
    crankNicolsonCoeff: float
    convectionScheme: ConvectionScheme
    faceDensityScheme: FaceDensityScheme
    formulation: Formulation
    equationForm: EquationForm
    nOuterCorrectors: int
    nCorrectors: int
    solverTolerance: float
    g: float
    omega: float

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            object.__setattr__(self, f.name, _check_entry(f.name, getattr(self, f.name)))
        _check_combinations(self.entries())

    @classmethod
    def from_entries(cls, entries: Mapping[str, Any]) -> CaseParameters:
        """The parameters from a mapping that holds every entry, and no other."""
        for name in RANGES:
            if name not in entries:
                raise ParameterError(name, None, "an entry of caseParameters", "it is missing")
        _refuse_unknown(entries)
        return cls(**{name: entries[name] for name in RANGES})

    def replace(self, **changes: Any) -> CaseParameters:
        """A copy with some entries changed, checked as a whole."""
        _refuse_unknown(changes)
        return dataclasses.replace(self, **changes)

    def entries(self) -> dict[str, Any]:
        """The entries by name, in the template's order."""
        return {name: getattr(self, name) for name in RANGES}

    @property
    def scales(self) -> Scales:
        """The units of the case: time 1/omega, length g/omega^2, velocity g/omega."""
        return scales(self.g, omega=self.omega)

    @property
    def period(self) -> float:
        """The drive period 2 pi/omega."""
        return 2 * math.pi / self.omega

    @property
    def end_time(self) -> float:
        """The time the run ends at."""
        return self.periods * self.period

    @property
    def average_start(self) -> float:
        """The time from which the period average runs."""
        return self.averageFrom * self.period

    @property
    def max_step(self) -> float:
        """The largest time step, period/samplesPerPeriod."""
        return self.period / self.samplesPerPeriod

    @property
    def last_write_time(self) -> float:
        """The last time at which fields are written: the last whole write interval."""
        # The fuzz keeps 16 periods of 2 periods each at 8 writes, not 7.
        return math.floor(self.periods / self.writeEvery + 1e-9) * self.writeEvery * self.period

    @property
    def periodic(self) -> bool:
        """Whether the side walls are periodic (cyclic)."""
        return self.sideWalls == "cyclic"

    @property
    def three_d(self) -> bool:
        """Whether the box is 3D (``ny`` cells deep) rather than one cell deep."""
        return self.box == "threeD"

    @property
    def cells(self) -> int:
        """The number of cells of the mesh."""
        return self.nx * self.nz * (self.ny if self.three_d else 1)

    @property
    def width(self) -> float:
        """The box width L in the units the case runs in (m for SI)."""
        return self.L * self.scales.length

    @property
    def height(self) -> float:
        """The box height H in the units the case runs in."""
        return self.H * self.scales.length

    @property
    def x_faces(self) -> NDArray[np.float64]:
        """The cell faces along x, 0 to the width (graded toward the side walls)."""
        return graded_faces(self.width, self.nx, self.sideWallGrading)

    @property
    def cell_centres(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """The cell centres of the box grid along x and z, shapes (nx,) and (nz,)."""
        x = self.x_faces
        return 0.5 * (x[1:] + x[:-1]), (np.arange(self.nz) + 0.5) * self.height / self.nz

    @property
    def depth(self) -> float:
        """The box depth W of a 3D box in the units the case runs in."""
        return self.W * self.scales.length

    @property
    def temperature(self) -> float:
        """The granular temperature T in the units the case runs in."""
        return self.T * self.scales.velocity**2
