"""Mass models of the beam frame: the inertia ``M(q) ä + g(q, v)`` of the equation of motion.

Three models, by name in :data:`MASS_MODELS` (default :data:`DEFAULT_MASS_MODEL`), each in
its vectorised implementation (the reference) and, in :data:`COMPILED_MASS_MODELS`, with
the compiled loops of :mod:`structure.mechanics.mass_kernel` (the kernel of
:mod:`structure.mechanics.kernels` chooses):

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
    them; see ``docs/modelling.md`` (Mass) for the measured errors.

    **Nodal first moment.**  The Hermite translation–rotation coupling (blocks
    ``∓c [r]×`` on ``(u_a, θ_a), (u_b, θ_b)`` and ``±d [r]×`` on ``(u_a, θ_b), (u_b, θ_a)``,
    ``c = 11 m L/210``, ``d = 13 m L/420``) gives the nodal spins a net linear
    momentum ``(c + d) r × (ω_b − ω_a)``, ``c + d = m L/12``: the first moment of
    the cubic's rotational shape functions.  Its symmetric part ``(c + d)/2`` is
    lumped (dropped); the part ``e = (c − d)/2`` that couples the spins to the
    chord's relative velocity ``v_b − v_a`` is kept.  Then ``M(r)`` times a uniform
    translation is the nodal mass shares ``m_i`` with no moments, the linear
    momentum is ``Σ m_i v_i`` and the centre of mass is ``Σ m_i x_i / Σ m_i`` in
    every state, as the orbit coupling, the COM-centred structure frame and the
    integrator's rigid split assume; and generalised-α keeps it exactly (the sum of
    the translational residuals is ``Σ m_i ä_i − Σ f_ext``, linear in the unknowns).
    With the full coupling the momentum ``Σ m_i v_i + (c + d) Σ r × (ω_b − ω_a)``
    changes by the Newmark quadrature error of its second part (6.5e-4 of an
    impulse on an inflated 2×2×2 lattice).  The first frequencies move by ≤ 0.9 %.

    Measured (docs/modelling.md, "Mass"): first three elastic frequencies +2.3 % of a
    converged refined-edge frame for a single inflated cell, −0.9 to −1.2 % for a 3×3×2
    lattice.  The element blocks and their products are :mod:`structure.mechanics.axis_mass`.

``lumped``
    Diagonal: half of each element's mass and an isotropic rotary inertia ``m J/(2A)``
    per node (:func:`structure.mechanics.beams.lumped_mass`).  Objective, no gyroscopic term,
    exact momentum conservation, the cheapest; its rotary inertia is far too large
    for the thick inflated cells (first frequency −24 % for a cell, −20 % for a 3×3×2
    lattice).  No diagonal mass reaches 3 %: with the translations lumped the first
    frequency is 5.3–5.6 % low whatever the rotary inertia (measured from 0.05 to
    1 × ``m L²/105``).

``consistent``
    The consistent mass (:func:`structure.mechanics.beams.consistent_mass`) in the *initial*
    element axes, constant: accurate for small motions (first frequency +4.6 % for a
    cell, +1.3 % for a 3×3×2 lattice), not objective.
"""

from __future__ import annotations

import copy
from abc import ABC, abstractmethod
from typing import TYPE_CHECKING, ClassVar

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray

from .axis_mass import (
    TRANSLATIONAL_LUMPING,
    AxisMassCoefficients,
    axis_mass_blocks,
    axis_mass_coefficients,
    axis_mass_product,
    axis_mass_velocity_terms,
)
from .beams import SectionProperties, consistent_mass, lumped_mass
from .mass_kernel import (
    axis_mass_kernel,
    axis_mass_matrix_kernel,
    edge_axis_mass_coefficients,
    lumped_nodal_sums,
)

if TYPE_CHECKING:
    from .model import StructuralModel

FloatArray = NDArray[np.float64]


