"""Reference integrators: :func:`scipy.integrate.solve_ivp` on the first-order
equations of motion (docs/modelling.md#equations-of-motion-and-solvers), for comparison
and for reference solutions at tight tolerance.

The state vector of ``n`` nodes is ::

    y = [x (3n, m), psi (3n, rad), v (6n, m/s and rad/s), D (1, J)]

with nodal rotations ``R_i = exp(psi_i) R_i⁰`` relative to a base ``R⁰`` (the
rotations when the current ``solve_ivp`` call started; the base is moved
forward whenever some ``|psi_i|`` reaches :data:`REBASE_ANGLE`, so ``psi`` stays
far from the singularity of ``Ts⁻¹`` at 2π) and ``D`` the energy dissipated by
damping. Its time derivative is ::

    ẋ = v_t,   ψ̇ = Ts⁻¹(ψ) ω,   M v̇ = f_ext(t, x, v) - f_int(x, R, v) - α M v,
    Ḋ = β (B v)ᵀ K_l (B v) + α vᵀ M v

(``ω`` the spatial angular velocity, ``f_int`` includes the stiffness damping
``β Bᵀ K_l B v``; the linear formulation adds rotation vectors, ``ψ̇ = ω``).
Held DOF keep zero rates. With the configuration-dependent ``corotational``
mass (:mod:`structure.mechanics.mass`) ``M = M(q)`` and its velocity terms ``g(q, v)`` join
the right-hand side, ``M(q) v̇ = f_ext - f_int - α M v - g``; the constant models
(``lumped``, ``consistent``) have ``g = 0``.  Rigid-body rotation is integrated
exactly up to the integrator's tolerance.

Methods ``RK45`` and ``DOP853`` are explicit (their step is bounded by the
stability limit ``h ≲ 3/(β ω_max²)`` of the stiffness damping); ``BDF`` and
``Radau`` are implicit. They get a sparse analytic
Jacobian from the model's tangent (one tangent evaluation per Jacobian, with
the sparsity pattern of the frame's connectivity,
:func:`structure.solvers.ode_newton_matrix.jacobian_pattern`);
a finite-difference Jacobian with ``jac_sparsity`` would cost one force
evaluation per colour of the pattern (~25 × 12 for a lattice) and scipy's
difference steps overflow on the column of ``D``, on which nothing depends.
Their Newton matrices ``a I - J`` are factorised by
:class:`~structure.solvers.ode_newton_matrix.ReducedLU` (block elimination onto the
velocities), through subclasses of scipy's solvers
(:data:`~structure.solvers.ode_newton_matrix.REDUCED_SOLVERS`).
With a non-diagonal mass (``corotational``, ``consistent``) ``M⁻¹ K`` would be
dense: the Jacobian's velocity rows are given scaled by ``M`` instead, and
``ReducedLU`` factorises ``M (a I − J)`` there, still with the stiffness's sparsity.
The solve ``M v̇ = f`` of the right-hand side is chosen once: a division by the diagonal of
the lumped mass, conjugate gradients for the others, or a dense solve (``dense_mass``).

The integration runs segment by segment between the loading breakpoints (gas
schedule kinks), since ``solve_ivp`` has no notion of them; samples come from
its dense output.
"""

from __future__ import annotations

import time as _time
from collections.abc import Callable, Iterable
from typing import Any

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray
from scipy.integrate import solve_ivp

from ..errors import IntegrationFailed, InvalidInput
from ..mechanics.model import State, StructuralModel
from .factorization import jacobi_cg
from .integrator_output import Sample, SolverStats
from .ode_newton_matrix import REDUCED_SOLVERS, configuration_permutation, node_blocks

Vector = NDArray[np.float64]

METHODS = ("RK45", "DOP853", "BDF", "Radau")
#: Relative residual of the conjugate-gradient solve ``M v̇ = f`` of a non-diagonal mass
#: (cheaper than a sparse LU per right-hand side; docs/performance.md).
MASS_SOLVE_RTOL = 1e-13
IMPLICIT = ("BDF", "Radau")

#: Largest nodal rotation vector (rad) before the rotation base moves forward.
REBASE_ANGLE = 1.0


