"""The Newton matrix factorised by Intel MKL PARDISO (Schenk & Gärtner 2004) through
``pypardiso`` (docs/modelling.md#time-integration, "Newton matrix").

Sparse Cholesky ``LLᵀ`` (supernodal, nested-dissection ordering): the symbolic analysis
(PARDISO phase 11) runs once per pattern, every later matrix is only refactorised
numerically (phase 22).  No iterative refinement (``iparm[7] = 0``): a Cholesky factor of
a positive-definite matrix has no perturbed pivots to correct, and MKL's default
refinement steps make each solve dearer for a residual already at round-off
(docs/performance.md).

A matrix that is not positive definite (PARDISO error −4: a stiffness softened past the
mass term, a buckling or unfolding structure) is factorised as ``LDLᵀ`` with
Bunch–Kaufman pivoting (PARDISO matrix type −2) on a second PARDISO state, whose analysis
also runs once per pattern.  Its inertia (``iparm[22]``, the negative eigenvalues) says
whether the next matrix is tried as a Cholesky again: while the matrices stay
indefinite, they go to ``LDLᵀ`` directly, without the refused Cholesky.  Where a pivot had
to be perturbed (``iparm[13] > 0``) the solves refine iteratively (``iparm[7] = 2``).
``LDLᵀ`` is not the default for positive-definite matrices: it refactorises them more
slowly than the Cholesky.

In single precision (``iparm[27] = 1``) the matrix values, the Cholesky factor and the
solves are 32-bit; the ``LDLᵀ`` stays in double.  ``pypardiso`` (and MKL) is a dependency
on x86-64 only, where MKL has wheels.
"""

from __future__ import annotations

import contextlib
import copy
import ctypes
import glob
import importlib
import os
import sys
from collections.abc import Callable
from typing import Any, ClassVar, TypeVar

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray

from .factor_interface import FACTOR_PRECISIONS, FreePattern, Precision, SparseFactorization

#: Threads of PARDISO (MKL's PARDISO domain only).  One: on a shared machine more threads
#: spin against the other processes and the BLAS of the rest of the step (docs/performance.md).
PARDISO_THREADS = 1
_MKL_DOMAIN_PARDISO = 4

#: PARDISO matrix types of a real symmetric positive-definite and a real symmetric
#: indefinite matrix, and the error code for a matrix that is not positive definite
#: (Intel oneMKL reference, ``pardiso``).
_SPD, _SYMMETRIC_INDEFINITE, _NOT_POSITIVE_DEFINITE = 2, -2, -4
#: Iterative refinement steps of the solves after an ``LDLᵀ`` with perturbed pivots.
_REFINEMENT_AFTER_PERTURBATION = 2

_HANDLE_TEMPLATE: Any = None
#: pypardiso's setting for the path of MKL's runtime library (it searches when unset).
_MKL_RUNTIME_VARIABLE = "PYPARDISO_MKL_RT"

_Built = TypeVar("_Built")


def _with_mkl_runtime(build: Callable[[], _Built]) -> _Built:
    """``build()`` with ``PYPARDISO_MKL_RT`` naming MKL's runtime in this environment's
    ``lib`` (where the ``mkl`` wheel installs ``libmkl_rt.so.*``), unless it is set
    already or no such file exists (pypardiso then searches as usual)."""
    if _MKL_RUNTIME_VARIABLE in os.environ:
        return build()
    found = sorted(glob.glob(os.path.join(sys.prefix, "lib", "libmkl_rt.so*")), key=len)
    if not found:
        return build()
    os.environ[_MKL_RUNTIME_VARIABLE] = found[0]
    try:
        return build()
    finally:
        del os.environ[_MKL_RUNTIME_VARIABLE]


pypardiso: Any
try:                                   # MKL wheels exist for x86-64 Linux and Windows only
    # pypardiso builds a solver when imported, which looks for MKL (a recursive glob of the
    # environment's lib: seconds; docs/performance.md) unless it is named
    pypardiso = _with_mkl_runtime(lambda: importlib.import_module("pypardiso"))
    from pypardiso.pardiso_wrapper import PyPardisoError
