"""A cell array as a structure: lattice + cell design + gas, actuators, heat.

:class:`CellArray` turns the per-cell state at time ``t`` — gas mass from the
schedule (plus any control transfers), uniaxial actuator strains and
temperature changes — into per-element beam sections for
:class:`structure.mechanics.model.StructuralModel` (docs/modelling.md#cell-properties-from-the-gas-state,
docs/modelling.md#beam-element-and-corotational-formulation, docs/modelling.md#gas-and-actuation).
Rest lengths carry every in-structure shape change:

    L0_e = 2 r_o(m_gas) · (1 + eps_act(t)) · (1 + C_TE ΔT(t))

(thesis Eq. 3-28, the actuator strain of §4.3.3 and Eq. 3-42's thermal strain).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from numba import njit
from numpy.typing import ArrayLike, NDArray

from ..errors import CellRuptured, InvalidInput
from ..geometry.faces import face_centres
from ..geometry.lattice import Lattice
from ..mechanics.beams import SectionProperties
from .design import DEFAULT_RIGID_FACTOR, CellDesign
from .properties import CellProperties, cell_properties, ruptured_cells
from .ramps import PROFILES, ramp_fraction, ramp_profile

FloatArray = NDArray[np.float64]
#: A cell state: the cell properties, the sections, and the gas and ramp values they came from.
_CellState = tuple[CellProperties, SectionProperties, FloatArray, list[FloatArray]]
#: Cell states a :class:`CellArray` keeps: a step's end ``t`` and the ``t ± δ`` of its gas
#: power (:mod:`structure.solvers.gas_work`) are asked for in turn, each several times
#: (docs/performance.md).
KEPT_STATES = 3


@njit(cache=True)
def _gather_sections(E: FloatArray, G: FloatArray, A: FloatArray, Iy: FloatArray, Iz: FloatArray,
                     J: FloatArray, L0: FloatArray, mass: FloatArray, element_cell: NDArray[np.int64],
                     out: FloatArray) -> None:
    """``out[:, e]`` = the eight per-cell arrays at the cell ``element_cell[e]`` of each element,
    in one compiled pass instead of eight NumPy gathers at every step while the gas changes
    (see docs/performance.md)."""
    for e in range(element_cell.shape[0]):
        c = element_cell[e]
        out[0, e] = E[c]
        out[1, e] = G[c]
        out[2, e] = A[c]
        out[3, e] = Iy[c]
        out[4, e] = Iz[c]
        out[5, e] = J[c]
        out[6, e] = L0[c]
        out[7, e] = mass[c]


@dataclass
class Ramped:
    """A per-cell amount reached over ``[start, start + duration]`` along ``profile``
    (a name of :data:`structure.cells.ramps.PROFILES`, :func:`structure.cells.ramps.ramp_fraction`)."""

    cells: NDArray[np.int64]
    amount: FloatArray
    start: float
    duration: float
    profile: str = "linear"

    def __post_init__(self) -> None:
        self.cells = np.asarray(self.cells, dtype=np.int64)
        self.amount = np.broadcast_to(np.asarray(self.amount, dtype=float), self.cells.shape).copy()
        if not self.duration > 0:
            raise InvalidInput(f"duration = {self.duration} s: must be positive")
        ramp_profile(self.profile)

    def value(self, t: float) -> FloatArray:
        """The amounts at ``t`` (one per selected cell)."""
        return self.amount * float(ramp_fraction(self.profile, (t - self.start) / self.duration))

    @property
    def breakpoints(self) -> tuple[float, ...]:
        """Times (s) where the ramp's rate changes its law (its knots)."""
        return PROFILES[self.profile].knots(self.start, self.start + self.duration)


@dataclass
class UniaxialActuator(Ramped):
    """Strain (``amount``, 1; negative shortens) of the selected cells' edges along ``axis``.

    The iSEDE soft-robotic element (thesis §4.3.3, Fig. 4-59/4-61).
    """

    axis: int = 2


class ThermalLoad(Ramped):
    """Temperature change (``amount``, K) of all edges of the selected cells (thesis Eq. 3-42)."""


