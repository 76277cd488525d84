"""Sunlight optics of a flying concentrator (issue 19; docs/control.md, "Control in flight").

:class:`FlightOptics` is a :class:`missions.simulate.flight_control.FlightController` that
never acts (no cycle times) and adds, at every output time of an orbit scene with
``[control]`` and SRP, the variables of :func:`structure.control.sunlight.sunlight_optics`:

- ``sun_spot_rms`` [m]: the power-weighted RMS spread of the face-centre rays on the
  receiver plane (NaN when no lit face's ray reaches it: the umbra);
- ``sun_incidence_angle`` [rad]: the angle between the dish axis and the Sun;
- ``focus_power`` [W]: the power the top faces reflect into the receiver disc of
  ``control.receiver_radius`` about the focus (0 in the umbra, partial in the penumbra).

Everything is taken in the structure's body frame (the rigid motion removed as in
:func:`missions.simulate.shape_control_in_flight.body_frame_state`): the top faces' centres,
outward normals and areas of the body-frame nodes; the Sun direction
``ŝ_b = Qᵀ (r_⊙ − R)/‖r_⊙ − R‖`` with ``Q`` the attitude; the dish axis ``â = +z`` of the
lattice; the focus ``F = c + f ẑ`` above the dish centre ``c``
(:func:`structure.control.shape_control.dish_centre`) at the target's optical focus ``f``
(the paraboloid's f, or R/2 of a sphere); each top face weighted by its illuminated fraction
ν from the coupling's shadow model.  The solar flux at the structure is
``S = S⊙ (1 au / d)²`` (S⊙ = :data:`orbit.srp.SOLAR_CONSTANT`, ``d = ‖r_⊙ − R‖``) for
physical SRP, else ``S = P c`` of the scene's pressure ``P`` (``c = S⊙ / P⊙``, the same
light speed as :data:`orbit.srp.SOLAR_PRESSURE_1AU`); the specular reflectivity is
``effects.srp.specular``.

**The receiver's acceptance.**  A fixed shape sends the light of a Sun at incidence θ to a
spot displaced by ``f tan θ`` on the receiver plane; the disc of radius ``r`` catches it
while ``θ < θ_a = atan(r / f)`` (:func:`acceptance_half_angle`).  Shape cannot widen this
range in flight: with the receiver fixed in the body frame the ideal off-axis dish differs
from the on-axis one by a uniform tilt θ/2 of every facet — a rigid rotation, which no gas
transfer makes (docs/control.md, "Heliotropic shape control").  The attitude keeps the Sun
inside it; each time the sampled incidence crosses ``θ_a`` (the crossing time interpolated
linearly between the samples; :class:`AcceptanceWatch`) is an event, said in the run summary
(:meth:`FlightOptics.notes`) and counted in the statistics.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from missions.simulate.control_loop import TargetGeometry
from missions.simulate.shape_control_in_flight import body_frame_state
from orbit.srp import SOLAR_CONSTANT, SOLAR_PRESSURE_1AU
from orbit.sun import AU
from structure.control.shape_control import dish_centre
from structure.control.sunlight import sunlight_optics
from structure.geometry.faces import face_geometry

if TYPE_CHECKING:
    from missions.scenario.loading import Scene
    from missions.simulate.build import Structure
    from missions.simulate.flight_control import FlightState
    from structure.mechanics.model import State


def acceptance_half_angle(receiver_radius: float, focus_height: float) -> float:
    """``θ_a = atan(r / f)`` [rad]: the largest Sun incidence at which a fixed shape's spot
    centre, displaced by ``f tan θ``, stays on the receiver disc (module docstring)."""
    return float(np.arctan2(receiver_radius, focus_height))


class AcceptanceWatch:
    """The crossings of the acceptance half-angle ``half_angle`` [rad] by the sampled Sun
    incidence (module docstring): ``crossings`` holds (t [s], left) pairs, ``left`` true
    for an exit; a run that starts outside counts an exit at its first sample."""

    def __init__(self, half_angle: float) -> None:
        self.half_angle = half_angle
        self.crossings: list[tuple[float, bool]] = []
        self._last: tuple[float, float] | None = None

    def update(self, t: float, incidence: float) -> None:
        """Take the incidence [rad] sampled at ``t`` (s); a crossing since the last sample
        is placed by linear interpolation between the two."""
        last, self._last = self._last, (t, incidence)
        outside = incidence > self.half_angle
        if last is None:
            if outside:
                self.crossings.append((t, True))
            return
        t0, a0 = last
        if (a0 > self.half_angle) != outside:
            self.crossings.append((t0 + (self.half_angle - a0) / (incidence - a0) * (t - t0), outside))

    @property
    def exits(self) -> int:
        """How many times the Sun left the acceptance."""
        return sum(left for _, left in self.crossings)

    def notes(self) -> list[str]:
        """One line per exit, with its return if there was one."""
        lines, deg = [], np.degrees(self.half_angle)
        for i, (t, left) in enumerate(self.crossings):
            if left:
                back = next((tb for tb, lb in self.crossings[i + 1:] if not lb), None)
                until = f"returned at t = {back:.6g} s" if back is not None else "did not return"
                lines.append(f"the Sun left the receiver's acceptance (incidence above {deg:.3g} deg "
                             f"= atan(receiver_radius / f)) at t = {t:.6g} s and {until}; "
                             f"focus_power falls off outside it")
        return lines


class FlightOptics:
    """The sunlight optics variables of a flying dish (module docstring).

    ``focus_height`` [m] is the target's optical focus above the dish centre,
    ``receiver_radius`` [m], ``pressure`` [N/m²] the scene's SRP pressure (None: physical,
    from the Sun's distance), ``specular`` [-] the top faces' specular reflectivity.
    """

    def __init__(self, structure: Structure, focus_height: float, receiver_radius: float,
                 pressure: float | None, specular: float) -> None:
        lattice = structure.lattice
        faces = lattice.faces_on("+z")
        #: indices of the top faces among the lattice's exterior faces, by cell
        self.top = faces[np.argsort(lattice.face_cell[faces])]
        self.face_nodes = lattice.face_nodes[self.top]
        self.p_body = lattice.frame.node_xyz.copy()
        self.masses = structure.model.nodal_masses
        self.focus_height = focus_height
        self.receiver_radius = receiver_radius
        self.pressure = pressure
        self.specular = specular
        self.acceptance = AcceptanceWatch(acceptance_half_angle(receiver_radius, focus_height))

    def solar_flux(self, distance: float) -> float:
        """S [W/m²] at ``distance`` (m) from the Sun (module docstring)."""
        if self.pressure is None:
            return SOLAR_CONSTANT * (AU / distance) ** 2
        return self.pressure * SOLAR_CONSTANT / SOLAR_PRESSURE_1AU

    # -- the FlightController protocol ---------------------------------------------------
    def cycle_times(self, duration: float) -> NDArray[np.float64]:
        """None: the optics only sample."""
        return np.zeros(0)

    def act(self, t: float, state: State, flight: FlightState) -> None:
        """Never called (no cycle times)."""

    def sample(self, t: float, state: State, flight: FlightState) -> dict[str, Any]:
        """``sun_spot_rms``, ``sun_incidence_angle`` and ``focus_power`` at ``t`` (s)."""
        sun, lit = flight.sun_position, flight.illuminated_fraction
        if sun is None or lit is None:
            return {}
        distance = float(np.linalg.norm(sun))
        x = body_frame_state(state, self.p_body, self.masses(t), flight.attitude).x
        centres, normals, areas = face_geometry(x, self.face_nodes)
        axis = np.array([0.0, 0.0, 1.0])
        optics = sunlight_optics(centres, normals, areas, illuminated_fraction=lit[self.top],
                                 sun_direction=flight.attitude.T @ sun / distance,
                                 solar_flux=self.solar_flux(distance),
                                 specular_reflectivity=self.specular,
                                 focus=dish_centre(centres) + self.focus_height * axis, axis=axis,
                                 receiver_radius=self.receiver_radius)
        self.acceptance.update(t, optics.sun_incidence_angle)
        return {"sun_spot_rms": optics.sun_spot_rms, "sun_incidence_angle": optics.sun_incidence_angle,
                "focus_power": optics.focus_power}

    def statistics(self) -> dict[str, Any]:
        """The acceptance half-angle and how often the Sun left it."""
        return {"sun_acceptance_half_angle_rad": self.acceptance.half_angle,
                "sun_acceptance_exits": self.acceptance.exits}

    def notes(self) -> list[str]:
        """The acceptance exits (:meth:`AcceptanceWatch.notes`)."""
        return self.acceptance.notes()


def flight_optics(scene: Scene, structure: Structure) -> FlightOptics | None:
    """The optics of an orbit scene with ``[control]`` and SRP (None otherwise)."""
    control, srp = scene.control, scene.effects.srp
    if control is None or srp is None:
        return None
    return FlightOptics(structure, TargetGeometry.of(control).optical_focus, control.receiver_radius,
                        srp.pressure, srp.specular)
