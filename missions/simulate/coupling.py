"""The coupling loop between the structure and the orbit layer (docs/orbit_coupling.md).

Frames (docs/modelling.md#units-and-frames): REBOUND carries the centre of mass (COM) in the orbit frame
(inertial, primary-centred); the structure is integrated in the structure frame
(axes parallel to the orbit frame, origin at the COM).

**Staggered stepping** (docs/orbit_coupling.md): coupling intervals ``[t_k, t_k+1]``
of ``solver.coupling_step``.  At ``t_k`` (:meth:`OrbitCoupling.begin_segment`) the
COM state comes from REBOUND, with the Sun and the air density; the structure
advances over the interval under loads from that environment, and REBOUND
advances the COM with the extra acceleration of the coupling scheme
(:mod:`missions.simulate.com_schemes`; default: linear in time with knots at the
faces' located shadow crossings).

:class:`OrbitCoupling` composes the parts, each in its module:

- :mod:`missions.simulate.com_motion`: the COM's propagation, advanced through the
  interval's knots, and the Taylor expansion of it that the loads see;
- :mod:`missions.simulate.orbit_forces`: gravity, the faces' SRP and drag, the COM
  acceleration terms and the relative loads on the nodes (they sum to zero);
- :mod:`missions.simulate.orbit_events`: the faces' shadow crossings and the collision
  with the primary's surface (:class:`missions.simulate.orbit_events.SurfaceCollision`);
- :mod:`missions.simulate.orbit_record`: the orbit variables of each output sample;
- :mod:`missions.simulate.flight_hook`: the flight controllers (shape control, sunlight
  optics, pointing, ...) acting at their cycle times, which are stops of the run.

**COM acceleration** (REBOUND): the primary's point gravity g(R) (+ J2), the
surface forces over M and, with ``effects.extended_body``, the correction
``ḡ(R) − g(R)`` on the node offsets ``x_i + v_i τ`` extrapolated from ``t_k``.

**Reference orbit**: the same initial state and gravity without extra forces, a
second test particle stepped with the COM (:class:`orbit.propagator.ComPropagator`);
``com_deviation`` is the COM minus it, in its RSW axes.
"""

from __future__ import annotations

import time as _time
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from missions.scenario.errors import ScenarioError
from missions.simulate import orbit_scene
from missions.simulate.build import build_structure
from missions.simulate.com_motion import ComMotion
from missions.simulate.com_schemes import (
    COUPLING_SCHEMES,
    DEFAULT_COUPLING_SCHEME,
    DEFAULT_LOAD_UPDATES,
    LOAD_UPDATES,
    constant_extra_acceleration,
    interval_end,
    knot_times,
)
from missions.simulate.flight_hook import ControllerHook, scene_controllers
from missions.simulate.orbit_events import CollisionWatch, ShadowEventLog
from missions.simulate.orbit_forces import OrbitForces
from missions.simulate.orbit_record import OrbitSampler
from missions.simulate.simulation import OnProgress, Recorder, StructureSimulation
from orbit.errors import InvalidInput
from orbit.propagator import PiecewiseLinearAcceleration
from structure.solvers.integrator_output import Energies

if TYPE_CHECKING:
    from missions.scenario.loading import Scene
    from missions.simulate.build import Structure
    from missions.simulate.flight_control import FlightController
    from orbit.atmosphere import ExponentialAtmosphere, MsisAtmosphere
    from orbit.bodies import Body
    from orbit.propagator import ComPropagator
    from orbit.shadow import ShadowEvent
    from orbit.sun import FixedSun, KeplerSun, SunEphemeris
    from structure.mechanics.model import State


# --------------------------------------------------------------------------- environment

