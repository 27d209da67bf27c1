"""The PDE's own linear stability against closed forms and its own nonlinear map.

Coarse grids and a viscous bed keep these fast; the convergence of the
scene's exponents (800 cells and more) is a slow test.
"""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from pyanalysis.continuum import shear_decay_rate, standing_wave
from pyanalysis.errors import ParameterError
from pyanalysis.pde import maps as pde_maps
from pyanalysis.pde.base import BaseState, hydrostatic_state, periodic_state
from pyanalysis.pde.floquet import PeriodMap, floquet_modes, linear_size
from pyanalysis.pde.maps import column
from pyanalysis.pde.params import FACTOR_BYTES_PER_CELL_STEP, BedParameters, Grid
from pyanalysis.pde.scheme import march
from pyanalysis.pde.stability import pde_stability, settled_state


def recorded_period(params: BedParameters, grid: Grid, y: np.ndarray) -> BaseState:
    """One period from ``y``, recorded for the linear map (not necessarily periodic)."""
    _, states, stages = march(y, params, grid, record=True)
    return BaseState(params, grid, states, stages, math.nan, 0)


@pytest.mark.heavy
def test_a_resting_bed_stays_at_rest() -> None:
    params = BedParameters(gamma=0.0, b=0.5)
    grid = Grid(64, 64)
    y = hydrostatic_state(params, grid.nz)
    assert y[0::2].mean() == pytest.approx(1.0, rel=1e-12)
    after, _, _ = march(y, params, grid)
    assert np.max(np.abs(after[1::2])) < 1e-12
    assert np.max(np.abs(after - y)) < 1e-12


@pytest.mark.heavy
@pytest.mark.parametrize("chi", [0.0, 1.0])
def test_sound_and_shear_modes_have_their_closed_forms(chi: float) -> None:
    """Without gravity the rest state's multipliers at k = 0 are those of the
    vertical sound mode (frequency c K, decay nu (1 + chi) K^2/2) and of the
    horizontal shear mode (decay nu K^2), K = pi/H; the frequency is seen
    modulo the drive's, once a period."""
    params = BedParameters(gamma=0.0, g=0.0, chi=chi)
    errors = []
    for nz in (50, 100):
        grid = Grid(nz, 2 * nz)
        base = recorded_period(params, grid, hydrostatic_state(params, nz))
        modes = floquet_modes(base, 0.0, count=3).modes
        K = math.pi / params.H
        wave = standing_wave(K, T=params.T, b=0.0, rho0=1.0, nu=params.nu, chi=chi)
        sound = next(m for m in modes if m.kind == "complex")
        shear = next(m for m in modes if m.kind == "real positive")
        phase = abs(math.atan2(sound.multiplier.imag, sound.multiplier.real))
        expected_phase = abs(math.remainder(2 * math.pi * wave.omega, 2 * math.pi))
        errors.append((sound.exponent + wave.decay, phase - expected_phase))
        assert sound.exponent == pytest.approx(-wave.decay, rel=2e-3)
        assert phase == pytest.approx(expected_phase, rel=5e-2)
        assert shear.exponent == pytest.approx(-shear_decay_rate(K, params.nu), rel=2e-3)
    # Second order in space and time: halving both quarters the error
    assert abs(errors[1][1]) < 0.3 * abs(errors[0][1])


@pytest.mark.heavy
def test_the_linear_map_is_the_derivative_of_the_period_map() -> None:
    """At k = 0 the linear map M and two nonlinear periods from y and y + eps v
    agree to second order in eps: |Phi(y + eps v) - Phi(y) - eps M v| = O(eps^2)."""
    params = BedParameters(gamma=0.5, R=1.0)
    grid = Grid(100, 200)
    y, _, _ = march(hydrostatic_state(params, grid.nz), params, grid, periods=2)
    base = recorded_period(params, grid, y)
    v = np.random.default_rng(1).standard_normal(y.size)
    v[0::2] -= v[0::2].mean()
    keep = np.ones(linear_size(grid.nz), dtype=bool)
    keep[1::3] = False  # the horizontal velocity, absent at k = 0
    x = np.zeros(keep.size)
    x[keep] = v
    mv = PeriodMap(base, 0.0)(x)[keep]
    assert np.max(np.abs(PeriodMap(base, 0.0)(x)[~keep])) == 0.0
    remainders = []
    for eps in (1e-3, 1e-4, 1e-5):
        perturbed, _, _ = march(y + eps * v, params, grid)
        remainders.append(np.max(np.abs(perturbed - base.states[-1] - eps * mv)))
    # Quadratic in eps over two decades, and small beside the linear part
    assert remainders[1] == pytest.approx(remainders[0] / 100, rel=0.05)
    assert remainders[2] == pytest.approx(remainders[1] / 100, rel=0.05)
    assert remainders[2] < 1e-4 * 1e-5 * np.max(np.abs(mv))


