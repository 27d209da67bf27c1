"""Markers that follow from where a test lives and what it needs.

Every test under ``tests/solver`` runs the compiled solver and is marked
``solver`` here; a module elsewhere that runs it marks itself with
``pytestmark = pytest.mark.solver``.  Without a build those tests are
skipped with the reason, so ``-m "not solver"`` is the fast subset and
``-m solver`` selects exactly the tests that need ``./Allwmake``.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from pyanalysis.foam import solver_available

SOLVER_TESTS = Path(__file__).parent / "solver"


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    # A conftest's pytestmark marks nothing; a mark added here is seen by -m,
    # whose own hook runs after this one.
    for item in items:
        if SOLVER_TESTS in item.path.parents:
            item.add_marker(pytest.mark.solver)
    if solver_available():
        return
    skip = pytest.mark.skip(reason="vibratedBedFoam is not built: run ./Allwmake")
    for item in items:
        if item.get_closest_marker("solver"):
            item.add_marker(skip)
