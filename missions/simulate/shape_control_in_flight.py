"""Shape control inside an orbit-coupled flight (issue 19; docs/control.md, "Control in flight").

A scene with ``[control]`` and ``[orbit]`` flies its structure with the orbit coupling
(:class:`missions.simulate.coupling.OrbitSimulation`) and shapes it with the law of its
``[control]`` table: :class:`ShapeControlInFlight`, a
:class:`missions.simulate.flight_control.FlightController`.

The law is the one of the shape-control loop (:class:`missions.simulate.control_loop.ControlSimulation`:
the PID on the local curvature error, or the regularised least squares on the sensed
facet tilts), run on an *onboard model*: a ControlSimulation of the same scene, whose own
structure (unloaded, body frame) gives the gas limits and, for the optical law, the tilt
sensitivity by finite differences through its static solver.  At each control cycle
``t_n = n τ`` (n = 1 … ``cycles``, τ = ``control.period``):

1. **Sense in the body frame.**  The rigid motion is removed from the flying nodes: with
   the best-fit rotation ``Q`` and the mass-weighted centres ``c_x``, ``c_p`` of the
   current nodes ``x_i`` and the lattice's ``p_i`` (``x_i − c_x ≈ Q (p_i − c_p)``;
   :func:`structure.mechanics.rotations.best_fit_rotation`), the body-frame positions are
   ``x̃_i = Qᵀ (x_i − c_x) + c_p`` [m] and the nodal rotation matrices ``R̃_i = Qᵀ R_i``.
   The height errors and the tilts are measured on ``x̃``.
2. **Update the actions** ``u`` [kg] by the law (its limits: no cell drained).
3. **Actuate**: the transfers become the flying cells' control gas
   (:meth:`structure.cells.array.CellArray.set_control_gas`, +u into each top cell, −u
   from the one below: the total gas of the cells is unchanged by construction).

Between cycles the structure settles dynamically under the flight's loads (SRP with the
shadow, gravity gradient) — the flight's own generalised-α integration; the orbit and the
attitude respond to the changing shape through the coupling.

Variables at each output time: ``control_error`` (cell) [m] of the body-frame shape,
``control_action`` (cell) [kg] and ``gas_moved_total`` [kg], the cumulative absolute gas
moved, ``Σ_n Σ_j |u_j^n − u_j^{n−1}|`` (each transfer increment moves ``|Δu_j|`` from one
cell to the other).
"""

from __future__ import annotations

import time as _time
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from missions.simulate.control_loop import ControlSimulation
from structure.mechanics.model import State

if TYPE_CHECKING:
    from missions.scenario.loading import Scene
    from missions.simulate.build import Structure
    from missions.simulate.flight_control import FlightState


def body_frame_state(state: State, p_body: NDArray[np.float64], m: NDArray[np.float64],
                     attitude: NDArray[np.float64]) -> State:
    """``state`` with its rigid motion removed (module docstring, step 1): positions
    ``x̃ = Qᵀ (x − c_x) + c_p`` [m], rotation matrices ``Qᵀ R_i`` (other rotation
    representations are kept), velocities zero (the static solves start at rest)."""
    w = m / m.sum()
    c_x, c_p = w @ state.x, w @ p_body
    x = (state.x - c_x) @ attitude + c_p
    rot = np.einsum("ji,njk->nik", attitude, state.rot) if state.rot.ndim == 3 else state.rot.copy()
    return State(x, rot, np.zeros_like(state.v))


class ShapeControlInFlight:
    """The ``[control]`` law acting on a flying structure (module docstring).

    Parameters
    ----------
    scene : missions.scenario.loading.Scene
        A scene with ``[control]`` and ``[orbit]``.
    structure : missions.simulate.build.Structure
        The flying structure (its cells receive the control gas).
    """

    def __init__(self, scene: Scene, structure: Structure) -> None:
        self.law = ControlSimulation(scene)
        self.cells = structure.cells
        self.p_body = structure.lattice.frame.node_xyz.copy()
        self.masses = structure.model.nodal_masses
        control = self.law.control
        self.cycles = control.cycles
        self.period = self.law.period
        n = structure.lattice.n_cells
        self.action = np.zeros(n)
        self.gas_moved = 0.0
        self.cycles_done = 0
        self.act_s = 0.0

    # -- the FlightController protocol ---------------------------------------------------
    def cycle_times(self, duration: float) -> NDArray[np.float64]:
        """``n τ`` (s) for n = 1 … cycles, within (0, duration]."""
        times = self.period * np.arange(1, self.cycles + 1, dtype=np.float64)
        return times[times <= duration * (1.0 + 1e-12)]

    def act(self, t: float, state: State, flight: FlightState) -> None:
        """Sense the body-frame shape, update the law's transfers, set the control gas."""
        start = _time.perf_counter()
        body = body_frame_state(state, self.p_body, self.masses(t), flight.attitude)
        law = self.law
        u = law.act(t, body, law.errors(body.x))   # the law of ControlSimulation, same pieces
        moved = np.zeros_like(self.action)
        moved[law.top], moved[law.below] = u, -u
        self.gas_moved += float(np.abs(u - self.action[law.top]).sum())
        self.action = moved
        self.cells.set_control_gas(moved)
        self.cycles_done += 1
        self.act_s += _time.perf_counter() - start

    def errors(self, t: float, state: State, flight: FlightState) -> NDArray[np.float64]:
        """Height errors (top cells,) [m] of the body-frame shape of ``state``."""
        body = body_frame_state(state, self.p_body, self.masses(t), flight.attitude)
        return self.law.errors(body.x)

    def sample(self, t: float, state: State, flight: FlightState) -> dict[str, Any]:
        """``control_error``, ``control_action`` and ``gas_moved_total`` (module docstring)."""
        err = np.full(self.action.size, np.nan)
        err[self.law.top] = self.errors(t, state, flight)
        return {"control_error": err, "control_action": self.action.copy(),
                "gas_moved_total": self.gas_moved}

    def statistics(self) -> dict[str, Any]:
        """Control cycles, the onboard model's static iterations and sensitivities, wall time."""
        law = self.law.statistics()
        out: dict[str, Any] = {"control_cycles": self.cycles_done, "control_act_s": self.act_s,
                               "control_static_newton_iterations": law["static_newton_iterations"]}
        if "sensitivities" in law:
            out["control_sensitivities"] = law["sensitivities"]
        return out

    def notes(self) -> list[str]:
        """No events of its own."""
        return []


def shape_controller(scene: Scene, structure: Structure) -> ShapeControlInFlight | None:
    """The shape controller of a scene with ``[control]`` (None without one)."""
    return None if scene.control is None else ShapeControlInFlight(scene, structure)