class MassModel(ABC):
    """The inertia of a :class:`~structure.mechanics.model.StructuralModel`: its mass matrix
    ``M(q)`` and the matrix-free ``M(q) w + g(q, v)``, for sections ``p`` and node positions
    ``x`` (n, 3)."""

    #: The model's name in :data:`MASS_MODELS`.
    name: ClassVar[str]
    #: Whether ``M`` depends on the sections only (then ``g = 0``).
    constant: ClassVar[bool]

    def __init__(self, model: StructuralModel) -> None:
        self._model = model

    @abstractmethod
    def matrix(self, p: SectionProperties, x: FloatArray) -> sp.csr_matrix:
        """The global mass matrix (kg, kg m, kg m²) at the configuration ``x``."""

    @abstractmethod
    def product(self, p: SectionProperties, x: FloatArray, w: FloatArray,
                v: FloatArray | None = None) -> FloatArray:
        """``M(q) w`` (n*6), plus the velocity terms ``g(q, v)`` when ``v`` is given."""


class _ConstantMass(MassModel):
    """A mass matrix that depends on the sections only: ``g = 0``, ``M(q) w = M w``."""

    constant = True

    def product(self, p: SectionProperties, x: FloatArray, w: FloatArray,
                v: FloatArray | None = None) -> FloatArray:
        """``M w``; a constant mass has no velocity terms."""
        out: FloatArray = self.matrix(p, x) @ np.ravel(w)
        return out


