"""The Newton correction of a generalised-α step with the rigid-body motions split off
(docs/modelling.md#time-integration, "No spurious momentum" and "Turning structures").

For a free structure the six rigid motions ``Φ`` of the current configuration are split
off: on them the Newton matrix is ``mass_factor·M`` (internal forces are
self-equilibrated), so their part is exact, ``Φᵀ M δ = -Φᵀ r/mass_factor``; the
factorisation, possibly from an earlier configuration, only sees the self-equilibrated
rest ``r - M Φ A⁻¹ Φᵀ r`` (``A = Φᵀ M Φ``), and its answer is made M-orthogonal to ``Φ``.
So Newton's leftover error injects no momentum and no angular momentum.

The factorisation is applied in the axes it was built in: the structure has turned by the
best-fit rotation ``Q`` of its nodes since, and by objectivity ``S_now ≈ Q S_then Qᵀ``, so
``δ = Q S_then⁻¹ Qᵀ (-r)``.  A stiff, light, turning structure (the Apophis dish) otherwise
needs a new factorisation every step.  The rotation modes turn about the centre of mass
and ``Q`` is weighted by the nodal masses of :meth:`StructuralModel.nodal_masses` (the
diagonal of a consistent or corotational ``M`` is not a node's mass).

A structure with held nodes has no rigid motion: its correction is ``-S⁻¹ r``.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from numba import njit
from numpy.typing import NDArray

from ..mechanics.model import StructuralModel
from .newton_matrix import NewtonMatrix
from .rigid_modes import add_rigid_motion, centred_positions, resultants, transposed_product

Vector = NDArray[np.float64]


@njit(cache=True, error_model="numpy")
def _add_entry(a: Vector, j: int, v: float, rel: Vector) -> None:
    """``a += v Φ[j]``: the entry ``v`` of ``M`` in column ``j`` times row ``j`` of the
    modes at ``rel`` (the unit entries add ``v``, the ``e_k × r`` entries ``v · (±r)``)."""
    node = j // 6
    c = j - 6 * node
    if c == 0:
        a[0] += v
        a[4] += v * rel[node, 2]
        a[5] += v * -rel[node, 1]
    elif c == 1:
        a[1] += v
        a[3] += v * -rel[node, 2]
        a[5] += v * rel[node, 0]
    elif c == 2:
        a[2] += v
        a[3] += v * rel[node, 1]
        a[4] += v * -rel[node, 0]
    else:
        a[c] += v


@njit(cache=True)
def _node_block(indices: NDArray[np.integer], p: int, stop: int) -> bool:
    """Whether the six entries from ``p`` (before ``stop``) are the columns ``6k … 6k+5``
    of one node ``k``, in order."""
    if p + 6 > stop or indices[p] % 6 != 0:
        return False
    j = indices[p]
    return bool(indices[p + 1] == j + 1 and indices[p + 2] == j + 2 and indices[p + 3] == j + 3
                and indices[p + 4] == j + 4 and indices[p + 5] == j + 5)


@njit(cache=True, error_model="numpy")
def mass_times_modes(indptr: NDArray[np.integer], indices: NDArray[np.integer], data: Vector,
                     rel: Vector) -> Vector:
    """``M Φ`` (6n × 6) of the CSR matrix ``M`` (``indptr``, ``indices``, ``data``; 6n × 6n)
    and the rigid modes ``Φ`` of nodes at ``rel`` (n, 3) from the centre of mass
    (:func:`structure.solvers.rigid_modes.rigid_modes`), ``Φ`` read off ``rel`` in place
    (:func:`_add_entry`).  Summed in each row's CSR order, as ``scipy.sparse``'s ``M @ Φ``
    does, so equal to it (but for the sign of a zero) in one pass over ``M`` without the
    6n × 6 ``Φ``; a run of six entries in one node's six columns (the node-pair blocks of
    :class:`structure.mechanics.assembly.SparsePattern`) is read as one block
    (:func:`_node_block`): 4.7 → 1.5 ms at 31,752 DOF (docs/performance.md)."""
    out = np.zeros((indptr.shape[0] - 1, 6))
    for i in range(out.shape[0]):
        a = out[i]
        p, stop = indptr[i], indptr[i + 1]
        while p < stop:
            j = indices[p]
            if _node_block(indices, p, stop):
                x, y, z = rel[j // 6, 0], rel[j // 6, 1], rel[j // 6, 2]
                v0, v1, v2 = data[p], data[p + 1], data[p + 2]
                # _add_entry's sums for the columns 0..5 of the node, in that order
                a[0] += v0
                a[4] += v0 * z
                a[5] += v0 * -y
                a[1] += v1
                a[3] += v1 * -z
                a[5] += v1 * x
                a[2] += v2
                a[3] += v2 * y
                a[4] += v2 * -x
                a[3] += data[p + 3]
                a[4] += data[p + 4]
                a[5] += data[p + 5]
                p += 6
            else:
                _add_entry(a, j, data[p], rel)
                p += 1
    return out


@njit(cache=True, error_model="numpy")
def turned(v: Vector, Q: Vector, transpose: bool) -> Vector:
    """Every 3-vector of ``v`` (3m,) turned by ``Qᵀ`` (``transpose``) or by ``Q`` (3 × 3):
    ``v.reshape(-1, 3) @ Q`` or ``@ Qᵀ``, raveled, without BLAS (whose threads wait on the
    solver's on a shared machine; docs/performance.md)."""
    out = np.empty_like(v)
    for b in range(0, v.shape[0], 3):
        for j in range(3):
            s = 0.0
            for k in range(3):
                s += v[b + k] * (Q[k, j] if transpose else Q[j, k])
            out[b + j] = s
    return out


@njit(cache=True, error_model="numpy")
def rigid_rest(r: Vector, M_phi: Vector, rigid: Vector) -> Vector:
    """``r − (M Φ) c`` (6n,) of the residual ``r`` and the rigid motion ``c = rigid`` (6,),
    without BLAS."""
    out = np.empty_like(r)
    for i in range(r.shape[0]):
        s = 0.0
        for c in range(6):
            s += M_phi[i, c] * rigid[c]
        out[i] = r[i] - s
    return out


class RigidSplitCorrection:
    """Newton corrections of ``model`` with the factorisation of ``matrix`` (module docstring).

    The nodal masses are taken anew with each new mass matrix.
    """

    def __init__(self, model: StructuralModel, matrix: NewtonMatrix) -> None:
        self.model = model
        self.matrix = matrix
        self._mass: sp.csr_matrix | None = None        # the mass matrix of the nodal masses
        self._masses: Vector = np.zeros(0)

    def correction(self, t: float, x: Vector, M: sp.csr_matrix, r: Vector, mass_factor: float) -> Vector:
        """Newton correction ``δ`` (free DOF) for the residual ``r`` (free DOF) at node
        positions ``x`` (n, 3) and time ``t`` (s), mass matrix ``M``, ``mass_factor`` the
        Newton matrix's weight of ``M`` (s⁻²)."""
        if self.model.held_nodes.size:
            return self.matrix.solve(-r)
        if self._mass is not M:                   # a new mass matrix: its masses
            self._mass, self._masses = M, self.model.nodal_masses(t)
        m = self._masses
        x_then = self.matrix.x
        assert x_then is not None, "the Newton matrix is factorised before the first correction"
        x, Q = self.model.formulation.rigid_motion_frame(self.model.frame, x_then, x, m)
        # the products with Φ in closed form, one compiled pass each (rigid_modes.py, and
        # M Φ above), and the sums without BLAS, whose threads wait on the solver's on a
        # shared machine
        rel = centred_positions(x, m)
        csr = M.tocsr()
        M_phi = mass_times_modes(csr.indptr, csr.indices, csr.data, rel)
        A_inv = np.linalg.inv(resultants(rel, M_phi))
        rigid = A_inv @ resultants(rel, r[:, None])[:, 0]
        # M Φ c as (M Φ) c, and Φᵀ M δ as (M Φ)ᵀ δ (M symmetric): no further product with M
        rest = turned(rigid_rest(r, M_phi, rigid), Q, True)       # Qᵀ on every 3-vector
        deformation = turned(self.matrix.solve(-rest), Q, False)
        add_rigid_motion(rel, A_inv @ transposed_product(M_phi, deformation), -1.0, deformation)
        add_rigid_motion(rel, rigid, -1.0 / mass_factor, deformation)
        return deformation
