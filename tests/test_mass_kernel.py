"""The compiled corotational-mass coefficients (structure/mechanics/mass_kernel.py,
``edge_axis_mass_coefficients``) against the vectorised reference
(structure/mechanics/axis_mass.py, ``axis_mass_coefficients`` summed over parallel elements).

Reference: the NumPy path itself, which test_mass.py checks against a refined-edge frame;
the compiled loop makes the same products in the same order, so the two must agree to the
last bit (asserted to a relative 1e-13, the brief's round-off bound).
"""

import dataclasses

import numpy as np
import pytest
from helpers import cell_structure

from structure.mechanics.mass import CompiledCorotationalMass, CorotationalMass


def _distorted_sections(p, seed):
    """Sections of ``p`` with every element's mass, rest length, J and A scaled by 0.5–1.5
    (independently per element: parallel elements of an edge then differ)."""
    rng = np.random.default_rng(seed)
    scaled = {name: getattr(p, name) * rng.uniform(0.5, 1.5, len(p.L0)) for name in ("mass", "L0", "J", "A")}
    return dataclasses.replace(p, **scaled)


@pytest.mark.parametrize("shape, seed", [((2, 2, 1), None), ((3, 2, 2), 5)])
def test_compiled_coefficients_equal_the_vectorised_ones(shape, seed):
    _, _, model = cell_structure(shape, mass_model="corotational")
    p = model.sections(0.0)
    if seed is not None:
        p = _distorted_sections(p, seed)
    numpy_path, compiled = CorotationalMass(model), CompiledCorotationalMass(model)
    for expected, got in zip(numpy_path._coefficients(p), compiled._coefficients(p), strict=True):
        assert got.shape == (len(model._edge_nodes), 4, 4)
        np.testing.assert_allclose(got, expected, rtol=1e-13, atol=0.0)
    # and the matrix and the kinetic energy built from them, in a deformed moving state
    rng = np.random.default_rng(7)
    x = model.frame.node_xyz + 0.01 * rng.standard_normal(model.frame.node_xyz.shape)
    v = rng.standard_normal(model.frame.n_dof)
    M_ref, M = numpy_path.matrix(p, x), compiled.matrix(p, x)
    assert abs(M - M_ref).max() <= 1e-13 * abs(M_ref).max()
    t_ref, t = v @ numpy_path.product(p, x, v), v @ compiled.product(p, x, v)
    assert t == pytest.approx(t_ref, rel=1e-13)


def test_coefficients_are_reused_for_equal_sections_and_rebuilt_for_others():
    # exact behaviour of the cache: a new object with the same inputs reuses the arrays,
    # one with another mass gets new ones (scaled by the mass: the coefficients are linear in m)
    _, _, model = cell_structure((2, 1, 1), mass_model="corotational")
    mass = CompiledCorotationalMass(model)
    p = model.sections(0.0)
    first = mass._coefficients(p)
    assert mass._coefficients(dataclasses.replace(p))[0] is first[0]
    heavier = mass._coefficients(dataclasses.replace(p, mass=2.0 * p.mass))
    assert heavier[0] is not first[0]
    np.testing.assert_allclose(heavier[0], 2.0 * first[0], rtol=1e-15, atol=0.0)
