"""Floquet multipliers of the 2D periodic state, with the solver as the one-period map.

With no-slip side walls the bouncing state is not x-uniform (the walls drive
a circulation), so :mod:`pyanalysis.pde.floquet` does not apply.  Its
periodic state is the solver's own: a long run settles onto it.  The
derivative of the solver's one-period map there is the matrix whose
eigenvalues are the Floquet multipliers; its product with a vector is

    M v = (Phi(x0 + eps v) - Phi(x0)) / eps,

two one-period runs from the settled state x0 and from a perturbed one, and
ARPACK (:func:`scipy.sparse.linalg.eigs`) finds the leading eigenvalues from
such products alone, as the stability studies of periodic flows do with
their time-steppers.

Each product is a fresh case (made from the template, run by the one runner
:func:`pyanalysis.foam.runner.run_case`) whose initial fields are the
perturbed state; every run starts the same way (the template's first small
Euler step, face fluxes from the cell fields), so the map is the same
function of its initial fields in every product.  The linear solves are
converged (every pressure solve to the final tolerance, 1e-12) and the fields
written to 17 digits, so that a perturbation of 1e-7 of the state is resolved
to about 1e-5 of itself.  A state is (rho, U_x/c, U_z/c) in every cell.  For
a box mirror-symmetric about x = L/2 (no-slip or slip sides) the map keeps
perturbations odd or even about it, and ``symmetry`` restricts it to one
class: ``odd``, the symmetry-breaking perturbations that a seed odd about
L/2 excites, is the default.
"""

from __future__ import annotations

import logging
import math
import shutil
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.sparse.linalg import LinearOperator, eigs

from pyanalysis import jsonout
from pyanalysis.campaign.lock import campaign_lock
from pyanalysis.errors import (
    ParameterError,
    check_choice,
    check_in_range,
    check_integer,
    check_positive,
)
from pyanalysis.foam.case import check_case_path, make_case, read_parameters, template_parameters
from pyanalysis.foam.fields import list_times, read_field, write_internal_field
from pyanalysis.foam.parameters import CaseParameters
from pyanalysis.foam.runner import run_case
from pyanalysis.jsonout import output_folder

__all__ = ["SYMMETRIES", "MAX_COUNT", "SolverFloquet", "ordered_multipliers", "solver_floquet"]

logger = logging.getLogger(__name__)

Array = NDArray[np.float64]

SYMMETRIES = ("odd", "even", "none")
#: Multipliers at most: ARPACK takes several products (one solver period each) per one.
MAX_COUNT = 20

#: Converged linear solves: the first pressure corrector too, to the final tolerance.
_CONVERGED = {"solverTolerance": 1e-12}


@dataclass(frozen=True)
class SolverFloquet:
    """The leading Floquet multipliers of the solver's periodic state.

    Attributes
    ----------
    multipliers : tuple of complex
        By decreasing modulus (a complex pair once, with positive imaginary part).
    exponents : tuple of float
        ln|mu|/(2 pi) per unit time of each.
    kinds : tuple of str
        ``real positive``, ``real negative`` or ``complex``.
    products : int
        One-period runs that Arnoldi used (besides the two of the base).
    epsilon : float
        The perturbation's size in the state's maximum norm.
    settle_change : float
        max |Phi(x0) - x0| over max |x0|: how nearly the settled state repeats
        under the map (a distance from the periodic state, and so a bound on
        the error of the linearisation's base).
    """

    multipliers: tuple[complex, ...]
    exponents: tuple[float, ...]
    kinds: tuple[str, ...]
    products: int
    epsilon: float
    settle_change: float


def _mirror(nx: int, nz: int) -> Callable[[Array], Array]:
    """The mirror x -> L - x of a state (rho, U_x, U_z per cell, x fastest)."""
    def mirror(state: Array) -> Array:
        fields = state.reshape(3, nz, nx)[:, :, ::-1].copy()
        fields[1] *= -1.0  # U_x changes sign under the mirror
        return fields.ravel()
    return mirror


