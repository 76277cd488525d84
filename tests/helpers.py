"""Shared builders for the structural-core tests: uniform beam chains and inflated cell lattices.

Material and cell design follow the brief's silicone-like cell (structure/cells/design.py
CellDesign): E = 1.5 MPa, nu = 0.49, rho = 1030 kg/m3, 1 mm wall at a 15 cm
reference radius, 100 Pa, 293 K.  Imported by the tests as ``from helpers import ...``
(pytest puts the tests folder on ``sys.path``: it has no ``__init__.py``); the fixtures
are in conftest.py.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from structure.cells.array import CellArray
from structure.cells.design import CellDesign, CellMaterial
from structure.cells.gas import GasSchedule
from structure.factory import build_cell_structure
from structure.geometry.frame import chain
from structure.geometry.lattice import Lattice
from structure.kinds import kind_codes
from structure.mechanics.beams import SectionProperties
from structure.mechanics.model import StructuralModel

MATERIAL = CellMaterial.from_poisson(1.5e6, 0.49, 1030.0)
DESIGN = CellDesign(MATERIAL, wall_thickness=1e-3, reference_radius=0.15, pressure=100.0,
                    temperature=293.0)
#: Gas mass that fills a cell to its 15 cm reference radius (kg).
INFLATED_GAS = float(DESIGN.gas_mass_for_radius(DESIGN.reference_radius))


def uniform_sections(n_elements: int, *, E: float = 70e9, G: float = 26e9, A: float = 1e-4,
                     Iy: float = 1e-9, Iz: float = 1e-9, J: float = 2e-9, L0: float = 0.1,
                     mass: float = 0.027) -> SectionProperties:
    """Identical :class:`SectionProperties` for ``n_elements`` elements (SI)."""
    fields = dict(E=E, G=G, A=A, Iy=Iy, Iz=Iz, J=J, L0=L0, mass=mass)
    return SectionProperties(**{k: np.full(n_elements, float(v)) for k, v in fields.items()})


def chain_model(n_elements: int, length: float, *, held: Sequence[int] = (0,),
                axis: Sequence[float] = (1.0, 0.0, 0.0), loads: Iterable[Any] = (),
                mass_model: str = "lumped", formulation: str = "corotational",
                damping_beta: float = 0.0, **section: float) -> StructuralModel:
    """A straight uniform chain of ``n_elements`` beams of total ``length`` (m).

    ``section`` overrides the keyword properties of :func:`uniform_sections` (``L0`` and
    ``mass`` are per element; by default ``L0`` is the element length).
    """
    frame = chain(n_elements, length, axis=axis)
    section.setdefault("L0", length / n_elements)
    p = uniform_sections(n_elements, **section)
    return StructuralModel(frame, lambda t: p, formulation=formulation, mass=mass_model,
                           damping_beta=damping_beta,
                           held_nodes=held, loads=list(loads))


def cell_structure(shape: tuple[int, int, int], *, gas: Iterable[Any] | None = None,
                   initial_gas: float = INFLATED_GAS, design: CellDesign = DESIGN,
                   actuators: Sequence[Any] = (), kinds: Any = None, held: Sequence[int] = (),
                   damping_beta: float = 0.0,
                   mass_model: str = "lumped") -> tuple[Lattice, CellArray, StructuralModel]:
    """Lattice, :class:`CellArray` and :class:`StructuralModel` of a cell array.

    The cells hold ``initial_gas`` (kg each; default: inflated to the reference
    radius) plus what the ``gas`` schedule components add; the lattice's edge is
    the mean rest length of that initial state, as ``missions.simulate.build`` builds it.
    """
    n_cells = int(np.prod(shape))
    schedule = GasSchedule(n_cells, gas or (), initial_mass=initial_gas,
                           kind=kind_codes(kinds, n_cells))
    built = build_cell_structure(shape, design, schedule, actuators=actuators, held=held,
                                 stop_on_rupture=True, centred=False, mass=mass_model,
                                 damping_beta=damping_beta)
    return built.lattice, built.cells, built.model


def rotation_about(axis: ArrayLike, angle: float) -> NDArray[np.float64]:
    """Rotation matrix of ``angle`` (rad) about ``axis`` (Rodrigues, written out independently)."""
    n = np.asarray(axis, dtype=float)
    n = n / np.linalg.norm(n)
    K = np.array([[0.0, -n[2], n[1]], [n[2], 0.0, -n[0]], [-n[1], n[0], 0.0]])
    return np.eye(3) + np.sin(angle) * K + (1.0 - np.cos(angle)) * K @ K


class RecordingStream:
    """A stderr stand-in that records what is written (``text``) and says whether it is a
    terminal (``tty``): the progress bar's stream in the CLI and progress tests."""

    def __init__(self, tty: bool) -> None:
        self.tty, self.text = tty, ""

    def isatty(self) -> bool:
        return self.tty

    def write(self, text: str) -> None:
        self.text += text

    def flush(self) -> None:
        pass
