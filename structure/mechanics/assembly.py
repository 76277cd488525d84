"""Sparse assembly with a precomputed index pattern.

The CSR structure of the global matrix is built once from the element DOF map;
afterwards assembling is one scatter-add of the element matrices into the CSR data
array (:func:`scatter_add`; structure untouched).

Where every element's DOF are whole nodes' blocks (``NODE_DOF`` consecutive DOF from
``NODE_DOF × node``, the beam frame) and every node is in an element, the structure is
built from the node pairs (:func:`node_blocks`): a sort of ``e m²`` node-pair keys (``m``
nodes per element) instead of ``e k²`` DOF-pair keys (``k = NODE_DOF m``), 36 times fewer,
expanded to the same CSR structure and scatter positions (docs/performance.md).
"""

from __future__ import annotations

from typing import Any

import numpy as np
import scipy.sparse as sp
from numba import njit
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]
#: Positions in the data array: 32-bit where they fit (half the memory of the scatter map).
IndexArray = NDArray[np.integer[Any]]
#: DOF per node of the frame (three translations, three rotations): the block of :func:`node_blocks`.
NODE_DOF = 6


@njit(cache=True)
def scatter_add(index: IndexArray, weights: FloatArray, out: FloatArray) -> None:
    """``out[index[i]] += weights[i]`` for every ``i``, in order: the sums of the weighted
    ``np.bincount`` it replaces, to the last bit, in one pass (``bincount`` first scans
    the index array for its largest entry; see docs/performance.md)."""
    for i in range(index.shape[0]):
        out[index[i]] += weights[i]


def _index_dtype(size: int) -> type[np.integer[Any]]:
    """The integer type of positions in an array of ``size`` entries: 32-bit where they fit."""
    return np.int32 if size <= np.iinfo(np.int32).max else np.int64


