"""Reports: figures and tables made from what was measured, apart from measuring.

:mod:`~pyanalysis.reports.scene` (the paper's Fig. 2), :mod:`~pyanalysis.reports.sweep`
and :mod:`~pyanalysis.reports.sweep_figures` (sweeps and onsets against the
theory), :mod:`~pyanalysis.reports.animation` (one period of a case),
:mod:`~pyanalysis.reports.study` (the speed-accuracy table),
:mod:`~pyanalysis.reports.theory` (Fig. 1 and the stability map) and
:mod:`~pyanalysis.reports.snapshot` (a case's fields through VTK's OpenFOAM reader,
as ParaView shows them).
"""
