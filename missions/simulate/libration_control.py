"""Attitude by shape in orbit: a cell beam damps its pitch libration by inflating and venting
its cells (issue 19, item 7; docs/control.md#attitude-by-shape-libration-damping).

A :class:`missions.simulate.flight_control.FlightController` of the orbit-coupled run.  At
each control cycle ``t_j = j τ`` it

1. senses the pitch libration from the flight state: ``θ = ψ`` of
   :func:`missions.simulate.attitude.rsw_angles` (rad; the in-plane angle of the lattice x
   axis from the local vertical R, positive about the orbit normal W = r × v/|r × v|, the
   sense of the orbital motion) and ``θ̇ = ω·Ŵ − n`` (rad/s), with ``ω`` the body rate
   (orbit frame) and ``n = |r × v|/|r|²`` the rate of the RSW axes (the mean motion of the
   circular orbit);
2. commands the relative inertia rate ``İ/I = k θ̇/n`` with ``k = gain · n``, saturated at
   ``±limit · n`` (:func:`structure.control.libration.libration_rate_command`); divides it by
   the cells' exponent ``d ln I/d ln L = 2 + 3 (m + m_s)/(m_wall + m)``
   (:func:`~structure.control.libration.cell_inertia_exponent`) to get the relative length
   rate ``L̇/L``;
3. moves gas into each cell ``i`` at the rate ``ṁ_i = 3 (m_i + m_s) L̇/L`` (kg/s)
   (:func:`~structure.control.libration.cell_gas_rate`) from a central tank at the centre of
   mass, which loses ``Σ ṁ_i``: cells + tank is conserved to round-off.  The rate is held
   over the cycle (a zero-order hold of the valves' rate), so each cell's gas is a linear
   ramp in time: :class:`HeldGasRate` adds it to the gas schedule of
   :class:`structure.cells.array.CellArray`, and the gas moved up to a cycle time goes into
   its control gas (:meth:`~structure.cells.array.CellArray.set_control_gas`).  A ramp, not
   a step, of the rest lengths: a step of the gas would set the 12 m beam ringing axially
   at millimetres, which the adaptive integrator then resolves in small steps (see
   docs/performance.md).

Each cell's gas over the cycle, ``Δm_i = ṁ_i τ``, is clipped so that its edge ends the
cycle within ``length_bounds`` of the initial edge ``L_ref``: with ``L ∝ (m + m_s)^(1/3)``
(exact at the set pressure), ``(m_i + m_s)((b L_ref/L_i)³ − 1)`` for the bounds ``b``, the
exact form of :func:`~structure.control.libration.guard_length_rate` with the horizon ``τ``
(its linear form ``(b L_ref − L)/(L τ)`` would pass the lower bound: ``L`` is concave in
``m``).  The tank starts with the gas that grows every cell to the upper bound,
``Σ (m_i + m_s)(b_max³ − 1)``, so it never runs dry.  The tank is bookkeeping: at the
centre of mass it adds nothing to the pitch inertia.  The structural model carries the
cells' gas at the nodes' velocity, so the gas mass itself exchanges no angular momentum
there; with the gas 0.3 % of the leo_beam cell the realised ``İ/I`` is ``2/2.0085`` of the
command (docs/control.md).
"""

from __future__ import annotations

import math
import time as _time
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from missions.simulate.attitude import rsw_angles, rsw_rows
from structure.control.libration import (
    amplitude_from_energy,
    cell_gas_rate,
    cell_inertia_exponent,
    libration_energy,
    libration_rate_command,
)
from structure.errors import InvalidInput

if TYPE_CHECKING:
    from missions.scenario.loading import Scene
    from missions.simulate.build import Structure
    from missions.simulate.flight_control import FlightState
    from structure.cells.array import CellArray
    from structure.cells.design import CellDesign
    from structure.mechanics.model import State


