"""The coupling loop between the structure and the orbit layer (docs/orbit_coupling.md).

Frames (docs/modelling.md#units-and-frames): REBOUND carries the centre of mass (COM) in the orbit frame
(inertial, primary-centred); the structure is integrated in the structure frame
(axes parallel to the orbit frame, origin at the COM).

**Staggered stepping.**  The run is cut into coupling intervals
``[t_k, t_k+1]`` of ``solver.coupling_step`` (default: the output interval, else
``solver.max_step``).  At ``t_k`` (:meth:`OrbitCoupling.begin_segment`) the
layer takes the COM state ``(R_k, V_k)`` from REBOUND, the Sun position and the
air density, and evaluates the net non-gravitational force ``F_k`` (SRP + drag)
on the structure's current shape.  The structure then advances over the
interval with loads evaluated from that environment, and REBOUND advances the
COM over the same interval with ``F_k/M`` held constant (plus the
extended-body correction, below).  So a shadow boundary never falls inside an
orbit step with a varying force: REBOUND integrates a smooth field over each
interval, and the penumbra is resolved by the coupling step (explicit,
first-order in it: the error halves with the step; tests/test_coupling.py).

**Relative loads** on node ``i`` (mass share ``m_i``, ``M = Σ m_i``, position
``x_i`` in the structure frame), in N:

    f_i = m_i·(g(R + x_i) − ḡ)             gravity gradient, ḡ = Σ m_j g(R + x_j)/M
        + Σ_faces ∋ i F_face/4 − (m_i/M)·Σ_faces F_face        SRP and drag

(:func:`orbit.gravity.relative_gravity_loads`, cancellation-free).  They sum to
zero, so the COM stays at the structure frame's origin.  Face forces use the
faces' current centres, normals and areas from the node positions (follower
loads, re-evaluated in every Newton iteration).  Within an interval the loads
see the COM at ``R(t) = R_k + V_k τ + A_k τ²/2`` (τ = t − t_k, ``A_k`` the COM
acceleration at ``t_k``): the gravity-gradient direction follows the orbit
instead of lagging by up to one coupling step (the Taylor error, ≈ |d³R/dt³|τ³/6,
is 2 m in position, 3e-7 rad in direction, for τ = 10 s in LEO).

**COM acceleration** (REBOUND): the primary's point gravity g(R) (+ J2),
``F_k/M``, and with ``effects.extended_body`` the correction ``ḡ(R) − g(R)``
evaluated by REBOUND at its own R with the node offsets ``x_i + v_i τ``
extrapolated from ``t_k`` (a beam turning with the orbit keeps its angle to the
radius to O((ωτ)²) instead of O(ωτ)).

**Reference orbit**: a second REBOUND propagation of the same initial state
with the same gravity model and no extra forces; ``com_deviation`` is the COM
minus that reference, in the reference's RSW axes.

**Events**: a node below the primary's surface at the end of an interval ends
the run (:class:`SurfaceCollision`) after the samples up to then are recorded.

Only what the scene lists is built: no Sun, shadow or SRP evaluation without
``effects.srp``, no atmosphere model (and no :mod:`pymsis`, not even
:mod:`orbit.atmosphere`) without ``effects.drag``, no load callable at all
without gravity gradient, SRP or drag.
"""

from __future__ import annotations

import time as _time

import numpy as np
import scipy.sparse as sp

from orbit.errors import InvalidInput, OrbitError
from orbit.frames import rsw_basis
from orbit.gravity import j2_acceleration, point_mass_acceleration, relative_gravity_loads
from orbit.propagator import ComPropagator
from orbit.srp import solar_pressure
from orbit.surface import drag_surface_forces, srp_surface_forces
from structure.faces import face_geometry
from structure.rotations import quaternion_to_matrix

from missions.run.attitude import best_fit_quaternion, rsw_angles
from missions.run.build import build_structure
from missions.run.orbit_scene import (atmosphere_model, default_coupling_step, initial_attitude,
                                      initial_com_state, primary_body, sun_model)
from missions.run.simulation import StructureSimulation
from missions.scenario.errors import ScenarioError


class SurfaceCollision(OrbitError):
    """A node of the structure reached the primary's surface; the run ends there."""


# --------------------------------------------------------------------------- environment

