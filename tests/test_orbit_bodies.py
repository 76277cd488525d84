"""Bodies, constants and input errors (orbit.bodies, orbit.errors)."""

import math

import pytest

from orbit.bodies import APOPHIS, EARTH, Body, G, body_named, spherical_body
from orbit.errors import InvalidInput, OrbitError, UnknownChoice


def test_earth_constants():
    # WGS-84 GM and a (NIMA TR8350.2), EGM2008 J2, IERS 2010 rotation rate
    assert EARTH.gm == 3.986004418e14
    assert EARTH.radius == 6378137.0
    assert EARTH.j2 == pytest.approx(1.08262668e-3, rel=1e-12)
    assert EARTH.rotation_rate == 7.292115e-5
    assert G * EARTH.mass == pytest.approx(EARTH.gm, rel=1e-15)
    assert EARTH.mass == pytest.approx(5.972e24, rel=1e-3)


def test_apophis_from_thesis_values():
    # thesis ch. 4 (asteroid case): 4e10 kg, 325 m diameter; GM = G·m = 2.66972 m³/s² (CODATA G)
    assert APOPHIS.mass == 4e10
    assert APOPHIS.radius == 162.5
    assert APOPHIS.gm == pytest.approx(6.6743e-11 * 4e10, rel=1e-12)
    # surface gravity G m / r² ≈ 1.01e-4 m/s²; circular speed 10 m above the surface ≈ 0.125 m/s
    assert APOPHIS.gm / APOPHIS.radius**2 == pytest.approx(1.011e-4, rel=1e-3)
    assert math.sqrt(APOPHIS.gm / 172.5) == pytest.approx(0.1244, rel=1e-3)


def test_body_named_and_custom_bodies():
    assert body_named("Earth") is EARTH
    assert body_named(" apophis ") is APOPHIS
    b = spherical_body("rock", mass=1e9, radius=50.0)
    assert b.gm == pytest.approx(G * 1e9) and b.j2 == 0.0


def test_unknown_body_names_value_and_choices():
    with pytest.raises(UnknownChoice) as err:
        body_named("mars")
    msg = str(err.value)
    assert "'mars'" in msg and "'apophis'" in msg and "'earth'" in msg
    assert isinstance(err.value, OrbitError) and isinstance(err.value, ValueError)


@pytest.mark.parametrize("kwargs, word", [
    (dict(name="x", gm=-1.0, radius=1.0), "gm"),
    (dict(name="x", gm=1.0, radius=0.0), "radius"),
    (dict(name="x", gm=1.0, radius=1.0, mass=-5.0), "mass"),
])
def test_bad_body_values_are_named(kwargs, word):
    with pytest.raises(InvalidInput, match=word):
        Body(**kwargs)
