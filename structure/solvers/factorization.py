"""Factorisation of the symmetric Newton matrix ``S = β' M + γ' C + K`` on the free DOF
(docs/modelling.md#time-integration, "Newton matrix" and "Precision of the Cholesky factor").

``S`` keeps the fixed sparsity pattern of :class:`structure.mechanics.assembly.SparsePattern`
(every matrix is assembled into it, explicit zeros included), so its fill-reducing
ordering and symbolic analysis depend on the frame alone.  The factorisations, by name in
:data:`FACTORIZATIONS` (each a :class:`~structure.solvers.factor_interface.SparseFactorization`,
chosen once when the integrator is built):

``pardiso``
    Sparse Cholesky of Intel MKL PARDISO, ``LDLᵀ`` for indefinite matrices
    (:mod:`structure.solvers.pardiso`).
``superlu``
    ``scipy.sparse.linalg.splu`` in symmetric mode (diagonal pivots) with a minimum-degree
    ordering of ``A + Aᵀ``, faster than its default COLAMD ordering on these matrices.

and ``solver = "auto"`` (default, :data:`SOLVERS`) takes ``pardiso`` from
:data:`PARDISO_MIN_DOF` free DOF where ``pypardiso`` is installed, else ``superlu``: on
small matrices both solve in well under a millisecond and SuperLU avoids PARDISO's
one-time start-up (loading MKL; docs/performance.md).

Precision of the factor, by name in :data:`PRECISIONS`: ``double``; ``single``, PARDISO's
Cholesky in single precision for positive-definite matrices, the ``LDLᵀ`` staying in
double; and ``auto`` (default), single from :data:`SINGLE_PRECISION_MIN_DOF` free DOF with
PARDISO, else double.  The factor only sets Newton's rate of convergence, as a factor kept
from an earlier configuration does: every residual is evaluated in double precision and
Newton stops on the size of its corrections, so the converged step is the same to the
factor's relative error (about ``κ₂(S) 2⁻²⁴``; Higham 2002, §10.1) times the last
correction.  Below the threshold the factorisation is not what a step costs, and double
keeps every scene's results those of a double factor (docs/performance.md).

Every other sparse solve of ``structure`` and ``missions`` goes through this module too
(a test scans the sources, tests/test_factorization_route.py):

- a symmetric positive-definite matrix on the pattern, the mass matrix (the initial
  accelerations, a velocity jump): :meth:`NewtonFactorization.solve_positive_definite`,
  in the Newton matrix's own factorisation, refined in double precision, or
  :func:`solve_positive_definite` with a factorisation of its own;
- matrices off the pattern (the static tangent, its saddle-point system, the block
  elimination of the ODE reference, shift-invert Lanczos): :func:`sparse_lu`, SciPy's
  SuperLU with the options of :data:`SUPERLU_OPTIONS`; :func:`shift_invert`;
  :func:`jacobi_cg`, conjugate gradients for a well-conditioned matrix.
"""

from __future__ import annotations

from typing import Any, ClassVar

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from numpy.typing import NDArray

from ..errors import InvalidInput
from ..mechanics.assembly import SparsePattern
from .factor_interface import FACTOR_PRECISIONS, FreePattern, Precision, SparseFactorization
from .linear_solver import LinearSolver, LinearSolverFactory
from .pardiso import PardisoFactorization

#: SuperLU's options (``scipy.sparse.linalg.splu`` keywords) by the structure of a matrix:
#: ``general`` its defaults (COLAMD ordering, partial pivoting); ``diagonal`` pivots on the
#: diagonal, minimum-degree ordering of ``A + Aᵀ`` (a diagonally dominant matrix);
#: ``symmetric`` that in SuperLU's symmetric mode (a positive-definite matrix).
SUPERLU_OPTIONS: dict[str, dict[str, Any]] = {
    "general": {},
    "diagonal": dict(permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0),
    "symmetric": dict(permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0,
                      options=dict(SymmetricMode=True)),
}


def sparse_lu(A: sp.spmatrix, structure: str = "general") -> spla.SuperLU:
    """SuperLU of the square sparse ``A`` with the options of ``structure`` (a key of
    :data:`SUPERLU_OPTIONS`); ``.solve(b)`` solves with it."""
    return spla.splu(sp.csc_matrix(A), **SUPERLU_OPTIONS[structure])


def shift_invert(A: sp.spmatrix, M: sp.spmatrix, sigma: float) -> spla.LinearOperator:
    """``(A - σ M)⁻¹`` as an operator, by SuperLU (the ``OPinv`` of shift-invert Lanczos,
    ``scipy.sparse.linalg.eigsh``; the factorisation it makes itself without one)."""
    shifted = A - sigma * M
    lu = sparse_lu(shifted)
    return spla.LinearOperator(shifted.shape, matvec=lu.solve, dtype=shifted.dtype)


