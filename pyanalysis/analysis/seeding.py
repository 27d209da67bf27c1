"""Seeded perturbations of a case's initial density or velocity.

Pure numpy: the shapes are functions of the cell centres; a campaign writes
one into a made case (:func:`pyanalysis.foam.write_internal_field`).
A seed lets a run measure whether that shape grows or decays
(:mod:`pyanalysis.analysis.growth`) instead of waiting for round-off to pick a mode.
"""

from __future__ import annotations

import logging
import math
from dataclasses import asdict, dataclass
from typing import Any, Literal, get_args

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pyanalysis.analysis.flow import check_x_faces
from pyanalysis.errors import (
    ParameterError,
    check_choice,
    check_integer,
    check_nonnegative,
    check_positive,
)

__all__ = ["SeedField", "SeedShape", "SEED_FIELDS", "SEED_SHAPES", "Seed", "seed_values"]

logger = logging.getLogger(__name__)

SeedField = Literal["rho", "U"]
SEED_FIELDS: tuple[SeedField, ...] = get_args(SeedField)
#: ``mode``: cos(m pi x/L) times the vertical shape; ``antisymmetric``: a
#: fixed random field made odd about x = L/2 (every mode that breaks the
#: mirror symmetry at once, so the least stable one shows).
SeedShape = Literal["mode", "antisymmetric"]
SEED_SHAPES: tuple[SeedShape, ...] = get_args(SeedShape)


@dataclass(frozen=True)
class Seed:
    """A perturbation added to a uniform initial field.

    Attributes
    ----------
    field : str
        ``rho``: ``rho0 (1 + amplitude f)``, relative, so ``amplitude < 1``
        keeps it positive.  ``U``: a divergence-free roll (or field) of peak
        speed ``amplitude`` whose stream function has the shape ``f``.
    amplitude : float
        Size of the perturbation (> 0); the default 1e-2 leaves two decades
        above the solver's asymmetry floor.
    shape : str
        One of :data:`SEED_SHAPES`.
    m : int
        Horizontal mode number of the ``mode`` shape: wavenumber ``m pi/L``.
    q : float
        Vertical wavenumber: ``cos(q z)`` for rho (0: uniform in z); for U
        the roll's ``sin(q z)`` (0 means pi/H, one roll between bottom and top).
    random_seed : int
        Seed of the generator for the ``antisymmetric`` shape.
    """

    field: SeedField = "rho"
    amplitude: float = 1e-2
    shape: SeedShape = "antisymmetric"
    m: int = 1
    q: float = 0.0
    random_seed: int = 0

    def __post_init__(self) -> None:
        object.__setattr__(self, "field", check_choice("seed field", self.field, SEED_FIELDS))
        object.__setattr__(self, "amplitude", check_positive("seed amplitude", self.amplitude))
        object.__setattr__(self, "shape", check_choice("seed shape", self.shape, SEED_SHAPES))
        object.__setattr__(self, "m", check_integer("seed m", self.m, 1))
        object.__setattr__(self, "q", float(check_nonnegative("seed q", self.q)))
        object.__setattr__(self, "random_seed", check_integer("random_seed", self.random_seed, 0))
        if self.field == "rho" and self.amplitude >= 1:
            raise ParameterError("seed amplitude", self.amplitude, "0 < amplitude < 1 for rho",
                                 "the seeded density must stay positive")

    def as_dict(self) -> dict[str, Any]:
        """The seed as JSON-ready values."""
        return asdict(self)


def _grid(x_faces: NDArray[np.float64], nz: int,
          H: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    x = 0.5 * (x_faces[1:] + x_faces[:-1])
    z = (np.arange(nz) + 0.5) * H / nz
    zz, xx = np.meshgrid(z, x, indexing="ij")
    return xx, zz


def _shape(seed: Seed, x: NDArray[np.float64], z: NDArray[np.float64],
           L: float) -> NDArray[np.float64]:
    """The shape f on the (nz, nx) grid: cos(m pi x/L), or a random field odd about L/2."""
    if seed.shape == "mode":
        return np.cos(seed.m * math.pi * x / L)
    # A smooth random field of a few waves in x and z; its odd part in x - L/2
    # is the grid reversed along x (the centres are mirror images).
    rng = np.random.default_rng(seed.random_seed)
    f = np.zeros_like(x)
    for kx in range(1, 6):
        for kz in range(3):
            a, px, pz = rng.normal(), rng.uniform(0, 2 * math.pi), rng.uniform(0, 2 * math.pi)
            f += a * np.cos(kx * math.pi * x / L + px) * np.cos(kz * z + pz) / (kx * (1 + kz))
    f = 0.5 * (f - f[:, ::-1])
    return f / np.max(np.abs(f))


def seed_values(seed: Seed, nx: int, nz: int, L: float, H: float, rho0: float = 1.0,
                ny: int = 1, x_faces: ArrayLike | None = None) -> NDArray[np.float64]:
    """The seeded initial field, one value (rho) or vector (U) per cell of the box.

    Parameters
    ----------
    seed : Seed
    nx, nz, ny : int
        The mesh; a 3D box (``ny > 1``) gets the same perturbation on every
        y-plane.
    L, H : float
        Box width and height.
    rho0 : float
        The uniform density that the rho seed perturbs.
    x_faces : array_like, shape (nx + 1,), optional
        The cell faces along x of a mesh graded toward the side walls
        (:attr:`pyanalysis.foam.parameters.CaseParameters.x_faces`); uniform
        by default.

    Returns
    -------
    ndarray
        Shape ``(cells,)`` for rho, ``(cells, 3)`` for U, in the mesh's cell
        order (x fastest, then y, then z).

    Notes
    -----
    The velocity seed is ``u = d psi/dz``, ``w = -d psi/dx`` with
    ``psi = f(x) sin(q z)/k`` differentiated analytically for the mode shape
    (``f = cos(m pi x/L)``, k the larger wavenumber, so the peak speed is about
    ``amplitude``); it is divergence-free, and its normal component vanishes
    on the bottom and top for ``q = n pi/H``.  For the antisymmetric shape the
    derivatives are taken numerically on the grid.
    """
    nx, nz, ny = (check_integer(n, v, 1) for n, v in (("nx", nx), ("nz", nz), ("ny", ny)))
    L, H, rho0 = check_positive("L", L), check_positive("H", H), check_positive("rho0", rho0)
    x, z = _grid(check_x_faces(x_faces, L, nx), nz, H)
    f = _shape(seed, x, z, L)
    if seed.field == "rho":
        vertical = np.cos(seed.q * z)
        grid = rho0 * (1.0 + seed.amplitude * f * vertical)
        out: NDArray[np.float64] = np.repeat(grid[:, None, :], ny, axis=1).reshape(-1)
    else:
        q = seed.q or math.pi / H
        if seed.shape == "mode":
            k = seed.m * math.pi / L
            scale = seed.amplitude / max(k, q)
            u = scale * f * q * np.cos(q * z)
            w = scale * k * np.sin(k * x) * np.sin(q * z)
        else:
            psi = f * np.sin(q * z)
            u = np.gradient(psi, H / nz, axis=0)
            w = -np.gradient(psi, x[0], axis=1)
            peak = float(np.max(np.hypot(u, w)))
            u, w = u * seed.amplitude / peak, w * seed.amplitude / peak
        vec = np.stack([u, np.zeros_like(u), w], axis=-1)
        out = np.repeat(vec[:, None, :, :], ny, axis=1).reshape(-1, 3)
    if not np.all(np.isfinite(out)):
        raise ParameterError("seed", seed, "a seed that gives finite values")
    return out
