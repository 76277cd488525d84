"""The fixed sparsity pattern (structure/mechanics/assembly.py): built from node pairs where
the elements' DOF are whole node blocks, from DOF pairs otherwise, the two identical.

Reference: SciPy's COO → CSR conversion, which sums duplicate entries (another code path).
"""

import numpy as np
import pytest
import scipy.sparse as sp
from helpers import cell_structure

from structure.mechanics.assembly import NODE_DOF, SparsePattern, node_blocks


def coo_reference(element_dofs, element_matrices, n_dof):
    """``Σ_e A_e`` by SciPy's COO constructor."""
    k = element_dofs.shape[1]
    rows = np.repeat(element_dofs, k, axis=1).ravel()
    cols = np.tile(element_dofs, (1, k)).ravel()
    return sp.coo_matrix((element_matrices.ravel(), (rows, cols)), shape=(n_dof, n_dof)).tocsr()


@pytest.fixture(scope="module")
def frame_dofs():
    _, _, model = cell_structure((3, 2, 2))
    return model.pattern.element_dofs, model.pattern.n_dof


def test_node_pairs_and_dof_pairs_give_the_same_pattern(frame_dofs):
    dofs, n = frame_dofs
    assert node_blocks(dofs, n) is not None              # the beam frame: node blocks
    by_nodes = SparsePattern(dofs, n)
    # the same DOF pairs with each node's DOF listed backwards: not in blocks, so the
    # pattern is built from the DOF pairs, and must come out the same
    e, k = dofs.shape
    order = (np.arange(k).reshape(-1, NODE_DOF)[:, ::-1]).ravel()
    assert node_blocks(dofs[:, order], n) is None
    by_dofs = SparsePattern(dofs[:, order], n)
    assert np.array_equal(by_nodes.indptr, by_dofs.indptr)
    assert np.array_equal(by_nodes.indices, by_dofs.indices)
    A = np.random.default_rng(3).standard_normal((e, k, k))
    diagonal = np.random.default_rng(4).standard_normal(n)
    ours = by_nodes.assemble_matrix(A, diagonal)
    theirs = by_dofs.assemble_matrix(A[:, order][:, :, order], diagonal)
    assert np.array_equal(ours.data, theirs.data)        # same sums in the same order, bit for bit
    reference = coo_reference(dofs, A, n) + sp.diags(diagonal)
    assert abs(ours - reference).max() <= 1e-14 * abs(reference).max()


def test_a_node_in_no_element_keeps_its_diagonal(frame_dofs):
    dofs, n = frame_dofs
    pattern = SparsePattern(dofs, n + NODE_DOF)          # one more node, in no element
    assert node_blocks(dofs, n + NODE_DOF) is None
    last = pattern.assemble_matrix(np.zeros((dofs.shape[0], dofs.shape[1], dofs.shape[1])),
                                   np.ones(n + NODE_DOF))[n:, :]
    assert last.nnz == NODE_DOF and np.array_equal(last.toarray()[:, n:], np.eye(NODE_DOF))


def test_values_of_a_matrix_in_the_pattern_and_outside_it(frame_dofs):
    dofs, n = frame_dofs
    pattern = SparsePattern(dofs, n)
    e, k = dofs.shape
    A = pattern.assemble_matrix(np.random.default_rng(5).standard_normal((e, k, k)))
    some = sp.csr_matrix(A.multiply(abs(A) > 1.0))        # a sub-pattern: zeros elsewhere
    data = pattern.values(some)
    assert np.array_equal(sp.csr_matrix((data, pattern.indices, pattern.indptr), shape=A.shape).toarray(),
                          some.toarray())
    assert n - 1 not in pattern.indices[pattern.indptr[0]:pattern.indptr[1]]   # DOF 0 and the last apart
    with pytest.raises(ValueError, match="outside the sparsity pattern"):
        pattern.values(sp.csr_matrix(([1.0], ([0], [n - 1])), shape=(n, n)))