def jacobi_cg(A: sp.spmatrix, b: NDArray[np.float64], rtol: float) -> NDArray[np.float64]:
    """``A⁻¹ b`` of a well-conditioned symmetric positive-definite ``A`` by conjugate
    gradients preconditioned by its diagonal, to the relative residual ``rtol``; SuperLU
    where CG does not converge."""
    x, info = spla.cg(A, b, rtol=rtol, atol=0.0, M=sp.diags(1.0 / A.diagonal()))
    if info:
        x = sparse_lu(A).solve(b)
    result: NDArray[np.float64] = x
    return result


class SuperLUFactorization(SparseFactorization):
    """SciPy's SuperLU of the free block (module docstring); double precision only."""

    name: ClassVar[str] = "superlu"
    precisions: ClassVar[tuple[str, ...]] = ("double",)

    def __init__(self, free: FreePattern, precision: Precision) -> None:
        super().__init__(free, precision)
        self._lu: spla.SuperLU | None = None

    def factorize(self, data: NDArray[np.float64]) -> None:
        self._lu = None                   # no earlier factor stays if splu raises
        self._lu = sparse_lu(self.free.symmetric_matrix(data), "symmetric")

    def solve(self, b: NDArray[np.float64]) -> NDArray[np.float64]:
        assert self._lu is not None, "solve() needs a factorisation"
        x: NDArray[np.float64] = self._lu.solve(b)
        return x


#: The factorisations by name.
FACTORIZATIONS: dict[str, type[SparseFactorization]] = {
    f.name: f for f in (PardisoFactorization, SuperLUFactorization)}
#: The name of the choice by size (module docstring), a solver and a precision.
AUTO = "auto"
#: Names of the ``solver``: ``auto`` or a factorisation's.
SOLVERS = (AUTO, *FACTORIZATIONS)
DEFAULT_SOLVER = AUTO
#: Precisions of the Cholesky factor (module docstring, "Precision of the factor").
PRECISIONS = (AUTO, *FACTOR_PRECISIONS)
DEFAULT_PRECISION = AUTO
#: Free DOF from which ``auto`` factorises in single precision.
SINGLE_PRECISION_MIN_DOF = 20_000
#: Free DOF from which ``auto`` takes PARDISO.
PARDISO_MIN_DOF = 1_000


def _chosen_solver(solver: str, n_free: int) -> type[SparseFactorization]:
    """The factorisation of the ``solver`` name for ``n_free`` free DOF (``auto``: by size)."""
    if solver == AUTO:
        large = n_free >= PARDISO_MIN_DOF
        return PardisoFactorization if large and PardisoFactorization.available() else SuperLUFactorization
    return FACTORIZATIONS[solver]


def _chosen_precision(precision: str, factorization: type[SparseFactorization], n_free: int) -> str:
    """The precision name of ``precision`` for ``factorization`` and ``n_free`` free DOF
    (``auto``: single from :data:`SINGLE_PRECISION_MIN_DOF` where it can)."""
    if precision == AUTO:
        large = n_free >= SINGLE_PRECISION_MIN_DOF
        precision = "single" if large and "single" in factorization.precisions else "double"
    if precision not in factorization.precisions:
        able = " or ".join(repr(name) for name, f in FACTORIZATIONS.items() if precision in f.precisions)
        raise InvalidInput(f"precision {precision!r} needs the solver {able}, not {factorization.name!r}")
    return precision


