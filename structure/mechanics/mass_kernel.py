"""Compiled loops (Numba) of the mass models: the corotational mass's coefficients per edge,
its matrix (the element blocks scattered as they are computed) and its matrix-free inertia
``M(r) w + g(v)`` summed at the nodes, the lumped diagonal, and the nodal mass shares
``Σ m_e/2``.

The same equations, term by term, as the vectorised functions of
:mod:`structure.mechanics.axis_mass` and :func:`structure.mechanics.beams.lumped_mass`
(the models: :mod:`structure.mechanics.mass`).  Each nodal sum adds the element ends in the
order of the ``np.bincount`` it replaces (all first nodes in element order, then all second
nodes), so the sums are the same to the last bit.
"""

from __future__ import annotations

import numpy as np
from numba import njit
from numpy.typing import NDArray

from .assembly import IndexArray

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]


@njit(cache=True, error_model="numpy", inline="always")
def _edge_axes(x: FloatArray, a: int, b: int, r: FloatArray) -> float:
    """Unit chord ``r`` (into ``r``) and length (returned) of the edge from node ``a`` to ``b``."""
    for k in range(3):
        r[k] = x[b, k] - x[a, k]
    length: float = np.sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2])
    for k in range(3):
        r[k] = r[k] / length
    return length


@njit(cache=True, error_model="numpy")
def edge_axis_mass_coefficients(mass: FloatArray, L0: FloatArray, J: FloatArray, A: FloatArray,
                                edge_of: IntArray, lumping: float, nodal_first_moment: bool,
                                alpha: FloatArray, beta: FloatArray, gamma: FloatArray) -> None:
    """Compiled :func:`~structure.mechanics.axis_mass.axis_mass_coefficients` of the elements
    (``mass`` kg, ``L0`` m, ``J``, ``A``), summed over the elements of each edge
    (``edge_of`` (e,)) into ``alpha``, ``beta``, ``gamma`` (E, 4, 4; zeroed): the same
    products in the same order, added in element order as the row sums they replace
    (:meth:`~structure.mechanics.kernels.Kernel.sum_rows`), so equal to the last bit,
    without the (e, 4, 4) temporaries of the vectorised path."""
    mu = lumping
    trans_aa = (1 - mu) * 13 / 35 + mu * 0.5
    trans_ab = (1 - mu) * 9 / 70
    axial_aa = (1 - mu) / 3 + mu * 0.5
    axial_ab = (1 - mu) / 6
    third, sixth = 1 / 3, 1 / 6
    for e in range(mass.shape[0]):
        g = edge_of[e]
        m, L = mass[e], L0[e]
        r2 = J[e] / A[e]
        # translations: transverse α, axial α + β
        t_aa, t_ab = m * trans_aa, m * trans_ab
        a_aa, a_ab = m * (axial_aa - trans_aa), m * (axial_ab - trans_ab)
        for i, j in ((0, 0), (2, 2)):
            alpha[g, i, j] += t_aa
            beta[g, i, j] += a_aa
        for i, j in ((0, 2), (2, 0)):
            alpha[g, i, j] += t_ab
            beta[g, i, j] += a_ab
        # rotations: bending α, torsion α + β
        L2 = L * L
        bend_aa, bend_ab = m * L2 / 105, -(1 - mu) * m * L2 / 140
        tor_aa, tor_ab = m * r2 * third - bend_aa, m * r2 * sixth - bend_ab
        for i, j in ((1, 1), (3, 3)):
            alpha[g, i, j] += bend_aa
            beta[g, i, j] += tor_aa
        for i, j in ((1, 3), (3, 1)):
            alpha[g, i, j] += bend_ab
            beta[g, i, j] += tor_ab
        # translation-rotation coupling, with the nodal first moment lumped
        c = (1 - mu) * m * L * 11 / 210
        d = (1 - mu) * m * L * 13 / 420
        if nodal_first_moment:
            c, d = (c - d) / 2, -(c - d) / 2
        for i, j, s in ((0, 1, -c), (2, 3, c), (0, 3, d), (1, 2, d)):
            gamma[g, i, j] += s
            gamma[g, j, i] += -s