def ordered_multipliers(values: Iterable[complex]) -> tuple[complex, ...]:
    """Eigenvalues of a real map by decreasing modulus, a complex pair once, as ``a + bi``, b > 0.

    ARPACK may return one member of a pair, either one: the map is real, so
    its conjugate is a multiplier too.
    """
    ordered: list[complex] = []
    for mu in sorted((complex(v) for v in values), key=lambda v: (-abs(v), -abs(v.imag))):
        mu = complex(mu.real, abs(mu.imag))
        if not any(abs(m - mu) <= 1e-6 * abs(mu) for m in ordered):
            ordered.append(mu)
    return tuple(ordered)


def _state(case: Path, time_name: str, sound: float) -> Array:
    rho = read_field(case, time_name, "rho")
    velocity = read_field(case, time_name, "U")
    return np.concatenate([rho, velocity[:, 0] / sound, velocity[:, 2] / sound])


def solver_floquet(out: str | Path, parameters: Mapping[str, Any], settle_periods: float = 20,
                   count: int = 4, epsilon: float = 1e-7, symmetry: str = "odd",
                   tolerance: float = 1e-5,
                   progress: Callable[[int, float], None] | None = None) -> SolverFloquet:
    """The leading multipliers of the solver's one-period map about its settled state.

    Parameters
    ----------
    out : path
        Folder of the runs (the settled run, the base period, one case per
        product, the latest kept) and of ``floquet.json``.
    parameters : mapping
        caseParameters entries that differ from the template (physics and
        numerics); a 2D box.
    settle_periods : float
        Length of the run that settles onto the periodic state.
    count : int
        Multipliers wanted.
    epsilon : float
        Size of the perturbation, in the state's maximum norm.
    symmetry : {"odd", "even", "none"}
        The perturbations about x = L/2 (``none`` for periodic sides).
    tolerance : float
        ARPACK's relative accuracy; the products are not more accurate than
        about 1e-5.
    progress : callable, optional
        Called with the number of products so far and the last one's norm.

    Returns
    -------
    SolverFloquet

    Raises
    ------
    ParameterError
        Before any run: for a parameter out of range, ``count`` above the
        state's size 3 nx nz less two (ARPACK's limit), ``out`` that is not a
        folder that can be written, or one that holds the settled run of
        other parameters.

    Notes
    -----
    A call stopped (Ctrl-C, SIGTERM) stops its run; a call again into the
    same ``out`` continues the settling run from its last whole write (or
    takes it as it is, if it ended) and does the periods after it again.
    """
    if not isinstance(parameters, Mapping):
        raise ParameterError("parameters", parameters, "a mapping of caseParameters entries")
    symmetry = check_choice("symmetry", symmetry, SYMMETRIES)
    count = check_integer("count", count, 1)
    if count > MAX_COUNT:
        raise ParameterError("count", count, f"1 <= count <= {MAX_COUNT}",
                             "each multiplier costs several solver runs of a period")
    epsilon = check_positive("epsilon", epsilon)
    settle_periods = check_positive("settle_periods", settle_periods)
    tolerance = check_in_range("tolerance", tolerance, 0.0, 1.0, low_inclusive=True,
                               reason="ARPACK's relative accuracy; 0 is the machine's")
    out = check_case_path(out, "out")
    base_params = dict(parameters) | _CONVERGED
    settle = base_params | {"periods": settle_periods, "averageFrom": 0,
                            "writeEvery": settle_periods}
    template = template_parameters().replace(**settle)
    if template.periodic and symmetry != "none":
        raise ParameterError("symmetry", symmetry, "none for cyclic sides",
                             "a periodic box has no mirror plane at x = L/2 of its own")
    if template.three_d:
        raise ParameterError("box", "threeD", "twoD")
    n = 3 * template.nx * template.nz
    if count > n - 2:
        raise ParameterError("count", count, f"1 <= count <= {n - 2}",
                             "ARPACK finds at most the state's size (3 nx nz) less two")
    out = output_folder(out, "out")
    with campaign_lock(out, "out", "a solver Floquet analysis"):
        return _solver_floquet(out, parameters, base_params, settle, template, settle_periods,
                               count, epsilon, symmetry, tolerance, progress)


