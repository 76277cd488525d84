"""Compiled per-edge tangent loop of the corotational beam (Numba): the material tangent
``Bᵀ K_l B``, the stiffness-damping matrix ``β Bᵀ K_l B`` and the geometric stiffness, the
same equations as :func:`structure.mechanics.corotational.element_tangent` and
:func:`structure.mechanics.corotational.geometric_tangent` (Battini & Pacoste 2002, §3.3).

Per edge, on the corotated geometry of :func:`structure.mechanics.corotational_kernel.edge_geometry`:
``Bᵀ K_l B`` plus the geometric stiffness ``∂Bᵀ/∂p : f`` in the consistent form of
``f = f_l + f_d`` (the elastic and the damping local forces), or of ``f_d`` alone with the
axial term ``N/l (I − r1 r1ᵀ)`` of ``f_l`` on the translations (docs/modelling.md, "The
damping term of the tangent").  Divisions as in NumPy (``error_model="numpy"``), as in the
force loop.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange
from numpy.typing import NDArray

from .beams import deformational_product, put_deformational_stiffness
from .corotational_kernel import (
    PARALLEL_BLOCK,
    edge_geometry,
    edge_geometry_scratch,
    local_elastic_forces,
    local_velocity,
    runs_in_parallel,
)

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]


@njit(cache=True, error_model="numpy")
def _matmul(A: FloatArray, B: FloatArray, out: FloatArray) -> None:
    """``out = A B`` of small dense matrices (``A`` may be a transposed view), each entry
    summed in the order of the inner index."""
    n, m = out.shape
    for i in range(n):
        for j in range(m):
            s = 0.0
            for k in range(A.shape[1]):
                s += A[i, k] * B[k, j]
            out[i, j] = s


@njit(cache=True, error_model="numpy", inline="always")
def _local_B(Ta: FloatArray, Tb: FloatArray, GT: FloatArray, B: FloatArray) -> None:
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


@njit(cache=True, error_model="numpy", inline="always")
def _tangent_inverse_derivative(d: FloatArray, k: int, m: FloatArray, H: FloatArray) -> None:
    """``H = ∂(Ts⁻ᵀ(θ) m)/∂θ`` (3, 3) of ``θ = d[k:k+3]`` and moments ``m`` (3,) (as
    :func:`structure.mechanics.corotational._tangent_inverse_derivative`, series below 0.05 rad)::

        H = (η'/t) m θᵀ + (c'/t)(θ·m) θθᵀ + c ((θ·m) I + θ mᵀ) − ½ [m]x
    """
    p0, p1, p2 = d[k], d[k + 1], d[k + 2]
    t2 = p0 * p0 + p1 * p1 + p2 * p2
    t = np.sqrt(t2)
    if t < 0.05:
        eta_t = -1.0 / 6.0 - t2 / 180.0 - t2 * t2 / 5040.0
        c = 1.0 / 12.0 + t2 / 720.0 + t2 * t2 / 30240.0
        c_t = 1.0 / 360.0 + t2 / 7560.0
    else:
        half = 0.5 * t
        eta = half / np.tan(half)
        d_eta = 0.5 / np.tan(half) - 0.25 * t / np.sin(half) ** 2
        eta_t = d_eta / t
        c = (1.0 - eta) / t2
        c_t = -d_eta / (t2 * t) - 2.0 * (1.0 - eta) / (t2 * t2)
    tm = p0 * m[0] + p1 * m[1] + p2 * m[2]
    for i in range(3):
        ti = d[k + i]
        for j in range(3):
            tj = d[k + j]
            H[i, j] = eta_t * m[i] * tj + c_t * tm * ti * tj + c * ti * m[j]
        H[i, i] += c * tm
    H[0, 1] += 0.5 * m[2]
    H[0, 2] -= 0.5 * m[1]
    H[1, 0] -= 0.5 * m[2]
    H[1, 2] += 0.5 * m[0]
    H[2, 0] += 0.5 * m[1]
    H[2, 1] -= 0.5 * m[0]


@njit(cache=True, error_model="numpy")
def _add_geometric_tangent(f: FloatArray, d: FloatArray, Ta: FloatArray, Tb: FloatArray, GT: FloatArray,
                           q_local: FloatArray, length: float, Rr: FloatArray, K: FloatArray,
                           Kl: FloatArray, P: FloatArray, HB: FloatArray, dq: FloatArray,
                           small: FloatArray) -> None:
    """Add the consistent geometric tangent ``∂(Bᵀ f)/∂p`` at fixed local force ``f`` (7,) of
    one edge, in global components, to ``K`` (12, 12): the same three terms as
    :func:`structure.mechanics.corotational.geometric_tangent` (Battini & Pacoste 2002, §3.3) —
    the rotation of the corotated frame carrying the forces, ``∂Ts⁻ᵀ/∂θ`` under the local
    moments, and the variation of ``Gᵀ`` (chord length ``l`` and the ratios ``η``).
    Scratch: ``Kl`` (12, 12) the local-component matrix, ``P``, ``HB`` (3, 12), ``dq``
    (3, 2, 12), ``small`` (6, 3, 3)."""
    mu_a, mu_b, mu, m = small[0, 0], small[0, 1], small[0, 2], small[1, 0]
    H, T3 = small[2], small[3]
    gl = small[4:].reshape(18)
    for i in range(3):
        mu_a[i] = Ta[0, i] * f[1] + Ta[1, i] * f[2] + Ta[2, i] * f[3]
        mu_b[i] = Tb[0, i] * f[4] + Tb[1, i] * f[5] + Tb[2, i] * f[6]
        mu[i] = mu_a[i] + mu_b[i]
    # 1. rotation of the corotated frame: K = −[g_k]x Gᵀ per nodal block, g = B̄ᵀ f
    for j in range(12):
        gl[j] = -(mu[0] * GT[0, j] + mu[1] * GT[1, j] + mu[2] * GT[2, j])
    gl[0] -= f[0]
    gl[6] += f[0]
    for i in range(3):
        gl[3 + i] += mu_a[i]
        gl[9 + i] += mu_b[i]
    for k in range(4):
        g0, g1, g2 = gl[3 * k], gl[3 * k + 1], gl[3 * k + 2]
        for j in range(12):
            Kl[3 * k, j] = g2 * GT[1, j] - g1 * GT[2, j]
            Kl[3 * k + 1, j] = g0 * GT[2, j] - g2 * GT[0, j]
            Kl[3 * k + 2, j] = g1 * GT[0, j] - g0 * GT[1, j]
    # 2. variation of Ts⁻ᵀ under the local moments: Pᵀ H Ts⁻¹ P, P = (selection − Gᵀ)
    for node in range(2):
        T = Ta if node == 0 else Tb
        col = 3 if node == 0 else 9
        for i in range(3):
            m[i] = f[1 + 3 * node + i]
        _tangent_inverse_derivative(d, 1 + 3 * node, m, H)
        for i in range(3):
            for j in range(12):
                P[i, j] = -GT[i, j]
            P[i, col + i] += 1.0
        for i in range(3):                        # HB = (H Ts⁻¹) P
            for k in range(3):
                T3[i, k] = H[i, 0] * T[0, k] + H[i, 1] * T[1, k] + H[i, 2] * T[2, k]
        for i in range(3):
            for j in range(12):
                HB[i, j] = T3[i, 0] * P[0, j] + T3[i, 1] * P[1, j] + T3[i, 2] * P[2, j]
        for i in range(12):
            for j in range(12):
                Kl[i, j] += P[0, i] * HB[0, j] + P[1, i] * HB[1, j] + P[2, i] * HB[2, j]
    # 3. variation of Gᵀ: rows 0, 1 of δq̄ = [q̄]x Gᵀ p̄ − (spin of the vector's node) × q̄
    # (dq: rows 0, 1 of δq̄, δq̄1, δq̄2)
    for v in range(3):
        v0, v1, v2 = q_local[v, 0], q_local[v, 1], q_local[v, 2]
        for j in range(12):
            dq[v, 0, j] = -v2 * GT[1, j] + v1 * GT[2, j]
            dq[v, 1, j] = v2 * GT[0, j] - v0 * GT[2, j]
    for v in range(1, 3):
        col = 3 if v == 1 else 9
        v0, v1, v2 = q_local[v, 0], q_local[v, 1], q_local[v, 2]
        dq[v, 0, col + 1] += v2
        dq[v, 0, col + 2] -= v1
        dq[v, 1, col] -= v2
        dq[v, 1, col + 2] += v0
        dq[0, 0, col + 1] += 0.5 * v2
        dq[0, 0, col + 2] -= 0.5 * v1
        dq[0, 1, col] -= 0.5 * v2
        dq[0, 1, col + 2] += 0.5 * v0
    qb2 = q_local[0, 1]
    eta = q_local[0, 0] / qb2
    inv_l2 = 1.0 / (length * length)
    for j in range(12):
        dl = -1.0 if j == 0 else (1.0 if j == 6 else 0.0)
        dq1 = dq[0, 1, j] / qb2
        d_eta = (dq[0, 0, j] - eta * dq[0, 1, j]) / qb2
        d_e11 = dq[1, 0, j] / qb2 - q_local[1, 0] / qb2 * dq1
        d_e12 = dq[1, 1, j] / qb2 - q_local[1, 1] / qb2 * dq1
        d_e21 = dq[2, 0, j] / qb2 - q_local[2, 0] / qb2 * dq1
        d_e22 = dq[2, 1, j] / qb2 - q_local[2, 1] / qb2 * dq1
        shear_z = mu[2] * inv_l2 * dl
        Kl[1, j] -= shear_z
        Kl[7, j] += shear_z
        col2 = -(eta * mu[0] + mu[1]) * inv_l2 * dl + mu[0] / length * d_eta
        Kl[2, j] -= col2
        Kl[8, j] += col2
        Kl[3, j] -= 0.5 * mu[0] * d_e12
        Kl[4, j] += 0.5 * mu[0] * d_e11
        Kl[9, j] -= 0.5 * mu[0] * d_e22
        Kl[10, j] += 0.5 * mu[0] * d_e21
    # local → global: E Kl Eᵀ, E = blockdiag(Rr, Rr, Rr, Rr)
    for a in range(4):
        for b in range(4):
            for i in range(3):
                for k in range(3):
                    T3[i, k] = (Rr[i, 0] * Kl[3 * a, 3 * b + k] + Rr[i, 1] * Kl[3 * a + 1, 3 * b + k]
                                + Rr[i, 2] * Kl[3 * a + 2, 3 * b + k])
            for i in range(3):
                for k in range(3):
                    K[3 * a + i, 3 * b + k] += (T3[i, 0] * Rr[k, 0] + T3[i, 1] * Rr[k, 1]
                                                + T3[i, 2] * Rr[k, 2])


def edge_tangents(x: FloatArray, R: FloatArray, v: FloatArray, edge_nodes: IntArray, frame0: FloatArray,
                  rigidities: FloatArray, ea: FloatArray, beta: float, damping: FloatArray,
                  stiffness: FloatArray, consistent: bool, damping_weight: float = 0.0,
                  rest_rate: FloatArray | None = None) -> None:
    """Per-edge tangents (global components), no (e, 12, 12) temporaries (the element matrices
    are 105 MB each at 100×100×2):

    - ``damping`` (e, 12, 12) ← ``β Bᵀ K_l B`` unless ``beta`` is 0 or ``damping`` has no
      rows; then ``damping_weight`` ``w`` times it is added to the stiffness instead,
      ``(1 + w β) Bᵀ K_l B`` (the Newton matrix's ``K + γ' C`` in one array);
    - ``stiffness`` (e, 12, 12) ← ``Bᵀ K_l B`` plus the geometric stiffness of the local
      forces: with ``consistent``, the consistent ∂Bᵀ/∂p : (f_l + f_d)
      (:func:`_add_geometric_tangent`); otherwise the axial term ``N/l (I − r1 r1ᵀ)`` of
      ``f_l`` on the translations plus the consistent term of ``f_d`` alone.

    ``f_d = β K_l (B v − ṡ e_1)`` is the damping force on the edge velocities ``v`` (n, 6),
    less each edge's rest-length rate ``rest_rate`` ``ṡ`` (e,; m/s; ``None``: 0) as in
    :func:`structure.mechanics.corotational_kernel.edge_forces`: its
    geometric stiffness at fixed ``v`` is as large as the elastic one where the structure
    moves fast (docs/modelling.md, "The damping term of the tangent")."""
    loop = _edge_tangents_parallel if runs_in_parallel(edge_nodes.shape[0]) else _edge_tangents_serial
    loop(x, R, v, edge_nodes, frame0, rigidities, ea, beta, damping, stiffness, consistent,
         damping_weight, rest_rate)


@njit(cache=True, error_model="numpy")
def _edge_tangents_block(start: int, stop: int, x: FloatArray, R: FloatArray, v: FloatArray,
                         edge_nodes: IntArray, frame0: FloatArray, rigidities: FloatArray,
                         ea: FloatArray, beta: float, damping: FloatArray, stiffness: FloatArray,
                         consistent: bool, damping_weight: float,
                         rest_rate: FloatArray | None) -> None:
    """:func:`edge_tangents` of the edges ``start`` to ``stop`` (their matrices only), with its
    own scratch."""
    Rr, Ta, Tb, GT, d, work, vec, q_local = edge_geometry_scratch()
    B = np.empty((7, 12))
    Bg = np.empty((7, 12))
    KB = np.empty((7, 12))
    Kl = np.empty((12, 12))
    P = np.empty((3, 12))
    HB = np.empty((3, 12))
    dq = np.empty((3, 2, 12))
    small = np.empty((6, 3, 3))
    f = np.empty(7)
    rate = np.empty(7)
    k_rate = np.empty(7)
    pv = np.empty(12)
    K_l = np.zeros((7, 7))          # its zero entries stay zero
    material_scale = 1.0 + damping_weight * beta
    for e in range(start, stop):
        a, b = edge_nodes[e, 0], edge_nodes[e, 1]
        length = edge_geometry(x, R, a, b, frame0[e], Rr, Ta, Tb, GT, d, work, vec, q_local)
        r1 = vec[0]
        _local_B(Ta, Tb, GT, B)
        for k in range(4):                       # B in global components: B̄ blockdiag(Rrᵀ)
            for i in range(7):
                for j in range(3):
                    s = 0.0
                    for m in range(3):
                        s += B[i, 3 * k + m] * Rr[j, m]
                    Bg[i, 3 * k + j] = s
        put_deformational_stiffness(rigidities[e], K_l)
        _matmul(K_l, Bg, KB)
        K = stiffness[e]
        _matmul(Bg.T, KB, K)
        if beta != 0.0 and damping.shape[0]:
            for i in range(12):
                for j in range(12):
                    damping[e, i, j] = beta * K[i, j]
        elif beta != 0.0 and damping_weight != 0.0:
            for i in range(12):
                for j in range(12):
                    K[i, j] *= material_scale
        # local forces whose geometric stiffness is added in the consistent form
        for i in range(7):
            f[i] = 0.0
        if consistent:
            local_elastic_forces(rigidities[e], d, ea[e], f)
        else:
            n_over_l = (-ea[e] + rigidities[e, 0] * d[0]) / length
            for i in range(3):
                for j in range(3):
                    g = n_over_l * ((1.0 if i == j else 0.0) - r1[i] * r1[j])
                    K[i, j] += g
                    K[6 + i, 6 + j] += g
                    K[i, 6 + j] += -g
                    K[6 + i, j] += -g
        if beta != 0.0:
            local_velocity(Rr, v, a, b, pv)      # B v = B̄ p̄
            for i in range(7):
                s = 0.0
                for j in range(12):
                    s += B[i, j] * pv[j]
                rate[i] = s
            if rest_rate is not None:
                rate[0] -= rest_rate[e]
            deformational_product(rigidities[e], rate, k_rate)
            for i in range(7):
                f[i] += beta * k_rate[i]
        if consistent or beta != 0.0:
            _add_geometric_tangent(f, d, Ta, Tb, GT, q_local, length, Rr, K, Kl, P, HB, dq, small)


@njit(cache=True, error_model="numpy")
def _edge_tangents_serial(x: FloatArray, R: FloatArray, v: FloatArray, edge_nodes: IntArray,
                          frame0: FloatArray, rigidities: FloatArray, ea: FloatArray, beta: float,
                          damping: FloatArray, stiffness: FloatArray, consistent: bool,
                          damping_weight: float, rest_rate: FloatArray | None) -> None:
    """:func:`edge_tangents` in one loop over the edges."""
    _edge_tangents_block(0, edge_nodes.shape[0], x, R, v, edge_nodes, frame0, rigidities, ea, beta,
                         damping, stiffness, consistent, damping_weight, rest_rate)


@njit(cache=True, error_model="numpy", parallel=True)
def _edge_tangents_parallel(x: FloatArray, R: FloatArray, v: FloatArray, edge_nodes: IntArray,
                            frame0: FloatArray, rigidities: FloatArray, ea: FloatArray, beta: float,
                            damping: FloatArray, stiffness: FloatArray, consistent: bool,
                            damping_weight: float, rest_rate: FloatArray | None) -> None:
    """:func:`edge_tangents` over blocks of :data:`~structure.mechanics.corotational_kernel.PARALLEL_BLOCK`
    edges on Numba's threads."""
    n = edge_nodes.shape[0]
    for block in prange((n + PARALLEL_BLOCK - 1) // PARALLEL_BLOCK):
        start = block * PARALLEL_BLOCK
        _edge_tangents_block(start, min(n, start + PARALLEL_BLOCK), x, R, v, edge_nodes, frame0,
                             rigidities, ea, beta, damping, stiffness, consistent, damping_weight,
                             rest_rate)