class OrbitCoupling:
    """The orbit layer as an :class:`missions.run.simulation.Environment` of the structure.

    Parameters
    ----------
    scene : missions.scenario.loading.Scene
    structure : missions.run.build.Structure
        The structure it acts on: :meth:`load` is the relative load to add to its
        model when :attr:`has_loads` (the simulation does so).
    r0, v0 : (3,) arrays
        Initial COM state (m, m/s), orbit frame.
    state0 : structure.model.State
        Initial structure state (structure frame).
    """

    def __init__(self, scene, structure, r0, v0, state0):
        effects = scene.effects
        self.body = primary_body(scene.orbit)
        self.j2 = effects["gravity"] == "j2"
        self.gradient = effects["gravity_gradient"]
        self.extended_body = effects["extended_body"]
        self.srp = effects["srp"]
        self.shadow = effects["shadow"]
        self.drag = effects["drag"]
        self.model = structure.model
        self.face_nodes = structure.lattice.face_nodes
        self.p_body = structure.lattice.frame.node_xyz.copy()
        self.coupling_step = default_coupling_step(scene)
        self.duration = scene.duration
        self.orbit = ComPropagator(self.body, r0, v0, j2=self.j2)
        self.reference = ComPropagator(self.body, r0, v0, j2=self.j2)
        self.sun = sun_model(scene) if self.srp is not None else None
        self.atmosphere = atmosphere_model(scene) if self.drag is not None else None
        n, f = len(self.p_body), len(self.face_nodes)
        #: (n, f) matrix giving each face's force to its 4 nodes in equal shares
        self._to_nodes = sp.csr_matrix((np.full(4 * f, 0.25), (self.face_nodes.ravel(),
                                        np.repeat(np.arange(f), 4))), shape=(n, f))
        self.evaluations = {"gravity_gradient": 0, "srp": 0, "drag": 0}
        self.time_s = {"propagation": 0.0, "loads": 0.0, "exchange": 0.0}
        self._masses_at = (None, None)
        #: sample times (s) whose RSW axes are undefined (r ∥ v, :func:`_rsw`): NaN RSW variables
        self.rsw_undefined = []
        #: whether the coupling puts relative loads on the nodes (gravity gradient, SRP, drag)
        self.has_loads = bool(self.gradient or self.srp is not None or self.drag is not None)
        self.begin_segment(0.0, state0)

    # -- the Environment protocol ------------------------------------------------------
    def stops(self, t0, t1):
        """Coupling times k·coupling_step in (t0, t1] (s), and t1."""
        h = self.coupling_step
        k = np.arange(np.floor(t0 / h) + 1, np.floor(t1 / h + 1e-9) + 1)
        return np.union1d(k * h, [t1])

    def begin_segment(self, t, state):
        """Take the COM state and environment at ``t``; fix the COM's force for the interval."""
        start = _time.perf_counter()
        self._advance(t)
        R, V = self.orbit.state()
        self.m = self._masses(t)
        self.M = float(self.m.sum())
        self.r_sun = None if self.sun is None else self.sun.position(t)
        self.rho = None if self.atmosphere is None else float(self.atmosphere.density_at(t, R))
        x, v = state.x.copy(), state.v[:, :3].copy()
        a_ng = np.zeros(3)
        if self.srp is not None or self.drag is not None:
            forces = self.surface_forces(R, V, x, v, self.rho)
            a_ng = sum(forces[k].sum(axis=0) for k in ("srp", "drag") if k in forces) / self.M
        if self.extended_body:
            gm, m, j2, radius = self.body.gm, self.m, self.body.j2 * self.j2, self.body.radius

            def com_acceleration(t_s, r, _v):
                x_t = x + v * (t_s - t)       # node offsets carried along (the beam turns)
                return relative_gravity_loads(gm, r, x_t, m, j2, radius)[1] + a_ng

            self.orbit.set_extra_acceleration(com_acceleration, velocity_dependent=False)
            dg = com_acceleration(t, R, V) - a_ng
        else:
            self.orbit.set_extra_acceleration(a_ng if np.any(a_ng) else None)
            dg = np.zeros(3)
        self._segment = (t, R, V, self.gravity(R) + dg + a_ng)
        self._clearance = (t, self._min_clearance(R, x))
        self.time_s["exchange"] += _time.perf_counter() - start

    def end_segment(self, t, state):
        """Advance the COM to ``t``; a node below the surface raises :class:`SurfaceCollision`."""
        self._advance(t)
        R, _ = self.orbit.state()
        (i, depth), (t0, (_, clear0)) = self._min_clearance(R, state.x), self._clearance
        if depth < 0.0:
            t_hit = t0 + (t - t0) * clear0 / (clear0 - depth) if clear0 > 0.0 else t0
            raise SurfaceCollision(
                f"node {i} reached the surface of {self.body.name} at t ≈ {t_hit:.1f} s "
                f"(detected at the coupling time {t:g} s, {-depth:.3g} m below the "
                f"{self.body.radius:g} m radius); the run stops there")

    def sample(self, t, x):
        """COM, deviation, attitude and environment totals at an output time ``t``.

        The totals are re-evaluated on the sampled shape at the COM state of
        ``t``; for drag every face moves with the COM velocity (node velocities
        relative to the COM, ≲ 1e-6 of the orbital speed, are in the loads but
        not in this recorded total).
        """
        start = _time.perf_counter()
        self._advance(t)
        if t > self.reference.t:
            self.reference.advance(t)
        R, V = self.orbit.state()
        r_ref, v_ref = self.reference.state()
        q = best_fit_quaternion(self.p_body, x, self._masses(t))
        out = {"com_position": R, "com_velocity": V,
               "com_deviation": _rsw(r_ref, v_ref) @ (R - r_ref),
               "attitude_quaternion": q,
               "attitude_rsw_angles": rsw_angles(quaternion_to_matrix(q), _rsw(R, V))}
        if np.isnan(out["com_deviation"]).any() or np.isnan(out["attitude_rsw_angles"]).any():
            self.rsw_undefined.append(t)
        if self.srp is not None or self.drag is not None:
            r_sun = None if self.sun is None else self.sun.position(t)
            rho = None if self.atmosphere is None else float(self.atmosphere.density_at(t, R))
            forces = self.surface_forces(R, V, x, np.zeros_like(x), rho, r_sun)
            if self.srp is not None:
                out["srp_force"] = forces["srp"].sum(axis=0)
                if self.shadow != "none":
                    out["face_illumination"] = forces["illumination"]
            if self.drag is not None:
                out["drag_force"] = forces["drag"].sum(axis=0)
                out["air_density"] = rho
        self.time_s["exchange"] += _time.perf_counter() - start
        return out

    def static_variables(self):
        """No extra static variables (the lattice's are written by the simulation)."""
        return {}

    # -- physics ----------------------------------------------------------------------
    def gravity(self, R):
        """The primary's gravity at the COM, point mass (+ J2), m/s²."""
        g = point_mass_acceleration(self.body.gm, R)
        if self.j2:
            g = g + j2_acceleration(self.body.gm, self.body.j2, self.body.radius, R)
        return g

    def com_at(self, t):
        """COM state the loads see at ``t`` within the current interval (Taylor, 2nd order)."""
        t0, R0, V0, A0 = self._segment
        tau = t - t0
        return R0 + V0 * tau + 0.5 * A0 * tau * tau, V0 + A0 * tau

    def surface_forces(self, R, V, x, v, rho, r_sun=None):
        """Per-face SRP and drag forces (N, orbit-frame axes) on the shape ``x`` at COM ``R``.

        Returns a dict with ``"srp"`` (f, 3) and ``"illumination"`` (f,) when
        SRP is on, ``"drag"`` (f, 3) when drag is on.  ``v`` are the node
        velocities relative to the COM (m/s); ``r_sun`` defaults to the Sun of
        the current interval.  Face centres inside the primary are unlit (the
        collision itself is reported at the end of the interval).
        """
        centre, normal, area = face_geometry(x, self.face_nodes)
        out = {}
        if self.srp is not None:
            self.evaluations["srp"] += 1
            r_sun = self.r_sun if r_sun is None else r_sun
            pressure = self.srp["pressure"] or solar_pressure(np.linalg.norm(r_sun - R))
            out["srp"], out["illumination"] = srp_surface_forces(
                R, centre, normal, area, r_sun, pressure, self.srp["specular"],
                self.srp["diffuse"], body_radius=self.body.radius, shadow=self.shadow)
        if self.drag is not None:
            self.evaluations["drag"] += 1
            out["drag"] = drag_surface_forces(R, V, centre, normal, area,
                                              v[self.face_nodes].mean(axis=1), rho,
                                              self.drag["cd"],
                                              rotation_rate=self.body.rotation_rate)
        return out

    def load(self, t, x, v):
        """Relative loads (n, 6) on the nodes, structure frame (see the module docstring)."""
        start = _time.perf_counter()
        R, V = self.com_at(t)
        f = np.zeros((len(x), 6))
        if self.gradient:
            self.evaluations["gravity_gradient"] += 1
            f[:, :3] = relative_gravity_loads(self.body.gm, R, x, self.m,
                                              self.body.j2 * self.j2, self.body.radius)[0]
        if self.srp is not None or self.drag is not None:
            forces = self.surface_forces(R, V, x, v[:, :3], self.rho)
            face_force = sum(forces[k] for k in ("srp", "drag") if k in forces)
            f[:, :3] += self._to_nodes @ face_force - np.outer(self.m / self.M,
                                                               face_force.sum(axis=0))
        self.time_s["loads"] += _time.perf_counter() - start
        return f

    # -- helpers ----------------------------------------------------------------------
    def _masses(self, t):
        """Node mass shares (kg) at ``t``; cached for the last time asked (sample, then begin)."""
        if self._masses_at[0] != t:
            self._masses_at = (t, self.model.nodal_masses(t))
        return self._masses_at[1]

    def _advance(self, t):
        if t > self.orbit.t:
            start = _time.perf_counter()
            self.orbit.advance(t)
            self.time_s["propagation"] += _time.perf_counter() - start

    def _min_clearance(self, R, x):
        """(node, height above the primary's surface in m) of the lowest node."""
        height = np.linalg.norm(R + x, axis=1) - self.body.radius
        i = int(np.argmin(height))
        return i, float(height[i])


