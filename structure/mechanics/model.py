"""The structural model: a frame, its time-dependent sections, mass, damping,
supports and loads, evaluated as residual and tangent for the solvers.

Equation of motion (docs/modelling.md#equations-of-motion-and-solvers, thesis Eq. 3-4 in
nonlinear form)::

    M(q) a + g(q, v) + alpha M(q) v + f_int(x, R; L0) + beta Bᵀ K_l (B v - ṡ e_1) = f_ext(t, x, v)

with ``g`` the velocity-dependent inertia of a configuration-dependent mass
(:mod:`structure.mechanics.mass`; zero for the constant mass models), ``x`` node positions
and ``R`` nodal rotations in the structure frame.  The stiffness damping acts on the elastic
deformation rate: the chord rate ``l̇`` less the edge's rest-length rate ``ṡ`` (the
stiffness-weighted mean ``Σ k_i L̇0_i / Σ k_i``, ``k_i = E_i A_i / L0_i``, of its elements), so
that it does not resist the shape change the gas drives (docs/modelling.md#energy-balance).
"""

from __future__ import annotations

import copy
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from numpy.typing import ArrayLike, NDArray

from ..errors import InvalidInput
from ..geometry.frame import Frame
from .assembly import SparsePattern
from .beams import SectionProperties, stiffness_of_rigidities
from .corotational import ElementKinematics, element_tangent
from .corotational_kernel import edge_forces
from .corotational_tangent_kernel import edge_tangents
from .formulations import DEFAULT_FORMULATION, FORMULATIONS, GEOMETRIC_TANGENTS, Formulation
from .kernels import DEFAULT_KERNEL, KERNELS, Kernel
from .mass import DEFAULT_MASS_MODEL, MASS_MODELS
from .mass_kernel import half_masses_at_end_nodes
from .rest_length_rate import EdgeRestRates

FloatArray = NDArray[np.float64]
#: A load is ``load(t, x, v) -> (n, 6)`` nodal forces (N) and moments (N m), global axes.
Load = Callable[[float, FloatArray, FloatArray], FloatArray]
#: ``(k_00 per element, K_l per edge, Σ EA per edge)`` (:meth:`StructuralModel._edge_stiffness`).
EdgeStiffness = tuple[FloatArray, FloatArray, FloatArray]


@dataclass
class State:
    """Configuration and velocity of all nodes.

    ``x`` (n, 3) positions (m); ``rot`` nodal rotations in the representation owned
    by the model's formulation (:mod:`structure.mechanics.formulations`: (n, 3, 3) matrices for
    ``Corotational``, (n, 3) additive rotation vectors (rad) for ``Linear``); ``v``
    (n, 6) translational (m/s) and angular (rad/s) velocities.
    """

    x: FloatArray
    rot: FloatArray
    v: FloatArray

    def copy(self) -> State:
        """A copy with its own arrays."""
        return State(self.x.copy(), self.rot.copy(), self.v.copy())


@dataclass
class Evaluation:
    """Internal force (elastic + stiffness damping), optional tangents, energies.

    ``strain_energy`` (J) of the edge ``deformation`` (E, 7; chord length first); ``damping_power``
    ``beta ėᵀ K_l ė`` (W) of the stiffness damping on the elastic rate ``ė = B v - ṡ e_1``; with
    damping, per edge ``elastic_rate`` ``ė`` (E, 7), the local ``damping_force`` (E, 7) and ``rest_rate``
    ``ṡ`` (E,; ``None``: none changes), for the energy account (docs/modelling.md#energy-balance).
    """

    f_int: FloatArray
    K: sp.csr_matrix | None
    C_beta: sp.csr_matrix | None
    strain_energy: float
    damping_power: float
    elastic_rate: FloatArray | None = None
    damping_force: FloatArray | None = None
    rest_rate: FloatArray | None = None
    deformation: FloatArray | None = None


