"""The seam a linear-solver backend plugs into: :class:`LinearSolver`, what the
generalised-α integrator needs of the factorisation of its Newton matrix, and
:class:`LinearSolverFactory`, how it builds one (docs/scaling.md, "The seam").

The integrator (:class:`structure.solvers.generalized_alpha.AlphaSettings`'s
``linear_solver``) takes a built-in name (:data:`structure.solvers.factorization.SOLVERS`)
or any factory: called once with the free block's pattern and the factor's precision,
it returns an object with

- ``factorize(data)``: factorise the free block of the matrix whose full-pattern CSR
  values are ``data`` (``FreePattern.matrix`` / ``symmetric_matrix`` gather it); the
  sparsity is the same at every call, so a backend may keep its ordering and symbolic
  analysis (or its preconditioner's set-up) from the first;
- ``solve(b)``: ``S⁻¹ b`` on the free DOF with the last factorisation, to the precision
  of its factor (Newton's residuals are evaluated in double precision apart from it);
- ``refine(block, b)``: ``block⁻¹ b`` for a matrix ``block`` the last ``factorize`` was
  given, refined to round-off in double precision, and the last correction's size
  (the mass matrix's solve for the initial accelerations; Higham 2002, §12.1);
- ``name``, ``precision`` (a :class:`~structure.solvers.factor_interface.Precision`),
  ``free`` (the :class:`~structure.solvers.factor_interface.FreePattern`) and the counters
  ``stats`` (``analyses``, ``refactorizations``, ``fallbacks``) and ``indefinite_stats``.

The two local backends, PARDISO (:mod:`structure.solvers.pardiso`) and SuperLU
(:class:`structure.solvers.factorization.SuperLUFactorization`), satisfy it through
:class:`~structure.solvers.factor_interface.SparseFactorization`; a distributed one
(PETSc's KSP with a block or algebraic-multigrid preconditioner, or MUMPS as a PETSc
``PCLU``/``PCCHOLESKY`` through petsc4py) would implement the same five members on the
same data (docs/scaling.md).
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray

from .factor_interface import FreePattern, Precision


@runtime_checkable
class LinearSolver(Protocol):
    """A factorisation (or preconditioned Krylov solver) of the Newton matrix's free block
    (module docstring)."""

    @property
    def name(self) -> str:
        """Its name (in messages and the solver statistics)."""

    @property
    def precision(self) -> Precision:
        """The precision of its factor."""

    @property
    def free(self) -> FreePattern:
        """The free block's pattern it factorises."""

    @property
    def stats(self) -> dict[str, int]:
        """Counts of ``analyses``, ``refactorizations`` and ``fallbacks``."""

    @property
    def indefinite_stats(self) -> dict[str, int]:
        """Counts of an indefinite factorisation's ``analyses`` and ``refactorizations``."""

    def factorize(self, data: NDArray[np.float64]) -> None:
        """Factorise the free block of the matrix with full-pattern values ``data``."""

    def solve(self, b: NDArray[np.float64]) -> NDArray[np.float64]:
        """``S⁻¹ b`` (free DOF) with the last factorisation."""

    def refine(self, block: sp.spmatrix, b: NDArray[np.float64]) -> tuple[NDArray[np.float64], float]:
        """``block⁻¹ b`` refined in double precision, and the last correction's size."""


class LinearSolverFactory(Protocol):
    """Builds a :class:`LinearSolver` for a free block and a precision (a class of one)."""

    def __call__(self, free: FreePattern, precision: Precision) -> LinearSolver:
        """The solver of ``free`` factorising in ``precision``."""
