"""The corotational mass matrix assembled in one compiled pass (issue 22; docs/performance.md,
"Mass assembly only where it is used").

- :func:`structure.mechanics.mass_kernel.axis_mass_matrix_kernel` scatters each block entry
  as it computes it, leaving out the structural zeros and computing block ``(j, i)`` as
  block ``(i, j)`` transposed.  Reference: the previous assembly, the (E, 12, 12) blocks
  ``(α_ij δ_km + β_ij r_k r_m) + γ_ij [r]×_km`` written out elementwise (IEEE operations
  one by one, as the compiled block loop did) and scatter-added by
  :meth:`structure.mechanics.assembly.SparsePattern.assemble_matrix`: equal to the last bit.
- Who asks for the assembled mass: the integrator once at a restart (the initial
  accelerations) and once per step attempt (Newton's matrix and the rigid split's ``M Φ``, at
  the time of the step and the configuration of the last factorisation), the model caching
  it for the same sections object and configuration.  So an inflating structure, whose
  sections are new at every step, assembles ``1 + attempts`` times; a structure whose
  sections stay assembles at the restart and once per factorisation.
"""

from dataclasses import replace

import numpy as np
import pytest
from helpers import INFLATED_GAS, cell_structure

from structure.cells.gas_components import Inflation
from structure.solvers.generalized_alpha import AlphaSettings, GeneralizedAlpha


def _previous_assembly(model, p, x):
    """The mass matrix as the (E, 12, 12) blocks of the compiled coefficients, entry by entry
    ``(α δ + β r_k r_m) + γ [r]×`` with the chords of the compiled loop
    (``d / sqrt((d₀² + d₁²) + d₂²)``), scatter-added on the model's pattern."""
    alpha, beta, gamma = model._mass._coefficients(p)
    nodes = model._edge_nodes
    d = x[nodes[:, 1]] - x[nodes[:, 0]]
    length = np.sqrt((d[:, 0] * d[:, 0] + d[:, 1] * d[:, 1]) + d[:, 2] * d[:, 2])
    r = d / length[:, None]
    zero = np.zeros(len(r))
    skew = np.stack([np.stack([zero, -r[:, 2], r[:, 1]], 1), np.stack([r[:, 2], zero, -r[:, 0]], 1),
                     np.stack([-r[:, 1], r[:, 0], zero], 1)], 1)             # (E, 3, 3)
    rr = r[:, :, None] * r[:, None, :]
    diagonal = np.where(np.eye(3, dtype=bool), alpha[:, :, :, None, None], 0.0)
    blocks = (diagonal + beta[:, :, :, None, None] * rr[:, None, None]) \
        + gamma[:, :, :, None, None] * skew[:, None, None]                  # (E, 4, 4, 3, 3)
    return model.pattern.assemble_matrix(blocks.transpose(0, 1, 3, 2, 4).reshape(-1, 12, 12))


@pytest.mark.parametrize("distortion", [0.0, 0.05])
def test_compiled_assembly_equals_the_previous_one_to_the_last_bit(distortion):
    inflate = Inflation(None, INFLATED_GAS, 0.0, 1.0)
    _, cells, model = cell_structure((3, 2, 2), gas=[inflate], initial_gas=0.2 * INFLATED_GAS,
                                     mass_model="corotational")
    rng = np.random.default_rng(7)
    edge = float(np.max(model.frame.reference_lengths))
    x = model.frame.node_xyz + distortion * edge * rng.standard_normal(model.frame.node_xyz.shape)
    inflating = cells.sections(0.4)
    # every element its own mass and rest length (parallel elements of an edge differ)
    n = len(inflating.mass)
    p = replace(inflating, mass=inflating.mass * (1.0 + 0.5 * rng.random(n)),
                L0=inflating.L0 * (1.0 + 0.2 * rng.random(n)))
    got = model._mass.matrix(p, x)
    expected = _previous_assembly(model, p, x)
    assert np.array_equal(got.indptr, expected.indptr) and np.array_equal(got.indices, expected.indices)
    # bit patterns equal: no sign of a zero differs either
    assert np.array_equal(got.data.view(np.int64), expected.data.view(np.int64))
    # not a comparison of zeros: the axis-aligned chords leave two thirds of the entries zero
    assert np.count_nonzero(got.data) > (0.5 if distortion else 0.3) * got.nnz
    assert abs(got - got.T).max() == 0.0              # symmetric exactly


def _count_assemblies(model):
    """Wrap the model's mass model so that its assemblies are counted (returned list)."""
    calls = []
    matrix = model._mass.matrix

    def counted(p, x):
        calls.append(p)
        return matrix(p, x)

    model._mass.matrix = counted
    return calls


def test_inflating_structure_assembles_once_a_step_attempt_and_at_the_restart():
    inflate = Inflation(None, INFLATED_GAS, 0.0, 1.0)
    _, _, model = cell_structure((2, 2, 1), gas=[inflate], initial_gas=0.2 * INFLATED_GAS,
                                 mass_model="corotational")
    calls = _count_assemblies(model)
    ga = GeneralizedAlpha(model, AlphaSettings(step=1e-3, adaptive=False))
    assert len(calls) == 1                            # the restart's initial accelerations
    ga.advance(0.01)
    attempts = ga.stats.steps + ga.stats.rejected
    assert ga.stats.steps == 10
    assert len(calls) == 1 + attempts


def test_steady_structure_assembles_once_per_factorised_configuration():
    _, _, model = cell_structure((2, 2, 1), mass_model="corotational")
    calls = _count_assemblies(model)
    ga = GeneralizedAlpha(model, AlphaSettings(step=1e-3, adaptive=False))
    ga.advance(0.01)
    # the restart's, which the first step shares (same sections, same state); then one per
    # factorisation, at the step after it (the configuration the factorisation was built in)
    assert ga.stats.steps == 10 and ga.stats.factorizations >= 1
    assert len(calls) == 1 + ga.stats.factorizations
    assert len({id(p) for p in calls}) == 1           # one sections object throughout