class _RotationLimit:
    """Event of ``solve_ivp``: ``REBASE_ANGLE - max_i |psi_i|`` (rad), terminal when it
    reaches 0 from above."""

    terminal = True
    direction = -1

    def __call__(self, t: float, y: Vector) -> float:
        n = (len(y) - 1) // 12
        psi = y[3 * n:6 * n].reshape(n, 3)
        return REBASE_ANGLE - float(np.sqrt(np.max(np.einsum("ni,ni->n", psi, psi))))


_rotation_limit = _RotationLimit()

#: ``v̇`` on the free DOF of ``M v̇ = f``: ``(M, f[free], free) -> v̇[free]``.
MassSolve = Callable[[sp.csr_matrix, Vector, NDArray[np.int64]], NDArray[np.floating[Any]]]


def _dense_mass_solve(M: sp.csr_matrix, f: Vector, free: NDArray[np.int64]) -> NDArray[np.floating[Any]]:
    """A dense ``M`` and ``np.linalg.solve`` (the thesis's MATLAB ``ode45`` set-up)."""
    dense: Vector = M.toarray()[np.ix_(free, free)]
    return np.linalg.solve(dense, f)


def _diagonal_mass_solve(M: sp.csr_matrix, f: Vector, free: NDArray[np.int64]) -> NDArray[np.floating[Any]]:
    """A diagonal (lumped) ``M``: a division."""
    diagonal: Vector = M.diagonal()[free]
    return f / diagonal


def _iterative_mass_solve(M: sp.csr_matrix, f: Vector, free: NDArray[np.int64]) -> NDArray[np.floating[Any]]:
    """M is well conditioned: CG with its diagonal as preconditioner, to round-off
    (:data:`MASS_SOLVE_RTOL`); a sparse LU where CG does not converge."""
    block = M[free][:, free].tocsr()
    return jacobi_cg(block, f, MASS_SOLVE_RTOL)


