"""Boxes of any shape from caseParameters: 3D boxes and side-wall choices."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest
from casetools import replace_in

from pyanalysis.foam import box_field, list_times, make_case, read_field, read_total_mass, run_case
from pyanalysis.foam.case import read_parameters
from pyanalysis.foam.mesh import read_points

SHORT = dict(Gamma=1.2, periods=1, averageFrom=0.5, writeEvery=1)


def boundary_patches(case: Path) -> dict[str, str]:
    text = (case / "constant" / "polyMesh" / "boundary").read_text()
    return dict(re.findall(r"^\s{4}(\w+)\s*\{\s*type\s+(\w+);", text, flags=re.M))


@pytest.mark.parametrize("sides", ["noSlip", "cyclic"])
def test_three_dimensional_box(tmp_path: Path, sides: str) -> None:
    nx, ny, nz = 6, 4, 6
    case = make_case(tmp_path / sides, box="threeD", W=5.0, nx=nx, ny=ny, nz=nz,
                     sideWalls=sides, **SHORT)
    run_case(case)
    patches = boundary_patches(case)
    wall = "wall" if sides == "noSlip" else "cyclic"
    assert patches == {"bottom": "wall", "top": "wall", "left": wall, "right": wall,
                       "front": wall, "back": wall}
    velocity = box_field(read_field(case, list_times(case)[-1], "U"), nx, nz, ny)
    assert velocity.shape == (nz, ny, nx, 3)
    assert np.abs(velocity).max() > 0.1  # the box is driven
    mass = read_total_mass(case).values
    assert abs(mass[-1] / mass[0] - 1) < 1e-10


def test_side_walls_of_a_two_dimensional_box(tmp_path: Path) -> None:
    """Started uniform, the bed stays horizontally uniform unless side walls drag it.

    Periodic sides admit the 1D bouncing solution exactly (to solver
    tolerance, once every pressure solve is converged); slip walls nearly so.
    """
    nx, nz = 8, 8
    departure = {}
    for sides in ("noSlip", "slip", "cyclic"):
        case = make_case(tmp_path / sides, nx=nx, nz=nz, sideWalls=sides, **SHORT)
        replace_in(case / "system" / "fvSolution", "relTol          0.01;", "relTol          0;")
        run_case(case)
        patches = boundary_patches(case)
        assert patches["front"] == patches["back"] == "empty"
        assert patches["left"] == patches["right"] == ("cyclic" if sides == "cyclic" else "wall")
        velocity = box_field(read_field(case, list_times(case)[-1], "U"), nx, nz)
        scale = np.abs(velocity).max()
        assert scale > 0.1
        departure[sides] = np.abs(velocity - velocity.mean(axis=1, keepdims=True)).max() / scale
    assert departure["noSlip"] > 0.05
    assert departure["cyclic"] < 1e-8
    # Slip walls leave a small horizontal breathing next to them (3e-4 here),
    # a wall discretisation effect, far below the drag of no-slip walls.
    assert departure["slip"] < 0.01 * departure["noSlip"]


def test_side_walls_graded_as_the_parameters_say(tmp_path: Path) -> None:
    """blockMesh's faces are CaseParameters.x_faces; the graded box stays mirror-symmetric."""
    nx, nz = 8, 6
    case = make_case(tmp_path / "graded", nx=nx, nz=nz, sideWallGrading=3.0, **SHORT)
    faces = read_parameters(case).x_faces
    widths = np.diff(faces)
    assert widths[nx // 2 - 1] / widths[0] == pytest.approx(3.0)
    run_case(case)
    points = read_points(case)
    bottom_front = points[(points[:, 1] == 0) & (points[:, 2] == 0), 0]
    assert np.allclose(np.sort(bottom_front), faces, rtol=0, atol=1e-9)
    velocity = box_field(read_field(case, list_times(case)[-1], "U"), nx, nz)
    assert np.abs(velocity).max() > 0.1
    # Started at rest and symmetric: u odd and w even about x = L/2
    assert np.allclose(velocity[..., 0], -velocity[:, ::-1, 0], atol=1e-8)
    assert np.allclose(velocity[..., 2], velocity[:, ::-1, 2], atol=1e-8)
    mass = read_total_mass(case).values
    assert abs(mass[-1] / mass[0] - 1) < 1e-10