@pytest.mark.parametrize("kept_steps", [0.0, 37.5])
def test_a_map_that_keeps_fewer_factors_gives_the_same_product(kept_steps: float) -> None:
    """Stages beyond the memory are factorised again in each product, across
    the chunk boundaries too: the product is the one of the map that keeps them all."""
    params = BedParameters(gamma=1.2, R=1.0)
    grid = Grid(40, 160)
    base = recorded_period(params, grid, hydrostatic_state(params, grid.nz))
    k = 0.3
    whole = PeriodMap(base, k)
    per_step = FACTOR_BYTES_PER_CELL_STEP * grid.nz
    part = PeriodMap(base, k, factor_memory=kept_steps * per_step)
    assert (whole.kept, part.kept) == (2 * grid.steps, int(2 * kept_steps))
    x = np.random.default_rng(3).standard_normal(whole.size)
    expected = whole(x)
    for _ in range(2):  # the chunk left from the first product is not reused wrongly
        assert np.array_equal(part(x), expected)
    with pytest.raises(ParameterError, match="factor_memory"):
        PeriodMap(base, k, factor_memory=-1.0)


@pytest.mark.heavy
def test_the_bouncing_state_repeats_and_its_stages_are_recorded() -> None:
    params = BedParameters(gamma=1.2, R=1.0)
    base = periodic_state(params, Grid(100, 200), tolerance=1e-9)
    assert base.periodicity <= 1e-9
    assert base.states.shape == (201, 199) and base.stages.shape == (200, 199)
    assert np.max(np.abs(base.states[-1] - base.states[0])) <= 1e-9 * np.max(base.states)
    # Mass is conserved to round-off at every step
    mass = base.density.sum(axis=1)
    assert np.max(np.abs(mass / mass[0] - 1)) < 1e-13
    s = base.summary()
    assert s["density_ratio"] > 1 and s["mach"] >= s["mach_local"] > 0
    # A start already near the state (a map's previous drive) settles from
    # its first period, before any rate of decay is known
    start = base.states[0].copy()
    start[1::2] += 1e-5
    assert settled_state(params, Grid(100, 200), start=start).periodicity <= 1e-9


@pytest.mark.heavy
def test_newton_steps_settle_a_hot_bed_that_marching_leaves_unsettled() -> None:
    """T = 30: marching alone still changes the state by 3e-4 a period after
    200 periods; Newton steps on the period map settle it, keeping its mass."""
    params = BedParameters(gamma=1.2, T=30.0)
    grid = Grid(32, 128)
    with pytest.raises(ParameterError, match="max_periods"):
        periodic_state(params, grid, max_periods=200)
    settled = settled_state(params, grid)
    assert settled.periodicity <= 1e-9 and settled.periods_marched < 200
    assert np.max(np.abs(settled.density.sum(axis=1) / grid.nz - 1.0)) < 1e-10


@pytest.mark.heavy
def test_a_bed_whose_bouncing_doubles_its_period_is_analysed_over_two_periods() -> None:
    """T = 2: the landing layer is dense enough that the flights alternate;
    the state repeats every two drive periods, not every one."""
    params = BedParameters(gamma=1.2, T=2.0)
    grid = Grid.resolving(params, 0.5)
    base = periodic_state(params, grid, tolerance=1e-9)
    assert base.periods == 2 and base.periodicity <= 1e-9
    assert base.states.shape == (2 * grid.steps + 1, 2 * grid.nz - 1)
    half = np.max(np.abs(base.states[grid.steps] - base.states[0])) / np.max(base.states)
    assert half > 1e-3
    assert base.summary()["periods"] == 2
    mode = floquet_modes(base, math.pi / 10.0, count=1).leading
    assert mode.exponent == pytest.approx(math.log(abs(mode.multiplier)) / (4.0 * math.pi))


def test_bad_parameters_name_themselves() -> None:
    with pytest.raises(ParameterError, match="b"):
        BedParameters(gamma=1.2, b=1.5)
    with pytest.raises(ParameterError, match="nz"):
        Grid(nz=2)
    with pytest.raises(ParameterError, match="gamma"):
        BedParameters(gamma=-1.0)