@dataclass(frozen=True)
class LibrationSettings:
    """The law's settings (the scene's ``[orbit.libration]``, :func:`libration_controller`).

    Attributes
    ----------
    gain : float
        ``k/n`` (dimensionless, ≥ 0): ``İ/I = gain · θ̇``; small librations decay at
        ``gain · n/2`` (1/s).
    limit : float
        Largest ``|İ/I|`` in units of ``n`` (dimensionless, > 0; the valves' reach).
    cycle : float
        Control period ``τ``, s: the gas is moved at ``τ, 2τ, ...``.
    length_bounds : tuple of float
        Bounds of the cells' edge as fractions of its initial value, e.g. ``(0.98, 1.02)``.
    """

    gain: float
    limit: float
    cycle: float
    length_bounds: tuple[float, float]

    def __post_init__(self) -> None:
        lo, hi = self.length_bounds
        if not (math.isfinite(self.gain) and self.gain >= 0.0):
            raise InvalidInput(f"gain must be finite and >= 0, got {self.gain!r}")
        for name, value in (("limit", self.limit), ("cycle", self.cycle)):
            if not (math.isfinite(value) and value > 0.0):
                raise InvalidInput(f"{name} must be positive and finite, got {value!r}")
        if not 0.0 < lo <= 1.0 <= hi:
            raise InvalidInput(f"length_bounds must hold 1 with 0 < low <= 1 <= high, got {lo}, {hi}")


@dataclass(frozen=True)
class PitchState:
    """The pitch libration sensed from a :class:`FlightState`: ``theta`` (rad) about the
    orbit normal from the local vertical, ``theta_dot`` (rad/s) against the RSW axes,
    ``mean_motion`` ``n = |r × v|/|r|²`` (rad/s) of the RSW axes."""

    theta: float
    theta_dot: float
    mean_motion: float

    @property
    def amplitude(self) -> float:
        """``θ_a = arcsin(sqrt(2E/(3n²)))`` (rad) of the energy ``E = ½θ̇² + (3/2)n² sin²θ``
        (:func:`structure.control.libration.amplitude_from_energy`); NaN above the separatrix."""
        energy = libration_energy(self.theta, self.theta_dot, self.mean_motion)
        return float(amplitude_from_energy(energy, self.mean_motion))


def sense_pitch(flight: FlightState) -> PitchState:
    """``θ``, ``θ̇`` and ``n`` of the module docstring, step 1, from the COM state and the
    best-fit attitude and body rate of ``flight``."""
    r, v = flight.com_position, flight.com_velocity
    h = np.cross(r, v)
    rate = float(np.linalg.norm(h) / np.dot(r, r))
    rows = rsw_rows(r, v)
    theta = float(rsw_angles(flight.attitude, rows)[2])
    theta_dot = float(np.dot(flight.angular_velocity, rows[2])) - rate
    return PitchState(theta, theta_dot, rate)


class HeldGasRate:
    """A cell array's gas provider ``t -> (c,)`` (kg): the gas ``schedule(t)`` plus a rate
    ``rate`` (c,) [kg/s] held from ``start`` (s) for at most ``span`` (s):
    ``schedule(t) + rate · min(max(t − start, 0), span)``."""

    def __init__(self, schedule: Callable[[float], NDArray[np.float64]], cells: int) -> None:
        self.schedule = schedule
        self.rate = np.zeros(cells)
        self.start = 0.0
        self.span = 0.0

    def moved(self, t: float) -> NDArray[np.float64]:
        """Gas moved into each cell since ``start`` up to ``t`` (s), kg."""
        gas: NDArray[np.float64] = self.rate * min(max(t - self.start, 0.0), self.span)
        return gas

    def __call__(self, t: float) -> NDArray[np.float64]:
        gas: NDArray[np.float64] = np.asarray(self.schedule(t), dtype=float) + self.moved(t)
        return gas


