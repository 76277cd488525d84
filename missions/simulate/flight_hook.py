"""The hook through which :class:`missions.simulate.flight_control.FlightController` objects
act inside an orbit-coupled run (issue 19: controlled flight; docs/control.md).

:class:`ControllerHook` holds a run's controllers.  Their cycle times are stops of the run
(:meth:`ControllerHook.stops`).  When the integrator reaches a stop that is a cycle time of
a controller, :meth:`ControllerHook.act` senses the :class:`FlightState` there and lets the
controller actuate; the run then restarts the integrator from the same state (a change of
control gas changes the rest lengths and the loads: the accelerations are taken afresh,
:meth:`structure.solvers.generalized_alpha.GeneralizedAlpha.restart`).  At every output
time :meth:`ControllerHook.sample` adds the controllers' variables to the sample.

The flight state (:func:`flight_state`):

- the attitude ``Q`` is the mass-weighted best-fit rotation of the lattice's nodes ``p_i``
  onto the current ones ``x_i`` (Horn 1987; :mod:`missions.simulate.attitude`);
- the angular velocity of the body axes is the rigid-body one that carries the
  structure's angular momentum about its centre of mass, ``ω = I⁻¹ L`` with
  ``L = Σ m_i x_i × v_i`` [kg m² s⁻¹] and ``I = Σ m_i (|x_i|² 1 − x_i x_iᵀ)`` [kg m²]
  (the structure frame's origin is the COM);
- the Sun's position is the ephemeris's relative to the COM [m]; the illuminated
  fraction of each exterior face is the shadow model's (1 without a shadow model).
"""

from __future__ import annotations

import importlib
import time as _time
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from missions.simulate.flight_control import FlightController, FlightState
from structure.mechanics.model import State
from structure.mechanics.rotations import best_fit_rotation

if TYPE_CHECKING:
    from missions.scenario.loading import Scene
    from missions.simulate.build import Structure
    from missions.simulate.com_motion import ComMotion
    from missions.simulate.orbit_forces import OrbitForces

#: Relative distance (of max(1 s, t)) within which a stop counts as a controller's cycle time.
CYCLE_TOLERANCE = 1e-9

#: Builds a scene's controller for the structure it flies (None: the scene has none of
#: its kind).
ControllerFactory = Callable[["Scene", "Structure"], "FlightController | None"]

def _has_control(scene: Scene) -> bool:
    """The scene has ``[control]`` (shape control, its optics and any pointing)."""
    return scene.control is not None


def _has_libration(scene: Scene) -> bool:
    """The scene has ``[orbit.libration]``."""
    return scene.orbit is not None and scene.orbit.libration is not None


#: The controller factories of an orbit scene: (does the scene call for it, module,
#: function of a :data:`ControllerFactory`).  A module is imported only for a scene that
#: calls for it; its factory may still return None (e.g. optics without SRP).
FACTORIES: tuple[tuple[Callable[[Scene], bool], str, str], ...] = (
    (_has_control, "missions.simulate.shape_control_in_flight", "shape_controller"),
    (_has_control, "missions.simulate.flight_optics", "flight_optics"),
    (_has_control, "missions.simulate.pointing_bus", "pointing_bus"),
    (_has_libration, "missions.simulate.libration_control", "libration_controller"),
)


def scene_controllers(scene: Scene, structure: Structure) -> list[FlightController]:
    """The controllers of ``scene`` flying ``structure``, in :data:`FACTORIES` order."""
    out = []
    for needed, module, name in FACTORIES:
        if not needed(scene):
            continue
        factory: ControllerFactory = getattr(importlib.import_module(module), name)
        controller = factory(scene, structure)
        if controller is not None:
            out.append(controller)
    return out


def inertia_about_origin(r: NDArray[np.float64], m: NDArray[np.float64]) -> NDArray[np.float64]:
    """``I = Σ m_i (|r_i|² 1 − r_i r_iᵀ)`` (3, 3) [kg m²] of point masses ``m`` (n,) [kg] at
    ``r`` (n, 3) [m] from the origin."""
    inertia: NDArray[np.float64] = (np.sum(m * np.einsum("ij,ij->i", r, r)) * np.eye(3)
                                    - np.einsum("i,ij,ik->jk", m, r, r))
    return inertia