class StructuralModel:
    """Frame + sections(t) + mass + damping + supports + loads.

    Parameters
    ----------
    frame : Frame
    sections : callable ``t -> SectionProperties`` (per element, SI)
    formulation : a strategy of :mod:`structure.mechanics.formulations` or its name in
        :data:`~structure.mechanics.formulations.FORMULATIONS`: ``"corotational"`` (objective,
        large rotations) or ``"linear"`` (small displacements about the initial geometry).
    mass : a name of :data:`structure.mechanics.mass.MASS_MODELS`: ``"corotational"`` (default;
        objective blended consistent mass in the current element axes), ``"lumped"``
        (diagonal, isotropic nodal inertia) or ``"consistent"`` (thesis Eq. 3-23 in
        the initial element axes).
    damping_alpha : mass-proportional Rayleigh coefficient (1/s).
    damping_beta : stiffness-proportional coefficient (s), applied to the elastic
        deformation rate ``B v - ṡ e_1`` so rigid motions and the rest-length change are
        undamped.
    held_nodes : node ids whose 6 DOF are fixed.
    loads : sequence of :data:`Load` callables.
    kernel : a :class:`~structure.mechanics.kernels.Kernel` or its name in
        :data:`~structure.mechanics.kernels.KERNELS`: ``"compiled"`` (default; the Numba
        per-edge loops: the corotational force and tangent of
        :mod:`structure.mechanics.corotational_kernel` and
        :mod:`structure.mechanics.corotational_tangent_kernel`, the summed deformational
        stiffness, the corotational mass and its products, the rotation update) or
        ``"numpy"`` (the vectorised path of :mod:`structure.mechanics.corotational`,
        :mod:`structure.mechanics.beams` and :mod:`structure.mechanics.axis_mass`, kept as
        the reference the compiled one is tested against).
    """

    def __init__(self, frame: Frame, sections: Callable[[float], SectionProperties],
                 formulation: str | Formulation = DEFAULT_FORMULATION, mass: str = DEFAULT_MASS_MODEL,
                 damping_alpha: float = 0.0, damping_beta: float = 0.05, held_nodes: Sequence[int] = (),
                 loads: Sequence[Load] = (), kernel: str | Kernel = DEFAULT_KERNEL) -> None:
        if isinstance(formulation, str):
            if formulation not in FORMULATIONS:
                raise InvalidInput(f"formulation {formulation!r} is not one of "
                                   f"{', '.join(FORMULATIONS)}")
            formulation = FORMULATIONS[formulation]
        if mass not in MASS_MODELS:
            raise InvalidInput(f"mass {mass!r} is not one of {', '.join(map(repr, MASS_MODELS))}")
        if damping_alpha < 0 or damping_beta < 0:
            raise InvalidInput("damping coefficients must be non-negative")
        if isinstance(kernel, str):
            if kernel not in KERNELS:
                raise InvalidInput(f"kernel {kernel!r} is not one of {', '.join(KERNELS)}")
            kernel = KERNELS[kernel]
        self.frame = frame
        self.sections = sections
        self.formulation = formulation
        self.mass_model = mass
        self.alpha = float(damping_alpha)
        self.beta = float(damping_beta)
        self.loads = list(loads)
        # Parallel elements on one node pair with one initial triad (the shared edges of
        # neighbouring cells) have identical kinematics; only their sections differ.  The
        # kinematics run once per such edge, with the summed deformational stiffness.
        ne = frame.n_elements
        key = np.concatenate([frame.element_nodes,
                              np.round(frame.element_frame0.reshape(ne, 9), 12)], axis=1)
        _, first, edge_of = np.unique(key, axis=0, return_index=True, return_inverse=True)
        edge_of = edge_of.ravel()
        self._edge_of = edge_of
        self._edge_sum = sp.csr_matrix((np.ones(ne), (edge_of, np.arange(ne))),
                                       shape=(len(first), ne))
        self._edge_nodes = frame.element_nodes[first]
        self._edge_frame0 = frame.element_frame0[first]
        self._edge_dofs = frame.element_dofs[first]
        self.pattern = SparsePattern(self._edge_dofs, frame.n_dof)
        self._element_nodes = np.ascontiguousarray(frame.element_nodes, dtype=np.int64)
        self.kernel = kernel
        # The compiled per-edge loop evaluates the forces where the kernel has one for the
        # formulation; it takes the summed rigidities, the vectorised path the 7×7 matrices.
        self._forces_compiled = kernel.has_edge_loop(formulation)
        self._mass = kernel.mass_models[mass](self)
        self._mass_cache: tuple[SectionProperties, FloatArray, sp.csr_matrix] | None = None
        self._stiffness_cache: tuple[SectionProperties, EdgeStiffness] | None = None
        self._rest_rates = EdgeRestRates()
        held = np.asarray(held_nodes, dtype=np.int64)
        fixed = np.zeros(frame.n_dof, dtype=bool)
        if held.size:
            fixed[(6 * held[:, None] + np.arange(6)).ravel()] = True
        self.free = np.flatnonzero(~fixed)
        self.held_nodes = held
        self._kinematics = formulation.element_kinematics(
            frame, self._edge_nodes, self._edge_frame0, self._edge_dofs, frame.reference_lengths[first])

    # -- states -------------------------------------------------------------------
    def initial_state(self, x: ArrayLike | None = None) -> State:
        """State at rest in configuration ``x`` (default: the frame's nodes)."""
        n = self.frame.n_nodes
        x0 = self.frame.node_xyz.copy() if x is None else np.array(x, dtype=float)
        return State(x0, self.formulation.identity_rotations(n), np.zeros((n, 6)))

    def displaced(self, state: State, dq: FloatArray) -> State:
        """Configuration updated by a DOF increment ``dq`` (n*6): translations added,
        rotations composed by the formulation (``exp(dw) R`` or ``ψ + dw``)."""
        d = dq.reshape(-1, 6)
        return State(state.x + d[:, :3], self.kernel.turned(self.formulation, state.rot, d[:, 3:]),
                     state.v)

    # -- inertia ------------------------------------------------------------------
    def mass_matrix(self, t: float, state: State | None = None) -> sp.csr_matrix:
        """Global mass matrix (kg, kg m, kg m2) at time ``t`` in configuration ``state``
        (default: the frame's initial geometry; the constant mass models ignore it).

        Cached for the sections object (and configuration) it was built from: a
        sections provider that returns the same object for the same state (as
        :class:`CellArray` does) is not asked to rebuild it.
        """
        p = self.sections(t)
        x = self.frame.node_xyz if state is None or self._mass.constant else state.x
        if self._mass_cache is not None and self._mass_cache[0] is p and self._mass_cache[1] is x:
            return self._mass_cache[2]
        M = self._mass.matrix(p, x)
        self._mass_cache = (p, x, M)
        return M

    def inertial_force(self, t: float, state: State, acc: FloatArray) -> FloatArray:
        """``M(q) acc + g(q, v)`` (n*6): the inertia force for nodal accelerations ``acc``
        (n*6), with ``g`` the velocity terms of a configuration-dependent mass
        (:mod:`structure.mechanics.mass`; zero for the constant models).  Matrix-free."""
        if self._mass.constant:
            force: FloatArray = self.mass_matrix(t) @ np.ravel(acc)
            return force
        return self._mass.product(self.sections(t), state.x, acc, state.v)

    def kinetic_energy(self, t: float, state: State) -> float:
        """``½ vᵀ M(q) v`` (J)."""
        v = state.v.ravel()
        if self._mass.constant:
            return kinetic_energy(self.mass_matrix(t), v)
        return _half_dot(v, self._mass.product(self.sections(t), state.x, v))

    def momenta(self, t: float, state: State) -> tuple[FloatArray, FloatArray]:
        """Linear momentum ``Σ p_x`` (kg m/s) and angular momentum about the origin
        ``Σ (x × p_x + p_ω)`` (kg m²/s) of ``p = M(q) v``."""
        p = (self.mass_matrix(t, state) @ state.v.ravel()).reshape(-1, 2, 3)
        return p[:, 0].sum(0), (np.cross(state.x, p[:, 0]) + p[:, 1]).sum(0)

    def _sum_over_edges(self, per_element: FloatArray) -> FloatArray:
        """Sum per-element arrays (e, ...) over the elements sharing an edge, in element order
        (:meth:`~structure.mechanics.kernels.Kernel.sum_rows`)."""
        shape = per_element.shape
        rows = per_element.reshape(shape[0], -1)
        return self.kernel.sum_rows(rows, self._edge_of, self._edge_sum).reshape((-1, *shape[1:]))

    def nodal_masses(self, t: float) -> FloatArray:
        """Translational mass share of each node (kg): the x momentum of each node when the
        whole frame translates at 1 m/s along x.

        Half of each element's mass at each of its end nodes, ``Σ m_e/2``: the row sums of
        every model's translational blocks are ``m/2`` (lumped ``1/2``; consistent
        ``13/35 + 9/70`` transverse, ``1/3 + 1/6`` axial), and the corotational mass's
        translation–rotation coupling has no net part (:mod:`structure.mechanics.mass`, nodal
        first moment), so this holds in every configuration.  Computed without the mass
        matrix: the orbit coupling asks for it at every coupling time and sample.
        """
        frame = self.frame
        masses = np.zeros(frame.n_nodes)
        half_masses_at_end_nodes(self._element_nodes, np.asarray(self.sections(t).mass, dtype=float),
                                 masses)
        return masses

    # -- internal forces ---------------------------------------------------------------
    def kinematics(self, state: State) -> ElementKinematics:
        """Kinematics of every edge with rest length 0: ``d[:, 0]`` is the chord length."""
        return self._kinematics(state)

    def evaluate(self, t: float, state: State, tangent: bool = False,
                 geometric: str = "consistent", damping_weight: float | None = None,
                 rate_side: int = -1) -> Evaluation:
        """Internal force ``f_int + beta Bᵀ K_l B v`` (N, N m; n*6) and, if asked,
        the stiffness tangent and the stiffness-damping matrix ``beta Bᵀ K_l B``.

        ``geometric``: the geometric stiffness in the tangent, ``"consistent"`` (the
        exact derivative of ``f_int``) or ``"axial"`` (its axial-force term only, cheaper;
        for mass-dominated Newton matrices).

        ``damping_weight`` ``w`` (s⁻¹): the tangent comes as ``K + w C_β`` in ``K``, summed per
        edge and assembled once, and ``C_beta`` is ``None`` (the Newton matrix's stiffness
        and damping parts, ``w = γ'``: one (edges, 12, 12) array and one assembly fewer).

        ``rate_side``: the rest-length rates from the left (−1, a step ending at ``t``) or the
        right (+1, one starting there; :mod:`structure.mechanics.rest_length_rate`).

        Per edge, ``f_l = K d - (Σ EA) e_axial`` with ``K = Σ K_l`` over the edge's
        elements: the axial force ``Σ EA/L0 (l - L0)`` of parallel elements.

        The tangent includes the geometric stiffness of the damping forces
        ``f_d = beta K_l B v`` at fixed ``v``, ``∂Bᵀ/∂q : f_d``, always in the consistent
        form (docs/modelling.md, "The damping term of the tangent"); the rest of their
        derivative, ``Bᵀ beta K_l ∂(B v)/∂q``, is not symmetric and is left out.
        """
        if geometric not in GEOMETRIC_TANGENTS:
            raise InvalidInput(f"geometric {geometric!r} is not one of {', '.join(GEOMETRIC_TANGENTS)}")
        rest_rate = None if self.beta == 0.0 else self._rest_rates.at(
            self.sections, t, lambda q: self._edge_stiffness(q)[0], self._sum_over_edges, rate_side)
        p = self.sections(t)
        kl_e00, kl, ea = self._edge_stiffness(p)
        fused = damping_weight is not None and self.beta != 0.0
        internal_forces = self._evaluate_compiled if self._forces_compiled else self._evaluate_vectorised
        return internal_forces(p, state, tangent, geometric, kl_e00, kl, ea,
                               damping_weight if fused else None, rest_rate)

    def _evaluate_vectorised(self, p: SectionProperties, state: State, tangent: bool, geometric: str,
                             kl_e00: FloatArray, kl: FloatArray, ea: FloatArray,
                             damping_weight: float | None, rest_rate: FloatArray | None) -> Evaluation:
        """:meth:`evaluate` through the formulation's vectorised element kinematics;
        ``damping_weight``: ``None``, or the weight of the damping matrix summed into ``K``;
        ``rest_rate``: each edge's rest-length rate (m/s) or ``None`` (none changes)."""
        kin = self.kinematics(state)
        f_local = np.matmul(kl, kin.d[:, :, None])[:, :, 0]
        f_local[:, 0] -= ea
        total = f_local
        power = 0.0
        f_damp = rate = None
        if self.beta:
            rate = kin.apply_B(state.v.ravel()[self._edge_dofs])
            if rest_rate is not None:
                rate[:, 0] -= rest_rate
            f_damp = self.beta * np.matmul(kl, rate[:, :, None])[:, :, 0]
            total = f_local + f_damp
            power = float(np.einsum("ei,ei->", rate, f_damp))
        f = self.pattern.assemble_vector(kin.apply_BT(total))
        K = C = None
        if tangent:
            Km = element_tangent(kin, kl)
            if damping_weight is not None:
                Km *= 1.0 + damping_weight * self.beta
            elif self.beta:
                C = self.pattern.assemble_matrix(self.beta * Km)
            # with the damping forces' own, always consistent
            Kg = self.formulation.geometric_tangent(kin, f_local, geometric, f_damp)
            if Kg is not None:
                Km = Km + Kg
            K = self.pattern.assemble_matrix(Km)
        return Evaluation(f, K, C, self._strain_energy(p, kin.d, f_local, kl_e00), power,
                          rate, f_damp, rest_rate, kin.d)

    def _evaluate_compiled(self, p: SectionProperties, state: State, tangent: bool, geometric: str,
                           kl_e00: FloatArray, kl: FloatArray, ea: FloatArray,
                           damping_weight: float | None, rest_rate: FloatArray | None) -> Evaluation:
        """:meth:`evaluate` through the compiled per-edge loops
        (:mod:`structure.mechanics.corotational_kernel`,
        :mod:`structure.mechanics.corotational_tangent_kernel`); ``damping_weight``: ``None``,
        or the weight of the damping matrix summed into ``K``; ``rest_rate`` as
        :meth:`_evaluate_vectorised`."""
        n_edges = len(self._edge_nodes)
        force = np.empty((n_edges, 12))
        d = np.empty((n_edges, 7))
        f_local = np.empty((n_edges, 7))
        rates = np.zeros(n_edges) if rest_rate is None else rest_rate
        damped = (n_edges if self.beta else 0, 7)
        rate, f_damp = np.empty(damped), np.empty(damped)
        power = edge_forces(state.x, state.rot, state.v, self._edge_nodes, self._edge_frame0, kl, ea,
                            self.beta, rates, force, d, f_local, rate, f_damp)
        f = self.pattern.assemble_vector(force)
        K = C = None
        if tangent:
            stiffness = np.empty((n_edges, 12, 12))
            separate = self.beta != 0.0 and damping_weight is None
            damping = np.empty((n_edges if separate else 0, 12, 12))
            edge_tangents(state.x, state.rot, state.v, self._edge_nodes, self._edge_frame0, kl, ea,
                          self.beta, damping, stiffness, geometric == "consistent",
                          0.0 if damping_weight is None else damping_weight, rest_rate)
            C = self.pattern.assemble_matrix(damping) if separate else None
            del damping
            K = self.pattern.assemble_matrix(stiffness)
        return Evaluation(f, K, C, self._strain_energy(p, d, f_local, kl_e00), float(power),
                          *((rate, f_damp, rest_rate, d) if self.beta else (None, None, None, d)))

    def _edge_stiffness(self, p: SectionProperties) -> EdgeStiffness:
        """``(k_00 per element, K_l per edge, Σ EA per edge)``, cached per sections object:
        the deformational stiffness summed over parallel elements
        (:meth:`~structure.mechanics.kernels.Kernel.summed_stiffness`), as its four summed
        rigidities (E, 4) for the compiled force loop and as the (E, 7, 7) matrices for the
        vectorised one (:func:`structure.mechanics.beams.stiffness_of_rigidities`)."""
        if self._stiffness_cache is None or self._stiffness_cache[0] is not p:
            k00, k, ea = self.kernel.summed_stiffness(p, self._edge_of, self._edge_sum)
            stiffness = (k00, k if self._forces_compiled else stiffness_of_rigidities(k), ea)
            self._stiffness_cache = (p, stiffness)
        return self._stiffness_cache[1]

    def _strain_energy(self, p: SectionProperties, d: FloatArray, f_local: FloatArray,
                       kl_e00: FloatArray) -> float:
        """``½ Σ θ·m + ½ Σ_elements EA/L0 (l - L0)²`` (J) from the edge deformations ``d``."""
        return self.kernel.strain_energy(d, f_local, self._edge_of, p.L0, kl_e00)

    def external_force(self, t: float, state: State) -> FloatArray:
        """Sum of the load callables at ``t`` (n*6)."""
        f = np.zeros(self.frame.n_dof)
        for load in self.loads:
            f += np.asarray(load(t, state.x, state.v), dtype=float).ravel()
        return f

    def with_sections(self, sections: Callable[[float], SectionProperties]) -> StructuralModel:
        """A shallow copy of this model (sharing its arrays, caches and mass model) with
        another sections provider ``t -> SectionProperties``."""
        other = copy.copy(self)
        other.sections = sections
        return other


def kinetic_energy(M: sp.csr_matrix, v: FloatArray) -> float:
    """``½ vᵀ M v`` (J)."""
    v = v.ravel()
    return _half_dot(v, M @ v)


def _half_dot(v: FloatArray, w: FloatArray) -> float:
    """``½ v·w``, summed without BLAS (its threads wait on the solver's on a shared machine)."""
    return 0.5 * float(np.einsum("i,i->", v, w))
