"""The speed-accuracy study: what each numerical choice costs and what it gains.

For each of the paper's scenes the study runs one family of cases that differ
only in their numerics (see :func:`~pyanalysis.experiments.study.plan.study_plan`): a mesh series at fixed
Courant limits (each mesh halves the cell and, through the Courant limits,
the time step: a refinement in space and time together) for the default
numerics and for the first-order Euler step; at a middle mesh the time step
alone refined (both Courant limits divided by 2, 4, 8) for both; the other
time schemes and outer correctors; the Courant limits, the convection scheme
of div(phi,U), the PIMPLE correctors, the face-density scheme of the
transonic pressure equation, the pressure formulation and the solver
tolerance; and the presets of :mod:`pyanalysis.foam.presets`.  Every run
measures, over the same window of drive periods after the same spin-up:

- the centre probe's v_z: amplitude and phase of its drive-frequency tone;
- the mean-flow amplitude A (max |stream function| of the mean mass flux);
- the growth of A from one period's average to the next (per period);
- the largest relative deviation of the total mass;
- the solver's CPU time, the wall time of the whole Allrun (mesh and
  solver), steps and cell-steps per CPU second.

The reference of each output is the Richardson extrapolation of the default
numerics' three finest meshes, refined in space and time together, when they
converge monotonically with an observed order between 0.5 and 4, else the
finest run, which is the finest in both (:func:`pyanalysis.analysis.convergence.richardson`);
errors are against it.  The headline error of a run is the largest of the
relative errors of the probe amplitude and of A and the phase error in
radians (for a sine, a phase error d changes the signal by d relative to its
amplitude).  The default window, periods 8-12, measures the drive-locked
state that the scenes settle to (A per window is constant to 1e-6 after
about 10 periods), where a time error does not accumulate from the start.

Modules: :mod:`~pyanalysis.experiments.study.plan` (the runs), :mod:`~pyanalysis.experiments.study.run`
(a campaign per scene and the measures of a run),
:mod:`~pyanalysis.experiments.study.analysis` (errors, orders, Pareto fronts; pure);
:mod:`pyanalysis.reports.study` writes the table and the figure.
"""

from pyanalysis.experiments.study.analysis import OUTPUTS, analyse_study
from pyanalysis.experiments.study.plan import (
    BASE_NUMERICS,
    EULER_NUMERICS,
    TIME_REFINEMENT,
    StudyRun,
    mesh_series,
    study_plan,
)
from pyanalysis.experiments.study.run import measure_run, run_study

__all__ = [
    "StudyRun",
    "BASE_NUMERICS",
    "EULER_NUMERICS",
    "TIME_REFINEMENT",
    "OUTPUTS",
    "mesh_series",
    "study_plan",
    "measure_run",
    "run_study",
    "analyse_study",
]
