"""The thesis's edge effect (T. Sinn 2016, Fig. 3-27, Eq. 3-39…3-41) against the project's gas
model, measured by ``benchmarks/edge_effect.py`` (docs/modelling.md#edge-effect-of-shared-walls-fig-3-27).

Sources: Eq. 3-40 as the thesis prints it (its sign table, typed here); the pressure's
consistent nodal loads on the exterior faces (a wall between two cells at equal pressure is
not loaded); Newton's third law; the axial spring ``δ = F L / (E A)`` of one cell; the
superposition of single cells; and the deterministic linear solve of the script.
"""

import numpy as np
import pytest

from benchmarks.edge_effect import (
    cell_sizes,
    eq_3_39,
    exterior_pressure_loads,
    grown_from_a_point,
    inflated_sheet,
    project_ratios,
    thesis_loads,
    thesis_ratios,
)
from structure.geometry.lattice import Lattice

#: Eq. 3-40's rows as printed: the signs of (x, y, z) of nodes 1…8 (thesis Fig. 3-15 numbering,
#: the lattice's corner order).
EQ_3_40 = np.array([(-1, -1, -1), (1, -1, -1), (-1, 1, -1), (1, 1, -1),
                    (-1, -1, 1), (1, -1, 1), (-1, 1, 1), (1, 1, 1)], float)


@pytest.fixture(scope="module")
def sheet():
    """inflate_sheet's cells at 50 s on its 11 x 11 x 2 lattice (the script's state)."""
    return inflated_sheet()


def test_one_cell_gets_eq_3_40():
    """One cell's summed vector is Eq. 3-40's, F_node in each axis at each node, exactly."""
    lattice = Lattice((1, 1, 1), 0.3)
    assert np.array_equal(thesis_loads(lattice, np.array([2.5])), 2.5 * EQ_3_40)


def test_summed_loads_are_the_pressure_on_the_exterior_only(sheet):
    """Eq. 3-41 on the sheet = π/2 (r/r_o)³ × the exterior faces' pressure loads (1e-12 of F_node):
    the shared walls' loads cancel, and the net force is zero (Newton's third law)."""
    p, lattice = sheet.props, sheet.lattice
    f = eq_3_39(p.gas_mass, sheet.structure.design.gas_constant, p.temperature, 0.5 * p.rest_length)
    assert f[0] == pytest.approx(np.pi / 2 * p.pressure[0] * p.radius[0] ** 3 / p.outer_radius[0],
                                 rel=1e-12)   # Eq. 3-39 with m R T = p V, V = 4/3 π r³
    exterior = exterior_pressure_loads(lattice, float(p.pressure[0]))
    factor = np.pi / 2 * (p.radius[0] / p.outer_radius[0]) ** 3
    assert np.abs(sheet.loads - factor * exterior).max() < 1e-12 * f[0]
    assert np.abs(sheet.loads.sum(axis=0)).max() < 1e-12 * f[0]
    interior_top, interior_mid = lattice.node_id([5, 5, 2]), lattice.node_id([5, 5, 1])
    assert sheet.loads[interior_top] == pytest.approx([0.0, 0.0, 4.0 * f[0]], abs=1e-12)
    assert np.abs(sheet.loads[interior_mid]).max() < 1e-12 * f[0]


@pytest.mark.parametrize("law", ["thesis", "own walls", "single walls"])
def test_one_cell_stretches_as_its_springs(sheet, law):
    """A lone cell grown by Eq. 3-40: every edge F L / (E A) long (each node's F_node per axis
    held by its one beam along that axis), to 1e-9, whatever the wall law."""
    p = sheet.props
    lattice = Lattice((1, 1, 1), float(p.rest_length[0]))
    f = 3.0
    u = grown_from_a_point(lattice, p, thesis_loads(lattice, np.array([f])), law)
    spring = f * p.rest_length[0] / (p.youngs_modulus[0] * p.area[0])
    assert cell_sizes(lattice, u)[0] == pytest.approx([spring] * 3, rel=1e-9)


def test_the_held_node_gives_the_free_solution(sheet):
    """On a 3 x 3 x 2 lattice the held-node solve equals the free one (six rigid-motion
    constraints) in every cell's size, to 1e-9: the held node's rotation is zero by symmetry."""
    lattice = Lattice((3, 3, 2), sheet.lattice.edge_length)
    loads = thesis_loads(lattice, np.full(lattice.n_cells, 3.0))
    held, free = (cell_sizes(lattice, grown_from_a_point(lattice, sheet.props, loads, "thesis", held=h))
                  for h in (True, False))
    assert held == pytest.approx(free, rel=1e-9)


def test_the_thesis_model_makes_its_border_cells_lower(sheet):
    """Border ÷ centre height 0.7594908 (the script's linear solve, deterministic: 1e-6): between
    3/4, the columns carrying their own loads (the border cell's vertical edges 2F, 2F, 4F, 4F
    on one wall each, the centre's 4F), and 1; the single-wall lumping, 0.8544625, lies between.
    The thesis's centre cell is not a cube (height ÷ width 1.658760, 1e-6), its lone cell is."""
    ratios = thesis_ratios(sheet, "thesis")
    thesis, single = ratios.height, thesis_ratios(sheet, "single walls").height
    assert ratios.centre_aspect == pytest.approx(1.658760, rel=1e-6)
    assert thesis == pytest.approx(0.7594908, rel=1e-6)
    assert 0.75 < thesis < single < 1.0
    assert single == pytest.approx(0.8544625, rel=1e-6)


def test_own_walls_and_the_project_keep_every_cell_equal(sheet):
    """Eq. 3-41's loads on each cell's own beams superpose single cells (ratio 1 to 1e-12);
    the project's rest-length model, solved statically from stowed, gives 1 to 1e-12, its
    rest lengths all equal."""
    own = thesis_ratios(sheet, "own walls")
    project = project_ratios(sheet)
    for r in (own, project):
        assert (r.height, r.width_x, r.width_y, r.centre_aspect) == pytest.approx((1.0,) * 4, abs=1e-12)
    assert np.ptp(sheet.props.rest_length) == 0.0
