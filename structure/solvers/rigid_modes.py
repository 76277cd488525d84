"""The six rigid-body modes of a free structure, applied without a dense product.

With node positions ``r_i = x_i − x_c`` relative to the centre of mass ``x_c``, the modes
``Φ`` (6n × 6) are the unit translations ``e_k`` and the unit rotations about ``x_c``,
whose nodal translations are ``e_k × r_i`` and nodal rotations ``e_k``.  So

- ``Φ c`` has at node ``i`` the translation ``c_t + c_r × r_i`` and the rotation ``c_r``;
- ``Φᵀ v`` is the force and moment resultant ``(Σ f_i, Σ r_i × f_i + m_i)`` of nodal
  forces ``f_i`` and moments ``m_i``.

The Newton correction of :class:`structure.solvers.rigid_split.RigidSplitCorrection` splits
them off (docs/modelling.md, "No spurious momentum"); these loops do its products in one pass
over the nodes each, without forming ``Φ`` products by BLAS (docs/performance.md).
"""

from __future__ import annotations

import numpy as np
from numba import njit
from numpy.typing import NDArray

Array = NDArray[np.float64]


@njit(cache=True, error_model="numpy")
def centred_positions(x: Array, masses: Array) -> Array:
    """``x_i − x_c`` (n, 3) about the centre of mass ``x_c = Σ m_i x_i / Σ m_i`` (m) of nodes
    at ``x`` (n, 3) with translational masses ``masses`` (n,) (kg)."""
    total = 0.0
    centre = np.zeros(3)
    for i in range(x.shape[0]):
        total += masses[i]
        for k in range(3):
            centre[k] += masses[i] * x[i, k]
    for k in range(3):
        centre[k] /= total
    out = np.empty_like(x)
    for i in range(x.shape[0]):
        for k in range(3):
            out[i, k] = x[i, k] - centre[k]
    return out


@njit(cache=True, error_model="numpy")
def rigid_modes(rel: Array, phi: Array) -> None:
    """The modes ``Φ`` (6n × 6) of nodes at ``rel`` (n, 3) from the centre of mass into ``phi``
    (zeros, or an earlier result: every non-zero entry is written): the explicit matrix the
    one-pass products here and in :mod:`structure.solvers.rigid_split` stand for, and are
    tested against (``tests/test_rigid_modes.py``)."""
    for i in range(rel.shape[0]):
        row = 6 * i
        for k in range(6):
            phi[row + k, k] = 1.0
        # translations of the rotation modes: e_k × r
        phi[row + 1, 3], phi[row + 2, 3] = -rel[i, 2], rel[i, 1]
        phi[row + 0, 4], phi[row + 2, 4] = rel[i, 2], -rel[i, 0]
        phi[row + 0, 5], phi[row + 1, 5] = -rel[i, 1], rel[i, 0]


@njit(cache=True, error_model="numpy")
def resultants(rel: Array, v: Array) -> Array:
    """``Φᵀ v`` (6, k) of the columns of ``v`` (6n, k): per column the sums ``Σ f_i`` and
    ``Σ (r_i × f_i + m_i)`` of its nodal 3-vectors (``f_i`` its translational, ``m_i`` its
    rotational entries)."""
    out = np.zeros((6, v.shape[1]))
    for i in range(rel.shape[0]):
        row = 6 * i
        for c in range(v.shape[1]):
            fx, fy, fz = v[row, c], v[row + 1, c], v[row + 2, c]
            out[0, c] += fx
            out[1, c] += fy
            out[2, c] += fz
            out[3, c] += rel[i, 1] * fz - rel[i, 2] * fy + v[row + 3, c]
            out[4, c] += rel[i, 2] * fx - rel[i, 0] * fz + v[row + 4, c]
            out[5, c] += rel[i, 0] * fy - rel[i, 1] * fx + v[row + 5, c]
    return out


@njit(cache=True, error_model="numpy")
def add_rigid_motion(rel: Array, c: Array, scale: float, out: Array) -> None:
    """``out += scale Φ c`` (6n,): at node ``i`` the translation ``c_t + c_r × r_i`` and the
    rotation ``c_r`` of the rigid motion ``c`` (6,) (m, rad), times ``scale``."""
    for i in range(rel.shape[0]):
        row = 6 * i
        out[row] += scale * (c[0] + c[4] * rel[i, 2] - c[5] * rel[i, 1])
        out[row + 1] += scale * (c[1] + c[5] * rel[i, 0] - c[3] * rel[i, 2])
        out[row + 2] += scale * (c[2] + c[3] * rel[i, 1] - c[4] * rel[i, 0])
        out[row + 3] += scale * c[3]
        out[row + 4] += scale * c[4]
        out[row + 5] += scale * c[5]


@njit(cache=True, error_model="numpy")
def transposed_product(a: Array, v: Array) -> Array:
    """``aᵀ v`` (k,) of ``a`` (N, k) and ``v`` (N,), summed in row order without BLAS: for
    ``a = M Φ``, the rigid-mode work ``Φᵀ M v`` of a symmetric ``M``."""
    out = np.zeros(a.shape[1])
    for i in range(a.shape[0]):
        for c in range(a.shape[1]):
            out[c] += a[i, c] * v[i]
    return out