class NewtonFactorization:
    """Factorises successive matrices with one sparsity pattern; ``solve(b)`` with the last.

    ``pattern`` the model's :class:`SparsePattern`, ``free`` the free DOF indices,
    ``solver`` one of :data:`SOLVERS` or a
    :class:`~structure.solvers.linear_solver.LinearSolverFactory` (another backend; its
    ``auto`` precision is double), ``precision`` (of the Cholesky factor) one of
    :data:`PRECISIONS`; ``solver`` and ``precision`` hold the resolved names, ``factor``
    the chosen :class:`~structure.solvers.linear_solver.LinearSolver`.
    ``stats``: counts of the Cholesky's ``analyses`` and ``refactorizations``, and
    ``fallbacks`` (matrices factorised as ``LDLᵀ``: refused by the Cholesky, or sent
    straight to ``LDLᵀ`` after an indefinite one).  ``indefinite_stats``: the ``LDLᵀ``'s
    ``analyses`` and ``refactorizations``.
    """

    def __init__(self, pattern: SparsePattern, free: NDArray[np.int64],
                 solver: str | LinearSolverFactory = DEFAULT_SOLVER,
                 precision: str = DEFAULT_PRECISION) -> None:
        self.pattern, self.free, self.backend = pattern, free, solver
        self.factor: LinearSolver
        if not isinstance(solver, str):
            self._plug_in(solver, precision)
            return
        if solver not in SOLVERS:
            raise InvalidInput(f"solver {solver!r} is not one of {', '.join(SOLVERS)}")
        if precision not in PRECISIONS:
            raise InvalidInput(f"precision {precision!r} is not one of {', '.join(PRECISIONS)}")
        if solver in FACTORIZATIONS and not FACTORIZATIONS[solver].available():
            raise InvalidInput(f"solver {solver!r} needs {FACTORIZATIONS[solver].requirement}")
        factorization = _chosen_solver(solver, len(free))
        self.solver = factorization.name
        self.precision = _chosen_precision(precision, factorization, len(free))
        self.factor = factorization(FreePattern(pattern, free), FACTOR_PRECISIONS[self.precision])

    def _plug_in(self, factory: LinearSolverFactory, precision: str) -> None:
        """``factor`` from another backend's ``factory`` (class docstring)."""
        self.precision = "double" if precision == AUTO else precision
        if self.precision not in FACTOR_PRECISIONS:
            raise InvalidInput(f"precision {precision!r} is not one of {', '.join(PRECISIONS)}")
        factor = factory(FreePattern(self.pattern, self.free), FACTOR_PRECISIONS[self.precision])
        if not isinstance(factor, LinearSolver):
            raise InvalidInput(f"linear solver {factor!r} lacks a member of LinearSolver "
                               "(structure.solvers.linear_solver)")
        self.factor, self.solver = factor, factor.name

    @property
    def stats(self) -> dict[str, int]:
        """The Cholesky's ``analyses``, ``refactorizations`` and ``fallbacks`` (class docstring)."""
        return self.factor.stats

    @property
    def indefinite_stats(self) -> dict[str, int]:
        """The ``LDLᵀ``'s ``analyses`` and ``refactorizations``."""
        return self.factor.indefinite_stats

    def factorize(self, data: NDArray[np.float64]) -> None:
        """Factorise the matrix with full-pattern values ``data`` (the CSR data of
        :meth:`SparsePattern.assemble_matrix`)."""
        self.factor.factorize(data)

    def solve(self, b: NDArray[np.float64]) -> NDArray[np.float64]:
        """``S⁻¹ b`` with the last factorisation."""
        return self.factor.solve(b)

    def solve_positive_definite(self, A: sp.spmatrix, b: NDArray[np.float64]) -> NDArray[np.float64]:
        """``A⁻¹ b`` on the free DOF of a symmetric positive-definite ``A`` in the pattern
        (the mass matrix), to round-off in double precision.

        A diagonal ``A`` (a lumped mass) divides.  Otherwise ``A`` is factorised in place
        of the last factorisation (its symbolic analysis reused: the next matrix must be
        factorised anew) and the solution is refined iteratively, residuals in double
        precision, until a correction stops shrinking by half (Higham 2002, §12.1): from a
        factor of relative error ``ε_f`` each correction shrinks by about ``κ(A) ε_f``
        (the mass matrix: ``κ`` about 10³, 3 after scaling by its diagonal).  Where the
        last correction is not at round-off (``κ(A) ε_f`` near 1) it is solved again
        with a factor in double precision (:func:`solve_positive_definite`).
        """
        if _is_diagonal(A):
            x: NDArray[np.float64] = b / A.diagonal()[self.free]
            return x
        data = self.pattern.values(A)
        block = self.factor.free.symmetric_matrix(data)
        self.factor.factorize(data)
        x, size = self.factor.refine(block, b)
        if size > np.sqrt(np.finfo(float).eps) * np.abs(x).max() and self.precision != "double":
            return solve_positive_definite(self.pattern, self.free, A, b, self.backend)
        return x


def _is_diagonal(A: sp.spmatrix) -> bool:
    """Whether the sparse ``A`` stores its diagonal only."""
    if A.nnz > A.shape[0]:
        return False
    coo = sp.coo_matrix(A)
    return bool(np.array_equal(coo.row, coo.col))


def solve_positive_definite(pattern: SparsePattern, free: NDArray[np.int64], A: sp.spmatrix,
                            b: NDArray[np.float64],
                            solver: str | LinearSolverFactory = DEFAULT_SOLVER) -> NDArray[np.float64]:
    """``A⁻¹ b`` on the ``free`` DOF of a symmetric positive-definite ``A`` in ``pattern``
    (the mass matrix: a velocity jump), with a double-precision factorisation of ``solver``
    of its own (:meth:`NewtonFactorization.solve_positive_definite`)."""
    return NewtonFactorization(pattern, free, solver, "double").solve_positive_definite(A, b)