except ImportError:                    # pragma: no cover - depends on the platform
    pypardiso = None


def pardiso_handle() -> Any:
    """A fresh PARDISO solver state (a ``pypardiso.PyPardisoSolver`` with its own internal
    pointers, ``iparm`` and permutation) on the MKL library loaded once per process.

    ``PyPardisoSolver()`` looks for the library anew each time it is built
    (``ctypes.util.find_library`` and a recursive glob of the environment's ``lib``, for
    every integrator of a large model; docs/performance.md); the copies share the first
    one's library handle and start from zeroed state, and the first is pointed at the
    runtime the ``mkl`` wheel installs (:func:`_with_mkl_runtime`).
    """
    global _HANDLE_TEMPLATE
    if _HANDLE_TEMPLATE is None:
        _HANDLE_TEMPLATE = _with_mkl_runtime(lambda: pypardiso.PyPardisoSolver(mtype=_SPD))
    handle = copy.copy(_HANDLE_TEMPLATE)
    handle.pt = np.zeros_like(_HANDLE_TEMPLATE.pt)
    handle.iparm = np.zeros_like(_HANDLE_TEMPLATE.iparm)
    handle.perm = np.zeros_like(_HANDLE_TEMPLATE.perm)
    return handle


class PardisoFactor:
    """One PARDISO solver state for matrices of one pattern (``upper``: the CSR structure of
    the free upper triangle, converted to 1-based indices once) and one matrix type
    ``mtype``: the symbolic analysis at the first :meth:`factorize`, numeric
    refactorisations after it."""

    def __init__(self, upper: sp.csr_matrix, mtype: int,
                 precision: Precision = FACTOR_PRECISIONS["double"]) -> None:
        self.mtype = mtype
        self.precision = precision
        self.dtype = precision.dtype
        self.handle = ps = pardiso_handle()
        ps.libmkl.MKL_Domain_Set_Num_Threads(ctypes.c_int(PARDISO_THREADS),
                                             ctypes.c_int(_MKL_DOMAIN_PARDISO))
        # MKL's defaults for the matrix type (``pardisoinit``), then: no iterative
        # refinement (module docstring) and the precision of the factor (``iparm[27]``)
        ps.libmkl.pardisoinit(ps.pt.ctypes.data_as(ctypes.POINTER(ps._pt_type[0])),
                              ctypes.byref(ctypes.c_int32(mtype)),
                              ps.iparm.ctypes.data_as(ctypes.POINTER(ctypes.c_int32)))
        ps.iparm[7] = 0
        ps.iparm[27] = precision.pardiso_flag
        # 1-based CSR structure, converted once (the pattern is fixed)
        self._ia = upper.indptr.astype(np.int32) + 1
        self._ja = upper.indices.astype(np.int32) + 1
        self.analysed = False
        self._data: NDArray[np.floating[Any]] | None = None

    def factorize(self, data: NDArray[np.float64]) -> None:
        """Factorise the upper triangle with values ``data``; raises ``PyPardisoError``."""
        self._data = None
        values = np.ascontiguousarray(data, dtype=self.dtype)
        b = np.zeros(len(self._ia) - 1, dtype=self.dtype)
        if not self.analysed:
            self._call(11, values, b)
            self.analysed = True
        self.handle.iparm[7] = 0          # no refinement, unless this factor perturbs pivots
        self._call(22, values, b)
        if self.perturbed_pivots:
            self.handle.iparm[7] = _REFINEMENT_AFTER_PERTURBATION
        self._data = values

    @property
    def negative_eigenvalues(self) -> int:
        """Negative eigenvalues of the last ``LDLᵀ`` (its inertia, ``iparm[22]``)."""
        return int(self.handle.iparm[22])

    @property
    def perturbed_pivots(self) -> int:
        """Pivots the last factorisation perturbed (``iparm[13]``)."""
        return int(self.handle.iparm[13])

    def solve(self, b: NDArray[np.float64]) -> NDArray[np.float64]:
        """``S⁻¹ b`` with the last factorisation."""
        assert self._data is not None, "solve() needs a factorisation"
        x = self._call(33, self._data, np.ascontiguousarray(b, dtype=self.dtype))
        return x if x.dtype == float else x.astype(float)

    def _call(self, phase: int, data: NDArray[Any], b: NDArray[Any]) -> NDArray[Any]:
        """One PARDISO call (``phase`` 11 analysis, 22 numeric factorisation, 33 solve);
        ``data`` and ``b`` in the factor's precision."""
        ps = self.handle
        x = np.zeros_like(b)
        error = ctypes.c_int32(0)
        int_p, value_p = ctypes.POINTER(ctypes.c_int32), ctypes.c_void_p    # a, b, x: float32 or 64
        one = ctypes.c_int32(1)
        ps._mkl_pardiso(ps.pt.ctypes.data_as(ctypes.POINTER(ps._pt_type[0])), ctypes.byref(one),
                        ctypes.byref(one), ctypes.byref(ctypes.c_int32(self.mtype)),
                        ctypes.byref(ctypes.c_int32(phase)), ctypes.byref(ctypes.c_int32(len(b))),
                        data.ctypes.data_as(value_p), self._ia.ctypes.data_as(int_p),
                        self._ja.ctypes.data_as(int_p), ps.perm.ctypes.data_as(int_p),
                        ctypes.byref(one), ps.iparm.ctypes.data_as(int_p),
                        ctypes.byref(ctypes.c_int32(0)), b.ctypes.data_as(value_p),
                        x.ctypes.data_as(value_p), ctypes.byref(error))
        if error.value != 0:
            raise PyPardisoError(error.value)
        return x

    def __del__(self) -> None:
        # at interpreter shutdown MKL may be gone already
        with contextlib.suppress(Exception):
            self.handle.free_memory(everything=True)