class ReferenceIntegrator:
    """``solve_ivp`` integration of a :class:`StructuralModel` from ``(t0, state)``.

    Same interface as :class:`structure.solvers.generalized_alpha.GeneralizedAlpha`:
    :meth:`advance`, :meth:`restart`, ``t`` (s), ``state``, ``stats``,
    ``kinetic_energy``, ``strain_energy``, ``dissipated`` (J).

    Parameters
    ----------
    model : StructuralModel
    method : one of :data:`METHODS`.
    rtol, atol : ``solve_ivp`` tolerances; ``atol`` is in the SI units of each
        state component (m, rad, m/s, rad/s, J).
    t0 : start time (s); ``state`` start state (default the model's initial state).
    breakpoints : times of kinks in the loading (s): no step crosses them.
    dense_mass : solve ``M v̇ = f`` with a dense ``M`` and ``np.linalg.solve`` in
        every right-hand-side call (the thesis's MATLAB ``ode45`` set-up, kept as
        the cost baseline) instead of the diagonal or sparse solve.
    """

    def __init__(self, model: StructuralModel, method: str = "DOP853", rtol: float = 1e-6,
                 atol: float = 1e-9, t0: float = 0.0, state: State | None = None,
                 breakpoints: Iterable[float] = (), dense_mass: bool = False) -> None:
        if method not in METHODS:
            raise InvalidInput(f"method {method!r} is not one of {', '.join(METHODS)}")
        if not rtol > 0 or not atol > 0:
            raise InvalidInput(f"rtol = {rtol}, atol = {atol}: both must be positive")
        self.model = model
        self.method = method
        self.rtol, self.atol = float(rtol), float(atol)
        self.dense_mass = bool(dense_mass)
        self.t = float(t0)
        #: Furthest time (s) the right-hand side has been evaluated at: the progress of a
        #: ``solve_ivp`` call still in flight (ahead of the last accepted step by at most one
        #: step), read when a wall-time budget stops it.
        self.t_reached = self.t
        self.state = state.copy() if state is not None else model.initial_state()
        self.breakpoints = np.unique(np.asarray(breakpoints, dtype=float))
        self.stats = SolverStats()
        self.dissipated = 0.0
        self._n = model.frame.n_nodes
        self._fixed = np.ones(model.frame.n_dof, dtype=bool)
        self._fixed[model.free] = False
        # the mass is diagonal (lumped) or not, and how M v̇ = f is solved: chosen once
        self._diagonal_mass = model.mass_model == "lumped"
        self._solve_mass: MassSolve = (_dense_mass_solve if self.dense_mass else
                                       _diagonal_mass_solve if self._diagonal_mass else
                                       _iterative_mass_solve)
        self._options: dict[str, Any] = {}
        self._solver: str | type[Any] = method
        self._jacobian_mass: sp.csr_matrix | None = None
        if method in IMPLICIT:
            self._options["jac"] = self._jacobian
            if not self._diagonal_mass:
                self._options["jacobian_mass"] = lambda: self._jacobian_mass
            self._solver = REDUCED_SOLVERS[method]
            self._to_y = configuration_permutation(self._n)
        self._base = self.state.rot
        self.restart()

    def restart(self) -> None:
        """Take the current ``state`` as the start of the next :meth:`advance` (after a
        velocity jump): held DOF at rest, energies of the state."""
        self.state.v.ravel()[self._fixed] = 0.0
        self.kinetic_energy = self.model.kinetic_energy(self.t, self.state)
        self.strain_energy = self.model.evaluate(self.t, self.state).strain_energy

    # -- the first-order system ----------------------------------------------------------
    def _unpack(self, y: Vector) -> tuple[State, Vector]:
        """(State, psi) of a state vector ``y``."""
        n = self._n
        x = y[:3 * n].reshape(n, 3)
        psi = y[3 * n:6 * n].reshape(n, 3)
        v = y[6 * n:12 * n].reshape(n, 6)
        return State(x, self.model.formulation.compose(self._base, psi), v), psi

    def _pack(self) -> Vector:
        """The state vector ``y`` of the current state (``psi = 0``: the base is ``R(t)``)."""
        n = self._n
        return np.concatenate([self.state.x.ravel(), np.zeros(3 * n), self.state.v.ravel(),
                               [self.dissipated]])

    def _accelerations(self, M: sp.csr_matrix, f: Vector) -> Vector:
        """``v̇`` (n*6) from ``M v̇ = f`` on the free DOF (zero on the held)."""
        free = self.model.free
        acc = np.zeros_like(f)
        acc[free] = self._solve_mass(M, f[free], free)
        return acc

    def _rhs(self, t: float, y: Vector) -> Vector:
        """``ẏ`` of the first-order system (module docstring)."""
        self.stats.force_evaluations += 1
        self.t_reached = max(self.t_reached, float(t))
        model, n = self.model, self._n
        state, psi = self._unpack(y)
        M = model.mass_matrix(t, state)
        ev = model.evaluate(t, state)
        v = state.v.ravel()
        # α M v + g(q, v): the mass-proportional damping and the velocity terms of the inertia
        f = model.external_force(t, state) - ev.f_int - model.inertial_force(t, state, model.alpha * v)
        psi_rate = model.formulation.rotation_vector_rate(psi, state.v[:, 3:])
        dy = np.empty_like(y)
        dy[:3 * n] = state.v[:, :3].ravel()
        dy[3 * n:6 * n] = psi_rate.ravel()
        dy[6 * n:12 * n] = self._accelerations(M, f)
        dy[-1] = ev.damping_power + model.alpha * float(v @ (M @ v))
        return dy

    def _jacobian(self, t: float, y: Vector) -> sp.csc_matrix:
        """Sparse ``∂ẏ/∂y`` (pattern of :func:`~structure.solvers.ode_newton_matrix.jacobian_pattern`);
        for a non-diagonal mass with its velocity rows scaled by ``M``
        (:class:`~structure.solvers.ode_newton_matrix.ReducedLU`).

        With ``q = (x, w)`` the nodal DOF (spatial spins ``δw = Ts(ψ) δψ``)::

            ∂v̇/∂(x, ψ) = -M⁻¹ K Q,   ∂v̇/∂v = -M⁻¹ (C_β + α M),
            ∂ψ̇/∂ω = Ts⁻¹(ψ),        ∂ψ̇/∂ψ ≈ ½ [ω]×  (exact at ψ = 0)

        with ``Q = blockdiag(I, Ts(ψ_i))``, ``K`` and ``C_β`` the model's tangents
        (their approximations, as in generalised-α's Newton matrix; a configuration-dependent
        mass's own derivatives and velocity terms are left out of it: they change Newton's
        convergence, not the solution).
        """
        model, n = self.model, self._n
        self.stats.force_evaluations += 1
        state, psi = self._unpack(y)
        M = model.mass_matrix(t, state)
        ev = model.evaluate(t, state, tangent=True)
        held = np.ones(6 * n)
        held[model.free] = 0.0
        if self._diagonal_mass:
            scale = np.zeros(6 * n)
            scale[model.free] = 1.0 / M.diagonal()[model.free]
        else:       # rows scaled by M instead of M⁻¹ (ReducedLU): M on the free DOF, I on the held
            scale = 1.0 - held
            free = sp.diags(scale)
            self._jacobian_mass = (free @ M @ free + sp.diags(held)).tocsr()
        inv_m = sp.diags(scale)
        eye = np.broadcast_to(np.eye(3), (n, 3, 3))
        ts_inv, ts, psi_jac = model.formulation.rotation_vector_rate_jacobian(psi, state.v[:, 3:])
        Q = node_blocks(eye, ts) @ self._to_y
        damping = model.alpha * M if ev.C_beta is None else ev.C_beta + model.alpha * M
        top = self._to_y.T
        rows: sp.csc_matrix = sp.bmat([
            [top @ node_blocks(0 * eye, psi_jac) @ self._to_y, top @ node_blocks(eye, ts_inv), None],
            [-(inv_m @ ev.K @ Q), -(inv_m @ damping), None],
            [None, None, sp.csr_matrix((1, 1))]], format="csc")
        return rows

    def _take(self, t: float, y: Vector) -> None:
        """Make ``(t, y)`` the current time and state; the rotation base moves to ``R(t)``."""
        state, _ = self._unpack(y)
        self.t = float(t)
        self.state = state.copy()
        self._base = self.state.rot
        self.dissipated = float(y[-1])

    def _sample(self, ts: float, y: Vector) -> Sample:
        """The :class:`Sample` of the state vector ``y`` at ``ts`` (s)."""
        state, _ = self._unpack(y)
        strain = self.model.evaluate(ts, state).strain_energy
        return Sample(float(ts), state.x.copy(), state.v[:, :3].copy(),
                      self.model.kinetic_energy(ts, state), strain, float(y[-1]), 0)

    def _segment(self, t_end: float, sample_times: Vector) -> list[Sample]:
        """Integrate to ``t_end`` with no breakpoint inside; samples at ``sample_times``."""
        samples: list[Sample] = []
        eps = 1e-12 * max(1.0, abs(t_end))
        while self.t < t_end - eps:
            due = sample_times[(sample_times > self.t + eps) & (sample_times <= t_end + eps)]
            sol = solve_ivp(self._rhs, (self.t, t_end), self._pack(), method=self._solver,
                            rtol=self.rtol, atol=self.atol, dense_output=due.size > 0,
                            events=_rotation_limit, **self._options)
            if sol.status < 0:
                raise IntegrationFailed(self.t, f"{self.method}: {sol.message}")
            t_stop = sol.t[-1]
            samples += [self._sample(ts, sol.sol(ts)) for ts in due[due <= t_stop + eps]]
            self.stats.steps += len(sol.t) - 1
            self.stats.factorizations += sol.nlu
            self._take(t_stop, sol.y[:, -1])
        return samples

    # -- public ---------------------------------------------------------------------------
    def advance(self, t_end: float, sample_times: Iterable[float] = ()) -> list[Sample]:
        """Integrate to ``t_end`` (s); returns :class:`Sample` s at the requested times in
        (t, t_end], segment by segment between the breakpoints."""
        start = _time.perf_counter()
        times = np.asarray(sample_times, dtype=float)
        inner = self.breakpoints[(self.breakpoints > self.t + 1e-12) & (self.breakpoints < t_end)]
        samples: list[Sample] = []
        for stop in [*inner, t_end]:
            samples += self._segment(stop, times)
        self.restart()
        self.stats.wall_time += _time.perf_counter() - start
        return samples
