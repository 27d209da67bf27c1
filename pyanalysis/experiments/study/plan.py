"""The runs of the speed-accuracy study: one family per scene, differing only in numerics.

See :func:`study_plan`; :mod:`pyanalysis.experiments.study` tells what the study measures.
"""

from __future__ import annotations

import logging
import re
from dataclasses import dataclass, field
from typing import Any

from pyanalysis.errors import ParameterError, check_choice, check_integer
from pyanalysis.experiments.scenes import SCENES, scene_dir
from pyanalysis.foam.case import read_parameters
from pyanalysis.foam.presets import PRESETS, preset_parameters

__all__ = [
    "StudyRun",
    "BASE_NUMERICS",
    "EULER_NUMERICS",
    "MOMENTUM_NUMERICS",
    "GRADED_NUMERICS",
    "TIME_REFINEMENT",
    "TIME_SERIES",
    "mesh_series",
    "study_plan",
]

logger = logging.getLogger(__name__)

#: The numerics that each variation departs from: the template's (64 x 64,
#: Courant limits 0.5 and 2, backward in time with two outer correctors,
#: the velocity form, linearUpwind, limitedLinear, transonic, two correctors,
#: solver tolerance 1e-10), with the time-step cap loose enough that only the Courant limits
#: set the step.
BASE_NUMERICS: dict[str, Any] = {
    "nx": 64, "nz": 64, "maxCo": 0.5, "maxAcousticCo": 2.0, "samplesPerPeriod": 5,
    "timeScheme": "backward", "nOuterCorrectors": 2, "equationForm": "velocity",
    "convectionScheme": "linearUpwind", "faceDensityScheme": "limitedLinear",
    "formulation": "transonic", "nCorrectors": 2, "solverTolerance": 1e-10}

#: The first-order time step that the template used before: Euler, one outer
#: corrector.  Its mesh series and time refinement run beside the default's.
EULER_NUMERICS: dict[str, Any] = {"timeScheme": "Euler", "nOuterCorrectors": 1}

#: The momentum form (rho U conserved), the template's default before the
#: velocity form.  Its mesh series runs beside the default's.
MOMENTUM_NUMERICS: dict[str, Any] = {"equationForm": "momentum"}

#: Side walls graded (centre cell 4 times the wall cell along x): its mesh
#: series runs beside the default's in scenes with walls.  On the convection
#: scene, 32 x 32 graded so has the probe's amplitude and phase of 64 x 64
#: uniform, at the cost of 32 x 32 (docs/study.md).
GRADED_NUMERICS: dict[str, Any] = {"sideWallGrading": 4.0}

#: Courant limits divided by these in the time refinement at a fixed mesh.
TIME_REFINEMENT = (1, 2, 4, 8)

#: The time-refinement series, one per scheme: their groups' names.
TIME_SERIES = {"backward": "time backward", "Euler": "time Euler"}


@dataclass(frozen=True)
class StudyRun:
    """One case of the study.

    Attributes
    ----------
    scene : str
        The scene whose physics the case takes (``cases/<scene>``).
    group : str
        What the run varies: mesh (and mesh momentum, mesh Euler, mesh
        graded), time backward and time Euler (the step alone refined), time
        scheme, Courant, convection, correctors, face density, formulation,
        tolerance or preset.
    label : str
        The value varied, for the table.
    numerics : dict
        The case's numerical entries of ``caseParameters``.
    """

    scene: str
    group: str
    label: str
    numerics: dict[str, Any] = field(hash=False)

    @property
    def name(self) -> str:
        """The run's folder name: its group and label, file-safe."""
        return re.sub(r"[^A-Za-z0-9.]+", "_", f"{self.group}-{self.label}").strip("_")


def mesh_series(coarsest: int, finest: int) -> tuple[int, ...]:
    """Cells per side from ``coarsest`` to ``finest``, each twice the last."""
    coarsest = check_integer("coarsest", coarsest, 2)
    finest = check_integer("finest", finest, coarsest)
    meshes = [coarsest]
    while meshes[-1] < finest:
        meshes.append(2 * meshes[-1])
    if meshes[-1] != finest:
        raise ParameterError("finest", finest, f"coarsest times a power of 2 ({coarsest}, "
                             f"{2 * coarsest}, {4 * coarsest}, ...)")
    return tuple(meshes)


