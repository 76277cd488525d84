"""The Newton matrix of the implicit reference methods (BDF, Radau) of
:mod:`structure.solvers.ode_reference`: the sparsity of the first-order system's Jacobian
and the block-eliminated LU of ``a I - J`` (docs/accuracy.md, "Reference integrators on
inflate_sheet").

The state vector of ``n`` nodes is ``y = [x (3n), psi (3n), v (6n), D (1)]``
(:mod:`structure.solvers.ode_reference`); the configuration ``q = (x, ψ)`` and the
velocities ``v`` have 6n entries each.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray
from scipy.integrate import BDF, Radau

from ..mechanics.model import StructuralModel
from .factorization import sparse_lu


def jacobian_pattern(model: StructuralModel) -> sp.csr_matrix:
    """Sparsity pattern ``(12n+1, 12n+1)`` of ``∂ẏ/∂y`` for a lumped mass matrix.

    ``ẋ_i`` depends on ``v_i``; ``ψ̇_i`` on ``ψ_i`` and ``ω_i`` (full 3×3 blocks
    of ``Ts⁻¹``); ``v̇_i`` on the
    ``x, ψ, v`` of node ``i`` and of the nodes sharing an element with it.
    Held nodes have empty rows. Left out, as in the Newton matrix of
    generalised-α: the dependence of the external loads on the state and the
    row of ``Ḋ`` (a quadrature, converged by the Newton iterations of the
    implicit methods without it).
    """
    n = model.frame.n_nodes
    a, b = model.frame.element_nodes.T
    ones = np.ones(len(a))
    adjacency = sp.coo_matrix((ones, (a, b)), shape=(n, n))
    adjacency = ((adjacency + adjacency.T + sp.eye(n)) != 0).astype(float)
    free_nodes = np.ones(n)
    free_nodes[model.held_nodes] = 0.0
    keep = sp.diags(free_nodes)
    node = keep @ sp.eye(n)
    coupled = keep @ adjacency
    translation = np.hstack([np.eye(3), np.zeros((3, 3))])
    rotation = np.hstack([np.zeros((3, 3)), np.ones((3, 3))])
    zero = sp.csr_matrix((3 * n, 3 * n))
    rows_x = sp.hstack([zero, zero, sp.kron(node, translation)])
    rows_psi = sp.hstack([zero, sp.kron(node, np.ones((3, 3))), sp.kron(node, rotation)])
    rows_v = sp.hstack([sp.kron(coupled, np.ones((6, 3))), sp.kron(coupled, np.ones((6, 3))),
                        sp.kron(coupled, np.ones((6, 6)))])
    pattern = sp.vstack([rows_x, rows_psi, rows_v, sp.csr_matrix((1, 12 * n))])
    pattern = sp.hstack([pattern, sp.csr_matrix((12 * n + 1, 1))]).tocsr()
    pattern.eliminate_zeros()
    return pattern


def configuration_permutation(n: int) -> sp.csr_matrix:
    """``P`` (6n, 6n) with ``q = P (x, ψ)``: node-interleaved DOF from the blocks of ``y``."""
    dof = np.arange(6 * n)
    node, k = np.divmod(dof, 6)
    column = np.where(k < 3, 3 * node + k, 3 * n + 3 * node + k - 3)
    return sp.csr_matrix((np.ones(6 * n), (dof, column)), shape=(6 * n, 6 * n))


def node_blocks(upper: NDArray[np.float64], lower: NDArray[np.float64]) -> sp.bsr_matrix:
    """Block-diagonal (6n, 6n) of per-node ``[[upper_i, 0], [0, lower_i]]`` (3x3 each)."""
    n = len(upper)
    blocks = np.zeros((n, 6, 6))
    blocks[:, :3, :3] = upper
    blocks[:, 3:, 3:] = lower
    return sp.bsr_matrix((blocks, np.arange(n), np.arange(n + 1)), shape=(6 * n, 6 * n))


class ReducedLU:
    """LU of the Newton matrix ``A = a I - J`` of BDF/Radau by block elimination of
    the configuration rows (Schur complement onto the velocities).

    With the state blocks ``y = (q, v, D)`` (``q = (x, ψ)``, 6n; ``v``, 6n) and
    the pattern of :func:`jacobian_pattern` (``A_qq`` diagonal on ``x`` and 3×3
    blocks on ``ψ``; the row and column of ``D`` empty) ::

        S = A_vv - A_vq A_qq⁻¹ A_qv,     S x_v = b_v - A_vq A_qq⁻¹ b_q,
        x_q = A_qq⁻¹ (b_q - A_qv x_v),   x_D = b_D / A_DD

    ``S ≈ M⁻¹ (a² M + a C + K)`` has the sparsity of the stiffness matrix and is
    factorised like generalised-α's Newton matrix (minimum degree on
    ``S + Sᵀ``, diagonal pivots; Golub & Van Loan 2013, §3.2 and §4.2 on LU of
    diagonally dominant and symmetric positive definite matrices). SuperLU's
    default on the full ``A`` (COLAMD with partial pivoting) picks the large
    stiffness entries ``c M⁻¹ K`` as pivots and fills in several times more entries
    (docs/accuracy.md, "Reference integrators on inflate_sheet"; docs/performance.md).
    A complex ``S`` (Radau's complex-conjugate stage pair) is factorised as its real
    equivalent ``[[Re S, -Im S], [Im S, Re S]]``: scipy's complex SuperLU is much slower
    than the real one on this matrix.

    A non-diagonal mass (``mass`` given: the effective ``M`` of the free DOF, identity
    on the held ones) would make ``M⁻¹ K`` dense, so the Jacobian's velocity rows
    come scaled by ``M`` (``-K Q``, ``-(C + α M)``) and the velocity rows of
    ``A = a I − J`` are made those of ``M (a I − J)``: ``A_vv + a (M − I)`` with the
    right-hand side ``M b_v`` (``a`` read from the empty ``D`` row, ``A_DD = a``).
    """

    def __init__(self, A: sp.spmatrix, n: int, mass: sp.csr_matrix | None = None) -> None:
        A = sp.csr_matrix(A)
        q, v = slice(0, 6 * n), slice(6 * n, 12 * n)
        self._mass = mass
        A_vv = A[v, v]
        if mass is not None:     # velocity rows of J scaled by M: A_vv + a (M − I) (class doc)
            A_vv = A_vv + A[-1, -1] * (mass - sp.identity(6 * n, format="csr"))
        index = np.arange(6 * n).reshape(2 * n, 3)
        rows = np.repeat(index, 3, axis=1).ravel()
        cols = np.tile(index, (1, 3)).ravel()
        blocks = np.asarray(A[q, q][rows, cols]).reshape(2 * n, 3, 3)
        self._qq_inv = sp.bsr_matrix((np.linalg.inv(blocks), np.arange(2 * n),
                                      np.arange(2 * n + 1)), shape=(6 * n, 6 * n)).tocsr()
        self._qv, self._vq = A[q, v], A[v, q]
        schur = A_vv - self._vq @ (self._qq_inv @ self._qv)
        self._complex = np.iscomplexobj(schur)
        if self._complex:   # the real equivalent [[Re, -Im], [Im, Re]], interleaved per unknown
            schur = (sp.kron(schur.real, np.eye(2))
                     + sp.kron(schur.imag, np.array([[0.0, -1.0], [1.0, 0.0]])))
        self._lu = sparse_lu(schur, "diagonal")
        self._dd = A[-1, -1]
        self._n = n

    def _solve_schur(self, b: NDArray[Any]) -> NDArray[Any]:
        if not self._complex:
            x: NDArray[Any] = self._lu.solve(b)
            return x
        x = self._lu.solve(np.column_stack([b.real, b.imag]).ravel())
        z: NDArray[np.complex128] = x[0::2] + 1j * x[1::2]
        return z

    def solve(self, b: NDArray[Any]) -> NDArray[Any]:
        """``A⁻¹ b`` for ``b`` of shape (12n+1,)."""
        n = self._n
        bq, bv = b[:6 * n], b[6 * n:12 * n]
        if self._mass is not None:
            bv = self._mass @ bv
        xv = self._solve_schur(bv - self._vq @ (self._qq_inv @ bq))
        xq = self._qq_inv @ (bq - self._qv @ xv)
        return np.concatenate([xq, xv, [b[-1] / self._dd]])


JacobianMass = Callable[[], "sp.csr_matrix | None"]


def _reduced_lu_solver(base: type[Any]) -> type[Any]:
    """``base`` (scipy's BDF or Radau) factorising its Newton matrices with :class:`ReducedLU`;
    ``jacobian_mass()`` gives the mass the last Jacobian's velocity rows are scaled by
    (None: not scaled)."""

    class Solver(base):  # type: ignore[misc]  # scipy's solvers are untyped (Any)
        def __init__(self, fun: Callable[..., Any], t0: float, y0: NDArray[np.float64], t_bound: float,
                     jacobian_mass: JacobianMass = lambda: None, **options: Any) -> None:
            super().__init__(fun, t0, y0, t_bound, **options)
            n = (self.n - 1) // 12

            def lu(A: sp.spmatrix) -> ReducedLU:
                self.nlu += 1
                return ReducedLU(A, n, jacobian_mass())

            self.lu = lu
            self.solve_lu = lambda LU, b: LU.solve(b)

    Solver.__name__ = f"Reduced{base.__name__}"
    return Solver


#: The implicit methods with the reduced factorisation of :class:`ReducedLU`.
REDUCED_SOLVERS = {"BDF": _reduced_lu_solver(BDF), "Radau": _reduced_lu_solver(Radau)}
