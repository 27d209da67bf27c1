"""pyanalysis: cases, sweeps and the linear theory of granular convection.

The model is that of Hayakawa, Yue & Hong, Phys. Rev. Lett. 75, 2328 (1995),
in units ``g = omega = 1``.  The names here are the ones a script needs:

- a case: :class:`CaseParameters` (the checked ``caseParameters``),
  :func:`make_case`, :func:`run_case`, :func:`measure_case`;
- many cases: :class:`Seed`, :func:`case_settings`, :func:`run_sweep`,
  :func:`run_onset_search`, :func:`read_results`;
- the full equations' linear stability: :class:`BedParameters`,
  :class:`Grid`, :func:`pde_stability`, :func:`pde_onset`;
- the paper's theory: :func:`bounce`, :class:`ModelParameters`,
  :func:`sigma_eff`, :func:`onset`, :func:`floquet_exponent`, ...;
- physical units: :func:`to_dimensionless`, :func:`to_physical`;
- the errors (:mod:`pyanalysis.errors`), each with the command line's exit status.

Importing it needs neither OpenFOAM nor matplotlib; running a case needs
``./Allwmake``.  ``examples/first_sweep.py`` is a whole script:

>>> import pyanalysis as pa
>>> settings = pa.case_settings(mesh=(16, 16), periods=8)
>>> summary = pa.run_sweep({"Gamma": [1.0, 1.2]}, "runs/first_sweep", settings)  # doctest: +SKIP
"""

__version__ = "0.1.0"

from pyanalysis.analysis.seeding import Seed
from pyanalysis.campaign.onset import run_onset_search
from pyanalysis.campaign.plan import case_settings
from pyanalysis.campaign.results import read_results
from pyanalysis.campaign.sweep import run_sweep
from pyanalysis.errors import (
    CaseFailed,
    CorruptData,
    FoamNotBuilt,
    FolderBusy,
    Interrupted,
    ParameterError,
    PyanalysisError,
    RunFailed,
)
from pyanalysis.foam.case import make_case
from pyanalysis.foam.parameters import CaseParameters
from pyanalysis.foam.runner import run_case
from pyanalysis.measures.sweep import measure_case
from pyanalysis.pde.params import BedParameters, Grid
from pyanalysis.pde.stability import pde_onset, pde_stability
from pyanalysis.theory import (
    GAMMA_MAX,
    Bounce,
    ModelParameters,
    OnsetResult,
    Peak,
    bounce,
    floquet_exponent,
    onset,
    onset_over_modes,
    sigma_eff,
    sigma_m,
    sigma_pm,
)
from pyanalysis.units import DimensionlessSetup, PhysicalSetup, to_dimensionless, to_physical

__all__ = [
    "__version__",
    # a case
    "CaseParameters",
    "make_case",
    "run_case",
    "measure_case",
    # many cases
    "Seed",
    "case_settings",
    "run_sweep",
    "run_onset_search",
    "read_results",
    # the full equations' linear stability
    "BedParameters",
    "Grid",
    "pde_stability",
    "pde_onset",
    # the paper's theory
    "GAMMA_MAX",
    "Bounce",
    "bounce",
    "ModelParameters",
    "sigma_pm",
    "sigma_eff",
    "Peak",
    "sigma_m",
    "floquet_exponent",
    "OnsetResult",
    "onset",
    "onset_over_modes",
    # physical units
    "PhysicalSetup",
    "DimensionlessSetup",
    "to_dimensionless",
    "to_physical",
    # errors
    "PyanalysisError",
    "ParameterError",
    "CorruptData",
    "FolderBusy",
    "RunFailed",
    "FoamNotBuilt",
    "CaseFailed",
    "Interrupted",
]
