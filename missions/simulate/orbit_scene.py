"""The ``[orbit]`` section of a scene turned into orbit-layer objects: the primary,
the initial centre-of-mass state and attitude, the initial structure state, the COM
propagator, the coupling step and scheme, the Sun and the atmosphere (built only for
the effects the scene lists)."""

from __future__ import annotations

from datetime import UTC, datetime
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from missions.scenario.errors import ScenarioError
from missions.simulate.com_schemes import DEFAULT_COUPLING_SCHEME
from orbit.bodies import Body, body_named, spherical_body
from orbit.frames import rsw_basis
from orbit.propagator import ComPropagator, circular_velocity
from orbit.sun import EPHEMERIS_PRIMARIES, FixedSun, KeplerSun, SunEphemeris
from structure.mechanics.rotations import exp_so3

if TYPE_CHECKING:
    from missions.scenario.loading import Scene
    from missions.scenario.sections import OrbitSection
    from missions.simulate.build import Structure
    from orbit.atmosphere import ExponentialAtmosphere, MsisAtmosphere
    from structure.mechanics.model import State


def primary_body(orbit: OrbitSection) -> Body:
    """The :class:`orbit.bodies.Body` of ``[orbit] primary`` (a built-in name or a table)."""
    p = orbit.primary
    if isinstance(p, str):
        return body_named(p)
    return spherical_body(p.name, p.mass, p.radius)


def orbit_section(scene: Scene) -> OrbitSection:
    """The scene's ``[orbit]`` section; a scene without one is refused."""
    if scene.orbit is None:
        raise ScenarioError(scene.path, "orbit", "an orbit-coupled run needs an [orbit] section")
    return scene.orbit


def initial_com_state(orbit: OrbitSection, body: Body) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """COM position (m) and velocity (m/s) at the epoch, orbit frame.

    ``position``/``velocity`` as given, or a circular orbit of radius
    ``circular_radius`` (or ``body.radius + circular_altitude``) starting on +x
    with speed √(μ/r) in the plane of ``inclination`` about x.
    """
    if orbit.position is not None:
        return np.array(orbit.position, float), np.array(orbit.velocity, float)
    if orbit.circular_radius:
        radius = orbit.circular_radius
    elif orbit.circular_altitude is not None:
        radius = body.radius + orbit.circular_altitude
    else:
        raise ValueError("a circular orbit needs circular_radius or circular_altitude")
    inc = orbit.inclination if orbit.inclination is not None else 0.0
    speed = circular_velocity(body.gm, radius)
    return (np.array([radius, 0.0, 0.0]),
            speed * np.array([0.0, np.cos(inc), np.sin(inc)]))


