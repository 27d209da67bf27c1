"""The model's own linear stability: the full PDE about its x-uniform periodic state.

:mod:`~pyanalysis.pde.params` (the bed and the grid that resolves it),
:mod:`~pyanalysis.pde.scheme` (staggered finite volumes, TR-BDF2, Newton with
banded Jacobians), :mod:`~pyanalysis.pde.base` (the periodic state),
:mod:`~pyanalysis.pde.floquet` (the linearised one-period map, ARPACK),
:mod:`~pyanalysis.pde.stability` (exponents per mode, onset),
:mod:`~pyanalysis.pde.doubling` (tall boxes: where the period-one state is
lost, and growth along a state that does not repeat) and
:mod:`~pyanalysis.pde.maps` (exponents over a plane of parameters, beside the
paper's theory).  Pure numpy/scipy: no files, no OpenFOAM.
"""
