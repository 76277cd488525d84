"""Controllers that act inside an orbit-coupled run (issue 19: controlled flight).

A :class:`FlightController` is called by :class:`missions.simulate.coupling.OrbitSimulation`
at its control-cycle times, which are stops of the run: the structure is integrated up to
the cycle time, the controller senses the :class:`FlightState` there and actuates (moves
gas between cells through :meth:`structure.cells.array.CellArray.set_control_gas`, or sets
a torque that its own loads apply), and the run goes on from the same state.  At every
output time it adds its variables to the sample.  Every controller of a scene follows
this one interface, so shape control, pointing and attitude by shape compose.

:mod:`missions.simulate.flight_hook` runs them (:class:`missions.simulate.flight_hook.ControllerHook`)
and builds a scene's own from :data:`missions.simulate.flight_hook.FACTORIES`; others are
passed to :class:`missions.simulate.coupling.OrbitSimulation` as ``controllers``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Protocol

if TYPE_CHECKING:
    import numpy as np
    from numpy.typing import NDArray

    from structure.mechanics.model import State


@dataclass(frozen=True)
class FlightState:
    """What a controller senses at time ``t`` (s), all SI, orbit frame unless said.

    ``com_position`` and ``com_velocity`` (3,) [m, m/s] of the structure's centre of mass
    about the primary; ``sun_position`` (3,) [m] of the Sun relative to the centre of mass,
    or None for a scene without a Sun; ``attitude`` (3, 3) the best-fit rotation of the
    structure's body axes to the orbit frame (mass-weighted, Horn's method); ``angular_velocity``
    (3,) [rad/s] of the body axes, orbit frame; ``illuminated_fraction`` (f,) [-] of each
    exterior face (shadow model), or None without a Sun.
    """

    t: float
    com_position: NDArray[np.float64]
    com_velocity: NDArray[np.float64]
    sun_position: NDArray[np.float64] | None
    attitude: NDArray[np.float64]
    angular_velocity: NDArray[np.float64]
    illuminated_fraction: NDArray[np.float64] | None


class FlightController(Protocol):
    """One controller of an orbit-coupled run."""

    def cycle_times(self, duration: float) -> NDArray[np.float64]:
        """The times (s) in (0, duration] at which :meth:`act` is called."""
        ...

    def act(self, t: float, state: State, flight: FlightState) -> None:
        """Sense at ``t`` (s) from the structure ``state`` and ``flight``, then actuate."""
        ...

    def sample(self, t: float, state: State, flight: FlightState) -> dict[str, Any]:
        """The controller's dataset variables at an output time ``t`` (s)."""
        ...

    def statistics(self) -> dict[str, Any]:
        """Counts and costs for the run's attributes (cycles, wall time spent)."""
        ...

    def notes(self) -> list[str]:
        """Lines for the run summary: events the analyst should know of ([] if none)."""
        ...
