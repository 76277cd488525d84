"""Static equilibrium ``f_int(x, R; L0) = f_ext`` by Newton with line search and
load stepping (docs/modelling.md#equations-of-motion-and-solvers).

A free-flying structure is singular (6 rigid-body modes); rigid motion is
removed by constraints, never by an artificial spring:

- **free, unloaded** (no held nodes, no load callables): the equilibrium shape
  is invariant under rigid motion, so one node near the centre of mass is held
  while Newton runs (the tangent is then symmetric positive definite and is
  factorised in SuperLU's symmetric mode), and the rigid motion of the result
  is removed at the end: the mass-weighted centre of mass is put back where it
  was and the mass-weighted best-fit rotation (Kabsch/Horn) from the start
  configuration is undone, so ``Σ m_i Δx_i = 0`` holds exactly and the mean
  rotation is zero;
- **free, loaded** (follower loads are not rigid-motion invariant): six
  linearised constraints per Newton correction — ``Σ m_i δx_i = 0`` and
  ``Σ m_i (x_i − x_c) × δx_i = 0`` — solved as a saddle-point (KKT) system;
- **held nodes**: the held DOF are removed.

Newton uses the consistent tangent and is *modified*: the factorisation is reused across
iterations while each correction is at most ``contraction`` times the previous
one, and refreshed otherwise (the residual is always exact, so the converged
state is the same; only the path is cheaper).  The line search's trial residual
is the next iteration's residual, so each iteration costs one force evaluation
and one back-substitution.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, fields

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray

from ..errors import IntegrationFailed
from ..mechanics.beams import SectionProperties
from ..mechanics.formulations import Formulation
from ..mechanics.model import State, StructuralModel
from ..mechanics.rotations import best_fit_rotation
from .factorization import sparse_lu

Vector = NDArray[np.float64]
#: ``δ`` (n*6) of a residual (n*6) with one factorisation of the tangent.
TangentSolve = Callable[[Vector], Vector]


@dataclass
class StaticResult:
    """The equilibrium ``state``, the Newton ``iterations`` and load ``increments`` it took,
    the last ``residual_norm`` (N) and the tangent's ``factorizations``."""

    state: State
    iterations: int
    increments: int
    residual_norm: float
    factorizations: int = 0


def _rigid_constraints(x: np.ndarray, m: np.ndarray) -> sp.csr_matrix:
    """Rows (6, n*6): Σ m δx = 0 and Σ m (x - x_c) × δx = 0."""
    n = len(x)
    xc = (m[:, None] * x).sum(0) / m.sum()
    r = x - xc
    C = np.zeros((6, n, 6))
    for k in range(3):
        C[k, :, k] = m
    # (r × δx)_k = eps_kij r_i δx_j
    C[3, :, 1], C[3, :, 2] = -m * r[:, 2], m * r[:, 1]
    C[4, :, 0], C[4, :, 2] = m * r[:, 2], -m * r[:, 0]
    C[5, :, 0], C[5, :, 1] = -m * r[:, 1], m * r[:, 0]
    scale = np.linalg.norm(C.reshape(6, -1), axis=1)
    return sp.csr_matrix(C.reshape(6, -1) / scale[:, None])


def interpolate_sections(p0: SectionProperties, p1: SectionProperties, lam: float) -> SectionProperties:
    """Sections ``p0 + lam (p1 - p0)``, field by field (load stepping in rest lengths and stiffness)."""
    return SectionProperties(**{f.name: (1 - lam) * getattr(p0, f.name) + lam * getattr(p1, f.name)
                                for f in fields(SectionProperties)})


def _remove_rigid_motion(start: State, state: State, m: np.ndarray, formulation: Formulation) -> State:
    """``state`` moved rigidly so that its mass centre and best-fit attitude are those of ``start``."""
    Q = best_fit_rotation(start.x, state.x, m).T          # undo the rotation start -> state
    c0 = (m[:, None] * start.x).sum(0) / m.sum()
    c1 = (m[:, None] * state.x).sum(0) / m.sum()
    x = (state.x - c1) @ Q.T + c0
    # (linear kinematics: small rotation vectors, and the undone rotation is small as well)
    return State(x, formulation.turned(state.rot, Q), state.v)


def _weighted_norm(r: np.ndarray, free: np.ndarray, length_scale: float) -> float:
    """Euclidean norm of the free residual with moments divided by ``length_scale`` (N)."""
    w = r.reshape(-1, 6).copy()
    w[:, 3:] /= length_scale
    return float(np.linalg.norm(w.ravel()[free]))


def _held_node(x: np.ndarray, m: np.ndarray) -> int:
    """The node nearest the mass centre (held while a free, unloaded structure is solved)."""
    xc = (m[:, None] * x).sum(0) / m.sum()
    return int(np.argmin(np.linalg.norm(x - xc, axis=1)))


