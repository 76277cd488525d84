"""Compiled per-edge loop of the corotational beam (Numba): internal force, stiffness-damping
rate and the material-plus-axial tangent, the same equations as the vectorised NumPy path
of :mod:`structure.corotational` (Battini & Pacoste 2002; see that module's docstring).

Per edge ``e`` with nodes ``a, b``, initial triad ``R0``, deformational stiffness ``K_l``
(7×7, summed over parallel elements) and summed ``EA``:

- corotated frame ``Rr = [r1 r2 r3]``, ``r1`` the chord, ``r3 ∝ r1 × (q1 + q2)/2``;
- local rotations ``θ_i = log(Rrᵀ R_i R0)``; deformation ``d = (l, θ_a, θ_b)``;
- local force ``f_l = K_l d − EA e_1`` (the axial force ``Σ EA/L0 (l − L0)``);
- damping ``β K_l B v`` on the deformation rate ``B v`` and its power;
- global force ``Bᵀ (f_l + f_d)`` and, for the tangent, ``Bᵀ K_l B`` plus the axial
  geometric term ``N/l (I − r1 r1ᵀ)`` on the translations.

Vocabulary :data:`KERNELS`: ``"compiled"`` (this module) or ``"numpy"`` (the vectorised
path, kept as the reference the compiled one is tested against).
"""

from __future__ import annotations

import numpy as np
from numba import njit

KERNELS = ("compiled", "numpy")


@njit(cache=True)
def _matmul(A, B, out, transpose_a):
    """``out = A B`` or, with ``transpose_a``, ``Aᵀ B`` (small dense matrices)."""
    n, m = out.shape
    if transpose_a:
        for i in range(n):
            for j in range(m):
                s = 0.0
                for k in range(A.shape[0]):
                    s += A[k, i] * B[k, j]
                out[i, j] = s
    else:
        for i in range(n):
            for j in range(m):
                s = 0.0
                for k in range(A.shape[1]):
                    s += A[i, k] * B[k, j]
                out[i, j] = s


@njit(cache=True)
def _matvec(A, v, out, transpose_a):
    """``out = A v`` or ``Aᵀ v``."""
    if transpose_a:
        for i in range(out.shape[0]):
            s = 0.0
            for k in range(A.shape[0]):
                s += A[k, i] * v[k]
            out[i] = s
    else:
        for i in range(out.shape[0]):
            s = 0.0
            for k in range(A.shape[1]):
                s += A[i, k] * v[k]
            out[i] = s


@njit(cache=True)
def _log_local(M, out, k):
    """Rotation vector of the 3×3 rotation ``M`` (angle well below π) into ``out[k:k+3]``
    (as :func:`structure.rotations.log_so3_local`)."""
    v0 = 0.5 * (M[2, 1] - M[1, 2])
    v1 = 0.5 * (M[0, 2] - M[2, 0])
    v2 = 0.5 * (M[1, 0] - M[0, 1])
    s = np.sqrt(v0 * v0 + v1 * v1 + v2 * v2)
    c = 0.5 * (M[0, 0] + M[1, 1] + M[2, 2] - 1.0)
    f = 1.0 + s * s / 6.0 if s < 1e-7 else np.arctan2(s, c) / s
    out[k], out[k + 1], out[k + 2] = f * v0, f * v1, f * v2


@njit(cache=True)
def _tangent_inverse(d, k, T):
    """``Ts⁻¹(θ)`` of ``θ = d[k:k+3]`` into ``T`` (as :func:`structure.rotations.tangent_inverse`)."""
    p0, p1, p2 = d[k], d[k + 1], d[k + 2]
    t2 = p0 * p0 + p1 * p1 + p2 * p2
    t = np.sqrt(t2)
    if t < 1e-4:
        eta = 1.0 - t2 / 12.0
        c = 1.0 / 12.0 + t2 / 720.0
    else:
        eta = 0.5 * t / np.tan(0.5 * t)
        c = (1.0 - eta) / t2
    p = (p0, p1, p2)
    for i in range(3):
        for j in range(3):
            T[i, j] = c * p[i] * p[j]
        T[i, i] += eta
    T[0, 1] += 0.5 * p2
    T[0, 2] -= 0.5 * p1
    T[1, 0] -= 0.5 * p2
    T[1, 2] += 0.5 * p0
    T[2, 0] += 0.5 * p1
    T[2, 1] -= 0.5 * p0


