"""The gas's explicit power (structure/solvers/gas_work.py) from the state's one evaluation.

Reference: the definition it implements, the one-sided differences of ``E = T + U`` of a
fixed state with the sections at ``t`` and ``t ± δ`` (docs/modelling.md#energy-balance),
each energy from a full model evaluation (``GasWork.energies``, the previous
implementation).  The edge deformations of a state do not depend on the sections, so the
strain energies summed from them are the model's own sums: equal to the last bit with the
compiled kernel (asserted to 1e-12 of the power), to round-off with the vectorised one.
"""

import pytest
from helpers import INFLATED_GAS, cell_structure

from structure.cells.gas_components import Inflation
from structure.mechanics.model import StructuralModel
from structure.mechanics.rest_length_rate import REST_RATE_STEP
from structure.solvers.gas_work import GasWork
from structure.solvers.generalized_alpha import AlphaSettings, GeneralizedAlpha

H = 1e-3


@pytest.fixture(scope="module")
def inflating():
    """Four cells inflating from stowed over 1 s, integrated to 20 ms: (model, t, state)."""
    inflate = Inflation(None, INFLATED_GAS, 0.0, 1.0)
    _, _, model = cell_structure((2, 2, 1), gas=[inflate], initial_gas=0.0, mass_model="corotational",
                                 damping_beta=0.05)
    ga = GeneralizedAlpha(model, AlphaSettings(step=H, adaptive=False))
    ga.advance(0.02)
    return model, ga.t, ga.state


def test_gas_powers_equal_the_differences_of_full_evaluations(inflating):
    model, t, state = inflating
    gas = GasWork(model)
    delta = min(REST_RATE_STEP * max(1.0, abs(t)), 0.01 * H)
    before, now, after = (sum(gas.energies(s, state)) for s in (t - delta, t, t + delta))
    left, right, ev = gas.powers(t, state, H)
    assert ev is not None and ev.strain_energy == pytest.approx(gas.energies(t, state)[1], rel=1e-15)
    assert abs(left) > 0.0 and abs(right) > 0.0
    assert left == pytest.approx((now - before) / delta, rel=1e-12)
    assert right == pytest.approx((after - now) / delta, rel=1e-12)


@pytest.mark.parametrize("kernel", ["compiled", "numpy"])
def test_strain_energy_of_the_deformations_is_the_evaluations(inflating, kernel):
    model, t, state = inflating
    model = StructuralModel(model.frame, model.sections, mass="corotational", damping_beta=0.05,
                            kernel=kernel)
    gas = GasWork(model)
    d = model.evaluate(t, state).deformation
    for s in (t - 1e-3, t + 1e-3):
        assert gas.strain_energy(s, d) == pytest.approx(model.evaluate(s, state).strain_energy, rel=1e-13)
