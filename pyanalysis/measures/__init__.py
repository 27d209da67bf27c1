"""Measures of a finished run, from what its function objects and field files hold.

:mod:`~pyanalysis.measures.scene` measures what the paper's Fig. 2 shows;
:mod:`~pyanalysis.measures.sweep` adds the growth of a seeded perturbation
and the cost, for the cases of a sweep.
"""
