"""Solver tests: real vibratedBedFoam runs on coarse meshes and short times."""

from __future__ import annotations

import pytest

from pyanalysis.foam import solver_available

pytestmark = pytest.mark.solver


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    if solver_available():
        return
    skip = pytest.mark.skip(reason="vibratedBedFoam is not built: run ./Allwmake")
    for item in items:
        if "tests/solver" in str(item.fspath):
            item.add_marker(skip)