@njit(cache=True, error_model="numpy")
def axis_mass_matrix_kernel(alpha: FloatArray, beta: FloatArray, gamma: FloatArray, x: FloatArray,
                            edge_nodes: IntArray, scatter: IndexArray, data: FloatArray) -> None:
    """The blocks ``α_ij I + β_ij r rᵀ + γ_ij [r]×`` of
    :func:`~structure.mechanics.axis_mass.axis_mass_blocks` at the chords of the configuration
    ``x`` (n, 3), each entry added as it is computed into the CSR ``data`` array (zeroed) at its
    position ``scatter[144 e + 12 row + col]``
    (:attr:`structure.mechanics.assembly.SparsePattern.scatter`), without the (e, 12, 12)
    blocks array (docs/performance.md, "Mass assembly only where it is used").

    The sums of :func:`~structure.mechanics.assembly.scatter_add` of the (e, 12, 12) blocks
    with the entries ``(α_ij δ_km + β_ij r_k r_m) + γ_ij [r]×_km``, to the last bit: the same
    entries added to each position in the same (element) order.  It takes the structure of the
    coefficients (``α``, ``β`` between like nodal vectors, ``γ`` between a translation and a
    rotation; zero, i.e. ``+0.0``, elsewhere): the terms that are zero are left out, which
    changes no sum, as no entry nor partial sum is ``−0.0`` (``+0.0 + y`` is ``−0.0`` only
    for ``y = −0.0``); and block ``(j, i)`` is block ``(i, j)`` transposed, computed once
    (``γ_ji = −γ_ij`` and ``[r]×ᵀ = −[r]×`` exactly)."""
    r = np.empty(3)
    for e in range(edge_nodes.shape[0]):
        _edge_axes(x, edge_nodes[e, 0], edge_nodes[e, 1], r)
        base = 144 * e
        for i in range(4):
            for j in range(i, 4):
                ij = base + 36 * i + 3 * j           # entry (3i, 3j); (3j, 3i) at base + 36 j + 3 i
                ji = base + 36 * j + 3 * i
                if (i - j) % 2 == 0:                 # like vectors: α δ + β r rᵀ (symmetric)
                    a, b = alpha[e, i, j], beta[e, i, j]
                    for k in range(3):
                        for m in range(3):
                            value = (a if k == m else 0.0) + b * (r[k] * r[m])
                            data[scatter[ij + 12 * k + m]] += value
                            if i != j:
                                data[scatter[ji + 12 * m + k]] += value
                else:                                # γ [r]×, its zero diagonal left out
                    g = gamma[e, i, j]
                    for k, m, s in ((0, 1, -r[2]), (0, 2, r[1]), (1, 0, r[2]),
                                    (1, 2, -r[0]), (2, 0, -r[1]), (2, 1, r[0])):
                        value = 0.0 + g * s
                        data[scatter[ij + 12 * k + m]] += value
                        data[scatter[ji + 12 * m + k]] += value


