"""Fixed-surface film cells (kind ``film``, docs/modelling.md#fixed-surface-film-cells)
against their analytic laws: the Mylar-balloon volume (Paulsen 1994), the slack radius at
the unfolding pressure, the ideal gas law at the design volume (thesis Eq. 3-1), the thin
sphere's membrane strain (Timoshenko & Woinowsky-Krieger §14.1), continuity at the
transition and the membrane's pressure stiffness ``2π p r`` (Feng & Yang 1973)."""

import math

import numpy as np
import pytest
from scipy.integrate import quad

from structure.cells.design import MYLAR_BALLOON_VOLUME, CellDesign, CellMaterial, mylar_balloon
from structure.cells.properties import cell_properties
from structure.errors import InvalidInput
from structure.kinds import FILM, kind_codes

R_S, T = 287.05, 293.0
E_MYLAR, NU, T_FILM = 4.9e9, 0.38, 12e-6          # DuPont Mylar datasheet; 12 um film
R_D = float(mylar_balloon(0.0725)[0])             # 14.5 cm discs (thesis §3.3): 5.530 cm
P0 = 10.0                                         # unfolding pressure, Pa


@pytest.fixture(scope="module")
def design():
    return CellDesign(CellMaterial.from_poisson(E_MYLAR, NU, 1390.0), T_FILM, R_D, P0, T)


def film(design, masses):
    m = np.asarray(masses, dtype=float)
    return cell_properties(m, design, kind=["film"] * m.size)


def transition_mass(design):
    """Gas mass at which the slack film reaches its shape, stretched by the strain at p0."""
    stretch = (1 - NU) * R_D / (2 * E_MYLAR * T_FILM)
    return P0 * MYLAR_BALLOON_VOLUME * (R_D * (1 + stretch * P0)) ** 3 / (R_S * T), stretch


def test_mylar_balloon_volume_is_the_integral_of_its_profile():
    # Paulsen's profile z'(x) = -x^2 / sqrt(r^4 - x^4); V = 2 * int 2 pi x z dx, r = 1.
    def z(x):
        return quad(lambda u: u * u / math.sqrt(1 - u ** 4), x, 1)[0]
    volume = 2 * quad(lambda x: 2 * math.pi * x * z(x), 0, 1, limit=200)[0]
    kappa = MYLAR_BALLOON_VOLUME
    assert kappa == pytest.approx(volume, rel=1e-8)
    assert kappa == pytest.approx(2.74581, abs=1e-5)


def test_slack_radius_follows_the_gas_at_the_unfolding_pressure(design):
    m_t, _ = transition_mass(design)
    m = m_t * np.array([0.01, 0.2, 0.5, 0.999])
    props = film(design, m)
    volume = m * R_S * T / P0                     # ideal gas at p0 (Eq. 3-1)
    np.testing.assert_allclose(props.volume, volume, rtol=1e-13)
    np.testing.assert_allclose(props.radius, np.cbrt(volume / MYLAR_BALLOON_VOLUME), rtol=1e-13)
    np.testing.assert_array_equal(props.pressure, P0)


def test_taut_pressure_is_the_ideal_gas_at_the_design_volume(design):
    # The thesis's trapped air (§3.3): 5.95e-7 kg per cell.
    m = np.array([5.95e-7, 2e-6])
    props = film(design, m)
    np.testing.assert_allclose(props.pressure * props.volume, m * R_S * T, rtol=1e-13)
    # at the unstretched Mylar balloon V_d = 2.7458 r^3 = 464.4 cm3: p = m R_s T / V_d = q,
    # less the film's stretch: the series root of p (1 + s p)^3 = q, q (1 - 3 s q + 15 (s q)^2),
    # to O((s q)^3) ~ 1e-10 (s q <= 1e-4)
    v_d = MYLAR_BALLOON_VOLUME * R_D ** 3
    _, s = transition_mass(design)
    q = m * R_S * T / v_d
    np.testing.assert_allclose(props.pressure, q * (1 - 3 * s * q + 15 * (s * q) ** 2), rtol=1e-9)
    assert v_d == pytest.approx(464.4e-6, rel=1e-3)
    assert props.pressure[0] == pytest.approx(107.76, abs=0.01)


def test_taut_radius_is_the_design_radius_plus_the_membrane_strain(design):
    m_t, _ = transition_mass(design)
    props = film(design, m_t * np.array([1.5, 10.0, 100.0]))
    strain = (1 - NU) * props.pressure * R_D / (2 * E_MYLAR * T_FILM)   # thin sphere
    np.testing.assert_allclose(props.radius, R_D * (1 + strain), rtol=1e-14)
    # a film cannot grow its surface: 100 times the gas, 16 um more radius (0.029 %)
    assert props.radius[-1] / R_D - 1 == pytest.approx(2.91e-4, abs=1e-6)


def test_the_law_is_continuous_at_the_transition(design):
    m_t, s = transition_mass(design)
    below, above = film(design, [m_t * (1 - 1e-10)]), film(design, [m_t * (1 + 1e-10)])
    for field in ("radius", "volume", "pressure", "rest_length", "youngs_modulus"):
        a, b = getattr(below, field)[0], getattr(above, field)[0]
        assert b == pytest.approx(a, rel=1e-9), field
    assert above.radius[0] == pytest.approx(R_D * (1 + s * P0), rel=1e-9)


def test_the_edge_stiffens_with_pressure(design):
    m_t, _ = transition_mass(design)
    props = film(design, m_t * np.array([1.0, 2.0, 5.0, 10.0]))
    fraction = design.wall_volume() / (props.volume + design.wall_volume())
    # E = f E_mat + 2 pi p r L0 / A (Eq. 3-36 plus the pressure stiffness, Feng & Yang 1973)
    expected = fraction * E_MYLAR + 2 * math.pi * props.pressure * props.radius * props.rest_length \
        / design.beam_area
    np.testing.assert_allclose(props.youngs_modulus, expected, rtol=1e-13)
    assert np.all(np.diff(props.youngs_modulus) > 0)
    np.testing.assert_allclose(props.shear_modulus / props.youngs_modulus,
                               1 / (2 * (1 + NU)), rtol=1e-13)
    # at the thesis's 108 Pa the pressure term adds 82 % to the smeared film
    thesis = film(design, [5.95e-7])
    wall = design.wall_volume() / (thesis.volume[0] + design.wall_volume()) * E_MYLAR
    assert thesis.youngs_modulus[0] / wall - 1 == pytest.approx(0.8175, abs=1e-3)


def test_a_film_cell_beside_a_flexible_one_keeps_its_own_law(design):
    # the kernel reuses the column of an equal neighbour: never across the film law
    m = 5.95e-7
    mixed = cell_properties(np.array([m, m, m]), design, kind=["flexible", "film", "flexible"])
    alone = cell_properties(np.array([m]), design)
    assert mixed.radius[0] == alone.radius[0] == mixed.radius[2]
    assert mixed.pressure[0] == P0 and mixed.pressure[1] > 10 * P0
    assert mixed.radius[1] == film(design, [m]).radius[0]


def test_film_is_a_cell_kind():
    assert kind_codes(["film", "flexible"], 2).tolist() == [FILM, 0]
    with pytest.raises(InvalidInput, match=r"0\.\.4"):
        kind_codes([5], 1)
