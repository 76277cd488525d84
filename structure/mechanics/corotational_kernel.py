"""Compiled per-edge geometry and force loop of the corotational beam (Numba): the internal
force and the stiffness-damping rate, the same equations as the vectorised NumPy path of
:mod:`structure.mechanics.corotational` (Battini & Pacoste 2002; see that module's docstring).
The tangent loop that shares this geometry is :mod:`structure.mechanics.corotational_tangent_kernel`.

Per edge ``e`` with nodes ``a, b``, initial triad ``R0``, deformational stiffness ``K_l``
(7×7, summed over parallel elements; passed as its four summed rigidities ``EA/L0, GJ/L0,
EI_y/L0, EI_z/L0``, :data:`structure.mechanics.beams.RIGIDITIES`) and summed ``EA``:

- corotated frame ``Rr = [r1 r2 r3]``, ``r1`` the chord, ``r3 ∝ r1 × (q1 + q2)/2``;
- local rotations ``θ_i = log(Rrᵀ R_i R0)``; deformation ``d = (l, θ_a, θ_b)``;
- local force ``f_l = K_l d − EA e_1`` (the axial force ``Σ EA/L0 (l − L0)``);
- damping ``β K_l (B v − ṡ e_1)`` on the elastic deformation rate: the chord rate less the
  edge's rest-length rate ``ṡ`` (the gas's own shape change is not resisted,
  docs/modelling.md#energy-balance) and its power;
- global force ``Bᵀ (f_l + f_d)``.

The loops divide as NumPy does (``error_model="numpy"``): a degenerate Newton trial (a
zero-length chord, a node turned by π) gives non-finite forces, which the integrator
rejects, instead of raising.

The kernels that run these loops, and the vectorised path kept as the reference they are
tested against, are declared in :data:`structure.mechanics.kernels.KERNELS`.
"""

from __future__ import annotations

import numba
import numpy as np
from numba import njit, prange
from numpy.typing import NDArray

from .beams import deformational_product

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]

#: Edges from which the per-edge loops run in parallel, on Numba's threads (their number:
#: ``NUMBA_NUM_THREADS`` or :func:`numba.set_num_threads`; one thread runs the serial loop):
#: below it the threads' start and join cost more than they save (measured,
#: docs/performance.md#import-time-and-the-parallel-kernel).
PARALLEL_MIN_EDGES = 20_000
#: Edges per block of the parallel loop: each block has its own scratch and writes only its
#: own edges' rows, so the blocks need no locks and give the serial loop's numbers bit for bit.
PARALLEL_BLOCK = 256


def runs_in_parallel(n_edges: int) -> bool:
    """Whether the per-edge loops over ``n_edges`` edges take the parallel (``prange``) path:
    at least :data:`PARALLEL_MIN_EDGES` edges and more than one Numba thread."""
    return n_edges >= PARALLEL_MIN_EDGES and numba.get_num_threads() > 1


@njit(cache=True, error_model="numpy", inline="always")
def _matmul3(A: FloatArray, B: FloatArray, out: FloatArray, transpose_a: bool) -> None:
    """``out = A B`` or ``Aᵀ B`` of 3×3 matrices, unrolled."""
    if transpose_a:
        for i in range(3):
            for j in range(3):
                out[i, j] = A[0, i] * B[0, j] + A[1, i] * B[1, j] + A[2, i] * B[2, j]
    else:
        for i in range(3):
            for j in range(3):
                out[i, j] = A[i, 0] * B[0, j] + A[i, 1] * B[1, j] + A[i, 2] * B[2, j]


@njit(cache=True, error_model="numpy", inline="always")
def _log_local(M: FloatArray, out: FloatArray, k: int) -> float:
    """Rotation vector of the 3×3 rotation ``M`` (angle well below π) into ``out[k:k+3]``
    (as :func:`structure.mechanics.rotations.log_so3_local`); returns ``cot(t/2) = (1 + c)/s`` of its
    angle ``t`` (``s = sin t``, ``c = cos t``; 0 at ``t = π``) for :func:`_tangent_inverse`."""
    v0 = 0.5 * (M[2, 1] - M[1, 2])
    v1 = 0.5 * (M[0, 2] - M[2, 0])
    v2 = 0.5 * (M[1, 0] - M[0, 1])
    s = np.sqrt(v0 * v0 + v1 * v1 + v2 * v2)
    c = 0.5 * (M[0, 0] + M[1, 1] + M[2, 2] - 1.0)
    if s < 1e-7:
        f = 1.0 + s * s / 6.0
        cot_half = 0.0              # unused: below 1e-4 rad Ts⁻¹ takes its series
    else:
        f = np.arctan2(s, c) / s
        cot_half = (1.0 + c) / s
    out[k], out[k + 1], out[k + 2] = f * v0, f * v1, f * v2
    return cot_half


