"""Floquet analysis of the amplitude equation (9) over one full drive period.

Pure mathematics, no I/O.  Eq. (9) is linear in ``rho`` with ``2 pi``-periodic,
piecewise coefficients (time-dependent during flight, constant during contact),
so the growth over many periods is governed by the eigenvalues (Floquet
multipliers) of the one-period monodromy matrix.  Unlike
:func:`pyanalysis.theory.stability.sigma_eff` this keeps ``L_q, M_q, N_q`` as
functions of time: it is the exact answer for the same ODE.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Callable

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pyanalysis.errors import check_integer, check_nonnegative, check_positive
from pyanalysis.theory.bounce import bounce
from pyanalysis.theory.stability import (
    ModelParameters,
    Peak,
    _coefficients,
    _inhomogeneous,
    maximise_over_q,
)

__all__ = [
    "DEFAULT_STEPS",
    "propagator",
    "monodromy",
    "floquet_multipliers",
    "floquet_exponent",
    "floquet_peak",
]

logger = logging.getLogger(__name__)

Complex = NDArray[np.complex128]

#: Magnus steps over the flight; the exponent is then converged to about 1e-11
#: for the paper's parameters (see tests/theory/test_floquet.py).
DEFAULT_STEPS = 512

_GAUSS_OFFSET = math.sqrt(3.0) / 6.0


def _expm2(x: Complex) -> Complex:
    """Exponential of a stack of 2x2 matrices, in closed form.

    Notes
    -----
    With :math:`\\mu = \\mathrm{tr}X/2` and the traceless :math:`Y = X - \\mu I`,
    :math:`Y^2 = d^2 I` with :math:`d^2 = -\\det Y`, hence
    :math:`e^X = e^{\\mu}[\\cosh d\\,I + (\\sinh d/d)\\,Y]`.
    """
    mu = 0.5 * (x[..., 0, 0] + x[..., 1, 1])
    y00 = x[..., 0, 0] - mu
    d2 = -(y00 * (-y00) - x[..., 0, 1] * x[..., 1, 0])
    d = np.sqrt(d2)
    small = np.abs(d2) < 1e-3
    safe_d = np.where(small, 1.0, d)
    # sinh(d)/d from its series where d is tiny, so that d -> 0 is no 0/0.
    series = 1.0 + d2 / 6.0 + d2**2 / 120.0 + d2**3 / 5040.0
    shc = np.where(small, series, np.sinh(safe_d) / safe_d)
    ch = np.cosh(d)
    e = np.exp(mu)
    out = np.empty_like(x)
    out[..., 0, 0] = e * (ch + shc * y00)
    out[..., 1, 1] = e * (ch - shc * y00)
    out[..., 0, 1] = e * shc * x[..., 0, 1]
    out[..., 1, 0] = e * shc * x[..., 1, 0]
    return out


def _ordered_product(steps: Complex) -> Complex:
    """``E[n-1] @ ... @ E[1] @ E[0]`` over axis -3, by pairwise (tree) reduction."""
    e = steps
    while e.shape[-3] > 1:
        if e.shape[-3] % 2:
            eye = np.broadcast_to(np.eye(2, dtype=e.dtype), e.shape[:-3] + (1, 2, 2))
            e = np.concatenate([e, eye], axis=-3)
        e = e[..., 1::2, :, :] @ e[..., 0::2, :, :]
    return e[..., 0, :, :]


def _companion(a1: Complex, a0: Complex) -> Complex:
    a = np.zeros(np.broadcast_shapes(a1.shape, a0.shape) + (2, 2), dtype=complex)
    a[..., 0, 1] = 1.0
    a[..., 1, 0] = -a0
    a[..., 1, 1] = -a1
    return a


def propagator(
    a1: Callable[[NDArray[np.float64]], ArrayLike],
    a0: Callable[[NDArray[np.float64]], ArrayLike],
    t_end: float,
    n_steps: int = DEFAULT_STEPS,
) -> Complex:
    """Fundamental matrix of ``rho'' + a1(t) rho' + a0(t) rho = 0`` over ``[0, t_end]``.

    Parameters
    ----------
    a1, a0 : callable
        Map an array of times of shape ``(n,)`` to coefficients broadcastable to
        ``(..., n)``; the leading axes (e.g. wavenumbers) are carried through.
    t_end : float
        Length of the interval, ``> 0``.
    n_steps : int
        Number of equal Magnus steps.

    Returns
    -------
    ndarray, shape (..., 2, 2)
        :math:`\\Phi` with :math:`(\\rho, \\dot\\rho)(t_\\mathrm{end}) = \\Phi\\,(\\rho, \\dot\\rho)(0)`.

    Notes
    -----
    Fourth-order Magnus integrator on :math:`\\dot y = A(t) y`,
    :math:`A = \\begin{pmatrix}0 & 1\\\\ -a_0 & -a_1\\end{pmatrix}`, with the two
    Gauss-Legendre nodes :math:`t_{1,2} = t_n + (1/2 \\mp \\sqrt3/6)h`:

    .. math::
        \\Omega_n = \\frac h2 (A_1 + A_2) + \\frac{\\sqrt3 h^2}{12}[A_2, A_1],\\qquad
        \\Phi = \\prod_n e^{\\Omega_n}.

    The steps are independent, so all :math:`e^{\\Omega_n}` are formed at once and
    multiplied by a tree reduction: the cost is a few array operations, not a
    Python loop over steps.  The scheme keeps :math:`\\det\\Phi` equal to the
    Gauss quadrature of :math:`\\exp(-\\int a_1)`.
    """
    t_end = check_positive("t_end", t_end)
    n = check_integer("n_steps", n_steps, 1)
    h = t_end / n
    start = h * np.arange(n, dtype=float)
    t1 = start + (0.5 - _GAUSS_OFFSET) * h
    t2 = start + (0.5 + _GAUSS_OFFSET) * h
    m1 = _companion(np.asarray(a1(t1), dtype=complex), np.asarray(a0(t1), dtype=complex))
    m2 = _companion(np.asarray(a1(t2), dtype=complex), np.asarray(a0(t2), dtype=complex))
    omega = 0.5 * h * (m1 + m2) + (math.sqrt(3.0) * h**2 / 12.0) * (m2 @ m1 - m1 @ m2)
    return _ordered_product(_expm2(omega))


def monodromy(
    q: ArrayLike, gamma: float, params: ModelParameters, n_steps: int = DEFAULT_STEPS
) -> Complex:
    """One-period monodromy matrix of eq. (9), flight then contact.

    Parameters
    ----------
    q : array_like
        Wavenumbers ``q >= 0``.
    gamma : float
        Drive, ``1 < gamma < sqrt(1 + pi^2)``.
    params : ModelParameters
    n_steps : int
        Magnus steps over the flight.

    Returns
    -------
    ndarray, shape q.shape + (2, 2)

    Notes
    -----
    Flight, :math:`0 \\le \\tau < \\tau_0`:
    :math:`a_1 = B + iC - iL_q(\\tau)`, :math:`a_0 = D + iE - M_q(\\tau) - iN_q(\\tau)`.
    Contact, :math:`\\tau_0 \\le \\tau < 2\\pi`: :math:`a_1 = B`, :math:`a_0 = D_0`,
    constant, so that part is an exact matrix exponential.  ``rho`` and
    ``rho'`` are continuous at launch and landing.
    """
    qa = check_nonnegative("q", q)
    b = bounce(gamma)
    flat = qa.reshape(-1)
    c = _coefficients(flat, b, params)
    qc = flat[:, None]
    bc, cc, dc, ec = (x[:, None] for x in (c.B, c.C, c.D, c.E))

    def a1(t: NDArray[np.float64]) -> Complex:
        lq, _, _ = _inhomogeneous(t[None, :], qc, b, params)
        return bc + 1j * (cc - lq)

    def a0(t: NDArray[np.float64]) -> Complex:
        _, mq, nq = _inhomogeneous(t[None, :], qc, b, params)
        return dc - mq + 1j * (ec - nq)

    flight = propagator(a1, a0, b.tau0, n_steps)
    contact = _expm2((2.0 * math.pi - b.tau0) * _companion(c.B.astype(complex), c.D0.astype(complex)))
    return (contact @ flight).reshape(qa.shape + (2, 2))


def floquet_multipliers(
    q: ArrayLike, gamma: float, params: ModelParameters, n_steps: int = DEFAULT_STEPS
) -> Complex:
    """Both Floquet multipliers, largest modulus first, shape ``q.shape + (2,)``.

    Notes
    -----
    Eigenvalues of the 2x2 monodromy :math:`\\Phi`:
    :math:`\\mu_1 = \\mathrm{tr}/2 \\pm \\sqrt{\\mathrm{tr}^2/4 - \\det}` with the sign of
    larger modulus, and :math:`\\mu_2 = \\det/\\mu_1`, which stays accurate when
    :math:`|\\mu_2| \\ll |\\mu_1|`.
    """
    phi = monodromy(q, gamma, params, n_steps)
    half_tr = 0.5 * (phi[..., 0, 0] + phi[..., 1, 1])
    det = phi[..., 0, 0] * phi[..., 1, 1] - phi[..., 0, 1] * phi[..., 1, 0]
    root = np.sqrt(half_tr**2 - det)
    big = np.where(np.abs(half_tr + root) >= np.abs(half_tr - root), half_tr + root, half_tr - root)
    return np.stack([big, det / big], axis=-1)


def floquet_exponent(
    q: ArrayLike, gamma: float, params: ModelParameters, n_steps: int = DEFAULT_STEPS
) -> NDArray[np.float64]:
    """Growth exponent per unit time ``ln|mu_max| / (2 pi)`` of eq. (9).

    Positive means that the perturbation of wavenumber ``q`` grows from one
    period to the next: the bouncing state is unstable.
    """
    mu = floquet_multipliers(q, gamma, params, n_steps)[..., 0]
    return np.log(np.abs(mu)) / (2.0 * math.pi)


def floquet_peak(
    gamma: float,
    params: ModelParameters,
    *,
    q_max: float = 3.0,
    n_grid: int = 64,
    n_steps: int = DEFAULT_STEPS,
) -> Peak:
    """Largest Floquet exponent over ``0 <= q <= q_max`` and its wavenumber.

    The exponent has kinks where resonance tongues open, so the maximum is found
    on a grid and then refined by a bounded scalar search
    (:func:`pyanalysis.theory.stability.maximise_over_q`).
    """
    return maximise_over_q(lambda q: floquet_exponent(q, gamma, params, n_steps), q_max, n_grid)