def initial_attitude(orbit: OrbitSection, r0: NDArray[np.float64],
                     v0: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Initial rotation ``Q0`` (lattice body axes → orbit frame) and angular velocity (rad/s).

    ``attitude = "inertial"``: ``Q0 = I`` at rest; ``"rsw"``: the lattice axes
    along R, S, W (``Q0 = [R̂ Ŝ Ŵ]``) turning with the orbit rate
    ``ω = r × v/|r|²``.  ``attitude_offset`` (a rotation vector in the lattice
    axes) is applied after the alignment: ``Q0 ← Q0·exp(offset)``.
    """
    if orbit.attitude == "rsw":
        Q0 = rsw_basis(r0, v0).T
        omega = np.cross(r0, v0) / float(r0 @ r0)
    else:
        Q0, omega = np.eye(3), np.zeros(3)
    if orbit.attitude_offset is not None:
        Q0 = Q0 @ exp_so3(np.array(orbit.attitude_offset, float))
    return Q0, omega


def initial_structure_state(scene: Scene, structure: Structure, r0: NDArray[np.float64],
                            v0: NDArray[np.float64]) -> State:
    """The structure's initial state (structure frame): the lattice turned by the initial
    attitude ``Q0`` (:func:`initial_attitude`), with the rigid velocity ``ω × x`` and the
    nodal angular velocity ``ω``; a turned lattice needs an objective formulation."""
    Q0, omega = initial_attitude(orbit_section(scene), r0, v0)
    model = structure.model
    state = model.initial_state(structure.lattice.frame.node_xyz @ Q0.T)
    rotated = not np.allclose(Q0, np.eye(3))
    if rotated and not model.formulation.objective:
        raise ScenarioError(scene.path, "orbit.attitude", "a turned initial lattice needs "
                            "formulation = 'corotational'")
    if rotated:
        state.rot = np.tile(Q0, (len(state.x), 1, 1))
    state.v[:, :3] = np.cross(omega, state.x)
    state.v[:, 3:] = omega
    return state


def com_propagator(scene: Scene, body: Body, r0: NDArray[np.float64],
                   v0: NDArray[np.float64]) -> ComPropagator:
    """A :class:`orbit.propagator.ComPropagator` from (r0, v0) with the scene's
    ``orbit.integrator`` and ``orbit.integrator_step`` and, with ``effects.gravity = "j2"``, J2;
    it carries the reference orbit of ``com_deviation`` beside the COM."""
    orbit = orbit_section(scene)
    return ComPropagator(body, r0, v0, integrator=orbit.integrator,
                         j2=scene.effects.gravity == "j2", dt=orbit.integrator_step,
                         reference=True)


def coupling_scheme(scene: Scene) -> str:
    """``solver.coupling_scheme``, else :data:`missions.simulate.com_schemes.DEFAULT_COUPLING_SCHEME`."""
    return scene.solver.coupling_scheme or DEFAULT_COUPLING_SCHEME


def default_coupling_step(scene: Scene) -> float:
    """``solver.coupling_step``, else the output interval, else ``solver.max_step`` (s)."""
    for value in (scene.solver.coupling_step, scene.output.interval, scene.solver.max_step):
        if value is not None:
            return float(value)
    raise ScenarioError(scene.path, "solver.coupling_step", "missing required field for an "
                        "[orbit] scene without an output interval or max_step")


def sun_model(scene: Scene) -> SunEphemeris | KeplerSun | FixedSun:
    """The Sun of ``[orbit] sun`` from the scene epoch: ``"ephemeris"`` is DE421 for the
    Earth and the shipped Kepler orbit of a small body (:data:`orbit.sun.EPHEMERIS_PRIMARIES`);
    a table is a fixed direction and distance."""
    orbit = orbit_section(scene)
    sun = orbit.sun
    if isinstance(sun, str):        # "ephemeris": the validator admits no other name
        if not isinstance(orbit.primary, str) or orbit.primary not in EPHEMERIS_PRIMARIES:
            raise ScenarioError(scene.path, "orbit.sun", "expected a [orbit.sun] table (direction, "
                                "distance) for a primary without an ephemeris; ephemeris "
                                f"primaries: {', '.join(EPHEMERIS_PRIMARIES)}")
        elements = EPHEMERIS_PRIMARIES[orbit.primary]
        return SunEphemeris(scene.epoch) if elements is None else KeplerSun(scene.epoch, elements)
    return FixedSun(sun.direction, sun.distance)


#: The two-body Sun's error seen from Apophis on 2029-04-13T00:00Z, the epoch of the built-in
#: Apophis scenes: against an N-body integration of the same JPL#218 elements (REBOUND IAS15
#: with the Sun, planets and Moon of DE421; docs/thesis.md, the figures Q-sun-…, regenerated
#: there), which also checks these words.
KEPLER_SUN_ERROR = ("the planets' perturbations are left out: on 2029-04-13T00:00Z (the built-in "
                    "Apophis scenes' epoch) it puts the Sun 1.0068 au away against 1.0057 au from an "
                    "N-body integration of the same elements, +0.11 % in distance, -0.23 % in SRP, "
                    "1.6 mrad in direction (docs/thesis.md)")


#: The epoch at which :data:`KEPLER_SUN_ERROR` was measured, and how far from it (days) a
#: run's epoch may be for the statement to be its own: the error grows with time.
KEPLER_SUN_ERROR_EPOCH, KEPLER_SUN_ERROR_SPAN_DAYS = datetime(2029, 4, 13, tzinfo=UTC), 1.0


def sun_description(sun: SunEphemeris | KeplerSun | FixedSun, epoch: str) -> str:
    """What the Sun of a run from ``epoch`` (the scene's ISO UTC epoch) is, for its dataset's
    solver settings (``sun``; ``epoch`` as the schema writes it, ``...Z``): the ephemeris, or
    the two-body orbit with its error
    (:data:`KEPLER_SUN_ERROR`, said to be unmeasured at an epoch more than
    :data:`KEPLER_SUN_ERROR_SPAN_DAYS` from the one it was measured at), or the fixed table."""
    if isinstance(sun, KeplerSun):
        gap = datetime.fromisoformat(epoch) - KEPLER_SUN_ERROR_EPOCH
        days = abs(gap.total_seconds()) / 86400.0       # leap seconds: < 1e-4 day, immaterial
        error = KEPLER_SUN_ERROR if days <= KEPLER_SUN_ERROR_SPAN_DAYS else (
            f"the planets' perturbations are left out; their error is measured only on "
            f"{KEPLER_SUN_ERROR_EPOCH:%Y-%m-%dT%H:%M:%SZ} (docs/thesis.md), {days:.0f} days from "
            "this run's epoch: "
            "here it is not measured, and it grows with the time from the elements' epoch")
        return f"two-body Kepler orbit of {sun.name} from its shipped elements; {error}"
    if isinstance(sun, SunEphemeris):
        return "JPL DE421 through skyfield"
    return "fixed: the scene's [orbit.sun] direction and distance"


def atmosphere_model(scene: Scene) -> ExponentialAtmosphere | MsisAtmosphere:
    """The density model of ``[effects.drag]`` (imported only for scenes with drag)."""
    drag = scene.effects.drag
    if drag is None:
        raise ScenarioError(scene.path, "effects.drag", "an atmosphere model needs [effects.drag]")
    if drag.model == "exponential":
        from orbit.atmosphere import ExponentialAtmosphere

        return ExponentialAtmosphere()
    from orbit.atmosphere import MsisAtmosphere

    version = drag.model.removeprefix("msis")
    return MsisAtmosphere.from_preset(drag.activity, version=version, epoch=scene.epoch)