class CorotationalMass(MassModel):
    """The objective blended consistent mass in the current chord axes (module docstring),
    vectorised (:mod:`structure.mechanics.axis_mass`)."""

    name = "corotational"
    constant = False

    def __init__(self, model: StructuralModel) -> None:
        super().__init__(model)
        self._cache: tuple[SectionProperties, AxisMassCoefficients] | None = None

    def _coefficients(self, p: SectionProperties) -> AxisMassCoefficients:
        """Per-edge coefficients (sum over parallel elements), cached for the sections object
        and for sections with the same masses, rest lengths, ``J`` and ``A`` (a provider
        that caches one time builds a new object when asked again at a time it left: the
        gas work's and rest-length rates' neighbouring times, docs/performance.md)."""
        cached = self._cache
        if cached is None or (cached[0] is not p and not _same_mass_inputs(cached[0], p)):
            coefficients = self._edge_coefficients(p)
        else:
            coefficients = cached[1]
        self._cache = (p, coefficients)
        return coefficients

    def _edge_coefficients(self, p: SectionProperties) -> AxisMassCoefficients:
        """Per-edge coefficients: :func:`axis_mass_coefficients` summed over parallel elements."""
        alpha, beta, gamma = (self._model._sum_over_edges(c) for c in axis_mass_coefficients(p))
        return alpha, beta, gamma

    def _axes(self, x: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Unit chords (E, 3) and chord lengths (E,) (m) of the edges at node positions ``x``."""
        nodes = self._model._edge_nodes
        dx = x[nodes[:, 1]] - x[nodes[:, 0]]
        length = np.sqrt(np.einsum("ei,ei->e", dx, dx))
        return dx / length[:, None], length

    def _per_edge(self, w: FloatArray) -> FloatArray:
        """Nodal vectors ``(w_a, ω_a, w_b, ω_b)`` (E, 4, 3) of each edge from the DOF vector ``w``."""
        per_edge: FloatArray = np.ravel(w)[self._model._edge_dofs].reshape(-1, 4, 3)
        return per_edge

    def matrix(self, p: SectionProperties, x: FloatArray) -> sp.csr_matrix:
        """``M(r)`` at the chords of ``x``, assembled (:func:`axis_mass_blocks`)."""
        model = self._model
        return model.pattern.assemble_matrix(axis_mass_blocks(self._coefficients(p), self._axes(x)[0]))

    def product(self, p: SectionProperties, x: FloatArray, w: FloatArray,
                v: FloatArray | None = None) -> FloatArray:
        """``M(r) w`` (n*6), matrix-free, plus the velocity terms ``g(v)`` when ``v`` is given
        (:func:`axis_mass_product`, :func:`axis_mass_velocity_terms`)."""
        model = self._model
        coefficients = self._coefficients(p)
        r, length = self._axes(x)
        out = axis_mass_product(coefficients, r, self._per_edge(w))
        if v is not None:
            out += axis_mass_velocity_terms(coefficients, r, length, self._per_edge(v))
        return model.pattern.assemble_vector(out.reshape(-1, 12))


class CompiledCorotationalMass(CorotationalMass):
    """:class:`CorotationalMass` through the compiled loops of
    :mod:`structure.mechanics.mass_kernel`."""

    def _edge_coefficients(self, p: SectionProperties) -> AxisMassCoefficients:
        """Per-edge coefficients in one compiled pass over the elements
        (:func:`structure.mechanics.mass_kernel.edge_axis_mass_coefficients`, the same numbers)."""
        model = self._model
        alpha, beta, gamma = (np.zeros((len(model._edge_nodes), 4, 4)) for _ in range(3))
        edge_axis_mass_coefficients(p.mass, p.L0, p.J, p.A, model._edge_of, TRANSLATIONAL_LUMPING, True,
                                    alpha, beta, gamma)
        return alpha, beta, gamma

    def matrix(self, p: SectionProperties, x: FloatArray) -> sp.csr_matrix:
        """``M(r)`` at the chords of ``x``, assembled in one compiled loop that scatters each
        block entry as it computes it (:func:`~structure.mechanics.mass_kernel.axis_mass_matrix_kernel`;
        the sums of :meth:`~structure.mechanics.assembly.SparsePattern.assemble_matrix` of the
        blocks, to the last bit, without the (E, 12, 12) blocks: docs/performance.md)."""
        pattern = self._model.pattern
        data = np.zeros(pattern.nnz)
        axis_mass_matrix_kernel(*self._coefficients(p), np.ascontiguousarray(x), self._model._edge_nodes,
                                pattern.scatter, data)
        return pattern.matrix(data)

    def product(self, p: SectionProperties, x: FloatArray, w: FloatArray,
                v: FloatArray | None = None) -> FloatArray:
        """``M(r) w + g(v)`` (n*6) in one loop over the edges that gathers, evaluates and sums
        (:func:`structure.mechanics.mass_kernel.axis_mass_kernel`)."""
        model = self._model
        coefficients = self._coefficients(p)
        n = len(x)
        w_n = np.ascontiguousarray(np.reshape(w, (n, 6)))
        v_n = np.zeros((0, 6)) if v is None else np.ascontiguousarray(np.reshape(v, (n, 6)))
        out = np.zeros((n, 6))
        axis_mass_kernel(*coefficients, np.ascontiguousarray(x), model._edge_nodes, w_n, v_n, out)
        return out.ravel()


class LumpedMass(_ConstantMass):
    """Diagonal lumped mass with isotropic nodal rotary inertia
    (:func:`structure.mechanics.beams.lumped_mass`)."""

    name = "lumped"

    def __init__(self, model: StructuralModel) -> None:
        super().__init__(model)
        # The CSR structure of the diagonal, built (and checked by SciPy) once; each matrix
        # shares it.  With 32-bit indices: int64 ones are scanned and downcast by SciPy.
        n_dof = model.frame.n_dof
        index = np.arange(n_dof + 1, dtype=np.int32)
        self._structure = sp.csr_matrix((np.zeros(n_dof), index[:-1], index), shape=(n_dof, n_dof))
        self._structure.indices.flags.writeable = False
        self._structure.indptr.flags.writeable = False

    def _nodal_sums(self, p: SectionProperties) -> FloatArray:
        """Per node (n, 6) the summed element-end masses ``m/2`` (kg) on the translations and
        rotary inertias ``m J/(2A)`` (kg m²) on the rotations, by ``np.bincount``."""
        frame = self._model.frame
        n = frame.n_nodes
        nodal = np.empty((n, 6))
        m, j = lumped_mass(p)
        ends = frame.element_nodes.T.ravel()
        nodal[:, :3] = np.bincount(ends, weights=np.tile(m, 2), minlength=n)[:, None]
        nodal[:, 3:] = np.bincount(ends, weights=np.tile(j, 2), minlength=n)[:, None]
        return nodal

    def matrix(self, p: SectionProperties, x: FloatArray) -> sp.csr_matrix:
        """The diagonal mass matrix: a new CSR object for every call, on the shared structure
        (:meth:`_on_structure`)."""
        return self._on_structure(self._nodal_sums(p).ravel())

    def _on_structure(self, diagonal: FloatArray) -> sp.csr_matrix:
        """A new ``csr_matrix`` with the entries ``diagonal`` (n_dof,) on the shared diagonal
        structure: a shallow copy of it with its own data array, without SciPy's constructor,
        whose argument checks and index-dtype scans would be most of the time of a mass
        rebuilt at every step while the rest lengths change (see docs/performance.md).  A new
        object, not the old one refreshed in place: the callers cache on the matrix's
        identity (the integrator keeps its nodal masses for the matrix it was given), and a
        matrix handed out earlier keeps its values.  The structure arrays are shared,
        read-only."""
        matrix = copy.copy(self._structure)
        matrix.data = diagonal
        return matrix


class CompiledLumpedMass(LumpedMass):
    """:class:`LumpedMass` with its nodal sums in one compiled loop
    (:func:`structure.mechanics.mass_kernel.lumped_nodal_sums`, the same sums)."""

    def _nodal_sums(self, p: SectionProperties) -> FloatArray:
        """Per node (n, 6) the summed element-end masses and rotary inertias, compiled."""
        frame = self._model.frame
        nodal = np.empty((frame.n_nodes, 6))
        lumped_nodal_sums(p.mass, p.J, p.A, frame.element_nodes, nodal)
        return nodal


class InitialAxesConsistentMass(_ConstantMass):
    """Consistent mass in the initial element axes, constant (not objective)."""

    name = "consistent"

    def matrix(self, p: SectionProperties, x: FloatArray) -> sp.csr_matrix:
        """The consistent element masses turned to global axes by the initial triads, summed
        over parallel elements and assembled."""
        frame = self._model.frame
        R0T = np.swapaxes(frame.element_frame0, 1, 2)
        T = np.zeros((frame.n_elements, 12, 12))
        for k in range(4):
            T[:, 3 * k:3 * k + 3, 3 * k:3 * k + 3] = R0T
        Me = np.einsum("eji,ejk,ekl->eil", T, consistent_mass(p), T, optimize=True)
        return self._model.pattern.assemble_matrix(self._model._sum_over_edges(Me))


def _same_mass_inputs(p: SectionProperties, q: SectionProperties) -> bool:
    """Whether ``p`` and ``q`` have equal masses, rest lengths, ``J`` and ``A``: the inputs of
    :func:`axis_mass_coefficients`."""
    return all(np.array_equal(getattr(p, name), getattr(q, name)) for name in ("mass", "L0", "J", "A"))


#: Mass models by name, in their vectorised implementations (kernel ``"numpy"``).
MASS_MODELS: dict[str, type[MassModel]] = {
    cls.name: cls for cls in (CorotationalMass, LumpedMass, InitialAxesConsistentMass)}
#: The same models, by the same names, with their compiled loops (kernel ``"compiled"``).
COMPILED_MASS_MODELS: dict[str, type[MassModel]] = {
    cls.name: cls for cls in (CompiledCorotationalMass, CompiledLumpedMass, InitialAxesConsistentMass)}
#: The default: objective, first frequencies within 3 % of a converged frame, momentum kept
#: to round-off (docs/modelling.md, "Mass").
DEFAULT_MASS_MODEL = "corotational"
#: The objective mass model whose frequencies match a converged frame (docs/modelling.md).
ACCURATE_MASS_MODEL = "corotational"