@njit(cache=True, error_model="numpy")
def axis_mass_kernel(alpha: FloatArray, beta: FloatArray, gamma: FloatArray, x: FloatArray,
                     edge_nodes: IntArray, w: FloatArray, v: FloatArray, out: FloatArray) -> None:
    """Compiled :func:`~structure.mechanics.axis_mass.axis_mass_product` of the nodal vectors
    ``w`` (n, 6) plus, if ``v`` (n, 6) is not empty,
    :func:`~structure.mechanics.axis_mass.axis_mass_velocity_terms` of ``v``, at the chords
    of the configuration ``x`` (n, 3), summed over the edges into ``out`` (n, 6) (zeroed).

    Takes the structure of :func:`~structure.mechanics.axis_mass.axis_mass_coefficients`:
    ``α``, ``β`` couple translations with translations and rotations with rotations, ``γ``
    translations with rotations; the other entries (zero) are skipped."""
    with_v = v.shape[0] > 0
    re = np.empty(3)
    we = np.empty((4, 3))
    ve = np.empty((4, 3))
    oe = np.empty((4, 3))
    aw = np.empty(3)
    gw = np.empty((4, 3))
    pi = np.empty((4, 3))
    rdot = np.empty(3)
    dT = np.empty(3)
    rv = np.empty(4)
    rdv = np.empty(4)
    for e in range(edge_nodes.shape[0]):
        na, nb = edge_nodes[e, 0], edge_nodes[e, 1]
        length = _edge_axes(x, na, nb, re)
        for k in range(3):
            we[0, k], we[1, k], we[2, k], we[3, k] = w[na, k], w[na, 3 + k], w[nb, k], w[nb, 3 + k]
        for i in range(4):
            # M w: α w + β r (r·w) + γ r × w, summed over the 4 nodal vectors (α, β between
            # like vectors, γ between translations and rotations: the zeros are skipped)
            aw[:] = 0.0
            bw = 0.0
            g0 = g1 = g2 = 0.0
            for j in (i % 2, i % 2 + 2):
                rw = re[0] * we[j, 0] + re[1] * we[j, 1] + re[2] * we[j, 2]
                bw += beta[e, i, j] * rw
                for k in range(3):
                    aw[k] += alpha[e, i, j] * we[j, k]
            for j in (1 - i % 2, 3 - i % 2):
                g0 += gamma[e, i, j] * we[j, 0]
                g1 += gamma[e, i, j] * we[j, 1]
                g2 += gamma[e, i, j] * we[j, 2]
            oe[i, 0] = aw[0] + bw * re[0] + re[1] * g2 - re[2] * g1
            oe[i, 1] = aw[1] + bw * re[1] + re[2] * g0 - re[0] * g2
            oe[i, 2] = aw[2] + bw * re[2] + re[0] * g1 - re[1] * g0
        if with_v:
            for k in range(3):
                ve[0, k], ve[1, k], ve[2, k], ve[3, k] = v[na, k], v[na, 3 + k], v[nb, k], v[nb, 3 + k]
            _add_velocity_terms(alpha[e], beta[e], gamma[e], re, length, ve, oe, gw, pi, rdot, dT, rv, rdv)
        for k in range(3):
            out[na, k] += oe[0, k]
            out[na, 3 + k] += oe[1, k]
            out[nb, k] += oe[2, k]
            out[nb, 3 + k] += oe[3, k]