class OrbitCoupling:
    """The orbit layer as an :class:`missions.simulate.simulation.Environment` of the structure.

    Parameters
    ----------
    scene : missions.scenario.loading.Scene
    structure : missions.simulate.build.Structure
        The structure it acts on: :meth:`load` is the relative load to add to its
        model when :attr:`has_loads` (the simulation does so).
    body : orbit.bodies.Body
        The primary of ``[orbit] primary`` (:func:`missions.simulate.orbit_scene.primary_body`).
    r0, v0 : (3,) arrays
        Initial COM state (m, m/s), orbit frame.
    state0 : structure.mechanics.model.State
        Initial structure state (structure frame).
    scheme, load_updates : str
        One of :data:`COUPLING_SCHEMES` and of :data:`LOAD_UPDATES`.
    controllers : sequence of missions.simulate.flight_control.FlightController
        They act at their cycle times (:class:`missions.simulate.flight_hook.ControllerHook`),
        which are stops; ``on_actuated`` is called after they acted (the simulation
        restarts its integrator there).
    """

    def __init__(self, scene: Scene, structure: Structure, body: Body, r0: NDArray[np.float64],
                 v0: NDArray[np.float64], state0: State, scheme: str = DEFAULT_COUPLING_SCHEME,
                 load_updates: str = DEFAULT_LOAD_UPDATES,
                 controllers: Sequence[FlightController] = ()) -> None:
        for name, value, choices in (("coupling scheme", scheme, COUPLING_SCHEMES),
                                     ("load updates", load_updates, LOAD_UPDATES)):
            if value not in choices:
                raise InvalidInput(f"{name}: expected one of {', '.join(choices)}, got {value!r}")
        self.scheme, self.load_updates = scheme, load_updates
        self.body = body
        self.model = structure.model
        self.coupling_step = orbit_scene.default_coupling_step(scene)
        self.duration = scene.duration
        self.com = ComMotion(orbit_scene.com_propagator(scene, self.body, r0, v0), self.body.gm)
        self.forces = OrbitForces(scene, structure, self.body, self.com, load_updates)
        self.shadow_log = ShadowEventLog()
        self.collision = CollisionWatch(self.body)
        self.sampler = OrbitSampler(self.com, self.forces, structure.lattice.frame.node_xyz.copy())
        self.hook = ControllerHook(controllers, self.duration, self.sampler.p_body)
        #: called after controllers acted at the end of a segment
        self.on_actuated: Callable[[], None] = lambda: None
        #: node velocities (m/s) of the sample being recorded, for the controllers' samples
        self.sample_velocity: NDArray[np.float64] | None = None
        #: wall time (s) of the exchanges at the interval starts and the samples
        self.exchange_s = 0.0
        #: the time (s) of the last node masses asked for, and those masses (kg)
        self._masses_t: float | None = None
        self._masses_kg = np.zeros(0)
        self.begin_segment(0.0, state0)

    # -- what the parts hold -----------------------------------------------------------
    @property
    def orbit(self) -> ComPropagator:
        """The COM's :class:`orbit.propagator.ComPropagator`."""
        return self.com.orbit

    @property
    def sun(self) -> SunEphemeris | KeplerSun | FixedSun | None:
        """The Sun model (``None`` without SRP)."""
        return self.forces.sun

    @property
    def atmosphere(self) -> ExponentialAtmosphere | MsisAtmosphere | None:
        """The atmosphere model (``None`` without drag)."""
        return self.forces.atmosphere

    @property
    def has_loads(self) -> bool:
        """Whether the coupling puts relative loads on the nodes (gravity gradient, SRP, drag)."""
        return self.forces.has_loads

    @property
    def evaluations(self) -> dict[str, int]:
        """Evaluations of the gravity gradient, the SRP and the drag."""
        return self.forces.evaluations

    @property
    def time_s(self) -> dict[str, float]:
        """Wall time (s) spent propagating the COM, evaluating the loads and exchanging
        (the interval starts and the samples, propagation included)."""
        return {"propagation": self.com.propagation_s, "loads": self.forces.loads_s,
                "exchange": self.exchange_s}

    @property
    def shadow_events(self) -> list[ShadowEvent]:
        """Located shadow crossings (t s, face, kind) up to the last interval's end."""
        return self.shadow_log.events

    @property
    def rsw_undefined(self) -> list[float]:
        """Sample times (s) whose RSW axes are undefined (r ∥ v): NaN RSW variables."""
        return self.sampler.rsw_undefined

    # -- the Environment protocol ------------------------------------------------------
    def stops(self, t0: float, t1: float) -> NDArray[np.float64]:
        """Coupling times k·coupling_step in (t0, t1] (s), and t1."""
        h = self.coupling_step
        k = np.arange(np.floor(t0 / h) + 1, np.floor(t1 / h + 1e-9) + 1)
        out = np.union1d(k * h, [t1])
        if self.hook.controllers:
            cycles = self.hook.stops()
            out = np.union1d(out, cycles[(cycles > t0) & (cycles <= t1)])
        return out

    def begin_segment(self, t: float, state: State) -> None:
        """Take the COM state and environment at ``t``; fix the COM's force for the interval."""
        start = _time.perf_counter()
        com, forces = self.com, self.forces
        com.advance(t)
        R, V = com.state()
        m = self._masses(t)
        forces.begin_interval(t, R, m)
        x, v = state.x.copy(), state.v[:, :3].copy()
        a_ng = forces.surface_acceleration(R, V, x, v)
        dg = forces.extended_body_correction(R, x)
        com.begin(t, R, V, forces.gravity(R) + dg + a_ng)
        if self.scheme == "constant":
            com.orbit.set_extra_acceleration(*constant_extra_acceleration(
                self.body, forces.j2, m, x, v, t, a_ng, forces.extended_body))
        else:
            self._interpolate_linearly(t, x, v, a_ng + dg)
        self.collision.begin(t, R, x)
        self.exchange_s += _time.perf_counter() - start

    def _interpolate_linearly(self, t: float, x: NDArray[np.float64], v: NDArray[np.float64],
                              a0: NDArray[np.float64]) -> None:
        """The ``"linear"`` and ``"events"`` schemes (:mod:`missions.simulate.com_schemes`):
        the extra COM acceleration at the knots on the predicted motion, from ``a0`` at ``t``."""
        com, forces = self.com, self.forces
        t_end = interval_end(t, self.coupling_step, self.duration)
        penumbra: list[float] = []
        # r_sun is the interval's Sun, set exactly when SRP is on
        if self.scheme == "events" and forces.r_sun is not None and forces.shadow != "none":
            penumbra = self.shadow_log.predict(lambda s: com.at(s)[0], x, v, forces.face_nodes, t,
                                               t_end, forces.r_sun, self.body.radius, forces.shadow)
        times = knot_times(t, t_end, self.shadow_log.pending, forces.shadow == "cylindrical",
                           penumbra)
        values = [a0]
        for s in times[1:]:
            R, V = com.at(s)
            x_s = x + v * (s - t)
            values.append(forces.surface_acceleration(R, V, x_s, v)
                          + forces.extended_body_correction(R, x_s))
        com.knots = times[1:-1]
        com.orbit.set_extra_acceleration(PiecewiseLinearAcceleration(times, values)
                                         if np.any(values) else None)

    def end_segment(self, t: float, state: State) -> None:
        """Advance the COM to ``t``; a node below the surface raises
        :class:`missions.simulate.orbit_events.SurfaceCollision`.

        The shadow crossings located for the interval up to ``t`` are kept.
        """
        self.com.advance(t)
        self.shadow_log.keep_until(t)
        self.collision.check(t, self.com.state()[0], state.x)
        if self.hook.act(t, state, self._masses(t), self.com, self.forces):
            self._masses_t = None       # the control gas moved: node masses anew
            self.on_actuated()

    def sample(self, t: float, x: NDArray[np.float64]) -> dict[str, Any]:
        """COM, deviation, attitude and environment totals at an output time ``t``
        (:meth:`missions.simulate.orbit_record.OrbitSampler.sample`)."""
        start = _time.perf_counter()
        self.com.advance(t)
        out = self.sampler.sample(t, x, self._masses(t))
        if self.hook.controllers:
            v = np.zeros_like(x) if self.sample_velocity is None else self.sample_velocity
            out.update(self.hook.sample(t, x, v, self._masses(t), self.com, self.forces))
        self.exchange_s += _time.perf_counter() - start
        return out

    def static_variables(self) -> dict[str, NDArray[Any]]:
        """No extra static variables (the lattice's are written by the simulation)."""
        return {}

    def load(self, t: float, x: NDArray[np.float64], v: NDArray[np.float64]) -> NDArray[np.float64]:
        """Relative loads (n, 6) on the nodes, structure frame
        (:meth:`missions.simulate.orbit_forces.OrbitForces.load`)."""
        return self.forces.load(t, x, v)

    def _masses(self, t: float) -> NDArray[np.float64]:
        """Node mass shares (kg) at ``t``; cached for the last time asked (sample, then begin)."""
        if self._masses_t != t:
            self._masses_t, self._masses_kg = t, self.model.nodal_masses(t)
        return self._masses_kg


