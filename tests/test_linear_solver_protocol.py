"""The linear-solver seam (structure/solvers/linear_solver.py): both local backends satisfy
the :class:`LinearSolver` protocol and solve through it, and the integrator takes any
object that satisfies it.

References: NumPy's dense ``numpy.linalg.solve`` (LAPACK ``gesv``, another code path) on
the assembled matrix; for the integrator, the built-in factorisation's own steps, which a
dense LAPACK Cholesky (``scipy.linalg.cho_factor``, ``potrf``) must reproduce to round-off.
"""

import numpy as np
import pytest
import scipy.linalg as la
import scipy.sparse as sp
from helpers import INFLATED_GAS, cell_structure
from numpy.typing import NDArray

from structure.cells.gas_components import Inflation
from structure.errors import InvalidInput
from structure.solvers.factor_interface import (
    FACTOR_PRECISIONS,
    FreePattern,
    Precision,
    iterative_refinement,
)
from structure.solvers.factorization import FACTORIZATIONS, NewtonFactorization
from structure.solvers.generalized_alpha import AlphaSettings, GeneralizedAlpha
from structure.solvers.linear_solver import LinearSolver


class DenseCholesky:
    """A backend written against the protocol alone: LAPACK's dense Cholesky of the free
    block (``potrf``/``potrs`` through ``scipy.linalg``), for the test only."""

    name = "dense-cholesky"

    def __init__(self, free: FreePattern, precision: Precision) -> None:
        self.free, self.precision = free, precision
        self.stats = dict(analyses=0, refactorizations=0, fallbacks=0)
        self.indefinite_stats = dict(analyses=0, refactorizations=0)
        self._factor: tuple[NDArray[np.float64], bool] | None = None

    def factorize(self, data: NDArray[np.float64]) -> None:
        self._factor = la.cho_factor(self.free.symmetric_matrix(data).toarray())
        self.stats["refactorizations"] += 1

    def solve(self, b: NDArray[np.float64]) -> NDArray[np.float64]:
        assert self._factor is not None
        x: NDArray[np.float64] = la.cho_solve(self._factor, b)
        return x

    def refine(self, block: sp.spmatrix, b: NDArray[np.float64]) -> tuple[NDArray[np.float64], float]:
        return iterative_refinement(self.solve, block, b)


def spd_matrix():
    """An SPD Newton-like matrix of a 3×2×2 cell array held at one node: ``10⁵ M + K`` on
    the model's pattern (data) and as the dense free block."""
    _, _, model = cell_structure((3, 2, 2), held=(0,), mass_model="corotational")
    state = model.initial_state()
    S = 1e5 * model.mass_matrix(0.0, state) + model.evaluate(0.0, state, tangent=True).K
    free = model.free
    dense = S.toarray()[np.ix_(free, free)]
    assert np.linalg.eigvalsh(dense).min() > 0
    return model, model.pattern.values(S), dense


@pytest.mark.parametrize("name", ["pardiso", "superlu"])
def test_local_backends_solve_through_the_protocol(name):
    backend = FACTORIZATIONS[name]
    if not backend.available():
        pytest.skip(f"{name} needs {backend.requirement}")
    model, data, dense = spd_matrix()
    solver: LinearSolver = backend(FreePattern(model.pattern, model.free), FACTOR_PRECISIONS["double"])
    assert isinstance(solver, LinearSolver)
    assert solver.name == name and solver.precision.name == "double"
    b = np.random.default_rng(0).standard_normal(dense.shape[0])
    solver.factorize(data)
    expected = np.linalg.solve(dense, b)
    np.testing.assert_allclose(solver.solve(b), expected, rtol=1e-10, atol=1e-10 * np.abs(expected).max())
    x, last = solver.refine(sp.csr_matrix(dense), b)
    np.testing.assert_allclose(x, expected, rtol=1e-10, atol=1e-10 * np.abs(expected).max())
    assert last <= 1e-10 * np.abs(x).max()          # refinement ends at round-off


def test_an_object_lacking_a_member_is_not_a_linear_solver():
    class NoRefine:
        name, precision, free, stats, indefinite_stats = "x", None, None, {}, {}

        def factorize(self, data): ...

        def solve(self, b): ...

    assert isinstance(DenseCholesky(None, FACTOR_PRECISIONS["double"]), LinearSolver)
    assert not isinstance(NoRefine(), LinearSolver)
    _, _, model = cell_structure((1, 1, 1))
    with pytest.raises(InvalidInput, match="lacks a member of LinearSolver"):
        NewtonFactorization(model.pattern, model.free, lambda free, precision: NoRefine())


def test_the_integrator_steps_alike_with_a_backend_plugged_in():
    """A single inflating cell with the corotational mass (its initial accelerations solve
    a non-diagonal mass matrix through ``refine``), 30 fixed 1 ms steps: positions and
    velocities the built-in SuperLU's to 1e-12 (relative), the same Newton counts."""
    runs = {}
    for solver in ("superlu", DenseCholesky):
        inflate = Inflation(None, 0.5 * INFLATED_GAS, 0.0, 0.05)
        lattice, _, model = cell_structure((1, 1, 1), mass_model="corotational", gas=[inflate],
                                           damping_beta=0.05)
        ga = GeneralizedAlpha(model, AlphaSettings(step=1e-3, adaptive=False, linear_solver=solver))
        ga.advance(0.03)
        runs[solver if isinstance(solver, str) else "dense"] = (ga.state.x.copy(), ga.state.v.copy(),
                                                               ga.stats.newton_iterations,
                                                               lattice.edge_length)
    (x0, v0, n0, edge), (x1, v1, n1, _) = runs["superlu"], runs["dense"]
    assert np.abs(x1 - x0).max() <= 1e-12 * edge
    assert np.abs(v1 - v0).max() <= 1e-12 * np.abs(v0).max()
    assert n1 == n0 > 0
