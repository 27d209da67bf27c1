"""Cases of the OpenFOAM solver: make, run, read.

Everything here needs ``./Allwmake`` to have built the solver, except
:func:`make_case` and the readers, which need only the files.
"""

from pyanalysis.foam.case import (
    BOXES,
    SIDE_WALLS,
    CaseFailed,
    allrun_command,
    check_parameters,
    fatal_message,
    make_case,
    read_parameters,
    run_case,
    run_failure,
)
from pyanalysis.foam.environment import FoamNotBuilt, solver_available
from pyanalysis.foam.fields import write_internal_field
from pyanalysis.foam.read import (
    TimeSeries,
    box_field,
    list_times,
    read_cells,
    read_field,
    read_probes,
    read_total_mass,
)

__all__ = [
    "BOXES",
    "SIDE_WALLS",
    "CaseFailed",
    "FoamNotBuilt",
    "TimeSeries",
    "allrun_command",
    "box_field",
    "check_parameters",
    "fatal_message",
    "list_times",
    "make_case",
    "read_cells",
    "read_field",
    "read_parameters",
    "read_probes",
    "read_total_mass",
    "run_case",
    "run_failure",
    "solver_available",
    "write_internal_field",
]
