"""Markers that follow from where a test lives and what it needs.

Every test under ``tests/solver`` runs the compiled solver and is marked
``solver`` here; a module elsewhere that runs it marks itself with
``pytestmark = pytest.mark.solver``.  Without a build those tests are
skipped with the reason, so ``-m "not solver"`` is the fast subset and
``-m solver`` selects exactly the tests that need ``./Allwmake``.
"""

from __future__ import annotations

import subprocess
from collections.abc import Callable, Iterator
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


@pytest.fixture
def tmpfs(tmp_path: Path) -> Iterator[Callable[[str], Path]]:
    """``tmpfs(size)`` mounts a tmpfs of ``size`` (``"1m"``) under ``tmp_path`` (as root;
    skipped otherwise), to fill or make read-only; unmounted afterwards."""
    mounted: list[Path] = []

    def mount(size: str) -> Path:
        disk = tmp_path / f"disk{len(mounted)}"
        disk.mkdir()
        if subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={size}", "tmpfs", str(disk)],
                          capture_output=True).returncode:
            pytest.skip("cannot mount a tmpfs here (needs root)")
        mounted.append(disk)
        return disk

    yield mount
    for disk in mounted:
        subprocess.run(["umount", "-l", str(disk)], check=False)


@pytest.fixture
def small_disk(tmpfs: Callable[[str], Path]) -> Path:
    """A folder on a 1 MB tmpfs of its own (:func:`tmpfs`)."""
    return tmpfs("1m")


@pytest.fixture
def full_disk(small_disk: Path) -> Iterator[Callable[..., Path]]:
    """``fill(disk=small_disk)`` fills a disk to the last byte and returns the filler, to delete."""
    def fill(disk: Path = small_disk) -> Path:
        filler = disk / "filler"
        with filler.open("wb") as f:
            try:
                f.write(b"x" * (2 << 20))
                f.flush()
            except OSError:
                pass
        return filler

    yield fill
