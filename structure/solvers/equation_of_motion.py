"""The residual of the equation of motion that generalised-α drives to zero at ``t_{n+1}``
(docs/modelling.md#equations-of-motion-and-solvers)::

    r = M(q) (ä + α v) + g(q, v) + f_int(q, v) - f_ext(t, q, v)   (N, N m; n*6)

with ``g`` the velocity terms of a configuration-dependent mass
(:meth:`StructuralModel.inertial_force`) and ``α`` the mass-proportional damping.
Every force evaluation is counted in the integrator's :class:`SolverStats`.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray

from ..mechanics.model import Evaluation, State, StructuralModel
from .integrator_output import SolverStats

Vector = NDArray[np.float64]
#: A trial state at ``t_{n+1}``, its evaluation and its residual (n*6).
TrialEvaluation = tuple[State, Evaluation, Vector]
#: ``M⁻¹ b`` on the free DOF of the mass matrix ``M`` (full) and ``b`` (free DOF), e.g.
#: :meth:`structure.solvers.factorization.NewtonFactorization.solve_positive_definite`.
MassSolve = Callable[[sp.csr_matrix, Vector], Vector]


class EquationOfMotion:
    """Residuals of ``model`` at trial states, counting force evaluations in ``stats``."""

    def __init__(self, model: StructuralModel, stats: SolverStats) -> None:
        self.model = model
        self.stats = stats
        #: ``f_ext`` (n*6) of the last residual: the loads' power at a converged step
        #: (docs/modelling.md#energy-balance) without evaluating them again.
        self.external: Vector = np.zeros(model.frame.n_dof)

    def evaluate(self, t: float, state: State, rate_side: int = -1) -> Evaluation:
        """The model's evaluation (forces and energies, no tangent) at ``(t, state)``, counted;
        ``rate_side`` as :meth:`StructuralModel.evaluate`."""
        self.stats.force_evaluations += 1
        return self.model.evaluate(t, state, tangent=False, rate_side=rate_side)

    def residual(self, t: float, state: State, acc: Vector, ev: Evaluation) -> Vector:
        """``r`` (module docstring) of the true accelerations ``acc`` (n*6) and the
        evaluation ``ev`` at ``(t, state)``."""
        model = self.model
        if model.alpha:
            acc = acc + model.alpha * state.v.ravel()
        self.external = model.external_force(t, state)
        r: Vector = model.inertial_force(t, state, acc) + ev.f_int - self.external
        return r

    def external_power(self, state: State) -> float:
        """``f_extᵀ v`` (W) of the last residual's loads and the velocities of ``state``, summed
        without BLAS (its threads wait on the solver's on a shared machine: 7 ms CPU a call at
        31,752 DOF, docs/performance.md)."""
        return float(np.einsum("i,i->", self.external, state.v.ravel()))

    def trial(self, state: State, dq: Vector, v1: Vector) -> State:
        """``state`` displaced by ``dq`` (n*6), with the velocities ``v1`` (n*6; a view of it)."""
        trial = self.model.displaced(state, dq)
        trial.v = v1.reshape(-1, 6)
        return trial

    def at(self, t1: float, state: State, dq: Vector, acc1: Vector, v1: Vector) -> TrialEvaluation:
        """The trial state of :meth:`trial` at ``t1``, its evaluation and its residual with
        the true accelerations ``acc1``."""
        trial = self.trial(state, dq, v1)
        ev = self.evaluate(t1, trial)
        return trial, ev, self.residual(t1, trial, acc1, ev)

    def accelerations(self, t: float, state: State, mass_solve: MassSolve) -> tuple[Vector, Evaluation]:
        """True accelerations (n*6) from the equation of motion at ``(t, state)``,
        ``M ä = f_ext - f_int - α M v - g`` on the free DOF (zero on the held), solved by
        ``mass_solve``, and the evaluation there (with the rest-length rates of a step that
        starts at ``t``: their right derivative)."""
        model = self.model
        M = model.mass_matrix(t, state)
        ev = self.evaluate(t, state, rate_side=1)
        r = self.residual(t, state, np.zeros(model.frame.n_dof), ev)
        acc = np.zeros(model.frame.n_dof)
        free = model.free
        acc[free] = mass_solve(M, -r[free])
        return acc, ev
