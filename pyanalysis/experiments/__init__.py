"""What is run: the paper's scenes, the hard cases, the solver's own Floquet
multipliers, the speed-accuracy study and one period of a case as a film.

:mod:`~pyanalysis.experiments.scenes`, :mod:`~pyanalysis.experiments.extremes`,
:mod:`~pyanalysis.experiments.solver_floquet`,
:mod:`~pyanalysis.experiments.study` and
:mod:`~pyanalysis.experiments.animation`: each makes cases, runs them through
the one runner and measures them; drawing is left to :mod:`pyanalysis.reports`.
"""