@njit(cache=True)
def _edge_geometry(x, R, a, b, R0, Rr, Ta, Tb, GT, d, work, vec):
    """Corotated frame ``Rr``, local rotations ``d[1:7]``, ``Ts⁻¹`` and ``Gᵀ`` of one edge;
    returns its length; ``vec[0]`` holds ``r1``.  ``work`` (3, 3, 3), ``vec`` (3, 3) scratch."""
    Ra0, Rb0, M = work[0], work[1], work[2]
    r1, q, r3 = vec[0], vec[1], vec[2]
    for i in range(3):
        r1[i] = x[b, i] - x[a, i]
    length = np.sqrt(r1[0] ** 2 + r1[1] ** 2 + r1[2] ** 2)
    for i in range(3):
        r1[i] /= length
    _matmul(R[a], R0, Ra0, False)
    _matmul(R[b], R0, Rb0, False)
    for i in range(3):
        q[i] = 0.5 * (Ra0[i, 1] + Rb0[i, 1])
    r3[0] = r1[1] * q[2] - r1[2] * q[1]
    r3[1] = r1[2] * q[0] - r1[0] * q[2]
    r3[2] = r1[0] * q[1] - r1[1] * q[0]
    n3 = np.sqrt(r3[0] ** 2 + r3[1] ** 2 + r3[2] ** 2)
    for i in range(3):
        Rr[i, 0], Rr[i, 2] = r1[i], r3[i] / n3
    Rr[0, 1] = Rr[1, 2] * r1[2] - Rr[2, 2] * r1[1]
    Rr[1, 1] = Rr[2, 2] * r1[0] - Rr[0, 2] * r1[2]
    Rr[2, 1] = Rr[0, 2] * r1[1] - Rr[1, 2] * r1[0]
    d[0] = length
    _matmul(Rr, Ra0, M, True)
    _log_local(M, d, 1)
    # corotated components of q1 = Ra0[:, 1] (q̄1 = M[:, 1]) ...
    q1b0, q1b1 = M[0, 1], M[1, 1]
    _matmul(Rr, Rb0, M, True)
    _log_local(M, d, 4)
    q2b0, q2b1 = M[0, 1], M[1, 1]
    _tangent_inverse(d, 1, Ta)
    _tangent_inverse(d, 4, Tb)
    # ... of q2 and of q = (q1 + q2)/2
    qb0, qb1 = 0.5 * (q1b0 + q2b0), 0.5 * (q1b1 + q2b1)
    inv_l = 1.0 / length
    GT[:, :] = 0.0
    eta = qb0 / qb1
    GT[0, 2], GT[0, 8] = eta * inv_l, -eta * inv_l
    GT[0, 3], GT[0, 4] = 0.5 * q1b1 / qb1, -0.5 * q1b0 / qb1
    GT[0, 9], GT[0, 10] = 0.5 * q2b1 / qb1, -0.5 * q2b0 / qb1
    GT[1, 2], GT[1, 8] = inv_l, -inv_l
    GT[2, 1], GT[2, 7] = -inv_l, inv_l
    return length


@njit(cache=True)
def _local_B(Ta, Tb, GT, B):
    """Local gradient ``B̄`` (7, 12): ``δd = B̄ p̄`` with ``p̄`` in corotated components."""
    B[:, :] = 0.0
    B[0, 0], B[0, 6] = -1.0, 1.0
    for i in range(3):
        for j in range(12):
            sa = 0.0
            sb = 0.0
            for k in range(3):
                sa += Ta[i, k] * GT[k, j]
                sb += Tb[i, k] * GT[k, j]
            B[1 + i, j] = -sa
            B[4 + i, j] = -sb
        for j in range(3):
            B[1 + i, 3 + j] += Ta[i, j]
            B[4 + i, 9 + j] += Tb[i, j]


