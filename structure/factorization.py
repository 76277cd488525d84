"""Factorisation of the symmetric Newton matrix ``S = β' M + γ' C + K`` on the free DOF.

``S`` keeps the fixed sparsity pattern of :class:`structure.assembly.SparsePattern`
(every matrix is assembled into it, explicit zeros included), so its fill-reducing
ordering and symbolic analysis depend on the frame alone.  Solvers, by name in
:data:`SOLVERS`:

``auto`` (default)
    ``pardiso`` for at least :data:`PARDISO_MIN_DOF` free DOF where ``pypardiso`` is
    installed, else ``superlu``: on small matrices SuperLU's solve is faster
    (2,592 DOF, one thread: PARDISO factorises 8× faster but solves 2× slower, and
    modified Newton solves far more often than it factorises; at 8,712 DOF it
    factorises 9–13× faster and solves as fast).

``pardiso``
    Sparse Cholesky (``LLᵀ``, supernodal, nested-dissection ordering) of Intel MKL
    PARDISO (Schenk & Gärtner 2004) through ``pypardiso``: the symbolic analysis
    (PARDISO phase 11) runs once per pattern, every later matrix is only refactorised
    numerically (phase 22).  A matrix that is not positive definite (PARDISO error
    −4: a stiffness softened past the mass term, a buckling structure) is handed to
    SuperLU instead.  Measured on the 41×41×2 sheet's matrix (31,752 DOF):
    analysis 0.65 s, refactorisation 0.6–0.7 s, 7.4 M factor nonzeros, against
    SuperLU's 5.9 s and 19.3 M (see ``docs/modelling.md``, Newton matrix).
``superlu``
    ``scipy.sparse.linalg.splu`` in symmetric mode with a minimum-degree ordering of
    ``A + Aᵀ`` (about 2× faster than its default COLAMD ordering on these matrices).

``pypardiso`` (and MKL) is a dependency on x86-64 only, where MKL has wheels.
"""

from __future__ import annotations

import ctypes

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from .errors import InvalidInput

try:                                   # MKL wheels exist for x86-64 Linux and Windows only
    import pypardiso
    from pypardiso.pardiso_wrapper import PyPardisoError
except ImportError:                    # pragma: no cover - depends on the platform
    pypardiso = None

SOLVERS = ("auto", "pardiso", "superlu")
DEFAULT_SOLVER = "auto"
#: Free DOF from which ``auto`` takes PARDISO.
PARDISO_MIN_DOF = 5_000
#: Threads of PARDISO (MKL's PARDISO domain only).  One: on a shared 2-core machine more
#: threads spin against the other processes and the BLAS of the rest of the step (21×21×2
#: sheet, 0.3 s of inflation: 3.2 s with MKL's default two threads, 1.5 s with one; the
#: 41×41×2 refactorisation takes the same time with either).
PARDISO_THREADS = 1
_MKL_DOMAIN_PARDISO = 4

#: PARDISO matrix type of a real symmetric positive-definite matrix, and its
#: error code for a matrix that is not (Intel oneMKL reference, ``pardiso``).
_SPD, _NOT_POSITIVE_DEFINITE = 2, -4


class FreePattern:
    """The upper triangle of the free-DOF block of a :class:`SparsePattern`: CSR
    structure (fixed) and the positions of its entries in the full pattern's data."""

    def __init__(self, pattern, free):
        n = pattern.n_dof
        index = sp.csr_matrix((np.arange(1, pattern.nnz + 1, dtype=float), pattern.indices,
                               pattern.indptr), shape=(n, n))
        block = sp.triu(index[free][:, free], format="csr")
        block.sort_indices()
        self.take = block.data.astype(np.int64) - 1
        self.indptr, self.indices = block.indptr, block.indices
        self.shape = block.shape

    def matrix(self, data):
        """The free upper-triangular block (CSR) of full-pattern ``data``."""
        return sp.csr_matrix((data[self.take], self.indices, self.indptr), shape=self.shape)