@njit(cache=True, error_model="numpy", inline="always")
def _tangent_inverse(d: FloatArray, k: int, cot_half: float, T: FloatArray) -> None:
    """``Ts⁻¹(θ)`` of ``θ = d[k:k+3]`` into ``T`` (as :func:`structure.mechanics.rotations.tangent_inverse`),
    with ``η = (t/2)/tan(t/2)`` from ``cot_half`` = ``cot(t/2)`` (:func:`_log_local`)."""
    p0, p1, p2 = d[k], d[k + 1], d[k + 2]
    t2 = p0 * p0 + p1 * p1 + p2 * p2
    t = np.sqrt(t2)
    if t < 1e-4:
        eta = 1.0 - t2 / 12.0
        c = 1.0 / 12.0 + t2 / 720.0
    else:
        eta = 0.5 * t * cot_half
        c = (1.0 - eta) / t2
    T[0, 0] = c * p0 * p0 + eta
    T[1, 1] = c * p1 * p1 + eta
    T[2, 2] = c * p2 * p2 + eta
    T[0, 1] = c * p0 * p1 + 0.5 * p2
    T[1, 0] = c * p1 * p0 - 0.5 * p2
    T[0, 2] = c * p0 * p2 - 0.5 * p1
    T[2, 0] = c * p2 * p0 + 0.5 * p1
    T[1, 2] = c * p1 * p2 + 0.5 * p0
    T[2, 1] = c * p2 * p1 - 0.5 * p0


@njit(cache=True, error_model="numpy", inline="always")
def edge_geometry_scratch() -> tuple[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray,
                                     FloatArray, FloatArray, FloatArray]:
    """The arrays :func:`edge_geometry` fills, one edge at a time: ``Rr``, ``Ta``, ``Tb``
    (3, 3), ``GT`` (3, 12), ``d`` (7,), ``work`` (3, 3, 3), ``vec`` and ``q_local`` (3, 3)."""
    return (np.empty((3, 3)), np.empty((3, 3)), np.empty((3, 3)), np.empty((3, 12)), np.empty(7),
            np.empty((3, 3, 3)), np.empty((3, 3)), np.empty((3, 3)))


@njit(cache=True, error_model="numpy", inline="always")
def edge_geometry(x: FloatArray, R: FloatArray, a: int, b: int, R0: FloatArray, Rr: FloatArray,
                  Ta: FloatArray, Tb: FloatArray, GT: FloatArray, d: FloatArray, work: FloatArray,
                  vec: FloatArray, q_local: FloatArray) -> float:
    """Corotated frame ``Rr``, local rotations ``d[1:7]``, ``Ts⁻¹`` and ``Gᵀ`` of one edge;
    returns its length; ``vec[0]`` holds ``r1``, ``q_local`` (3, 3) the rows ``q, q1, q2`` in
    corotated components (for the geometric tangent of
    :mod:`structure.mechanics.corotational_tangent_kernel`).  ``work`` (3, 3, 3), ``vec``
    (3, 3) scratch."""
    Ra0, Rb0, M = work[0], work[1], work[2]
    r1, q, r3 = vec[0], vec[1], vec[2]
    for i in range(3):
        r1[i] = x[b, i] - x[a, i]
    length: float = np.sqrt(r1[0] ** 2 + r1[1] ** 2 + r1[2] ** 2)
    for i in range(3):
        r1[i] /= length
    _matmul3(R[a], R0, Ra0, False)
    _matmul3(R[b], R0, Rb0, False)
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
    _matmul3(Rr, Ra0, M, True)
    cot_a = _log_local(M, d, 1)
    # corotated components of q1 = Ra0[:, 1] (q̄1 = M[:, 1]) ...
    q1b0, q1b1 = M[0, 1], M[1, 1]
    for i in range(3):
        q_local[1, i] = M[i, 1]
    _matmul3(Rr, Rb0, M, True)
    cot_b = _log_local(M, d, 4)
    q2b0, q2b1 = M[0, 1], M[1, 1]
    for i in range(3):
        q_local[2, i] = M[i, 1]
        q_local[0, i] = 0.5 * (q_local[1, i] + q_local[2, i])
    _tangent_inverse(d, 1, cot_a, Ta)
    _tangent_inverse(d, 4, cot_b, Tb)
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


