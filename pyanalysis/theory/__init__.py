"""Linear theory of Hayakawa, Yue & Hong (1995), pure numpy/scipy, no I/O.

Modules
-------
bounce
    The completely inelastic ball: ``t0``, ``t1``, ``tau0``, ``Delta``, ``V_rel``.
stability
    Coefficients of eq. (9), flight-time averages, ``sigma_pm`` (eq. 10),
    ``sigma_eff`` (eq. 11) and its maximum over ``q``.
floquet
    Monodromy matrix and Floquet exponent of eq. (9) without averaging.
onset
    ``Gamma_c`` and ``q_c`` by root finding, for each criterion.
"""

from pyanalysis.theory.bounce import GAMMA_MAX, Bounce, bounce, delta, v_rel
from pyanalysis.theory.floquet import (
    floquet_exponent,
    floquet_multipliers,
    floquet_peak,
    monodromy,
    propagator,
)
from pyanalysis.theory.onset import METHODS, OnsetResult, onset, onset_over_modes
from pyanalysis.theory.stability import (
    Coefficients,
    ModelParameters,
    Peak,
    coefficients,
    flight_averages,
    growth_rate_averaged,
    inhomogeneous_terms,
    maximise_over_q,
    sigma_eff,
    sigma_eff_zero,
    sigma_m,
    sigma_pm,
    sigma_pm_contact,
)

__all__ = [
    "GAMMA_MAX", "Bounce", "bounce", "delta", "v_rel",
    "ModelParameters", "Coefficients", "Peak", "coefficients", "inhomogeneous_terms",
    "flight_averages", "sigma_pm", "sigma_pm_contact", "sigma_eff", "sigma_eff_zero",
    "growth_rate_averaged", "sigma_m", "maximise_over_q",
    "propagator", "monodromy", "floquet_multipliers", "floquet_exponent", "floquet_peak",
    "METHODS", "OnsetResult", "onset", "onset_over_modes",
]
