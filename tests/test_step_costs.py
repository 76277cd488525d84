"""Cost cuts of a step that must not change its numbers (issue 22; docs/performance.md).

- :class:`structure.cells.array.CellArray` keeps its last cell states: a time asked for
  again after others returns the state built for it, equal to the last bit to a rebuild
  (reference: a fresh :class:`CellArray` of the same cells, which builds every time anew).
- The energy meter books the kinetic energy once per step: ``½ vᵀ M v`` of the assembled
  mass matrix (the definition), to round-off.
"""

import numpy as np
import pytest
from helpers import INFLATED_GAS, cell_structure

from structure.cells.array import KEPT_STATES, CellArray
from structure.cells.gas_components import Inflation
from structure.solvers.generalized_alpha import AlphaSettings, GeneralizedAlpha

FIELDS = ("E", "G", "A", "Iy", "Iz", "J", "L0", "mass")


def _inflating(mass_model="lumped"):
    inflate = Inflation(None, INFLATED_GAS, 0.0, 1.0)
    return cell_structure((2, 2, 1), gas=[inflate], initial_gas=0.0, mass_model=mass_model,
                          damping_beta=0.05)


def test_a_time_asked_again_returns_its_state_equal_to_a_rebuild():
    lattice, cells, _ = _inflating()
    times = [0.30, 0.30 - 1e-7, 0.30 + 1e-7]
    first = [cells.sections(t) for t in times]
    assert len(times) == KEPT_STATES
    for t, kept in zip(times, first, strict=True):       # every time again, after the others
        again = cells.sections(t)
        assert again is kept
        fresh = CellArray(lattice, cells.design, cells.gas_mass).sections(t)
        for name in FIELDS:
            np.testing.assert_array_equal(getattr(again, name), getattr(fresh, name))
    assert len({id(s) for s in first}) == KEPT_STATES      # the gas differs at each time
    # three further times push the kept ones out: rebuilt, to equal values
    for t in (0.5, 0.6, 0.7):
        cells.sections(t)
    rebuilt = cells.sections(times[0])
    assert rebuilt is not first[0]
    for name in FIELDS:
        np.testing.assert_array_equal(getattr(rebuilt, name), getattr(first[0], name))


def test_moved_control_gas_is_not_served_from_a_kept_state():
    _, cells, _ = _inflating()
    before = cells.sections(0.3)
    cells.sections(0.4)
    cells.set_control_gas(np.full(4, 1e-6))
    after = cells.sections(0.3)
    assert after is not before and np.all(after.mass > before.mass)


@pytest.mark.parametrize("mass_model", ["lumped", "corotational"])
def test_booked_kinetic_energy_is_half_v_M_v(mass_model):
    _, _, model = _inflating(mass_model)
    ga = GeneralizedAlpha(model, AlphaSettings(step=1e-3, adaptive=False))
    ga.advance(0.01)
    v = ga.state.v.ravel()
    expected = 0.5 * v @ (model.mass_matrix(ga.t, ga.state) @ v)
    assert expected > 0.0
    assert ga.kinetic_energy == pytest.approx(expected, rel=1e-12)
