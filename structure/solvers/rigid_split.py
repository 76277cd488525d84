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
from numpy.typing import NDArray

from ..mechanics.model import StructuralModel
from .newton_matrix import NewtonMatrix
from .rigid_modes import add_rigid_motion, centred_positions, resultants, rigid_modes, transposed_product

Vector = NDArray[np.float64]


class RigidSplitCorrection:
    """Newton corrections of ``model`` with the factorisation of ``matrix`` (module docstring).

    The nodal masses are taken anew with each new mass matrix, and the buffer of the
    modes ``Φ`` (free DOF × 6) is kept between corrections.
    """

    def __init__(self, model: StructuralModel, matrix: NewtonMatrix) -> None:
        self.model = model
        self.matrix = matrix
        self._mass: sp.csr_matrix | None = None        # the mass matrix of the nodal masses
        self._masses: Vector = np.zeros(0)
        self._phi: Vector | None = None

    def correction(self, t: float, x: Vector, M: sp.csr_matrix, r: Vector, mass_factor: float) -> Vector:
        """Newton correction ``δ`` (free DOF) for the residual ``r`` (free DOF) at node
        positions ``x`` (n, 3) and time ``t`` (s), mass matrix ``M``, ``mass_factor`` the
        Newton matrix's weight of ``M`` (s⁻²)."""
        if self.model.held_nodes.size:
            return self.matrix.solve(-r)
        if self._phi is None:
            self._phi = np.zeros((len(r), 6))
        if self._mass is not M:                   # a new mass matrix: its masses
            self._mass, self._masses = M, self.model.nodal_masses(t)
        m, phi = self._masses, self._phi
        x_then = self.matrix.x
        assert x_then is not None, "the Newton matrix is factorised before the first correction"
        x, Q = self.model.formulation.rigid_motion_frame(self.model.frame, x_then, x, m)
        # the products with Φ in closed form, one compiled pass each (rigid_modes.py), and
        # the sums without BLAS, whose threads wait on the solver's on a shared machine
        rel = centred_positions(x, m)
        rigid_modes(rel, phi)
        M_phi = M @ phi
        A_inv = np.linalg.inv(resultants(rel, M_phi))
        rigid = A_inv @ resultants(rel, r[:, None])[:, 0]
        # M Φ c as (M Φ) c, and Φᵀ M δ as (M Φ)ᵀ δ (M symmetric): no further product with M
        rest = (r - M_phi @ rigid).reshape(-1, 3) @ Q            # Qᵀ on every 3-vector
        deformation: Vector = (self.matrix.solve(-rest.ravel()).reshape(-1, 3) @ Q.T).ravel()
        add_rigid_motion(rel, A_inv @ transposed_product(M_phi, deformation), -1.0, deformation)
        add_rigid_motion(rel, rigid, -1.0 / mass_factor, deformation)
        return deformation
