"""Reaction-wheel pointing of a flying dish (issue 19; docs/control.md, "Pointing").

:class:`PointingBus` is a :class:`missions.simulate.flight_control.FlightController` for
``[control.pointing]``: a rigid bus at the nodes ``bus_nodes`` carries reaction wheels
whose torque turns the dish axis ``â`` (body frame) onto the target: the Sun, or the
primary's sub-spacecraft surface point (``target``;
:func:`structure.control.pointing.target_direction`).

Law.  Every ``period`` τ_w, at ``t_n``: with the attitude ``Q`` and the body-axes rate
``ω`` of the :class:`missions.simulate.flight_control.FlightState`, the reference
``Q_R = reference_attitude(â, d̂, Q)`` (the smallest turn of the axis onto the target
direction d̂, :func:`structure.control.pointing.reference_attitude`), the error
``σ_BR = attitude_error(Q, Q_R)`` and the torque of the MRP feedback
(:class:`structure.control.pointing.MrpFeedback`, Basilisk's ``mrpFeedback`` style)

    u = limited(−K σ_BR − P ω_B),      ω_B = Qᵀ ω  [rad/s],  h_B = Qᵀ h  [N m s],

with ``K``, ``P`` of :func:`structure.control.pointing.design_gains` for the scene's
``natural_frequency`` ω_n and ``damping`` ζ on the structure's rigid inertia ``I`` (body
frame, about the COM, of the lattice's node positions and masses at t = 0), and the
``torque_limit``, ``momentum_limit``.

Actuation (zero-order hold).  Over ``[t_n, t_n+1)`` the wheels push the structure with the
constant orbit-frame torque ``τ = Q(t_n) u`` [N m] and take ``−τ``: the wheel momentum
(orbit frame) is ``h(t) = h(t_n) − τ (t − t_n)``, so the structure's angular momentum
plus ``h`` changes only by the external torques (SRP, gravity gradient).  The torque acts
as forces on the bus nodes, ``f_i = w × d_i`` with ``d_i`` the node offsets from the bus
nodes' mean and ``w = G⁻¹ τ``, ``G = Σ (|d_i|² 1 − d_i d_iᵀ)``: they sum to zero and
``Σ d_i × f_i = G w = τ`` exactly on the current shape (``G`` is invertible for 3 or more
nodes not on one line).

Variables at each output time: ``pointing_error`` [rad] (the angle between ``Q â`` and the
target), ``wheel_torque`` (xyz) [N m] the commanded ``u`` (body frame) and ``wheel_momentum``
(xyz) [N m s] ``h`` (orbit frame).
"""

from __future__ import annotations

import time as _time
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from missions.simulate.flight_hook import inertia_about_origin
from structure.control.pointing import (
    attitude_error,
    design_gains,
    pointing_error,
    reference_attitude,
    target_direction,
)

if TYPE_CHECKING:
    from missions.scenario.loading import Scene
    from missions.scenario.sections import PointingTable
    from missions.simulate.build import Structure
    from missions.simulate.flight_control import FlightState
    from structure.mechanics.model import State


def rigid_inertia(p: NDArray[np.float64], m: NDArray[np.float64]) -> NDArray[np.float64]:
    """``I = Σ m_i (|r_i|² 1 − r_i r_iᵀ)`` (3, 3) [kg m²] of point masses ``m`` (n,) [kg] at
    ``p`` (n, 3) [m], ``r_i`` from their mass centre."""
    return inertia_about_origin(p - m @ p / m.sum(), m)


