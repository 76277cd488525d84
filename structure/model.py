"""The structural model: a frame, its time-dependent sections, mass, damping,
supports and loads, evaluated as residual and tangent for the solvers.

Equation of motion (docs/modelling.md#equations-of-motion-and-solvers, thesis Eq. 3-4 in nonlinear form)::

    M a + alpha M v + f_int(x, R; L0) + beta Bᵀ K_l B v = f_ext(t, x, v)

with ``x`` node positions and ``R`` nodal rotations in the structure frame.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Sequence

import numpy as np
import scipy.sparse as sp

from .assembly import SparsePattern
from .beams import SectionProperties, consistent_mass, deformational_stiffness, lumped_mass
from .corotational import (LinearKinematics, axial_geometric_tangent, corotational_kinematics,
                           element_tangent, geometric_tangent)
from .errors import InvalidInput
from .frame import Frame
from .rotations import exp_so3

FORMULATIONS = ("corotational", "linear")
MASS_MODELS = ("consistent", "lumped")

#: A load is ``load(t, x, v) -> (n, 6)`` nodal forces (N) and moments (N m), global axes.
Load = Callable[[float, np.ndarray, np.ndarray], np.ndarray]


@dataclass
class State:
    """Configuration and velocity of all nodes.

    ``x`` (n, 3) positions (m); ``rot`` nodal rotations, (n, 3, 3) matrices for the
    corotational model or (n, 3) additive rotation vectors (rad) for the linear
    one; ``v`` (n, 6) translational (m/s) and angular (rad/s) velocities.
    """

    x: np.ndarray
    rot: np.ndarray
    v: np.ndarray

    def copy(self) -> "State":
        return State(self.x.copy(), self.rot.copy(), self.v.copy())


@dataclass
class Evaluation:
    """Internal force (elastic + stiffness damping), optional tangents, energies.

    ``strain_energy`` (J); ``damping_power`` ``beta (Bv)ᵀ K_l (Bv)`` (W) dissipated by
    the stiffness-proportional damping.
    """

    f_int: np.ndarray
    K: sp.csr_matrix | None
    C_beta: sp.csr_matrix | None
    strain_energy: float
    damping_power: float


class StructuralModel:
    """Frame + sections(t) + mass + damping + supports + loads.

    Parameters
    ----------
    frame : Frame
    sections : callable ``t -> SectionProperties`` (per element, SI)
    formulation : ``"corotational"`` (objective, large rotations) or ``"linear"``
        (small displacements about the initial geometry).
    mass : ``"lumped"`` (diagonal, isotropic nodal inertia) or ``"consistent"``
        (thesis Eq. 3-23 in the initial element axes).
    damping_alpha : mass-proportional Rayleigh coefficient (1/s).
    damping_beta : stiffness-proportional coefficient (s), applied to the
        deformation rate ``B v`` so rigid motions are undamped.
    held_nodes : node ids whose 6 DOF are fixed.
    loads : sequence of :data:`Load` callables.
    """

    def __init__(self, frame: Frame, sections: Callable[[float], SectionProperties],
                 formulation="corotational", mass="lumped", damping_alpha=0.0,
                 damping_beta=0.05, held_nodes: Sequence[int] = (), loads: Sequence[Load] = ()):
        if formulation not in FORMULATIONS:
            raise InvalidInput(f"formulation {formulation!r} is not one of {', '.join(FORMULATIONS)}")
        if mass not in MASS_MODELS:
            raise InvalidInput(f"mass {mass!r} is not one of {', '.join(MASS_MODELS)}")
        if damping_alpha < 0 or damping_beta < 0:
            raise InvalidInput("damping coefficients must be non-negative")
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
        self._mass_cache = None
        held = np.asarray(held_nodes, dtype=np.int64)
        fixed = np.zeros(frame.n_dof, dtype=bool)
        if held.size:
            fixed[(6 * held[:, None] + np.arange(6)).ravel()] = True
        self.free = np.flatnonzero(~fixed)
        self.held_nodes = held
        if formulation == "linear":
            self._linear = LinearKinematics(self._edge_frame0, frame.reference_lengths[first])

    # -- states -------------------------------------------------------------------
    def initial_state(self, x=None) -> State:
        """State at rest in configuration ``x`` (default: the frame's nodes)."""
        n = self.frame.n_nodes
        x = self.frame.node_xyz.copy() if x is None else np.array(x, dtype=float)
        rot = np.zeros((n, 3)) if self.formulation == "linear" else np.tile(np.eye(3), (n, 1, 1))
        return State(x, rot, np.zeros((n, 6)))

    def displaced(self, state: State, dq: np.ndarray) -> State:
        """Configuration updated by a DOF increment ``dq`` (n*6): translations added,
        rotations composed with ``exp(dw)`` (corotational) or added (linear)."""
        d = dq.reshape(-1, 6)
        if self.formulation == "linear":
            rot = state.rot + d[:, 3:]
        else:
            rot = exp_so3(d[:, 3:]) @ state.rot
        return State(state.x + d[:, :3], rot, state.v)

    # -- matrices -----------------------------------------------------------------
    def mass_matrix(self, t: float) -> sp.csr_matrix:
        """Global mass matrix (kg, kg m2) at time ``t``.

        Cached for the sections object it was built from: a sections provider that
        returns the same object for the same state (as :class:`CellArray` does) is
        not asked to rebuild it.
        """
        p = self.sections(t)
        if self._mass_cache is not None and self._mass_cache[0] is p:
            return self._mass_cache[1]
        if self.mass_model == "lumped":
            m, j = lumped_mass(p)
            n = self.frame.n_nodes
            ends = self.frame.element_nodes.T.ravel()
            nodal = np.empty((n, 6))
            nodal[:, :3] = np.bincount(ends, weights=np.tile(m, 2), minlength=n)[:, None]
            nodal[:, 3:] = np.bincount(ends, weights=np.tile(j, 2), minlength=n)[:, None]
            M = sp.diags(nodal.ravel()).tocsr()
        else:
            T = self._element_rotation_blocks()
            Me = np.einsum("eji,ejk,ekl->eil", T, consistent_mass(p), T, optimize=True)
            M = self.pattern.assemble_matrix(self._sum_over_edges(Me))
        self._mass_cache = (p, M)
        return M

    def _sum_over_edges(self, per_element: np.ndarray) -> np.ndarray:
        """Sum per-element arrays (e, ...) over the elements sharing an edge."""
        shape = per_element.shape
        return (self._edge_sum @ per_element.reshape(shape[0], -1)).reshape((-1,) + shape[1:])

    def _element_rotation_blocks(self) -> np.ndarray:
        """``blockdiag(R0ᵀ)`` (e, 12, 12) taking global element DOF to initial local axes."""
        R0T = np.swapaxes(self.frame.element_frame0, 1, 2)
        T = np.zeros((self.frame.n_elements, 12, 12))
        for k in range(4):
            T[:, 3 * k:3 * k + 3, 3 * k:3 * k + 3] = R0T
        return T

    def nodal_masses(self, t: float) -> np.ndarray:
        """Translational mass share of each node (kg): the row sums of M's x rows."""
        M = self.mass_matrix(t)
        return np.asarray(M[0::6].sum(axis=1)).ravel()

    # -- internal forces ---------------------------------------------------------------
    def kinematics(self, state: State):
        """Kinematics of every edge with rest length 0: ``d[:, 0]`` is the chord length."""
        if self.formulation == "linear":
            u = np.concatenate([state.x - self.frame.node_xyz, state.rot], axis=1).ravel()
            return self._linear(u[self._edge_dofs], 0.0)
        return corotational_kinematics(state.x, state.rot, self._edge_nodes, self._edge_frame0, 0.0)

    def evaluate(self, t: float, state: State, tangent: bool = False,
                 geometric: str = "consistent") -> Evaluation:
        """Internal force ``f_int + beta Bᵀ K_l B v`` (N, N m; n*6) and, if asked,
        the stiffness tangent and the stiffness-damping matrix ``beta Bᵀ K_l B``.

        ``geometric``: the geometric stiffness in the tangent, ``"consistent"`` (the
        exact derivative of ``f_int``) or ``"axial"`` (its axial-force term only,
        about 4x cheaper; for mass-dominated Newton matrices).

        Per edge, ``f_l = K d - (Σ EA) e_axial`` with ``K = Σ K_l`` over the edge's
        elements: the axial force ``Σ EA/L0 (l - L0)`` of parallel elements.
        """
        p = self.sections(t)
        kin = self.kinematics(state)
        kl_e = deformational_stiffness(p)
        kl = self._sum_over_edges(kl_e)
        f_local = np.matmul(kl, kin.d[:, :, None])[:, :, 0]
        f_local[:, 0] -= self._edge_sum @ (p.E * p.A)
        total = f_local
        power = 0.0
        if self.beta:
            rate = kin.apply_B(state.v.ravel()[self._edge_dofs])
            f_damp = self.beta * np.matmul(kl, rate[:, :, None])[:, :, 0]
            total = f_local + f_damp
            power = float(np.einsum("ei,ei->", rate, f_damp))
        f = self.pattern.assemble_vector(kin.apply_BT(total))
        K = C = None
        if tangent:
            Km = element_tangent(kin, kl)
            C = self.pattern.assemble_matrix(self.beta * Km) if self.beta else None
            if self.formulation == "corotational":
                Km = Km + (geometric_tangent(kin, f_local) if geometric == "consistent"
                           else axial_geometric_tangent(kin, f_local[:, 0]))
            K = self.pattern.assemble_matrix(Km)
        stretch = kin.d[self._edge_of, 0] - p.L0
        energy = 0.5 * float(np.einsum("ei,ei->", kin.d[:, 1:], f_local[:, 1:])
                             + np.dot(kl_e[:, 0, 0] * stretch, stretch))
        return Evaluation(f, K, C, energy, power)

    def external_force(self, t: float, state: State) -> np.ndarray:
        """Sum of the load callables at ``t`` (n*6)."""
        f = np.zeros(self.frame.n_dof)
        for load in self.loads:
            f += np.asarray(load(t, state.x, state.v), dtype=float).ravel()
        return f

    def with_sections(self, sections) -> "StructuralModel":
        """A shallow copy of this model with another sections provider ``t -> SectionProperties``."""
        other = object.__new__(StructuralModel)
        other.__dict__.update(self.__dict__)
        other.sections = sections
        return other


def kinetic_energy(M: sp.csr_matrix, v: np.ndarray) -> float:
    """``½ vᵀ M v`` (J)."""
    v = v.ravel()
    return 0.5 * float(v @ (M @ v))
