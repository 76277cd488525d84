"""What a factorisation of the Newton matrix is given and what it offers
(:mod:`structure.solvers.factorization`).

- :class:`FreePattern`: the free-DOF block of the model's fixed sparsity pattern
  (:class:`structure.mechanics.assembly.SparsePattern`), gathered from the full pattern's
  data in one indexing, as its upper triangle (CSR) or as the whole symmetric block (CSC);
- :class:`Precision`: the floating-point precision of the factor;
- :class:`SparseFactorization`: the interface every built-in factorisation implements,
  chosen once by name when the integrator is built (it satisfies
  :class:`structure.solvers.linear_solver.LinearSolver`, the seam of other backends);
- :func:`iterative_refinement` of a solve with a factor.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray

from ..mechanics.assembly import SparsePattern


class FreePattern:
    """The upper triangle of the free-DOF block of a :class:`SparsePattern`: CSR
    structure (fixed) and the positions of its entries in the full pattern's data; and
    the whole free block (CSC) with the upper triangle's positions mirrored below the
    diagonal, so both are gathered from the data in one indexing each."""

    def __init__(self, pattern: SparsePattern, free: NDArray[np.int64]) -> None:
        n = pattern.n_dof
        # positions in the pattern's data, 32-bit where they fit (half the memory)
        position = np.int32 if pattern.nnz < np.iinfo(np.int32).max else np.int64
        index = sp.csr_matrix((np.arange(1, pattern.nnz + 1, dtype=float), pattern.indices,
                               pattern.indptr), shape=(n, n))
        block = sp.triu(index[free][:, free], format="csr")
        block.sort_indices()
        self.take = block.data.astype(position) - 1
        self.indptr, self.indices = block.indptr, block.indices
        self.shape = block.shape
        mirrored = (block + sp.triu(block, k=1, format="csr").T).tocsc()
        mirrored.sort_indices()
        self.mirrored_take = mirrored.data.astype(position) - 1
        self.mirrored_indptr, self.mirrored_indices = mirrored.indptr, mirrored.indices

    def matrix(self, data: NDArray[np.float64]) -> sp.csr_matrix:
        """The free upper-triangular block (CSR) of full-pattern ``data``."""
        return sp.csr_matrix((data[self.take], self.indices, self.indptr), shape=self.shape)

    def symmetric_matrix(self, data: NDArray[np.float64]) -> sp.csc_matrix:
        """The free block (CSC) of full-pattern ``data``, its upper triangle mirrored: the
        matrix the upper triangle stands for, without building and transposing it."""
        return sp.csc_matrix((data[self.mirrored_take], self.mirrored_indices,
                              self.mirrored_indptr), shape=self.shape)


@dataclass(frozen=True)
class Precision:
    """A precision of the factor: its ``name``, the ``dtype`` of the factorised values and
    the solves, and MKL PARDISO's ``iparm[27]`` for it (0 double, 1 single)."""

    name: str
    dtype: type[np.floating[Any]]
    pardiso_flag: int


#: The precisions of the factor by name (module docstring of :mod:`structure.solvers.factorization`).
FACTOR_PRECISIONS = {p.name: p for p in (Precision("double", np.float64, 0),
                                         Precision("single", np.float32, 1))}


#: Iterative refinement steps at most of :func:`iterative_refinement`.
MAX_REFINEMENTS = 8


def iterative_refinement(solve: Callable[[NDArray[np.float64]], NDArray[np.float64]],
                         block: sp.spmatrix, b: NDArray[np.float64]) -> tuple[NDArray[np.float64], float]:
    """``block⁻¹ b`` from ``solve`` (a factor of ``block``, perhaps in lower precision),
    refined with residuals in double precision until a correction stops shrinking by half
    or reaches round-off, at most :data:`MAX_REFINEMENTS` times (Higham 2002, §12.1: from
    a factor of relative error ``ε_f`` each correction shrinks by about ``κ(block) ε_f``);
    returns the solution and the last correction's largest entry."""
    x = solve(b)
    previous = size = np.inf
    for _ in range(MAX_REFINEMENTS):
        dx = solve(b - block @ x)
        x = x + dx
        size = float(np.abs(dx).max())
        if size > 0.5 * previous or size <= np.finfo(float).eps * np.abs(x).max():
            break
        previous = size
    return x, size


class SparseFactorization(ABC):
    """Factorises successive matrices of one :class:`FreePattern`; :meth:`solve` with the last.

    ``stats``: the Cholesky's ``analyses`` and ``refactorizations`` and the ``fallbacks``
    to ``LDLᵀ``; ``indefinite_stats``: the ``LDLᵀ``'s ``analyses`` and
    ``refactorizations`` (zero where a factorisation has no such step).
    """

    #: Its name in :data:`structure.solvers.factorization.SOLVERS`.
    name: ClassVar[str]
    #: The names of the precisions it factorises in.
    precisions: ClassVar[tuple[str, ...]]
    #: What it needs installed (for the message when it is not).
    requirement: ClassVar[str] = ""

    def __init__(self, free: FreePattern, precision: Precision) -> None:
        self.free = free
        self.precision = precision
        self.stats = dict(analyses=0, refactorizations=0, fallbacks=0)
        self.indefinite_stats = dict(analyses=0, refactorizations=0)

    @classmethod
    def available(cls) -> bool:
        """Whether it can run here (its libraries are installed)."""
        return True

    @abstractmethod
    def factorize(self, data: NDArray[np.float64]) -> None:
        """Factorise the matrix with full-pattern values ``data``."""

    @abstractmethod
    def solve(self, b: NDArray[np.float64]) -> NDArray[np.float64]:
        """``S⁻¹ b`` (free DOF) with the last factorisation."""

    def refine(self, block: sp.spmatrix, b: NDArray[np.float64]) -> tuple[NDArray[np.float64], float]:
        """``block⁻¹ b`` for the matrix ``block`` last factorised, refined
        (:func:`iterative_refinement`), and the last correction's largest entry."""
        return iterative_refinement(self.solve, block, b)