class CellArray:
    """Sections of a lattice's elements from the cells' state at time ``t``.

    Parameters
    ----------
    lattice : Lattice
    design : CellDesign
    gas_mass : callable ``t -> (c,)`` gas mass per cell (kg), e.g. ``GasSchedule.mass``
    actuators, thermal : :class:`UniaxialActuator` and :class:`ThermalLoad` ramps
    rigid_factor : stiffness multiplier of rigid cells
    thermal_expansion : ``C_TE`` (1/K)
    stop_on_rupture : raise :class:`CellRuptured` when a cell's inner radius
        passes ``design.rupture_radius``; otherwise the event is recorded in
        :attr:`ruptures` and the run goes on.
    """

    def __init__(self, lattice: Lattice, design: CellDesign, gas_mass: Callable[[float], FloatArray],
                 actuators: Sequence[UniaxialActuator] = (), thermal: Sequence[ThermalLoad] = (),
                 rigid_factor: float = DEFAULT_RIGID_FACTOR, stop_on_rupture: bool = True) -> None:
        self.lattice = lattice
        self.design = design
        self.gas_mass = gas_mass
        self.actuators = list(actuators)
        self.thermal = list(thermal)
        self.rigid_factor = rigid_factor
        self.stop_on_rupture = stop_on_rupture
        n = lattice.n_cells
        self._control_gas = np.zeros(n)
        self.ruptures: list[tuple[float, list[int]]] = []
        self._cache_t: float | None = None
        # the cell states last built, the latest first: the cell properties and sections,
        # and the gas and ramp values they came from; _cache_t is the time of the first
        self._recent: list[_CellState] = []
        ec, ea = lattice.element_cell, lattice.element_axis
        # For each ramp: the elements it acts on and, per element, the index of its cell
        # in the ramp's selection.
        self._targets: list[tuple[NDArray[np.intp], NDArray[np.int64]]] = []
        for ramp, axis in [(a, a.axis) for a in self.actuators] + [(th, None) for th in self.thermal]:
            slot = np.full(n, -1)
            slot[ramp.cells] = np.arange(ramp.cells.size)
            hit = slot[ec] >= 0
            if axis is not None:
                hit &= ea == axis
            self._targets.append((np.flatnonzero(hit), slot[ec[hit]]))

    def breakpoints(self) -> list[float]:
        """Times where actuator and thermal histories have kinks (s)."""
        return sorted({t for r in self.actuators + self.thermal for t in r.breakpoints})

    def cell_state(self, t: float) -> CellProperties:
        """Properties of every cell at ``t`` (cached for repeated calls at one time)."""
        return self._state(t)[0]

    def sections(self, t: float) -> SectionProperties:
        """Per-element sections at ``t`` (the :class:`StructuralModel` provider)."""
        return self._state(t)[1]

    def _state(self, t: float) -> _CellState:
        """The cell properties and sections at ``t``, computed only when the gas or a ramp
        changed: a state equal in gas and ramps to one of the last :data:`KEPT_STATES` built
        is returned as that same object."""
        if self._cache_t == t and self._recent:
            return self._recent[0]
        gas = np.asarray(self.gas_mass(t)) + self._control_gas
        ramps = [ramp.value(t) for ramp in self.actuators + self.thermal]
        for kept in self._recent:
            if np.array_equal(gas, kept[2]) and all(
                    np.array_equal(a, b) for a, b in zip(ramps, kept[3], strict=False)):
                # nothing changed since that state: the same objects, so the model's mass
                # and stiffness caches (keyed on the sections object) hold
                return self._keep(t, kept)
        props = cell_properties(gas, self.design, kind=self.lattice.cell_kind,
                                rigid_factor=self.rigid_factor)
        bad = ruptured_cells(props, self.design.rupture_radius)
        if bad.size:
            if self.stop_on_rupture:
                raise CellRuptured(bad, props.radius[bad], self.design.rupture_radius, t)
            if not self.ruptures or self.ruptures[-1][1] != bad.tolist():
                self.ruptures.append((t, bad.tolist()))
        return self._keep(t, (props, self._sections(t, props), gas, ramps))

    def _keep(self, t: float, state: _CellState) -> _CellState:
        """``state`` as the one at ``t``, first of the :data:`KEPT_STATES` kept."""
        others = [kept for kept in self._recent if kept is not state]
        self._recent = [state, *others[:KEPT_STATES - 1]]
        self._cache_t = t
        return state

    @property
    def control_gas(self) -> FloatArray:
        """Gas moved by shape control, added to the schedule (kg per cell; a read-only copy)."""
        out = self._control_gas.copy()
        out.flags.writeable = False
        return out

    def set_actuator_amount(self, index: int, amount: ArrayLike) -> None:
        """Set the final strain of actuator ``index`` (one value per selected cell, or
        a scalar); the cached cell state is rebuilt at the next call."""
        self.actuators[index].amount[:] = amount
        self._cache_t = None

    def set_control_gas(self, masses: ArrayLike) -> None:
        """Set the gas moved by shape control (kg per cell, added to the schedule);
        the cached cell state is rebuilt at the next call."""
        moved = np.asarray(masses, dtype=float)
        if moved.shape != self._control_gas.shape:
            raise InvalidInput(f"control gas needs one mass per cell {self._control_gas.shape}, "
                               f"got {moved.shape}")
        self._control_gas = moved.copy()
        self._cache_t = None
        self._recent = []

    def _sections(self, t: float, props: CellProperties) -> SectionProperties:
        """Each element's section from its cell's properties (:func:`_gather_sections`), the
        rest lengths scaled by the actuator and thermal strains."""
        rows = np.empty((8, self.lattice.element_cell.size))
        _gather_sections(props.youngs_modulus, props.shear_modulus, props.area, props.inertia_y,
                         props.inertia_z, props.torsion_constant, props.rest_length,
                         props.element_mass, self.lattice.element_cell, rows)
        E, G, A, Iy, Iz, J, L0, mass = rows
        cte = self.design.material.thermal_expansion
        for ramp, (elements, slot) in zip(self.actuators + self.thermal, self._targets, strict=False):
            scale = 1.0 if isinstance(ramp, UniaxialActuator) else cte
            L0[elements] *= 1.0 + scale * ramp.value(t)[slot]
        return SectionProperties(E=E, G=G, A=A, Iy=Iy, Iz=Iz, J=J, L0=L0, mass=mass)

    def top_face_centres(self, x: FloatArray) -> FloatArray:
        """Centres (c_top, 3) of the ``+z`` faces of the top-layer cells, ordered by cell id."""
        faces = self.lattice.faces_on("+z")
        order = np.argsort(self.lattice.face_cell[faces])
        return face_centres(x, self.lattice.face_nodes[faces[order]])