@njit(cache=True)
def edge_forces(x, R, v, edge_nodes, frame0, kl, ea, beta, force, d_out, f_out):
    """Per-edge global forces ``Bᵀ (f_l + β K_l B v)`` into ``force`` (e, 12); deformations
    ``d`` into ``d_out`` (e, 7) and elastic local forces ``f_l`` into ``f_out`` (e, 7).
    Returns the stiffness-damping power ``Σ β (B v)ᵀ K_l (B v)`` (W)."""
    Rr = np.empty((3, 3))
    Ta = np.empty((3, 3))
    Tb = np.empty((3, 3))
    GT = np.empty((3, 12))
    B = np.empty((7, 12))
    work = np.empty((3, 3, 3))
    vec = np.empty((3, 3))
    d = np.empty(7)
    f = np.empty(7)
    rate = np.empty(7)
    fd = np.empty(7)
    pv = np.empty(12)
    fl = np.empty(12)
    power = 0.0
    for e in range(edge_nodes.shape[0]):
        a, b = edge_nodes[e, 0], edge_nodes[e, 1]
        _edge_geometry(x, R, a, b, frame0[e], Rr, Ta, Tb, GT, d, work, vec)
        _matvec(kl[e], d, f, False)
        f[0] -= ea[e]
        d_out[e] = d
        f_out[e] = f
        _local_B(Ta, Tb, GT, B)
        if beta != 0.0:
            for k in range(4):
                node = a if k < 2 else b
                off = 3 * (k % 2)
                for i in range(3):
                    s = 0.0
                    for j in range(3):
                        s += Rr[j, i] * v[node, off + j]
                    pv[3 * k + i] = s
            _matvec(B, pv, rate, False)
            _matvec(kl[e], rate, fd, False)
            for i in range(7):
                fd[i] *= beta
                power += rate[i] * fd[i]
                f[i] += fd[i]
        _matvec(B, f, fl, True)
        for k in range(4):
            for i in range(3):
                s = 0.0
                for j in range(3):
                    s += Rr[i, j] * fl[3 * k + j]
                force[e, 3 * k + i] = s
    return power


@njit(cache=True)
def edge_tangents(x, R, edge_nodes, frame0, kl, ea, material, axial):
    """Per-edge ``Bᵀ K_l B`` into ``material`` (e, 12, 12) and the axial geometric term
    ``N/l (I − r1 r1ᵀ)`` (translations) into ``axial`` (e, 12, 12), global components."""
    Rr = np.empty((3, 3))
    Ta = np.empty((3, 3))
    Tb = np.empty((3, 3))
    GT = np.empty((3, 12))
    B = np.empty((7, 12))
    Bg = np.empty((7, 12))
    KB = np.empty((7, 12))
    work = np.empty((3, 3, 3))
    vec = np.empty((3, 3))
    d = np.empty(7)
    for e in range(edge_nodes.shape[0]):
        length = _edge_geometry(x, R, edge_nodes[e, 0], edge_nodes[e, 1], frame0[e],
                                Rr, Ta, Tb, GT, d, work, vec)
        r1 = vec[0]
        _local_B(Ta, Tb, GT, B)
        for k in range(4):                       # B in global components: B̄ blockdiag(Rrᵀ)
            for i in range(7):
                for j in range(3):
                    s = 0.0
                    for m in range(3):
                        s += B[i, 3 * k + m] * Rr[j, m]
                    Bg[i, 3 * k + j] = s
        _matmul(kl[e], Bg, KB, False)
        _matmul(Bg, KB, material[e], True)
        s = -ea[e]
        for j in range(7):
            s += kl[e, 0, j] * d[j]
        n_over_l = s / length
        axial[e, :, :] = 0.0
        for i in range(3):
            for j in range(3):
                g = n_over_l * ((1.0 if i == j else 0.0) - r1[i] * r1[j])
                axial[e, i, j] = g
                axial[e, 6 + i, 6 + j] = g
                axial[e, i, 6 + j] = -g
                axial[e, 6 + i, j] = -g