def study_plan(scenes: tuple[str, ...] = ("convection", "bouncing"),
               meshes: tuple[int, ...] = (16, 32, 64, 128),
               middle: int = 64, presets: bool = True,
               compared_meshes: tuple[int, ...] | None = None) -> list[StudyRun]:
    """The runs of the study, scene by scene.

    Parameters
    ----------
    scenes : tuple of str
        Scenes under ``cases/``.
    meshes : tuple of int
        Cells per side of the mesh series (square box), coarse to fine; at
        least three, each twice the previous, for Richardson extrapolation.
    middle : int
        The mesh on which the other choices are varied.
    presets : bool
        Include a run of each preset of :mod:`pyanalysis.foam.presets`.
    compared_meshes : tuple of int, optional
        The mesh series of the momentum form and of Euler, which are compared
        with the default's rather than giving the reference; ``meshes`` by
        default.

    Returns
    -------
    list of StudyRun
        Without duplicates: a variation equal to the base run is run once.
    """
    scenes = tuple(check_choice("scene", scene, SCENES) for scene in scenes)
    meshes = tuple(check_integer("meshes", n, 2) for n in meshes)
    if len(meshes) < 3 or any(b != 2 * a for a, b in zip(meshes, meshes[1:])):
        raise ParameterError("meshes", meshes, "three or more sizes, each twice the last")
    middle = check_integer("middle", middle, 2)
    compared = meshes if compared_meshes is None else tuple(
        check_integer("compared_meshes", n, 2) for n in compared_meshes)
    base = dict(BASE_NUMERICS)
    at_middle = base | {"nx": middle, "nz": middle}
    variations: list[tuple[str, str, dict[str, Any]]] = [
        ("mesh", f"{n}x{n}", base | {"nx": n, "nz": n}) for n in meshes]
    variations += [("mesh momentum", f"{n}x{n} momentum",
                    base | MOMENTUM_NUMERICS | {"nx": n, "nz": n}) for n in compared]
    variations += [("mesh Euler", f"{n}x{n} Euler", base | EULER_NUMERICS | {"nx": n, "nz": n})
                   for n in compared]
    variations += [("mesh graded", f"{n}x{n} graded", base | GRADED_NUMERICS | {"nx": n, "nz": n})
                   for n in compared]
    # The time step alone refined: the mesh held, both Courant limits divided
    for scheme, numerics in (("backward", at_middle), ("Euler", at_middle | EULER_NUMERICS)):
        for f in TIME_REFINEMENT:
            variations.append((TIME_SERIES[scheme], f"{scheme} Co/{f}",
                               numerics | {"maxCo": numerics["maxCo"] / f,
                                           "maxAcousticCo": numerics["maxAcousticCo"] / f}))
    for label, numerics in (("Euler, 2 outer", {"timeScheme": "Euler"}),
                            ("backward, 1 outer", {"nOuterCorrectors": 1}),
                            ("backward, 3 outer", {"nOuterCorrectors": 3}),
                            ("CrankNicolson 0.9, momentum form",
                             MOMENTUM_NUMERICS | {"timeScheme": "CrankNicolson",
                                                  "crankNicolsonCoeff": 0.9})):
        variations.append(("time scheme", label, at_middle | numerics))
    # The velocity form's flow limit is at most VELOCITY_FORM_MAX_CO = 1
    for co, aco in ((0.2, 0.8), (0.5, 1.0), (1.0, 4.0), (1.0, 8.0), (1.0, 16.0)):
        variations.append(("Courant", f"Co {co:g} acoustic {aco:g}",
                           at_middle | {"maxCo": co, "maxAcousticCo": aco}))
    # div(phi,U) is the momentum form's: the velocity form's face K is central
    for scheme in ("linearUpwind", "upwind", "linear"):
        variations.append(("convection", f"{scheme}, momentum form",
                           at_middle | MOMENTUM_NUMERICS | {"convectionScheme": scheme}))
    for n in (1, 3):
        variations.append(("correctors", f"nCorrectors {n}", at_middle | {"nCorrectors": n}))
    for scheme in ("upwind", "linear"):
        variations.append(("face density", scheme, at_middle | {"faceDensityScheme": scheme}))
    variations.append(("formulation", "subsonic", at_middle | {"formulation": "subsonic"}))
    for tolerance in (1e-8, 1e-6, 1e-4):
        variations.append(("tolerance", f"solverTolerance {tolerance:g}",
                           at_middle | {"solverTolerance": tolerance}))
    for preset in PRESETS if presets else ():
        variations.append(("preset", preset, preset_parameters(preset)))

    runs: list[StudyRun] = []
    for scene in scenes:
        walled = read_parameters(scene_dir(scene)).sideWalls != "cyclic"
        seen: list[dict[str, Any]] = []
        for group, label, numerics in variations:
            if (group != "preset" and numerics in seen) or (group == "mesh graded"
                                                             and not walled):
                continue
            seen.append(numerics)
            runs.append(StudyRun(scene, group, label, numerics))
    return runs


