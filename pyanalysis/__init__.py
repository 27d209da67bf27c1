"""pyanalysis: cases, sweeps and the linear theory of granular convection.

The model is that of Hayakawa, Yue & Hong, Phys. Rev. Lett. 75, 2328 (1995),
in units ``g = omega = 1``.  The top level re-exports the small typed API of
the linear theory, the unit conversion and the error hierarchy; importing
it needs neither OpenFOAM nor matplotlib.
"""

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
    "PyanalysisError",
    "ParameterError",
    "CorruptData",
    "FolderBusy",
    "RunFailed",
    "FoamNotBuilt",
    "CaseFailed",
    "Interrupted",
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
    "PhysicalSetup",
    "DimensionlessSetup",
    "to_dimensionless",
    "to_physical",
]