class PardisoFactorization(SparseFactorization):
    """PARDISO's Cholesky of the free block, ``LDLᵀ`` when it is refused (module docstring)."""

    name: ClassVar[str] = "pardiso"
    precisions: ClassVar[tuple[str, ...]] = ("double", "single")
    requirement: ClassVar[str] = "the pypardiso package (MKL, x86-64 only)"

    def __init__(self, free: FreePattern, precision: Precision) -> None:
        super().__init__(free, precision)
        self._cholesky: PardisoFactor | None = None
        #: The ``LDLᵀ`` of indefinite matrices (built at the first).
        self.ldlt: PardisoFactor | None = None
        self._indefinite = False          # the last matrix was indefinite: LDLᵀ first
        self._active: PardisoFactor | None = None       # the factor solve() uses

    @classmethod
    def available(cls) -> bool:
        return pypardiso is not None

    def factorize(self, data: NDArray[np.float64]) -> None:
        self._active = None
        upper = self.free.matrix(data)
        if not self._indefinite and self._pardiso_cholesky(upper):
            return
        if self.ldlt is None:
            self.ldlt = PardisoFactor(upper, _SYMMETRIC_INDEFINITE)
        self.indefinite_stats["analyses"] += not self.ldlt.analysed
        self.ldlt.factorize(upper.data)
        self.indefinite_stats["refactorizations"] += 1
        self._indefinite = self.ldlt.negative_eigenvalues > 0
        self.stats["fallbacks"] += 1
        self._active = self.ldlt

    def _pardiso_cholesky(self, upper: sp.csr_matrix) -> bool:
        """PARDISO ``LLᵀ`` of ``upper``; False if the matrix is not positive definite."""
        if self._cholesky is None:
            self._cholesky = PardisoFactor(upper, _SPD, self.precision)
        self.stats["analyses"] += not self._cholesky.analysed
        try:
            self._cholesky.factorize(upper.data)
        except PyPardisoError as error:
            if error.value != _NOT_POSITIVE_DEFINITE:
                raise
            return False
        self.stats["refactorizations"] += 1
        self._active = self._cholesky
        return True

    def solve(self, b: NDArray[np.float64]) -> NDArray[np.float64]:
        assert self._active is not None, "solve() needs a factorisation"
        return self._active.solve(b)