@pytest.mark.heavy
def test_a_map_column_halves_its_step_where_the_stages_fail(monkeypatch: pytest.MonkeyPatch) -> None:
    """A viscous bed (R = 1) on a twentieth of the resolving grid: at Gamma = 3
    the stages do not converge with 32 steps a period; the column computes
    that drive again with 64."""
    bed = BedParameters(gamma=1.0, R=1.0)
    points = column(bed, "H", 10.0, [2.0, 3.0], [1], 10.0, "slip", 0.05)
    coarse = Grid.resolving(BedParameters(gamma=3.0, R=1.0), 0.05)
    assert points[0].grid == (coarse.nz, coarse.steps) and points[0].exponents["1"] < 0
    assert points[1].grid == (coarse.nz, 2 * coarse.steps)
    # The same number as that grid's own, from the same start
    direct = pde_maps.settled_state(BedParameters(gamma=3.0, R=1.0),
                                    Grid(coarse.nz, 2 * coarse.steps))
    exponent = floquet_modes(direct, math.pi / 10.0, count=2).leading.exponent
    assert points[1].exponents["1"] == pytest.approx(exponent, rel=1e-9)

    # A step that is still too long once halved is a point's named failure
    monkeypatch.setattr(pde_maps, "_REFINEMENTS", 1)
    failed = column(bed, "H", 10.0, [3.0], [1], 10.0, "slip", 0.025)[0]
    assert failed.largest is None and failed.failed is not None
    assert failed.failed.startswith("grid = '16 cells, 32 steps a period' is out of range")


@pytest.mark.heavy
def test_a_map_point_that_grows_on_a_coarse_grid_is_decided_on_the_resolving_grid(
        monkeypatch: pytest.MonkeyPatch) -> None:
    """At R = 40, Gamma = 1.6 half the resolving grid gave m = 2 a growing
    exponent (+0.0067) that the resolving grid does not (-0.036).  Here the
    coarse grid's exponents are shifted up by hand, so that the point must be
    computed again; the resolving grid's own exponents are the ones kept."""
    bed = BedParameters(gamma=1.2, R=1.0)
    resolving = Grid.resolving(bed, 1.0)
    honest = pde_maps.pde_stability

    def coarse_grows(params, modes, L, sides, grid, **kw):  # type: ignore[no-untyped-def]
        result = honest(params, modes, L, sides, grid, **kw)
        if grid.nz >= resolving.nz:
            return result
        shifted = [SimpleNamespace(m=e.m, exponent=e.exponent + 1.0, modes=e.modes)
                   for e in result.exponents]
        return SimpleNamespace(base=result.base, exponents=shifted,
                               largest=max(shifted, key=lambda e: e.exponent))

    monkeypatch.setattr(pde_maps, "pde_stability", coarse_grows)
    point = column(bed, "H", 10.0, [1.2], [1], 10.0, "slip", 0.5)[0]
    direct = column(bed, "H", 10.0, [1.2], [1], 10.0, "slip", 1.0)[0]
    assert point.grid == (resolving.nz, resolving.steps)
    assert point.largest is not None and point.coarse_largest is not None
    assert point.coarse_largest > 0 > point.largest == direct.largest


def test_modes_that_are_not_a_sequence_are_named() -> None:
    """Before: pde_stability(B, 1, L=10) raised TypeError."""
    with pytest.raises(ParameterError, match="modes = 1 is out of range"):
        pde_stability(BedParameters(gamma=0.9), 1, L=10)  # type: ignore[arg-type]


@pytest.mark.heavy
def test_a_guided_march_reaches_the_same_state_in_fewer_iterations(
        monkeypatch: pytest.MonkeyPatch) -> None:
    """A period started from the one before (nearly periodic) ends where the
    unguided period ends, to the stages' Newton tolerance, with fewer
    evaluations of the equations; so does the exponent of a settled state."""
    import pyanalysis.pde.base as pde_base
    import pyanalysis.pde.scheme as scheme

    params = BedParameters(gamma=1.2, R=1.0)
    grid = Grid(100, 200)
    y, _, _ = march(hydrostatic_state(params, grid.nz), params, grid, periods=6)
    _, states, stages = march(y, params, grid, record=True)
    calls = {"n": 0}
    honest = scheme.right_hand_side

    def counted(*args):  # type: ignore[no-untyped-def]
        calls["n"] += 1
        return honest(*args)

    monkeypatch.setattr(scheme, "right_hand_side", counted)
    plain, _, _ = march(states[-1], params, grid)
    unguided, calls["n"] = calls["n"], 0
    guided, _, _ = march(states[-1], params, grid, guide=(states, stages))
    assert np.max(np.abs(guided - plain)) <= 1e-11 * np.max(np.abs(plain))
    assert calls["n"] < 0.7 * unguided
    monkeypatch.setattr(scheme, "right_hand_side", honest)

    k = math.pi / 10.0
    with_guide = floquet_modes(periodic_state(params, grid), k, count=1).leading.exponent
    monkeypatch.setattr(pde_base, "GUIDED", 0.0)
    without = floquet_modes(periodic_state(params, grid), k, count=1).leading.exponent
    assert with_guide == pytest.approx(without, rel=1e-8)