def _constant(p: SectionProperties) -> Callable[[float], SectionProperties]:
    """The sections provider that gives ``p`` at every time (one load step)."""
    def sections(_t: float) -> SectionProperties:
        return p
    return sections


def _kkt_solve(K: sp.csr_matrix, C: sp.csr_matrix, n_dof: int) -> TangentSolve:
    """The solve of the tangent ``K`` with the six rigid-motion constraints ``C δ = 0`` (KKT)."""
    lu = sparse_lu(sp.bmat([[K, C.T], [C, None]]))

    def solve(rhs: Vector) -> Vector:
        x: Vector = lu.solve(np.concatenate([rhs, np.zeros(6)]))[:n_dof]
        return x
    return solve


def _reduced_solve(K: sp.csr_matrix, free: NDArray[np.int64], n_dof: int) -> TangentSolve:
    """The solve of the tangent ``K`` on the ``free`` DOF (SPD: SuperLU's symmetric mode)."""
    lu = sparse_lu(K[free][:, free], "symmetric")

    def solve(rhs: Vector) -> Vector:
        out = np.zeros(n_dof)
        out[free] = lu.solve(rhs[free])
        return out
    return solve


def solve_static(model: StructuralModel, t: float, state: State,
                 start_sections: SectionProperties | None = None, increments: int = 1,
                 tol: float = 1e-9, max_iter: int = 40, contraction: float = 0.3) -> StaticResult:
    """Equilibrium at time ``t`` starting from ``state``.

    With ``start_sections`` the sections are ramped from them to ``model.sections(t)``
    in ``increments`` equal load steps.  ``tol`` bounds the relative correction
    (translations over the largest element length, rotations in rad).  The
    tangent factorisation is reused while corrections shrink by at least
    ``contraction`` per iteration (modified Newton; ``contraction = 0`` refactorises
    every iteration, i.e. full Newton).
    """
    target = model.sections(t)
    p0 = target if start_sections is None else start_sections
    length_scale = float(np.max(model.frame.reference_lengths))
    n_dof = model.frame.n_dof
    masses = model.nodal_masses(t)
    kkt = model.held_nodes.size == 0 and bool(model.loads)
    hold_one = model.held_nodes.size == 0 and not model.loads
    if hold_one:
        node = _held_node(state.x, masses)
        free = np.setdiff1d(np.arange(n_dof), 6 * node + np.arange(6))
    else:
        free = model.free
    start = state.copy()
    state = state.copy()
    state.v[:] = 0.0
    total_iters = factorizations = 0
    res_norm = np.inf
    for inc in range(1, increments + 1):
        lam = inc / increments
        p = interpolate_sections(p0, target, lam)
        stepped = model.with_sections(_constant(p))
        solve: TangentSolve | None = None
        previous = 0.0            # no contraction measured yet: refresh after the first step
        r = stepped.evaluate(t, state).f_int - stepped.external_force(t, state)
        for _it in range(max_iter):
            if solve is None:
                K = stepped.evaluate(t, state, tangent=True).K
                assert K is not None, "evaluate(tangent=True) gives the tangent"
                factorizations += 1
                solve = (_kkt_solve(K, _rigid_constraints(state.x, masses), n_dof) if kkt
                         else _reduced_solve(K, free, n_dof))
            delta = solve(-r)
            # Safeguarded full step: with the consistent tangent Newton converges
            # quadratically from the full step, even when the first residual after it is
            # much larger (a straight cantilever under a large end moment: 4700x).  The step
            # is halved only while the trial residual is not finite or blows up (1e8x;
            # moments weighted by 1/length_scale to compare them with forces).
            r0 = _weighted_norm(r, free, length_scale)
            step = 1.0
            for _ in range(8):
                trial = model.displaced(state, step * delta)
                r_t = stepped.evaluate(t, trial).f_int - stepped.external_force(t, trial)
                if np.all(np.isfinite(r_t)) and \
                        _weighted_norm(r_t, free, length_scale) <= 1e8 * r0:
                    break
                step *= 0.5
            state, r = trial, r_t
            res_norm = float(np.linalg.norm(r if kkt else r[free]))
            total_iters += 1
            d = step * delta.reshape(-1, 6)
            size = max(np.abs(d[:, :3]).max() / length_scale, np.abs(d[:, 3:]).max())
            if size <= tol:
                break
            if size > contraction * previous:
                solve = None          # slow progress: refresh the tangent
            previous = size
        else:
            raise IntegrationFailed(t, f"static equilibrium did not converge in {max_iter} Newton "
                                       f"iterations at load step {inc}/{increments} "
                                       f"(last correction {size:.3g}, residual {res_norm:.3g} N)")
    if hold_one:
        state = _remove_rigid_motion(start, state, masses, model.formulation)
    return StaticResult(state, total_iters, increments, res_norm, factorizations)