def _solver_floquet(out: Path, parameters: Mapping[str, Any], base_params: dict[str, Any],
                    settle: dict[str, Any], template: CaseParameters, settle_periods: float,
                    count: int, epsilon: float, symmetry: str, tolerance: float,
                    progress: Callable[[int, float], None] | None) -> SolverFloquet:
    """:func:`solver_floquet` once its input is checked, in the folder it holds."""
    if (out / "settled").exists():
        if read_parameters(out / "settled") != template:
            raise ParameterError("out", str(out), "a new folder, or one of a call with the "
                                 "same parameters", f"{out / 'settled'} settles other ones")
        logger.info("continuing the settling run in %s", out / "settled")
    else:
        make_case(out / "settled", **settle)

    def fresh(name: str, periods: float, state: Array | None) -> Path:
        case = out / name
        if case.exists():
            shutil.rmtree(case)
        made = make_case(case, **(base_params | {"periods": periods, "averageFrom": 0,
                                                 "writeEvery": periods}))
        control = made / "system" / "fvSolution"
        control.write_text(control.read_text().replace("relTol          0.01;",
                                                       "relTol          0;"))
        dictionary = made / "system" / "controlDict"
        dictionary.write_text(dictionary.read_text().replace("writePrecision  12;",
                                                             "writePrecision  17;", 1))
        if state is not None:
            rho, ux, uz = state.reshape(3, -1)
            write_internal_field(made, "rho", rho)
            write_internal_field(made, "U", np.column_stack([ux, np.zeros_like(ux), uz]) * sound)
        return made

    nx, nz = template.nx, template.nz
    sound = math.sqrt(template.T)
    mirror = _mirror(nx, nz)
    if symmetry == "none":
        def project(v: Array) -> Array:
            return v
    else:
        sign = -1.0 if symmetry == "odd" else 1.0

        def project(v: Array) -> Array:
            return 0.5 * (v + sign * mirror(v))

    run_case(out / "settled", resume=True)
    settled = _state(out / "settled", list_times(out / "settled")[-1], sound)
    period_runs = {"done": 0}

    def one_period(name: str, state: Array) -> Array:
        case = fresh(name, 1, state)
        run_case(case)
        return _state(case, list_times(case)[-1], sound)

    base_end = one_period("base", settled)
    settle_change = float(np.max(np.abs(base_end - settled)) / np.max(np.abs(settled)))

    def product(v: Array) -> Array:
        v = project(np.asarray(v, dtype=float).ravel())
        norm = float(np.max(np.abs(v)))
        if norm == 0:
            return v
        result = project(one_period("product", settled + epsilon * v / norm) - base_end)
        period_runs["done"] += 1
        if progress is not None:
            progress(period_runs["done"], norm)
        return result * norm / epsilon

    n = settled.size
    start = project(np.random.default_rng(7).standard_normal(n))
    values = eigs(LinearOperator((n, n), matvec=product, dtype=float), k=count, which="LM",
                  tol=tolerance, v0=start, ncv=min(n - 1, max(2 * count + 1, 12)),
                  return_eigenvectors=False)
    ordered = ordered_multipliers(values)
    kinds = tuple(("complex" if abs(mu.imag) > 1e-6 * abs(mu) else
                   "real positive" if mu.real > 0 else "real negative") for mu in ordered)
    result = SolverFloquet(tuple(ordered), tuple(math.log(abs(mu)) / (2 * math.pi)
                                                 for mu in ordered),
                           kinds, period_runs["done"], epsilon, settle_change)
    jsonout.write(out / "floquet.json", {
        "parameters": dict(parameters), "settle_periods": settle_periods,
        "symmetry": symmetry, "epsilon": epsilon, "settle_change": settle_change,
        "products": result.products,
        "multipliers": [{"abs": abs(mu), "arg": math.atan2(mu.imag, mu.real),
                         "exponent": e, "kind": k}
                        for mu, e, k in zip(ordered, result.exponents, kinds)]})
    logger.info("solver Floquet: leading exponent %.5f (%s) from %d products",
                result.exponents[0], kinds[0], result.products)
    return result