class LibrationController:
    """The libration-damping controller of the module docstring (a ``FlightController``).

    Parameters
    ----------
    cells : structure.cells.array.CellArray
        The beam's cells; the controller owns their control gas and wraps their gas
        schedule in a :class:`HeldGasRate` (``cells.gas_mass``).
    design : structure.cells.design.CellDesign
        Their design (wall volume and mass, set state).
    settings : LibrationSettings
    tank_gas : float, optional
        Gas in the tank at the start, kg; default the gas that grows every cell to the upper
        length bound (module docstring).
    """

    def __init__(self, cells: CellArray, design: CellDesign, settings: LibrationSettings,
                 tank_gas: float | None = None) -> None:
        self.cells, self.settings = cells, settings
        gas = np.asarray(cells.cell_state(0.0).gas_mass, dtype=float)
        #: gas of the wall volume at the set state ``m_s`` (kg) and the wall mass (kg)
        self.wall_gas = float(design.gas_mass_for_volume(design.wall_volume()))
        self.wall_mass = design.material.density * design.wall_volume()
        #: the cells' mean edge at the start (m): the reference of the length bounds
        self.edge0 = float(np.mean(cells.cell_state(0.0).rest_length))
        grow = (gas + self.wall_gas) * (settings.length_bounds[1] ** 3 - 1.0)
        self.tank0 = float(np.sum(grow)) if tank_gas is None else float(tank_gas)
        #: tank gas (kg) and gas moved in or out of the cells (kg, summed magnitudes) up to
        #: the last cycle time
        self.tank, self.moved = self.tank0, 0.0
        self.held = HeldGasRate(cells.gas_mass, gas.size)
        cells.gas_mass = self.held
        #: the command in effect: ``İ/I`` and ``L̇/L`` (1/s)
        self.inertia_rate = 0.0
        self.length_rate = 0.0
        self.cycles = 0
        self.wall_s = 0.0

    def cycle_times(self, duration: float) -> NDArray[np.float64]:
        """``τ, 2τ, ...`` in (0, duration) (s): the last cycle before the end acts."""
        tau = self.settings.cycle
        count = math.ceil(duration / tau - 1e-9) - 1
        return tau * np.arange(1, max(count, 0) + 1, dtype=np.float64)

    def act(self, t: float, state: State, flight: FlightState) -> None:
        """Sense ``θ̇`` at ``t`` (s), command the law and move the cycle's gas (module docstring)."""
        start = _time.perf_counter()
        s = self.settings
        pitch = sense_pitch(flight)
        props = self.cells.cell_state(t)
        gas = np.asarray(props.gas_mass, dtype=float)
        n = pitch.mean_motion
        self.inertia_rate = libration_rate_command(pitch.theta_dot, n, s.gain * n, s.limit * n)
        exponent = cell_inertia_exponent(float(np.mean(gas)), self.wall_gas, self.wall_mass)
        fill = gas + self.wall_gas
        room = [fill * ((b * self.edge0 / props.rest_length) ** 3 - 1.0) for b in s.length_bounds]
        rate = [cell_gas_rate(self.inertia_rate / exponent, m, self.wall_gas) for m in gas]
        step = np.clip(np.array(rate) * s.cycle, room[0], room[1])
        self.length_rate = float(np.mean(step / (3.0 * fill * s.cycle)))
        done = self.held.moved(t)                  # the last cycle's gas, now in the cells
        self.tank -= float(np.sum(done))
        self.moved += float(np.sum(np.abs(done)))
        self.cells.set_control_gas(self.cells.control_gas + done)
        self.held.rate = step / s.cycle
        self.held.start, self.held.span = t, s.cycle
        self.cycles += 1
        self.wall_s += _time.perf_counter() - start

    def sample(self, t: float, state: State, flight: FlightState) -> dict[str, Any]:
        """``libration_pitch`` (rad), ``libration_pitch_rate`` (rad/s), ``libration_amplitude``
        (rad), the command in effect ``libration_inertia_rate`` and ``libration_length_rate``
        (1/s), ``tank_gas_mass`` and ``gas_moved_total`` (kg) at ``t`` (s)."""
        pitch = sense_pitch(flight)
        ramp = self.held.moved(t)
        return {"libration_pitch": pitch.theta, "libration_pitch_rate": pitch.theta_dot,
                "libration_amplitude": pitch.amplitude,
                "libration_inertia_rate": self.inertia_rate,
                "libration_length_rate": self.length_rate,
                "tank_gas_mass": self.tank - float(np.sum(ramp)),
                "gas_moved_total": self.moved + float(np.sum(np.abs(ramp)))}

    def statistics(self) -> dict[str, Any]:
        """``libration_control_cycles`` and the wall time (s) spent in :meth:`act`."""
        return {"libration_control_cycles": self.cycles, "libration_control_s": self.wall_s}

    def notes(self) -> list[str]:
        """No events of its own."""
        return []


def libration_controller(scene: Scene, structure: Structure) -> LibrationController | None:
    """The controller of ``[orbit.libration]`` flying ``structure``, or None without it (a
    :data:`missions.simulate.flight_hook.ControllerFactory`)."""
    table = None if scene.orbit is None else scene.orbit.libration
    if table is None:
        return None
    settings = LibrationSettings(table.gain, table.limit, table.period,
                                 (table.length_min, table.length_max))
    return LibrationController(structure.cells, structure.design, settings)