# --------------------------------------------------------------------------- simulation

class OrbitSimulation(StructureSimulation):
    """A scene's structure coupled to its COM orbit (docs/orbit_coupling.md): the simulation
    of ``[orbit]`` scenes.

    The initial structure state is the lattice turned by the initial attitude, with the
    rigid velocity ``ω × x`` (:func:`missions.simulate.orbit_scene.initial_structure_state`).
    ``scheme`` is the coupling scheme (:data:`COUPLING_SCHEMES`; default the scene's
    ``solver.coupling_scheme``), ``load_updates`` when the relative loads are
    re-evaluated (:data:`LOAD_UPDATES`).  The controllers of the scene
    (:func:`missions.simulate.flight_hook.scene_controllers`; e.g. ``[control]``'s shape
    control), then those that ``controllers`` builds for the structure, act at their
    cycle times; the integrator restarts after they act.
    """

    def __init__(self, scene: Scene, scheme: str | None = None,
                 load_updates: str = DEFAULT_LOAD_UPDATES,
                 controllers: Callable[[Structure], Sequence[FlightController]] = lambda s: ()
                 ) -> None:
        orbit = scene.orbit
        if orbit is None:
            raise ScenarioError(scene.path, "orbit", "an orbit-coupled run needs an [orbit] section")
        structure = build_structure(scene)
        body = orbit_scene.primary_body(orbit)
        r0, v0 = orbit_scene.initial_com_state(orbit, body)
        state = orbit_scene.initial_structure_state(scene, structure, r0, v0)
        acting = [*scene_controllers(scene, structure), *controllers(structure)]
        self.coupling = OrbitCoupling(scene, structure, body, r0, v0, state,
                                      scheme or orbit_scene.coupling_scheme(scene), load_updates,
                                      acting)
        if self.coupling.has_loads:
            structure.model.loads.append(self.coupling.load)   # the relative loads act on the nodes
        super().__init__(scene, structure, environment=self.coupling, initial_state=state)
        self.coupling.on_actuated = self.integrator.restart

    def solver_settings(self) -> dict[str, Any]:
        sun = self.coupling.sun
        return {**super().solver_settings(), "coupling_step_s": self.coupling.coupling_step,
                "orbit_integrator": self.coupling.orbit.integrator,
                "coupling": f"staggered, {self.coupling.scheme} COM force per interval",
                "load_updates": self.coupling.load_updates,
                **({} if sun is None else {"sun": orbit_scene.sun_description(sun, self.scene.epoch)})}

    def run(self, recorder: Recorder, on_progress: OnProgress = lambda t: None) -> None:
        """The structure's run (:meth:`StructureSimulation.run`); then the located shadow
        crossings, also when the run stops early (a collision)."""
        try:
            super().run(recorder, on_progress)
        finally:
            for name, array in self.coupling.shadow_log.variables().items():
                recorder.add_static(name, array)

    def _record(self, recorder: Recorder, t: float, x: NDArray[np.float64], v: NDArray[np.float64],
                energies: Energies, iterations: int) -> None:
        """:meth:`StructureSimulation._record`, the node velocities ``v`` (m/s) handed to the
        controllers' samples."""
        self.coupling.sample_velocity = v
        super()._record(recorder, t, x, v, energies, iterations)

    def warnings(self) -> list[str]:
        """The structure run's warnings, then the flight controllers' notes (an event such
        as the Sun leaving the receiver's acceptance)."""
        return [*super().warnings(), *self.coupling.hook.notes()]

    def statistics(self) -> dict[str, Any]:
        c = self.coupling
        hook = c.hook.statistics() if c.hook.controllers else {}
        return {**super().statistics(), **hook,
                **{f"orbit_{k}_s": v for k, v in c.time_s.items()},
                **{f"{k}_evaluations": v for k, v in c.evaluations.items()}}


def orbit_simulation(scene: Scene) -> OrbitSimulation:
    """The simulation of a scene with ``[orbit]`` (called by :mod:`missions.api`)."""
    return OrbitSimulation(scene)