class PointingBus:
    """The reaction wheels of ``[control.pointing]`` on ``structure`` (module docstring)."""

    def __init__(self, structure: Structure, pointing: PointingTable) -> None:
        self.bus = np.array(pointing.bus_nodes, dtype=np.intp)
        axis = np.array(pointing.axis, dtype=float)
        self.axis = axis / np.linalg.norm(axis)
        self.target = pointing.target
        self.period = pointing.period
        inertia = rigid_inertia(structure.lattice.frame.node_xyz, structure.model.nodal_masses(0.0))
        inf = float("inf")
        self.law = design_gains(inertia, pointing.natural_frequency, pointing.damping,
                                torque_limit=pointing.torque_limit or inf,
                                momentum_limit=pointing.momentum_limit or inf)
        self.n_nodes = structure.lattice.frame.node_xyz.shape[0]
        #: torque on the structure [N m, orbit frame] held since the last cycle
        self.torque = np.zeros(3)
        #: the last commanded wheel torque u [N m, body frame]
        self.command = np.zeros(3)
        #: wheel momentum [N m s, orbit frame] at the last cycle, and its time [s]
        self.h0, self.t0 = np.zeros(3), 0.0
        self.cycles_done = 0
        self.act_s = 0.0
        structure.model.loads.append(self.load)

    def momentum(self, t: float) -> NDArray[np.float64]:
        """Wheel momentum ``h(t) = h(t_n) − τ (t − t_n)`` [N m s, orbit frame]."""
        return self.h0 - self.torque * (t - self.t0)

    def load(self, t: float, x: NDArray[np.float64], v: NDArray[np.float64]) -> NDArray[np.float64]:
        """The bus-node forces (n, 6) [N] of the held torque (module docstring)."""
        f = np.zeros((self.n_nodes, 6))
        if not self.torque.any():
            return f
        d = x[self.bus] - x[self.bus].mean(axis=0)
        gram = np.sum(np.einsum("ij,ij->i", d, d)) * np.eye(3) - d.T @ d
        f[self.bus, :3] = np.cross(np.linalg.solve(gram, self.torque), d)
        return f

    # -- the FlightController protocol ---------------------------------------------------
    def cycle_times(self, duration: float) -> NDArray[np.float64]:
        """``n τ_w`` (s) in (0, duration)."""
        count = int(np.ceil(duration / self.period - 1e-9)) - 1
        return self.period * np.arange(1, max(count, 0) + 1, dtype=np.float64)

    def direction(self, flight: FlightState) -> NDArray[np.float64] | None:
        """The unit target direction (orbit frame) seen from the structure, None without one."""
        return target_direction(self.target, flight.sun_position, flight.com_position)

    def act(self, t: float, state: State, flight: FlightState) -> None:
        """The MRP feedback on the target direction; the torque held until the next cycle."""
        start = _time.perf_counter()
        self.h0, self.t0 = self.momentum(t), t
        direction = self.direction(flight)
        if direction is not None:
            Q = flight.attitude
            reference = reference_attitude(self.axis, direction, Q)
            self.command = self.law.torque(attitude_error(Q, reference), Q.T @ flight.angular_velocity,
                                           Q.T @ self.h0)
            self.torque = Q @ self.command
        self.cycles_done += 1
        self.act_s += _time.perf_counter() - start

    def sample(self, t: float, state: State, flight: FlightState) -> dict[str, Any]:
        """``pointing_error``, ``wheel_torque`` and ``wheel_momentum`` (module docstring)."""
        out: dict[str, Any] = {"wheel_torque": self.command.copy(), "wheel_momentum": self.momentum(t)}
        direction = self.direction(flight)
        if direction is not None:
            out["pointing_error"] = pointing_error(flight.attitude, self.axis, direction)
        return out

    def statistics(self) -> dict[str, Any]:
        """Wheel cycles and their wall time; the feedback gains."""
        return {"pointing_cycles": self.cycles_done, "pointing_act_s": self.act_s,
                "pointing_gain_K_N_m": self.law.K,
                "pointing_gain_P_N_m_s": float(np.max(np.linalg.eigvalsh(self.law.P)))}

    def notes(self) -> list[str]:
        """No events of its own."""
        return []


def pointing_bus(scene: Scene, structure: Structure) -> PointingBus | None:
    """The wheels of a scene with ``[control.pointing]`` (None without)."""
    control = scene.control
    if control is None or control.pointing is None:
        return None
    return PointingBus(structure, control.pointing)
