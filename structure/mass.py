"""Mass models of the beam frame: the inertia ``M(q) ä + g(q, v)`` of the equation of motion.

Three models, by name in :data:`MASS_MODELS` (default :data:`DEFAULT_MASS_MODEL`):

``corotational`` (default)
    Per element, the Euler–Bernoulli consistent mass (Przemieniecki 1968, §11; thesis
    Eq. 3-23) blended with a translational lumping, written in the *current* chord
    axis ``r`` of the element.  Every 3×3 block of the element mass between the four
    nodal vectors ``(v_a, ω_a, v_b, ω_b)`` has the form ::

        M_ij(r) = α_ij I + β_ij r rᵀ + γ_ij [r]×         (α, β symmetric; γ antisymmetric)

    because the section's mass is the same in both bending planes (the consistent
    mass depends on the beam axis only, not on the section's principal axes).  So
    ``M(Q r) = Q M(r) Qᵀ``: the model is objective for any rotation ``Q``.  The
    kinetic energy ``T = ½ vᵀ M(r) v`` (spatial angular velocities ``ω``) depends on
    the configuration through ``r`` alone, and its Euler–Lagrange / Euler–Poincaré
    equations (Le, Battini & Hjiaj 2014, CMAME 269, §4, for the corotational
    element; Marsden & Ratiu 1999, §13.5, for the spatial form) give the inertia
    force ::

        f_ine = M(r) ä + Ṁ v − [∂T/∂x_a ; ω_a × π_a ; ∂T/∂x_b ; ω_b × π_b]

    with ``π = ∂T/∂ω`` the nodal angular momenta, ``Ṁ = ∂M/∂r ṙ``,
    ``ṙ = (I − r rᵀ)(v_b − v_a)/l`` and ``∂T/∂x_b = −∂T/∂x_a = (I − r rᵀ) ∂T/∂r / l``.
    ``T`` is invariant under translations and rotations of the whole frame, so the
    linear momentum ``Σ p_x`` and the angular momentum ``Σ (x × p_x + π)``,
    ``p = M(r) v``, are conserved (Noether).

    The blend ``(1 − μ) M_consistent + μ M_lumped`` on the translations and the
    bending rotary inertia (:data:`TRANSLATIONAL_LUMPING` ``μ``): one consistent
    element per edge is a Rayleigh–Ritz upper bound of the edge's frequencies
    (+4.6 % for the first mode of an inflated cell, measured against a refined
    frame), translational lumping a lower one (−5.6 %).  ``μ = 1/3`` sits between
    them; see ``docs/modelling.md`` (Mass models) for the measured errors.

``lumped``
    Diagonal: half of each element's mass and an isotropic rotary inertia ``m J/(2A)``
    per node (:func:`structure.beams.lumped_mass`).  Objective, no gyroscopic term,
    exact momentum conservation; its rotary inertia is far too large for the
    thick inflated cells (first frequencies 18–36 % low).

``consistent``
    The consistent mass (:func:`structure.beams.consistent_mass`) in the *initial*
    element axes, constant: accurate for small motions, not objective.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from .beams import SectionProperties, consistent_mass, lumped_mass
from .errors import InvalidInput

#: Share ``μ`` of the translational (and bending rotary) mass lumped in the corotational model.
TRANSLATIONAL_LUMPING = 1.0 / 3.0


def axis_mass_coefficients(p: SectionProperties, lumping: float = TRANSLATIONAL_LUMPING):
    """Coefficients ``(α, β, γ)``, each ``(e, 4, 4)``, of the element mass blocks
    ``M_ij = α_ij I + β_ij r rᵀ + γ_ij [r]×`` between the nodal vectors
    ``(v_a, ω_a, v_b, ω_b)`` (kg, kg m, kg m²).

    Consistent part (Przemieniecki 1968, Eq. 11.42, element mass ``m``, length ``L``,
    torsional radius of gyration² ``J/A``): transverse ``13/35, 9/70``, axial
    ``1/3, 1/6`` of ``m``; translation–rotation ``11 L/210, 13 L/420`` of ``m``; bending
    rotary ``L²/105, −L²/140``; torsion ``J/A (1/3, 1/6)``.  Lumped part: ``m/2`` per
    node on the translations, the diagonal bending rotary inertia ``m L²/105``, the
    same torsion.  Blended with weight ``lumping`` on the lumped part.
    """
    if not 0.0 <= lumping <= 1.0:
        raise InvalidInput(f"lumping = {lumping}: must lie in [0, 1]")
    m, L = np.asarray(p.mass, dtype=float), np.asarray(p.L0, dtype=float)
    r2 = p.J / p.A
    e = m.shape[0]
    alpha, beta, gamma = (np.zeros((e, 4, 4)) for _ in range(3))
    mu = lumping
    # translations: transverse α, axial α + β
    trans_aa = (1 - mu) * 13 / 35 + mu * 0.5
    trans_ab = (1 - mu) * 9 / 70
    axial_aa = (1 - mu) / 3 + mu * 0.5
    axial_ab = (1 - mu) / 6
    for i, j, t, a in ((0, 0, trans_aa, axial_aa), (2, 2, trans_aa, axial_aa),
                       (0, 2, trans_ab, axial_ab), (2, 0, trans_ab, axial_ab)):
        alpha[:, i, j] = m * t
        beta[:, i, j] = m * (a - t)
    # rotations: bending α, torsion α + β
    bend_aa, bend_ab = m * L ** 2 / 105, -(1 - mu) * m * L ** 2 / 140
    for i, j, b, tor in ((1, 1, bend_aa, 1 / 3), (3, 3, bend_aa, 1 / 3),
                         (1, 3, bend_ab, 1 / 6), (3, 1, bend_ab, 1 / 6)):
        alpha[:, i, j] = b
        beta[:, i, j] = m * r2 * tor - b
    # translation-rotation coupling: block(u_a, θ_a) = −c [r]x, (u_b, θ_b) = c [r]x,
    # (u_a, θ_b) = (θ_a, u_b) = d [r]x (Hermite cubics, local y/z entries ±11L/210, ±13L/420)
    c = (1 - mu) * m * L * 11 / 210
    d = (1 - mu) * m * L * 13 / 420
    for i, j, g in ((0, 1, -c), (2, 3, c), (0, 3, d), (1, 2, d)):
        gamma[:, i, j] = g
        gamma[:, j, i] = -g
    return alpha, beta, gamma


def _skew(v):
    """``[v]x`` (..., 3, 3)."""
    out = np.zeros(v.shape + (3,))
    out[..., 0, 1], out[..., 0, 2] = -v[..., 2], v[..., 1]
    out[..., 1, 0], out[..., 1, 2] = v[..., 2], -v[..., 0]
    out[..., 2, 0], out[..., 2, 1] = -v[..., 1], v[..., 0]
    return out


def axis_mass_product(coefficients, r, w):
    """``M(r) w`` per element (e, 4, 3) for nodal vectors ``w`` (e, 4, 3) and unit axes ``r`` (e, 3)."""
    alpha, beta, gamma = coefficients
    rw = np.einsum("ek,ejk->ej", r, w)
    return (np.einsum("eij,ejk->eik", alpha, w)
            + np.einsum("eij,ej->ei", beta, rw)[:, :, None] * r[:, None, :]
            + np.cross(r[:, None, :], np.einsum("eij,ejk->eik", gamma, w)))


def axis_mass_blocks(coefficients, r):
    """The element matrices ``M(r)`` (e, 12, 12) in global axes."""
    alpha, beta, gamma = coefficients
    rr = r[:, :, None] * r[:, None, :]
    blocks = (alpha[:, :, :, None, None] * np.eye(3) + beta[:, :, :, None, None] * rr[:, None, None]
              + gamma[:, :, :, None, None] * _skew(r)[:, None, None])
    return blocks.transpose(0, 1, 3, 2, 4).reshape(-1, 12, 12)


def axis_mass_velocity_terms(coefficients, r, length, v):
    """Velocity-dependent inertia ``Ṁ v − [∂T/∂x_a; ω_a × π_a; ∂T/∂x_b; ω_b × π_b]`` (e, 4, 3).

    ``v`` (e, 4, 3) the nodal vectors ``(v_a, ω_a, v_b, ω_b)``; ``length`` (e,) the chord (m).
    With ``T = ½ Σ_ij v_iᵀ M_ij(r) v_j``: ``∂T/∂r = Σ_ij β_ij (r·v_j) v_i + ½ Σ_i (Σ_j γ_ij v_j) × v_i``.
    """
    alpha, beta, gamma = coefficients
    proj = np.eye(3) - r[:, :, None] * r[:, None, :]
    r_dot = np.einsum("eij,ej->ei", proj, v[:, 2] - v[:, 0]) / length[:, None]
    rv = np.einsum("ek,ejk->ej", r, v)
    rdv = np.einsum("ek,ejk->ej", r_dot, v)
    gv = np.einsum("eij,ejk->eik", gamma, v)
    brv = np.einsum("eij,ej->ei", beta, rv)
    out = (brv[:, :, None] * r_dot[:, None, :]
           + np.einsum("eij,ej->ei", beta, rdv)[:, :, None] * r[:, None, :]
           + np.cross(r_dot[:, None, :], gv))
    dT_dr = np.einsum("ei,eik->ek", brv, v) + 0.5 * np.cross(gv, v).sum(axis=1)
    dT_dxb = np.einsum("eij,ej->ei", proj, dT_dr) / length[:, None]
    out[:, 0] += dT_dxb
    out[:, 2] -= dT_dxb
    pi = axis_mass_product(coefficients, r, v)
    out[:, 1] -= np.cross(v[:, 1], pi[:, 1])
    out[:, 3] -= np.cross(v[:, 3], pi[:, 3])
    return out


class _ConstantMass:
    """A mass matrix that depends on the sections only: ``g = 0``, ``M(q) w = M w``."""

    constant = True

    def __init__(self, model):
        self._model = model

    def product(self, p, x, w):
        return self.matrix(p, x) @ np.ravel(w)

    def velocity_terms(self, p, x, v):
        return None


class CorotationalMass:
    """The objective blended consistent mass in the current chord axes (module docstring)."""

    name = "corotational"
    constant = False

    def __init__(self, model):
        self._model = model
        self._cache = None

    def _coefficients(self, p):
        """Per-edge coefficients (sum over parallel elements), cached per sections object."""
        if self._cache is None or self._cache[0] is not p:
            per_element = axis_mass_coefficients(p)
            self._cache = (p, tuple(self._model._sum_over_edges(c) for c in per_element))
        return self._cache[1]

    def _axes(self, x):
        nodes = self._model._edge_nodes
        dx = x[nodes[:, 1]] - x[nodes[:, 0]]
        length = np.sqrt(np.einsum("ei,ei->e", dx, dx))
        return dx / length[:, None], length

    def _per_edge(self, w):
        return np.ravel(w)[self._model._edge_dofs].reshape(-1, 4, 3)

    def matrix(self, p, x):
        r, _ = self._axes(x)
        return self._model.pattern.assemble_matrix(axis_mass_blocks(self._coefficients(p), r))

    def product(self, p, x, w):
        """``M(r) w`` (n*6), matrix-free."""
        r, _ = self._axes(x)
        out = axis_mass_product(self._coefficients(p), r, self._per_edge(w))
        return self._model.pattern.assemble_vector(out.reshape(-1, 12))

    def velocity_terms(self, p, x, v):
        """``g = Ṁ v − ∂T/∂q`` (n*6) (:func:`axis_mass_velocity_terms`); None at rest."""
        v_e = self._per_edge(v)
        if not np.any(v_e):
            return None
        r, length = self._axes(x)
        out = axis_mass_velocity_terms(self._coefficients(p), r, length, v_e)
        return self._model.pattern.assemble_vector(out.reshape(-1, 12))


class LumpedMass(_ConstantMass):
    """Diagonal lumped mass with isotropic nodal rotary inertia (:func:`structure.beams.lumped_mass`)."""

    name = "lumped"

    def matrix(self, p, x):
        m, j = lumped_mass(p)
        frame = self._model.frame
        n = frame.n_nodes
        ends = frame.element_nodes.T.ravel()
        nodal = np.empty((n, 6))
        nodal[:, :3] = np.bincount(ends, weights=np.tile(m, 2), minlength=n)[:, None]
        nodal[:, 3:] = np.bincount(ends, weights=np.tile(j, 2), minlength=n)[:, None]
        return sp.diags(nodal.ravel()).tocsr()


class InitialAxesConsistentMass(_ConstantMass):
    """Consistent mass in the initial element axes, constant (not objective)."""

    name = "consistent"

    def matrix(self, p, x):
        frame = self._model.frame
        R0T = np.swapaxes(frame.element_frame0, 1, 2)
        T = np.zeros((frame.n_elements, 12, 12))
        for k in range(4):
            T[:, 3 * k:3 * k + 3, 3 * k:3 * k + 3] = R0T
        Me = np.einsum("eji,ejk,ekl->eil", T, consistent_mass(p), T, optimize=True)
        return self._model.pattern.assemble_matrix(self._model._sum_over_edges(Me))


#: Mass models by name; the first is the default.
MASS_MODELS = {cls.name: cls for cls in (CorotationalMass, LumpedMass, InitialAxesConsistentMass)}
DEFAULT_MASS_MODEL = "corotational"