class NewtonFactorization:
    """Factorises successive matrices with one sparsity pattern; ``solve(b)`` with the last.

    ``pattern`` the model's :class:`SparsePattern`, ``free`` the free DOF indices,
    ``solver`` one of :data:`SOLVERS`.  ``stats``: counts of ``analyses``,
    ``refactorizations`` and ``fallbacks`` (indefinite matrices sent to SuperLU).
    """

    def __init__(self, pattern, free, solver: str = DEFAULT_SOLVER):
        if solver not in SOLVERS:
            raise InvalidInput(f"solver {solver!r} is not one of {', '.join(SOLVERS)}")
        if solver == "pardiso" and pypardiso is None:
            raise InvalidInput("solver 'pardiso' needs the pypardiso package (MKL, x86-64 only)")
        if solver == "auto":
            large = len(free) >= PARDISO_MIN_DOF
            solver = "pardiso" if large and pypardiso is not None else "superlu"
        self.solver = solver
        self._free = FreePattern(pattern, free)
        self._pardiso = None
        self._upper = None
        self._lu = None
        self.stats = dict(analyses=0, refactorizations=0, fallbacks=0)

    def factorize(self, data: np.ndarray):
        """Factorise the matrix with full-pattern values ``data`` (the CSR data of
        :meth:`SparsePattern.assemble_matrix`)."""
        upper = self._free.matrix(data)
        self._lu = None
        if self.solver == "pardiso" and self._pardiso_factorize(upper):
            return
        full = upper + sp.triu(upper, k=1, format="csr").T
        self._lu = spla.splu(full.tocsc(), permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0,
                             options=dict(SymmetricMode=True))

    def _pardiso_factorize(self, upper) -> bool:
        """PARDISO ``LLᵀ``: analysis once, numeric refactorisation afterwards; False if
        the matrix is not positive definite."""
        if self._pardiso is None:
            self._pardiso = pypardiso.PyPardisoSolver(mtype=_SPD)
            self._pardiso.libmkl.MKL_Domain_Set_Num_Threads(ctypes.c_int(PARDISO_THREADS),
                                                            ctypes.c_int(_MKL_DOMAIN_PARDISO))
            # 1-based CSR structure, converted once (the pattern is fixed)
            self._ia = upper.indptr.astype(np.int32) + 1
            self._ja = upper.indices.astype(np.int32) + 1
            self._call(11, upper.data, np.zeros(upper.shape[0]))
            self.stats["analyses"] += 1
        try:
            self._call(22, upper.data, np.zeros(upper.shape[0]))
        except PyPardisoError as error:
            if error.value != _NOT_POSITIVE_DEFINITE:
                raise
            self.stats["fallbacks"] += 1
            self._upper = None
            return False
        self.stats["refactorizations"] += 1
        self._upper = np.ascontiguousarray(upper.data)
        return True

    def _call(self, phase, data, b):
        """One PARDISO call (``phase`` 11 analysis, 22 numeric factorisation, 33 solve)."""
        ps = self._pardiso
        x = np.zeros_like(b)
        error = ctypes.c_int32(0)
        int_p, double_p = ctypes.POINTER(ctypes.c_int32), ctypes.POINTER(ctypes.c_double)
        one = ctypes.c_int32(1)
        ps._mkl_pardiso(ps.pt.ctypes.data_as(ctypes.POINTER(ps._pt_type[0])), ctypes.byref(one),
                        ctypes.byref(one), ctypes.byref(ctypes.c_int32(_SPD)),
                        ctypes.byref(ctypes.c_int32(phase)), ctypes.byref(ctypes.c_int32(len(b))),
                        data.ctypes.data_as(double_p), self._ia.ctypes.data_as(int_p),
                        self._ja.ctypes.data_as(int_p), ps.perm.ctypes.data_as(int_p),
                        ctypes.byref(one), ps.iparm.ctypes.data_as(int_p),
                        ctypes.byref(ctypes.c_int32(0)), b.ctypes.data_as(double_p),
                        x.ctypes.data_as(double_p), ctypes.byref(error))
        if error.value != 0:
            raise PyPardisoError(error.value)
        return x

    def solve(self, b: np.ndarray) -> np.ndarray:
        """``S⁻¹ b`` with the last factorisation."""
        if self._lu is not None:
            return self._lu.solve(b)
        return self._call(33, self._upper, np.ascontiguousarray(b, dtype=float))

    def __del__(self):
        if self._pardiso is not None:
            try:
                self._pardiso.free_memory(everything=True)
            except Exception:             # interpreter shutdown: MKL may be gone already
                pass