@njit(cache=True, error_model="numpy", inline="always")
def local_elastic_forces(k: FloatArray, d: FloatArray, ea: float, f: FloatArray) -> None:
    """The edge's local elastic forces ``f = K_l d − (Σ EA) e_1`` (N, N m; 7) into ``f``:
    the summed deformational stiffness ``K_l`` of the rigidities ``k`` (4,) times the local
    deformations ``d``, the axial force measured from the chord (``d[0] = l``) less the
    rigidity ``Σ EA`` (docs/modelling.md, "Beam element and corotational formulation")."""
    deformational_product(k, d, f)
    f[0] -= ea


@njit(cache=True, error_model="numpy", inline="always")
def local_velocity(Rr: FloatArray, v: FloatArray, a: int, b: int, pv: FloatArray) -> None:
    """``p̄ = Rrᵀ v`` of an edge's 12 nodal velocities (m/s, rad/s) into ``pv``, nodal
    vector by nodal vector (translation and spin of node a, then of node b)."""
    for k in range(4):
        node = a if k < 2 else b
        off = 3 * (k % 2)
        for i in range(3):
            pv[3 * k + i] = (Rr[0, i] * v[node, off] + Rr[1, i] * v[node, off + 1]
                             + Rr[2, i] * v[node, off + 2])


def edge_forces(x: FloatArray, R: FloatArray, v: FloatArray, edge_nodes: IntArray, frame0: FloatArray,
                rigidities: FloatArray, ea: FloatArray, beta: float, rest_rate: FloatArray,
                force: FloatArray, d_out: FloatArray, f_out: FloatArray, rate_out: FloatArray,
                damp_out: FloatArray) -> float:
    """Per-edge global forces ``Bᵀ (f_l + f_d)`` into ``force`` (e, 12), ``f_d = β K_l ė`` on
    the elastic deformation rate ``ė = B v − ṡ e_1`` (``rest_rate`` ``ṡ`` (e,), m/s: each
    edge's rest-length rate); deformations ``d`` into ``d_out`` (e, 7) and elastic local
    forces ``f_l`` into ``f_out`` (e, 7); with ``beta`` the elastic rates ``ė`` into ``rate_out``
    and the damping forces ``f_d`` into ``damp_out`` (e, 7).  Returns the stiffness-damping
    power ``Σ β ėᵀ K_l ė`` (W, dissipated).

    ``B̄`` is applied in factored form, not built: with ``g = Gᵀ p̄`` the products are
    ``B̄ p̄ = (p̄_u,b − p̄_u,a, Ts⁻¹(θ_a) (p̄_θ,a − g), Ts⁻¹(θ_b) (p̄_θ,b − g))`` and, with
    ``u_a = Ts⁻ᵀ(θ_a) f_θa``, ``u_b = Ts⁻ᵀ(θ_b) f_θb``,
    ``B̄ᵀ f = (−f_u, 0, 0, 0, u_a, f_u, 0, 0, 0, u_b) − G (u_a + u_b)`` (the blocks of
    ``B̄`` that the tangent loop builds, :mod:`structure.mechanics.corotational_tangent_kernel`)."""
    loop = _edge_forces_parallel if runs_in_parallel(edge_nodes.shape[0]) else _edge_forces_serial
    return float(loop(x, R, v, edge_nodes, frame0, rigidities, ea, beta, rest_rate, force, d_out,
                      f_out, rate_out, damp_out))


