"""Physical units <-> dimensionless parameters."""

import math

import pytest

from pyanalysis import ParameterError
from pyanalysis.units import DimensionlessSetup, scales, to_dimensionless, to_physical


def test_round_trip():
    phys = dict(amplitude=2e-3, box_width=0.05, box_height=0.04, nu=3e-5,
                granular_temperature=0.01)
    d = to_dimensionless(frequency=25.0, **phys)
    back = to_physical(d, frequency=25.0)
    for key, value in phys.items():
        assert getattr(back, key) == pytest.approx(value, rel=1e-14)
    assert back.frequency == pytest.approx(25.0)
    again = to_dimensionless(omega=back.omega, **phys)
    for key in ("gamma", "L", "H", "R", "T"):
        assert getattr(again, key) == pytest.approx(getattr(d, key), rel=1e-14)


def test_scales_and_definitions():
    g, w = 9.81, 2 * math.pi * 20.0
    sc = scales(g, omega=w)
    assert (sc.time, sc.length, sc.velocity) == pytest.approx((1 / w, g / w**2, g / w))
    d = to_dimensionless(amplitude=1e-3, omega=w, box_width=1.0, box_height=1.0, nu=5e-3,
                         granular_temperature=0.02, g=g)
    assert d.gamma == pytest.approx(1e-3 * w**2 / g)
    assert d.R == pytest.approx(g**2 / (w**3 * 5e-3))
    assert d.T == pytest.approx(0.02 * w**2 / g**2)


def test_paper_box_size():
    # The paper: L = 10 is a box of about 0.6 cm at 20 Hz.
    d = to_dimensionless(amplitude=1e-3, frequency=20.0, box_width=0.006, box_height=0.006,
                         nu=1e-3, granular_temperature=1e-3)
    assert d.L == pytest.approx(10.0, rel=0.05)


@pytest.mark.parametrize("kwargs, name", [
    ({"amplitude": -1e-3}, "amplitude"), ({"nu": 0.0}, "nu"), ({"box_width": math.nan}, "box_width"),
    ({"frequency": -3.0}, "frequency"), ({"omega": 10.0}, "omega/frequency"),
])
def test_bad_physical_input(kwargs, name):
    base = dict(amplitude=1e-3, frequency=20.0, box_width=0.01, box_height=0.01, nu=1e-3,
                granular_temperature=1e-3)
    base.update(kwargs)
    with pytest.raises(ParameterError) as info:
        to_dimensionless(**base)
    assert info.value.name == name


def test_bad_dimensionless_input():
    with pytest.raises(ParameterError) as info:
        to_physical(DimensionlessSetup(gamma=1.2, L=10.0, H=10.0, R=-1.0, T=10.0), frequency=20.0)
    assert info.value.name == "R"
