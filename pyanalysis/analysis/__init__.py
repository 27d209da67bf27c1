"""Analysis of arrays: pure numpy/scipy, no files, no OpenFOAM.

:mod:`~pyanalysis.analysis.flow` (tone, stream function, rolls, Mach number),
:mod:`~pyanalysis.analysis.growth` (the seeded mode's signal and its
exponential window), :mod:`~pyanalysis.analysis.convergence` (Richardson,
observed order, Pareto front), :mod:`~pyanalysis.analysis.onset_search` (the
propose/record search for an onset) and :mod:`~pyanalysis.analysis.seeding`
(the shapes of a seeded perturbation).
"""