@pytest.mark.heavy
def test_growth_along_a_trajectory_is_the_floquet_exponent_of_a_periodic_state() -> None:
    """About a state that repeats, the growth of a perturbation carried period
    by period settles to the leading multiplier's (power iteration against
    Arnoldi): every period's at k = 0 (a real multiplier), on average at
    k = pi/L (a complex pair: the growth of one period beats); the probe repeats."""
    from pyanalysis.pde.doubling import trajectory

    params = BedParameters(gamma=1.2, R=1.0)
    grid = Grid(48, 208)
    base = settled_state(params, grid)
    run = trajectory(params, grid, [0.0, math.pi / 10.0], 40, transient=0,
                     start=base.states[0])
    assert np.ptp(run.probe) < 1e-6 * np.max(np.abs(run.probe))
    exponents = [floquet_modes(base, k, count=2, uniform=k == 0).leading for k in run.ks]
    assert exponents[0].kind == "real positive" and exponents[1].kind == "complex"
    assert run.growth[0, -1] / (2 * math.pi) == pytest.approx(exponents[0].exponent, rel=1e-6)
    late = run.growth[1, 8:].mean() / (2 * math.pi)
    assert late == pytest.approx(exponents[1].exponent, rel=0.03)
    mean, error = run.exponent(1)
    assert error < 0.1 * abs(mean)


def test_a_doubling_search_bisects_where_the_leading_multiplier_leaves_the_unit_circle(
        monkeypatch: pytest.MonkeyPatch) -> None:
    """With a stand-in for the states and multipliers: a real negative
    multiplier -(0.5 + (H - 10)/6) crosses -1 at H = 13 exactly, and above
    H = 14 only a period-two state is found.  The search brackets the
    crossing to the tolerance and interpolates it; each height after the
    first starts from a state of the nearest one before."""
    from pyanalysis.pde import doubling
    from pyanalysis.pde.floquet import FloquetMode

    starts: list[float | None] = []

    def state(params, grid, start=None, max_periods=400):  # type: ignore[no-untyped-def]
        starts.append(None if start is None else float(start[0]))
        periods = 2 if params.H > 14 else 1
        return SimpleNamespace(periods=periods, states=np.full((1, 2 * grid.nz - 1), params.H))

    def modes(base, k, count=4, uniform=False):  # type: ignore[no-untyped-def]
        H = base.states[0, 0]
        mu = -(0.5 + (H - 10.0) / 6.0)
        return SimpleNamespace(modes=(FloquetMode(complex(mu), 0.0, "real negative"),
                                      FloquetMode(0.2 + 0j, 0.0, "real positive")))

    monkeypatch.setattr(doubling, "settled_state", state)
    monkeypatch.setattr(doubling, "floquet_modes", modes)
    result = doubling.pde_doubling(BedParameters(gamma=1.2, R=1.0), 10.0, 20.0, 0.5, 3, 0.1)
    assert result.found and result.bracket[1] - result.bracket[0] <= 0.5
    assert result.bracket[0] < 13.0 < result.bracket[1]
    assert result.H_pd == pytest.approx(13.0, abs=1e-9)
    assert "real negative" in result.message
    assert [s.periods for s in result.samples[:3]] == [1, 2, 2]
    assert starts[0] is None and all(s is not None for s in starts[1:])


def test_a_state_moved_to_another_grid_keeps_its_mass_and_its_profile() -> None:
    from pyanalysis.pde.base import regrid

    nz = 40
    z = (np.arange(nz) + 0.5) / nz
    faces = np.arange(1, nz) / nz
    y = np.empty(2 * nz - 1)
    y[0::2], y[1::2] = 2.0 - z, np.sin(np.pi * faces)
    assert np.allclose(regrid(y, nz), y, rtol=1e-15, atol=0.0)
    finer = regrid(y, 3 * nz)
    assert finer[0::2].mean() == pytest.approx(y[0::2].mean(), rel=1e-14)
    # A linear density stays linear (inside the old cell centres); the
    # velocity is the sine to the interpolation's second order
    inside = (np.arange(3 * nz) + 0.5) / (3 * nz)
    ok = (inside > z[0]) & (inside < z[-1])
    assert np.allclose(finer[0::2][ok], (2.0 - inside[ok]) * finer[0::2].mean()
                       / (2.0 - inside).mean(), rtol=2e-3)
    assert np.max(np.abs(finer[1::2] - np.sin(np.pi * np.arange(1, 3 * nz) / (3 * nz)))) < 1e-2