@njit(cache=True, error_model="numpy", inline="always")
def _add_velocity_terms(alpha: FloatArray, beta: FloatArray, gamma: FloatArray, re: FloatArray,
                        length: float, ve: FloatArray, out: FloatArray, gw: FloatArray, pi: FloatArray,
                        rdot: FloatArray, dT: FloatArray, rv: FloatArray, rdv: FloatArray) -> None:
    """:func:`~structure.mechanics.axis_mass.axis_mass_velocity_terms` of one edge (coefficients
    (4, 4), chord ``re``, nodal vectors ``ve`` (4, 3)) added to ``out`` (4, 3); the other
    arguments are scratch."""
    for k in range(3):
        rdot[k] = ve[2, k] - ve[0, k]
    rr = re[0] * rdot[0] + re[1] * rdot[1] + re[2] * rdot[2]
    for k in range(3):
        rdot[k] = (rdot[k] - rr * re[k]) / length
    for j in range(4):
        rv[j] = re[0] * ve[j, 0] + re[1] * ve[j, 1] + re[2] * ve[j, 2]
        rdv[j] = rdot[0] * ve[j, 0] + rdot[1] * ve[j, 1] + rdot[2] * ve[j, 2]
    for i in range(4):
        for k in range(3):
            gw[i, k] = 0.0
            pi[i, k] = 0.0
        brv = 0.0
        brdv = 0.0
        for j in (i % 2, i % 2 + 2):
            brv += beta[i, j] * rv[j]
            brdv += beta[i, j] * rdv[j]
            for k in range(3):
                pi[i, k] += alpha[i, j] * ve[j, k]
        for j in (1 - i % 2, 3 - i % 2):
            for k in range(3):
                gw[i, k] += gamma[i, j] * ve[j, k]
        for k in range(3):
            pi[i, k] += brv * re[k]
        pi[i, 0] += re[1] * gw[i, 2] - re[2] * gw[i, 1]
        pi[i, 1] += re[2] * gw[i, 0] - re[0] * gw[i, 2]
        pi[i, 2] += re[0] * gw[i, 1] - re[1] * gw[i, 0]
        # Ṁ v: β (ṙ (r·v) + r (ṙ·v)) + γ ṙ × v
        out[i, 0] += brv * rdot[0] + brdv * re[0] + rdot[1] * gw[i, 2] - rdot[2] * gw[i, 1]
        out[i, 1] += brv * rdot[1] + brdv * re[1] + rdot[2] * gw[i, 0] - rdot[0] * gw[i, 2]
        out[i, 2] += brv * rdot[2] + brdv * re[2] + rdot[0] * gw[i, 1] - rdot[1] * gw[i, 0]
    # ∂T/∂r = Σ_i (β r·v)_i v_i + ½ Σ_i (γ v)_i × v_i ; ∂T/∂x_b = (I − r rᵀ) ∂T/∂r / l
    dT[:] = 0.0
    for i in range(4):
        brv = 0.0
        for j in (i % 2, i % 2 + 2):
            brv += beta[i, j] * rv[j]
        dT[0] += brv * ve[i, 0] + 0.5 * (gw[i, 1] * ve[i, 2] - gw[i, 2] * ve[i, 1])
        dT[1] += brv * ve[i, 1] + 0.5 * (gw[i, 2] * ve[i, 0] - gw[i, 0] * ve[i, 2])
        dT[2] += brv * ve[i, 2] + 0.5 * (gw[i, 0] * ve[i, 1] - gw[i, 1] * ve[i, 0])
    rd = re[0] * dT[0] + re[1] * dT[1] + re[2] * dT[2]
    for k in range(3):
        g = (dT[k] - rd * re[k]) / length
        out[0, k] += g
        out[2, k] -= g
    # − ω × π on the rotational rows
    for i in (1, 3):
        out[i, 0] -= ve[i, 1] * pi[i, 2] - ve[i, 2] * pi[i, 1]
        out[i, 1] -= ve[i, 2] * pi[i, 0] - ve[i, 0] * pi[i, 2]
        out[i, 2] -= ve[i, 0] * pi[i, 1] - ve[i, 1] * pi[i, 0]


@njit(cache=True, error_model="numpy")
def lumped_nodal_sums(mass: FloatArray, J: FloatArray, A: FloatArray, element_nodes: IntArray,
                      nodal: FloatArray) -> None:
    """Per node (rows of ``nodal`` (n, 6)) the sums of the element-end masses ``m/2`` (kg) on
    the translations and rotary inertias ``m J/(2A)`` (kg m²) on the rotations
    (:func:`structure.mechanics.beams.lumped_mass`, the same products) of the elements of mass ``mass``:
    all ``a`` ends in element order, then all ``b`` ends (the order of the NumPy path's
    ``bincount``).  Summed into the first translation and rotation of each node, then
    copied to the other two."""
    nodal[:, 0] = 0.0
    nodal[:, 3] = 0.0
    for end in range(2):
        for e in range(element_nodes.shape[0]):
            node = element_nodes[e, end]
            m = 0.5 * mass[e]
            nodal[node, 0] += m
            nodal[node, 3] += m * J[e] / A[e]
    for node in range(nodal.shape[0]):
        nodal[node, 1] = nodal[node, 2] = nodal[node, 0]
        nodal[node, 4] = nodal[node, 5] = nodal[node, 3]


@njit(cache=True, error_model="numpy")
def half_masses_at_end_nodes(element_nodes: IntArray, mass: FloatArray, out: FloatArray) -> None:
    """``out[n] += m_e / 2`` at both end nodes ``n`` of every element ``e`` (``out`` zeroed):
    all first nodes in element order, then all second nodes, the order of the
    ``bincount`` it replaces (the same sums to the last bit, without the tiled weights)."""
    for k in range(2):
        for e in range(mass.shape[0]):
            out[element_nodes[e, k]] += 0.5 * mass[e]