def angular_velocity(x: NDArray[np.float64], v: NDArray[np.float64],
                     m: NDArray[np.float64]) -> NDArray[np.float64]:
    """``ω = I⁻¹ L`` (3,) [rad/s] of nodes at ``x`` (n, 3) [m, about the COM] moving at ``v``
    (n, 3) [m/s] with masses ``m`` (n,) [kg] (zero when ``I`` is singular: all on a line)."""
    L = np.sum(m[:, None] * np.cross(x, v), axis=0)
    try:
        return np.linalg.solve(inertia_about_origin(x, m), L)
    except np.linalg.LinAlgError:
        return np.zeros(3)


def flight_state(t: float, x: NDArray[np.float64], v: NDArray[np.float64], m: NDArray[np.float64],
                 p_body: NDArray[np.float64], com: ComMotion, forces: OrbitForces) -> FlightState:
    """The :class:`FlightState` at ``t`` (s) of node positions ``x`` and velocities ``v``
    (structure frame), node masses ``m`` (kg) and lattice positions ``p_body`` (m); the
    COM ``com`` advanced to ``t``."""
    R, V = com.state()
    r_sun = forces.sun_position(t)
    lit: NDArray[np.float64] | None = None
    if r_sun is not None:
        if forces.shadow == "none":
            lit = np.ones(forces.face_nodes.shape[0])
        else:
            lit = forces.surface_forces(R, V, x, np.zeros_like(x), None, r_sun)["illumination"]
    return FlightState(t=t, com_position=R, com_velocity=V,
                       sun_position=None if r_sun is None else r_sun - R,
                       attitude=best_fit_rotation(p_body, x, m),
                       angular_velocity=angular_velocity(x, v, m), illuminated_fraction=lit)


class ControllerHook:
    """The controllers of an orbit-coupled run and their cycles (see the module docstring).

    ``controllers`` act in the order given at a common cycle time; ``duration`` (s) is the
    run's; ``p_body`` (n, 3) the lattice's node positions [m].
    """

    def __init__(self, controllers: Sequence[FlightController], duration: float,
                 p_body: NDArray[np.float64]) -> None:
        self.controllers = list(controllers)
        self.p_body = p_body
        self.cycles = [np.asarray(c.cycle_times(duration), dtype=np.float64)
                       for c in self.controllers]
        self._next = [0] * len(self.controllers)
        #: wall time (s) spent sensing and acting
        self.act_s = 0.0

    def stops(self) -> NDArray[np.float64]:
        """Every controller's cycle times (s)."""
        return np.unique(np.concatenate([np.zeros(0), *self.cycles]))

    def due(self, t: float) -> list[int]:
        """The controllers whose next cycle time is ``t`` (s), to round-off."""
        tol = CYCLE_TOLERANCE * max(1.0, abs(t))
        return [i for i, times in enumerate(self.cycles)
                if self._next[i] < times.size and times[self._next[i]] <= t + tol]

    def act(self, t: float, state: State, m: NDArray[np.float64], com: ComMotion,
            forces: OrbitForces) -> bool:
        """Let every controller due at ``t`` act on ``state``; whether any did."""
        due = self.due(t)
        if not due:
            return False
        start = _time.perf_counter()
        flight = flight_state(t, state.x, state.v[:, :3], m, self.p_body, com, forces)
        for i in due:
            self.controllers[i].act(t, state, flight)
            self._next[i] += 1
        self.act_s += _time.perf_counter() - start
        return True

    def sample(self, t: float, x: NDArray[np.float64], v: NDArray[np.float64],
               m: NDArray[np.float64], com: ComMotion, forces: OrbitForces) -> dict[str, Any]:
        """The controllers' variables at the output time ``t`` (s).  The state they see
        holds the sampled positions ``x`` and velocities ``v`` (angular velocities zero,
        no nodal rotations: a sample carries neither)."""
        if not self.controllers:
            return {}
        flight = flight_state(t, x, v, m, self.p_body, com, forces)
        state = State(x, np.zeros((0, 3)), np.hstack([v, np.zeros_like(v)]))
        out: dict[str, Any] = {}
        for c in self.controllers:
            out.update(c.sample(t, state, flight))
        return out

    def statistics(self) -> dict[str, Any]:
        """The controllers' statistics and the wall time spent acting (s)."""
        out: dict[str, Any] = {"flight_control_s": self.act_s}
        for c in self.controllers:
            out.update(c.statistics())
        return out

    def notes(self) -> list[str]:
        """The controllers' lines for the run summary, in order."""
        return [line for c in self.controllers for line in c.notes()]