def node_blocks(element_dofs: IntArray, n_dof: int) -> IntArray | None:
    """The nodes (e, k / NODE_DOF) of elements whose DOF ``element_dofs`` (e, k) are whole
    nodes' blocks ``NODE_DOF × node + (0, …, NODE_DOF − 1)``, where every node of the
    ``n_dof`` unknowns is in an element; None otherwise."""
    e, k = element_dofs.shape
    b = NODE_DOF
    if e == 0 or k % b or n_dof % b:
        return None
    blocks = element_dofs.reshape(e, k // b, b)
    nodes = blocks[:, :, 0] // b
    if not np.array_equal(blocks, b * nodes[:, :, None] + np.arange(b)):
        return None
    if np.unique(nodes).size != n_dof // b:
        return None
    result: IntArray = nodes
    return result


class SparsePattern:
    """CSR pattern for elements with DOF map ``element_dofs`` (e, k) in ``n_dof`` unknowns."""

    def __init__(self, element_dofs: IntArray, n_dof: int) -> None:
        self.element_dofs = np.asarray(element_dofs, dtype=np.int64)
        self._element_dofs_flat = self.element_dofs.ravel()
        self.n_dof = int(n_dof)
        self._diagonal_indptr = np.arange(self.n_dof + 1)
        nodes = node_blocks(self.element_dofs, self.n_dof)
        keys = self._from_dof_pairs() if nodes is None else self._from_node_pairs(nodes)
        self.nnz = keys.size
        self.indices = (keys % self.n_dof).astype(np.int32)
        self.indptr = np.searchsorted(keys // self.n_dof, self._diagonal_indptr).astype(np.int32)

    def _from_dof_pairs(self) -> IntArray:
        """The sorted keys ``row n + col`` of the entries (returned), and the scatter positions
        of the element entries and of the diagonal, from the DOF pairs of every element."""
        _e, k = self.element_dofs.shape
        rows = np.repeat(self.element_dofs, k, axis=1).ravel()
        cols = np.tile(self.element_dofs, (1, k)).ravel()
        # Diagonal always present (so added diagonal terms, e.g. lumped mass, fit the pattern).
        diag = np.arange(self.n_dof)
        keys = np.concatenate([rows * self.n_dof + cols, diag * self.n_dof + diag])
        unique, inverse = np.unique(keys, return_inverse=True)
        inverse = inverse.astype(_index_dtype(unique.size))
        self._scatter = inverse[: rows.size]
        self._diag_pos = inverse[rows.size:]
        result: IntArray = unique
        return result

    def _from_node_pairs(self, nodes: IntArray) -> IntArray:
        """:meth:`_from_dof_pairs` from the node pairs of the elements' ``nodes`` (e, m): the
        CSR row ``b I + i`` (``b = NODE_DOF``) holds the blocks ``J`` of the node row ``I``
        in order, ``b`` columns each, so the entry ``(i, j)`` of the ``q``-th block of row
        ``I`` sits at ``b² start_I + i b count_I + b q + j``."""
        b, n_nodes = NODE_DOF, self.n_dof // NODE_DOF
        e, m = nodes.shape
        pairs, inverse = np.unique((nodes[:, :, None] * n_nodes + nodes[:, None, :]).ravel(),
                                   return_inverse=True)
        block_row, block_col = pairs // n_nodes, pairs % n_nodes
        start = np.searchsorted(block_row, np.arange(n_nodes + 1))
        count = np.diff(start)[block_row]
        q = np.arange(pairs.size) - start[block_row]
        i = np.arange(b)
        position = (b * b * start[block_row, None, None] + i[None, :, None] * b * count[:, None, None]
                    + b * q[:, None, None] + i[None, None, :])           # (pairs, i, j)
        position = position.astype(_index_dtype(position.size))
        keys = np.empty(pairs.size * b * b, dtype=np.int64)
        keys[position] = ((b * block_row[:, None, None] + i[None, :, None]) * self.n_dof
                          + b * block_col[:, None, None] + i[None, None, :])
        # element entry (row slot α, DOF i; column slot γ, DOF j) -> position of its block's (i, j)
        self._scatter = position[inverse.reshape(e, m, m)].transpose(0, 1, 3, 2, 4).ravel()
        diagonal = np.searchsorted(pairs, np.arange(n_nodes) * (n_nodes + 1))
        self._diag_pos = position[diagonal][:, i, i].ravel()
        return keys

    def assemble_matrix(self, element_matrices: FloatArray,
                        diagonal: FloatArray | None = None) -> sp.csr_matrix:
        """CSR matrix ``Σ_e A_e`` (+ ``diag(diagonal)``) from element matrices (e, k, k)."""
        data = np.zeros(self.nnz)
        scatter_add(self._scatter, np.ravel(element_matrices), data)
        if diagonal is not None:
            data[self._diag_pos] += diagonal
        return self.matrix(data)

    @property
    def scatter(self) -> IndexArray:
        """The position in the data array of every element entry (e k k,), element by element,
        each element's ``k × k`` entries row by row: for a loop that adds the entries as it
        computes them (:func:`structure.mechanics.mass_kernel.axis_mass_matrix_kernel`)."""
        return self._scatter

    def matrix(self, data: FloatArray) -> sp.csr_matrix:
        """The CSR matrix with the entries ``data`` (nnz,) aligned with :attr:`indices`."""
        return sp.csr_matrix((data, self.indices, self.indptr), shape=(self.n_dof, self.n_dof))

    def assemble_vector(self, element_vectors: FloatArray) -> FloatArray:
        """Global vector ``Σ_e f_e`` from element vectors (e, k)."""
        out = np.zeros(self.n_dof)
        scatter_add(self._element_dofs_flat, np.ravel(element_vectors), out)
        return out

    def values(self, A: sp.spmatrix) -> FloatArray:
        """The entries of a matrix ``A`` whose nonzeros lie in the pattern, as a data array
        aligned with :attr:`indices` (zeros elsewhere): for sums on the fixed pattern."""
        A = A.tocsr()
        if A.nnz == self.nnz and np.array_equal(A.indptr, self.indptr) \
                and np.array_equal(A.indices, self.indices):
            data: FloatArray = A.data
            return data
        if A.nnz == self.n_dof and np.array_equal(A.indptr, self._diagonal_indptr) \
                and np.array_equal(A.indices, self._diagonal_indptr[:-1]):
            data = np.zeros(self.nnz)       # a diagonal matrix (the lumped mass)
            data[self._diag_pos] = A.data
            return data
        coo = A.tocoo()
        keys = coo.row.astype(np.int64) * self.n_dof + coo.col
        # the pattern's sorted keys ``row n + col``, rebuilt here (not kept: 8 bytes an entry)
        ours = np.repeat(np.arange(self.n_dof, dtype=np.int64), np.diff(self.indptr)) * self.n_dof \
            + self.indices
        pos = np.searchsorted(ours, keys)
        if np.any(pos >= self.nnz) or np.any(ours[np.minimum(pos, self.nnz - 1)] != keys):
            raise ValueError("matrix entries outside the sparsity pattern")
        return np.asarray(np.bincount(pos, weights=coo.data, minlength=self.nnz), dtype=np.float64)
