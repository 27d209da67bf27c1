"""The compiled banded LU and solve against LAPACK's (scipy), whose algorithm it repeats."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.linalg.lapack import dgbtrf, dgbtrs

from pyanalysis.errors import ParameterError
from pyanalysis.pde.banded import band_system, factorise, regular_factors, solve


def random_band(kl: int, ku: int, n: int, seed: int) -> np.ndarray:
    """A band matrix whose diagonal is not the largest entry of its column, so
    that partial pivoting interchanges rows."""
    rng = np.random.default_rng(seed)
    system = band_system(kl, ku, n)
    system[kl:] = rng.standard_normal((kl + ku + 1, n))
    return system


@pytest.mark.parametrize("kl, ku, n", [(2, 2, 3167), (3, 3, 950), (1, 2, 7), (0, 1, 5),
                                       (3, 3, 4), (2, 2, 1), (3, 1, 40)])
def test_factors_and_solutions_are_lapack_s(kl: int, ku: int, n: int) -> None:
    system = random_band(kl, ku, n, seed=n)
    reference, reference_pivots, reference_info = dgbtrf(system.copy(order="F"), kl, ku)
    lu, pivots, info = factorise(system, kl, ku)
    assert info == reference_info == 0
    # scipy gives LAPACK's pivots 0-based; these are LAPACK's own, 1-based
    np.testing.assert_array_equal(pivots, reference_pivots + 1)
    if kl > 0:
        assert np.any(pivots != np.arange(1, n + 1)) or n < 3
    scale = np.abs(reference).max()
    np.testing.assert_allclose(lu, reference, rtol=0, atol=1e-13 * scale)

    rhs = np.random.default_rng(n + 1).standard_normal(n)
    kept = rhs.copy()
    x = solve(lu, pivots, kl, ku, rhs)
    np.testing.assert_array_equal(rhs, kept)
    expected, _ = dgbtrs(reference, kl, ku, rhs, reference_pivots)
    np.testing.assert_allclose(x, expected, rtol=0, atol=1e-11 * np.abs(expected).max())


def test_the_solution_solves_the_system() -> None:
    kl = ku = 3
    n = 600
    system = random_band(kl, ku, n, seed=3)
    dense = np.zeros((n, n))
    for j in range(n):
        for i in range(max(0, j - ku), min(n, j + kl + 1)):
            dense[i, j] = system[kl + ku + i - j, j]
    rhs = np.arange(n, dtype=float)
    x = solve(*factorise(system, kl, ku)[:2], kl, ku, rhs)
    assert np.abs(dense @ x - rhs).max() < 1e-9 * np.abs(rhs).max() * np.linalg.cond(dense, 1)


def test_a_zero_pivot_is_reported_as_lapack_reports_it() -> None:
    system = random_band(2, 2, 10, seed=5)
    system[2:, 4] = 0.0  # column 4 of A is zero: U[4, 4] = 0
    _, _, reference_info = dgbtrf(system.copy(order="F"), 2, 2)
    assert factorise(system, 2, 2)[2] == reference_info == 5


def test_a_singular_stage_matrix_names_the_argument_it_came_from() -> None:
    system = random_band(2, 2, 9, seed=3)
    system[2:, 4] = 0.0
    with pytest.raises(ParameterError, match=r"base = .*U\[4, 4\] = 0"):
        regular_factors(system, 2, 2, "base")
    lu, pivots = regular_factors(random_band(2, 2, 9, seed=3), 2, 2, "base")
    assert lu.shape == (7, 9) and pivots.shape == (9,)


def test_storage_that_is_not_lapack_s_is_refused() -> None:
    with pytest.raises(TypeError, match="Fortran-ordered float64"):
        factorise(np.zeros((7, 10)), 2, 2)
    lu, pivots, _ = factorise(random_band(2, 2, 10, seed=6), 2, 2)
    with pytest.raises(ValueError, match="2 kl \\+ ku \\+ 1 = 10 rows"):
        solve(lu, pivots, 3, 3, np.ones(10))
    with pytest.raises(ValueError, match="b must hold 10 doubles"):
        solve(lu, pivots, 2, 2, np.ones(11))
