"""Banded LU factors and solves for the stage matrices of the PDE.

LAPACK's dgbtrf and dgbtrs, as the compiled :mod:`pyanalysis.pde._banded`
runs them: the same operations in the same order, in LAPACK's band storage,
without the BLAS call a column that dominates LAPACK's time for a matrix with
2-3 diagonals either side (two to four times as fast, docs/performance.md).

A system is held as LAPACK holds it: ``2 kl + ku + 1`` rows by ``n`` columns
in Fortran order, ``A[i, j]`` in row ``kl + ku + i - j`` of column ``j``, the
first ``kl`` rows left for the fill-in of the row interchanges.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from pyanalysis.errors import ParameterError
from pyanalysis.pde import _banded

Array = NDArray[np.float64]
Pivots = NDArray[np.intc]
#: A matrix's LU factors in band storage and its row interchanges
Factors = tuple[Array, Pivots]


def band_system(kl: int, ku: int, n: int) -> Array:
    """Zeros in the shape and order that :func:`factorise` takes."""
    return np.zeros((2 * kl + ku + 1, n), order="F")


def factorise(system: Array, kl: int, ku: int) -> tuple[Array, Pivots, int]:
    """LU factors with partial pivoting of a banded matrix, in place.

    Parameters
    ----------
    system : array, shape (2 kl + ku + 1, n), Fortran order, float64
        The matrix in band storage (:func:`band_system`); overwritten by its
        factors.
    kl, ku : int
        Diagonals below and above the main one.

    Returns
    -------
    lu : array
        ``system``, now holding the factors.
    pivots : array of int32
        The row interchanges, 1-based, as LAPACK's.
    info : int
        0, or ``j + 1`` where ``U[j, j]`` is exactly zero (LAPACK's info).
    """
    if system.dtype != np.float64 or not system.flags.f_contiguous or system.ndim != 2:
        raise TypeError("system must be a Fortran-ordered float64 array (band_system)")
    pivots = np.empty(system.shape[1], dtype=np.intc)
    info = _banded.factorise(system.T, kl, ku, pivots)
    return system, pivots, info


def regular_factors(system: Array, kl: int, ku: int, source: str) -> Factors:
    """:func:`factorise`'s factors of a matrix built from the argument ``source``;
    a ParameterError naming it where a pivot is zero, since a stage matrix
    I - c J is singular only for a state no step can take."""
    lu, pivots, info = factorise(system, kl, ku)
    if info != 0:
        raise ParameterError(source, "a stage matrix", "a regular system",
                             f"a zero pivot, U[{info - 1}, {info - 1}] = 0")
    return lu, pivots


def solve(lu: Array, pivots: Pivots, kl: int, ku: int, rhs: Array) -> Array:
    """The solution x of A x = rhs from A's :func:`factorise` factors."""
    x = np.array(rhs, dtype=np.float64)
    _banded.solve(lu.T, kl, ku, pivots, x)
    return x