def _rsw(r, v):
    """RSW rows of the state (r, v) (:func:`orbit.frames.rsw_basis`); NaN where undefined
    (r ∥ v: a radial fall), so the RSW variables of such samples are NaN."""
    try:
        return rsw_basis(r, v)
    except InvalidInput:
        return np.full((3, 3), np.nan)


# --------------------------------------------------------------------------- simulation

class OrbitSimulation(StructureSimulation):
    """A scene's structure coupled to its COM orbit (docs/orbit_coupling.md): the simulation of ``[orbit]`` scenes.

    The initial structure state is the lattice turned by the initial attitude
    (:func:`initial_attitude`), with the rigid velocity ``ω × x``.
    """

    def __init__(self, scene):
        structure = build_structure(scene)
        body = primary_body(scene.orbit)
        r0, v0 = initial_com_state(scene.orbit, body)
        Q0, omega = initial_attitude(scene.orbit, r0, v0)
        model = structure.model
        state = model.initial_state(structure.lattice.frame.node_xyz @ Q0.T)
        rotated = not np.allclose(Q0, np.eye(3))
        if rotated and model.formulation == "linear":
            raise ScenarioError(scene.path, "orbit.attitude", "a turned initial lattice needs "
                                "formulation = 'corotational'")
        if rotated:
            state.rot = np.tile(Q0, (len(state.x), 1, 1))
        state.v[:, :3] = np.cross(omega, state.x)
        state.v[:, 3:] = omega
        self.coupling = OrbitCoupling(scene, structure, r0, v0, state)
        if self.coupling.has_loads:
            model.loads.append(self.coupling.load)      # the relative loads act on the nodes
        super().__init__(scene, structure, environment=self.coupling, initial_state=state)

    def solver_settings(self) -> dict:
        return {**super().solver_settings(), "coupling_step_s": self.coupling.coupling_step,
                "orbit_integrator": self.coupling.orbit.integrator,
                "coupling": "staggered, constant non-gravitational COM force per interval"}

    def statistics(self) -> dict:
        c = self.coupling
        return {**super().statistics(),
                **{f"orbit_{k}_s": v for k, v in c.time_s.items()},
                **{f"{k}_evaluations": v for k, v in c.evaluations.items()}}


def orbit_simulation(scene) -> OrbitSimulation:
    """The simulation of a scene with ``[orbit]`` (called by :mod:`missions.api`)."""
    return OrbitSimulation(scene)
