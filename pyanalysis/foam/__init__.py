"""Cases of the OpenFOAM solver: their parameters, making, running and reading.

- :mod:`~pyanalysis.foam.parameters`: :class:`CaseParameters`, the typed and
  checked ``caseParameters``, with the one table of ranges;
- :mod:`~pyanalysis.foam.case`: make a case from the template, read and
  change its parameters;
- :mod:`~pyanalysis.foam.runner` and :mod:`~pyanalysis.foam.executors`: the
  one case runner, and where it runs a case;
- :mod:`~pyanalysis.foam.logs`, :mod:`~pyanalysis.foam.fields`,
  :mod:`~pyanalysis.foam.mesh`, :mod:`~pyanalysis.foam.tables`: what a run
  wrote.

Running needs ``./Allwmake`` to have built the solver; making and reading
need only the files.
"""

from pyanalysis.foam.case import make_case, read_parameters, template_parameters, write_parameters
from pyanalysis.foam.environment import solver_available
from pyanalysis.foam.executors import Executor, LocalExecutor
from pyanalysis.foam.fields import (
    box_field,
    list_times,
    read_cells,
    read_field,
    time_value,
    write_internal_field,
)
from pyanalysis.foam.parameters import CaseParameters, check_parameters
from pyanalysis.foam.runner import Run, run_case
from pyanalysis.foam.tables import TimeSeries, read_extrema, read_probes, read_total_mass

__all__ = [
    "CaseParameters",
    "check_parameters",
    "make_case",
    "read_parameters",
    "template_parameters",
    "write_parameters",
    "Executor",
    "LocalExecutor",
    "Run",
    "run_case",
    "solver_available",
    "TimeSeries",
    "box_field",
    "list_times",
    "time_value",
    "read_cells",
    "read_extrema",
    "read_field",
    "read_probes",
    "read_total_mass",
    "write_internal_field",
]
