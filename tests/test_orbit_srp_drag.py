"""Flat-face solar radiation pressure and drag (orbit.srp, orbit.drag)."""

import math

import numpy as np
import pytest

from orbit.bodies import EARTH
from orbit.drag import corotating_air_velocity, face_drag_forces
from orbit.srp import SOLAR_PRESSURE_1AU, face_srp_forces, solar_pressure
from orbit.sun import AU

ANGLES = [0.0, 30.0, 60.0, 85.0, 120.0, 180.0]  # incidence angle between n̂ and ŝ (or v̂), deg


def test_solar_pressure_inverse_square():
    # P = S/c at 1 au with the measured total solar irradiance S = 1361 W/m² (Kopp & Lean
    # 2011, GRL 38, L01706) and c = 299 792 458 m/s (SI, exact): 4.5398e-6 N/m²;
    # four times that at 0.5 au
    assert solar_pressure(AU) == pytest.approx(1361.0 / 299_792_458.0, rel=1e-15)
    assert solar_pressure(AU) == pytest.approx(4.5398e-6, rel=1e-5)
    assert solar_pressure(0.5 * AU) == pytest.approx(4 * SOLAR_PRESSURE_1AU, rel=1e-15)


@pytest.mark.parametrize("deg", ANGLES)
def test_srp_single_face_closed_form(deg):
    # face n̂ = ẑ, Sun direction ŝ at angle θ in the x-z plane. Closed form of
    # F = −P ν A cosθ [(1 − ρs) ŝ + 2(ρs cosθ + ρd/3) n̂] for cosθ > 0, else 0:
    # F_x = −P ν A cosθ (1 − ρs) sinθ,  F_z = −P ν A cosθ [(1 − ρs) cosθ + 2(ρs cosθ + ρd/3)]
    P, nu, A, rs, rd = 4.56e-6, 0.8, 2.5, 0.6, 0.25
    th = math.radians(deg)
    s = np.array([math.sin(th), 0.0, math.cos(th)])
    F = face_srp_forces(np.array([[0.0, 0.0, 1.0]]), np.array([A]), s, np.array([nu]), P, rs, rd)[0]
    c = math.cos(th)
    if c > 0:
        fx = -P * nu * A * c * (1 - rs) * math.sin(th)
        fz = -P * nu * A * c * ((1 - rs) * c + 2 * (rs * c + rd / 3))
        np.testing.assert_allclose(F, [fx, 0.0, fz], rtol=1e-14, atol=1e-22)
        assert F @ s < 0.0  # pushes away from the Sun (docs/orbit_coupling.md)
    else:
        np.testing.assert_array_equal(F, 0.0)  # face turned away from the Sun


def test_srp_apophis_dish_value():
    # docs/orbit_coupling.md / thesis asteroid case: P = 100 µN/m², ρs = 1, 9 m² at normal incidence → 1.8 mN
    F = face_srp_forces(np.array([[0.0, 0.0, -1.0]]), np.array([9.0]), np.array([0.0, 0.0, -1.0]),
                        np.array([1.0]), 100e-6, 1.0, 0.0)[0]
    np.testing.assert_allclose(F, [0.0, 0.0, 1.8e-3], rtol=1e-14)


@pytest.mark.parametrize("deg", ANGLES)
def test_drag_single_face_closed_form(deg):
    # F = −½ ρ C_D A max(0, n̂·v̂) |v| v: magnitude ½ρ C_D A cosθ v², along −v̂; zero if cosθ ≤ 0
    rho, cd, A, speed = 3.7e-12, 2.2, 1.5, 7700.0
    th = math.radians(deg)
    v = speed * np.array([math.cos(th), math.sin(th), 0.0])
    F = face_drag_forces(np.array([[1.0, 0.0, 0.0]]), np.array([A]), v, rho, cd)[0]
    c = math.cos(th)
    if c > 0:
        np.testing.assert_allclose(F, -0.5 * rho * cd * A * c * speed * v, rtol=1e-14)
    else:
        np.testing.assert_array_equal(F, 0.0)


def test_corotating_air_at_equator():
    # v_air = ω × r: ω r = 7.292115e-5 · 6771e3 = 493.75 m/s along +y at (r, 0, 0)
    v = corotating_air_velocity(np.array([[6771e3, 0.0, 0.0], [0.0, 0.0, 7e6]]), EARTH.rotation_rate)
    np.testing.assert_allclose(v[0], [0.0, 7.292115e-5 * 6771e3, 0.0], rtol=1e-15)
    np.testing.assert_array_equal(v[1], 0.0)


def test_bad_reflectivities_and_density():
    n, a = np.array([[0.0, 0.0, 1.0]]), np.array([1.0])
    with pytest.raises(ValueError, match="specular"):
        face_srp_forces(n, a, [0, 0, 1], [1.0], 4.56e-6, 0.8, 0.5)
    with pytest.raises(ValueError, match="rho"):
        face_drag_forces(n, a, [0, 0, 1], -1.0, 2.2)
