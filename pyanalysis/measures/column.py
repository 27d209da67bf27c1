"""Measure the solver's x-uniform column against the PDE's periodic state.

Between periodic (or slip) side walls the solver's bouncing state is
x-uniform, the state that :func:`pyanalysis.pde.base.periodic_state`
resolves in 1D.  The three outputs compared are those of
:meth:`pyanalysis.pde.base.BaseState.summary`, over the run's last
two periods, once the column repeats: the largest density ratio
max(rho)/min(rho) of an instant, the largest density (the landing layer's),
the largest Mach number max|U|/c(min rho),
and the amplitude and phase (to sin t) of the drive-frequency tone of v_z at
the box centre.
"""

from __future__ import annotations

from pathlib import Path
from typing import TypedDict

import numpy as np

from pyanalysis.analysis.flow import dominant_tone, mach_number
from pyanalysis.foam.case import read_parameters
from pyanalysis.foam.tables import read_extrema, read_probes

__all__ = ["ColumnMeasures", "measure_column"]

#: Periods at the end of the run that the measures take
MEASURED_PERIODS = 2


class ColumnMeasures(TypedDict):
    """The column's outputs, named as the PDE's summary names them."""

    density_ratio: float
    max_density: float
    mach: float
    probe_amplitude: float
    probe_phase: float
    cells_z: int


def measure_column(run_dir: str | Path) -> ColumnMeasures:
    """The column's density ratio, Mach number and centre-probe tone over its last periods.

    Parameters
    ----------
    run_dir : path
        A finished run of at least three periods.
    """
    run_dir = Path(run_dir)
    params = read_parameters(run_dir)
    omega, period = params.omega, params.period
    t_start = (params.periods - MEASURED_PERIODS) * period

    probes = read_probes(run_dir, "U")
    centre = probes.nearest(params.width / 2, params.height / 2)
    tone = dominant_tone(probes.time * omega, probes.values[:, centre, 2],
                         t_start=t_start * omega)

    extrema = read_extrema(run_dir)
    last = extrema[extrema[:, 0] >= t_start]
    mach = mach_number(last[:, 2], last[:, 3], params.temperature, params.b)
    return ColumnMeasures(density_ratio=float(np.max(last[:, 4] / last[:, 3])),
                          max_density=float(np.max(last[:, 4])),
                          mach=float(np.max(mach)),
                          probe_amplitude=tone.amplitude, probe_phase=tone.phase,
                          cells_z=params.nz)