@njit(cache=True, error_model="numpy")
def _edge_forces_block(start: int, stop: int, x: FloatArray, R: FloatArray, v: FloatArray,
                       edge_nodes: IntArray, frame0: FloatArray, rigidities: FloatArray, ea: FloatArray,
                       beta: float, rest_rate: FloatArray, force: FloatArray, d_out: FloatArray,
                       f_out: FloatArray, rate_out: FloatArray, damp_out: FloatArray) -> None:
    """:func:`edge_forces` of the edges ``start`` to ``stop`` (their rows only), with its own scratch."""
    Rr, Ta, Tb, GT, d, work, vec, q_local = edge_geometry_scratch()
    f = np.empty(7)
    rate = np.empty(7)
    k_rate = np.empty(7)
    pv = np.empty(12)
    fl = np.empty(12)
    g = np.empty(3)
    for e in range(start, stop):
        a, b = edge_nodes[e, 0], edge_nodes[e, 1]
        edge_geometry(x, R, a, b, frame0[e], Rr, Ta, Tb, GT, d, work, vec, q_local)
        k = rigidities[e]
        local_elastic_forces(k, d, ea[e], f)
        for i in range(7):
            d_out[e, i] = d[i]
            f_out[e, i] = f[i]
        if beta != 0.0:
            local_velocity(Rr, v, a, b, pv)      # p̄ = Rrᵀ v
            for i in range(3):
                s = 0.0
                for j in range(12):
                    s += GT[i, j] * pv[j]
                g[i] = s
            rate[0] = pv[6] - pv[0] - rest_rate[e]
            for i in range(3):
                rate[1 + i] = (Ta[i, 0] * (pv[3] - g[0]) + Ta[i, 1] * (pv[4] - g[1])
                               + Ta[i, 2] * (pv[5] - g[2]))
                rate[4 + i] = (Tb[i, 0] * (pv[9] - g[0]) + Tb[i, 1] * (pv[10] - g[1])
                               + Tb[i, 2] * (pv[11] - g[2]))
            deformational_product(k, rate, k_rate)
            for i in range(7):
                s = k_rate[i] * beta
                f[i] += s
                rate_out[e, i] = rate[i]
                damp_out[e, i] = s
        for i in range(3):
            ua = Ta[0, i] * f[1] + Ta[1, i] * f[2] + Ta[2, i] * f[3]
            ub = Tb[0, i] * f[4] + Tb[1, i] * f[5] + Tb[2, i] * f[6]
            g[i] = ua + ub
            fl[3 + i] = ua
            fl[9 + i] = ub
            fl[i] = 0.0
            fl[6 + i] = 0.0
        fl[0] = -f[0]
        fl[6] = f[0]
        for j in range(12):
            fl[j] -= GT[0, j] * g[0] + GT[1, j] * g[1] + GT[2, j] * g[2]
        for k in range(4):
            for i in range(3):
                force[e, 3 * k + i] = (Rr[i, 0] * fl[3 * k] + Rr[i, 1] * fl[3 * k + 1]
                                       + Rr[i, 2] * fl[3 * k + 2])


@njit(cache=True, error_model="numpy")
def _damping_power(beta: float, rate_out: FloatArray, damp_out: FloatArray) -> float:
    """``Σ β ėᵀ K_l ė`` (W) of the stored rates and damping forces, summed edge by edge in
    edge order (the same sum whichever loop filled them)."""
    power = 0.0
    if beta != 0.0:
        for e in range(rate_out.shape[0]):
            for i in range(7):
                power += rate_out[e, i] * damp_out[e, i]
    return power


@njit(cache=True, error_model="numpy")
def _edge_forces_serial(x: FloatArray, R: FloatArray, v: FloatArray, edge_nodes: IntArray,
                        frame0: FloatArray, rigidities: FloatArray, ea: FloatArray, beta: float,
                        rest_rate: FloatArray, force: FloatArray, d_out: FloatArray, f_out: FloatArray,
                        rate_out: FloatArray, damp_out: FloatArray) -> float:
    """:func:`edge_forces` in one loop over the edges."""
    _edge_forces_block(0, edge_nodes.shape[0], x, R, v, edge_nodes, frame0, rigidities, ea, beta,
                       rest_rate, force, d_out, f_out, rate_out, damp_out)
    return _damping_power(beta, rate_out, damp_out)


@njit(cache=True, error_model="numpy", parallel=True)
def _edge_forces_parallel(x: FloatArray, R: FloatArray, v: FloatArray, edge_nodes: IntArray,
                          frame0: FloatArray, rigidities: FloatArray, ea: FloatArray, beta: float,
                          rest_rate: FloatArray, force: FloatArray, d_out: FloatArray,
                          f_out: FloatArray, rate_out: FloatArray, damp_out: FloatArray) -> float:
    """:func:`edge_forces` over blocks of :data:`PARALLEL_BLOCK` edges on Numba's threads."""
    n = edge_nodes.shape[0]
    for block in prange((n + PARALLEL_BLOCK - 1) // PARALLEL_BLOCK):
        start = block * PARALLEL_BLOCK
        _edge_forces_block(start, min(n, start + PARALLEL_BLOCK), x, R, v, edge_nodes, frame0,
                           rigidities, ea, beta, rest_rate, force, d_out, f_out, rate_out, damp_out)
    return _damping_power(beta, rate_out, damp_out)
