"""Numerical presets: fast, balanced, accurate.

A preset fixes the numerics of a case (mesh resolution, Courant limits,
schemes, PIMPLE correctors) and nothing of its physics.  It is the one place
where those choices live; ``python -m pyanalysis study`` measured what each
costs and how far its outputs lie from the converged answer (see the study's
table), and :func:`preset_parameters` turns one into the entries of
``caseParameters`` that :func:`pyanalysis.foam.make_case` takes, for a box
of any size.  Pure data: no files.
"""

from __future__ import annotations

import logging
import math
from dataclasses import asdict, dataclass
from typing import Any

from pyanalysis.errors import check_choice, check_positive

__all__ = ["Preset", "PRESETS", "preset_parameters"]

logger = logging.getLogger(__name__)


@dataclass(frozen=True)
class Preset:
    """The numerics of a run.

    Attributes
    ----------
    cells_per_length : float
        Cells per unit length g/omega^2 in x and z (6.4: 64 cells across L = 10).
    maxCo, maxAcousticCo : float
        Flow and acoustic Courant limits of the adaptive time step.
    samplesPerPeriod : int
        The time step never exceeds period/samplesPerPeriod; set low enough
        that the Courant limits, not this cap, decide the step.
    timeScheme : str
        The time derivative: Euler, backward or CrankNicolson.
    nOuterCorrectors : int
        PIMPLE outer iterations per step.
    convectionScheme, faceDensityScheme, formulation : str
        The template's choices for div(phi,U), div(phid,p) and the pressure equation.
    nCorrectors : int
        PIMPLE pressure correctors per step.
    solverTolerance : float
        Normalised residual at which the U and the final p solves stop.
    """

    cells_per_length: float
    maxCo: float
    maxAcousticCo: float
    samplesPerPeriod: int
    timeScheme: str
    nOuterCorrectors: int
    convectionScheme: str
    faceDensityScheme: str
    formulation: str
    nCorrectors: int
    solverTolerance: float


#: The presets, chosen from the speed-accuracy study of the paper's scenes
#: (Gamma = 0.9 and 1.2, R = T = 10, 10 x 10 box, 12 periods, the velocity
#: form; docs/study.md).  All three are on its Pareto front.  ``balanced``
#: takes the template's mesh at maxCo 1, where the flow limit binds (acoustic
#: 4, 8 and 16 give the same outputs to 1e-5): half the steps of 0.5/2.  The
#: cap of 10 steps per period never binds on these meshes.  Each preset's
#: solver tolerance moves the outputs by under 1% of that preset's
#: discretisation error.  The measured errors of each preset: docs/study.md.
PRESETS: dict[str, Preset] = {
    "fast": Preset(cells_per_length=3.2, maxCo=1.0, maxAcousticCo=4.0, samplesPerPeriod=10,
                   timeScheme="backward", nOuterCorrectors=2,
                   convectionScheme="linearUpwind", faceDensityScheme="limitedLinear",
                   formulation="transonic", nCorrectors=2,
                   solverTolerance=1e-4),
    "balanced": Preset(cells_per_length=6.4, maxCo=1.0, maxAcousticCo=4.0, samplesPerPeriod=10,
                       timeScheme="backward", nOuterCorrectors=2,
                       convectionScheme="linearUpwind", faceDensityScheme="limitedLinear",
                       formulation="transonic", nCorrectors=2,
                       solverTolerance=1e-6),
    "accurate": Preset(cells_per_length=12.8, maxCo=0.5, maxAcousticCo=2.0, samplesPerPeriod=10,
                       timeScheme="backward", nOuterCorrectors=2,
                       convectionScheme="linearUpwind", faceDensityScheme="limitedLinear",
                       formulation="transonic", nCorrectors=2,
                       solverTolerance=1e-8),
}


def preset_parameters(name: str, L: float = 10.0, H: float = 10.0,
                      W: float | None = None) -> dict[str, Any]:
    """The ``caseParameters`` entries of preset ``name`` for a box ``L`` wide and ``H`` high.

    Parameters
    ----------
    name : str
        One of :data:`PRESETS`.
    L, H : float
        Box width and height in the paper's units; they set ``nx`` and ``nz``.
    W : float, optional
        The depth of a 3D box; it sets ``ny``.

    Returns
    -------
    dict
        ``nx``, ``nz`` (and ``ny`` for a given ``W``) and the numerical entries, ready for
        :func:`pyanalysis.foam.make_case` (which checks them).
    """
    preset = PRESETS[check_choice("preset", name, tuple(PRESETS))]
    L, H = check_positive("L", L), check_positive("H", H)
    params = asdict(preset)
    resolution = params.pop("cells_per_length")
    # Rounded first, so that 10 x 6.4 gives 64 cells, not 65.
    params["nx"] = max(1, math.ceil(round(L * resolution, 9)))
    params["nz"] = max(1, math.ceil(round(H * resolution, 9)))
    if W is not None:
        params["ny"] = max(1, math.ceil(round(check_positive("W", W) * resolution, 9)))
    logger.debug("preset %s for L = %g, H = %g: %s", name, L, H, params)
    return params
