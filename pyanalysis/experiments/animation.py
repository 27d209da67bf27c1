"""One more period of a finished case, run and read for a film of it.

The period is run anew from the case's last write, in a copy, through the
one runner (:func:`pyanalysis.foam.runner.run_case`) with its parameters
changed and checked by :func:`pyanalysis.foam.case.write_parameters`; the
frames are read through pyvista (float32 is enough for a picture) and
handed to :func:`pyanalysis.reports.animation.draw_period`.
"""

from __future__ import annotations

import logging
import shutil
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from pyanalysis.errors import ParameterError, check_integer
from pyanalysis.foam.case import read_parameters, write_parameters
from pyanalysis.foam.fields import box_field, list_times, read_cells, time_value
from pyanalysis.foam.parameters import CaseParameters
from pyanalysis.foam.runner import run_case

__all__ = ["MAX_FRAMES", "PeriodFrames", "check_frames", "run_period"]

logger = logging.getLogger(__name__)


#: Frames of a film at most: each is a write of the period's run (200 play 25 s at 8 a second)
MAX_FRAMES = 200


def check_frames(frames: int) -> int:
    """``frames`` after checking 2 <= frames <= :data:`MAX_FRAMES`."""
    frames = check_integer("frames", frames, 2)
    if frames > MAX_FRAMES:
        raise ParameterError("frames", frames, f"2 <= frames <= {MAX_FRAMES}",
                             "each frame is a write of the period's run")
    return frames


@dataclass(frozen=True)
class PeriodFrames:
    """The frames of one period of a case.

    Attributes
    ----------
    params : CaseParameters
        The case's parameters (box, mesh, drive, period).
    start : float
        The period's start, in drive periods.
    times : list of float
        The frames' times.
    density, velocity : list of ndarray
        rho as ``(nz, nx)`` and U as ``(nz, nx, 3)`` at each frame.
    """

    params: CaseParameters
    start: float
    times: list[float]
    density: list[NDArray[np.float32]]
    velocity: list[NDArray[np.float32]]


def run_period(case: Path, work_root: Path, frames: int = 16) -> PeriodFrames:
    """Run one more period of a finished case with a write every ``1/frames`` of it.

    The case's last written state is copied to ``work_root/<case name>``
    (made anew) and run from there; the case itself is not touched.
    """
    frames = check_frames(frames)
    work = work_root / case.name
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
    begin = time_value(case, last)
    start = begin / params.period
    write_parameters(work, periods=round(start) + 1, writeEvery=1.0 / frames)
    run_case(work)
    times = [t for t in (time_value(work, name) for name in list_times(work)) if t > begin + 1e-9]
    cells = [read_cells(work, t) for t in times]
    return PeriodFrames(params, start, times,
                        [box_field(c["rho"], params.nx, params.nz) for c in cells],
                        [box_field(c["U"], params.nx, params.nz) for c in cells])
