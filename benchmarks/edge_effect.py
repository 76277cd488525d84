"""The thesis's edge effect (T. Sinn 2016, Fig. 3-27, Eq. 3-39…3-41) measured on the project's
own 11 × 11 × 2 lattice of ``inflate_sheet`` at its inflated gas state
(docs/modelling.md#edge-effect-of-shared-walls-fig-3-27).

    python benchmarks/edge_effect.py

The thesis inflates its cells by a nodal force per cell, ``F_node = 3/8 m R T / r`` (Eq. 3-39,
``r`` half the edge), pushing each of the cell's 8 nodes outward along its corner diagonal
(Eq. 3-40), summed at shared nodes (Eq. 3-41), against beams of one wall's properties
whatever the sharing; its cells grow from one point (§3.3.3), so a cell's edge is the
displacement difference of its ends, ``u = K⁻¹ F`` (linear).  Measured here, each by the
project's static solver (:func:`structure.solvers.static.solve_static`):

- ``thesis``: Eq. 3-41's loads, one beam per lattice edge (the thesis's model);
- ``own walls``: Eq. 3-41's loads, each cell's own 12 beams (the project's lattice, where a
  shared edge carries the beams of every cell on it: each cell's wall is its own);
- ``single walls``: Eq. 3-41's loads, each edge's beam scaled by the cell faces on it over
  two (one membrane per wall, a shared wall counted once: an estimate for an array built with
  one wall between neighbours, of the outer walls' thickness);
- ``project``: the project's own gas model, ``inflate_sheet``'s structure solved statically
  from the stowed lattice to the sections of its gas at 50 s (rest lengths ``2 r_o``).

Each reports the border ÷ centre cell height, cell (0, 5, ·) ÷ (5, 5, ·), and the in-plane
widths.  Independent checks: one cell's Eq. 3-41 vector is Eq. 3-40's; the array's summed
loads are ``π/2 (r/r_o)³`` times the consistent nodal loads of the pressure on its exterior
faces only (a wall between two cells carries none); the net force is zero; one cell stretches
each edge by ``F L / (E A)``.
"""

from __future__ import annotations

import sys
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

if TYPE_CHECKING:
    from missions.simulate.build import Structure

if __name__ == "__main__":
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))   # run as a script

from structure.cells.properties import CellProperties
from structure.geometry.frame import Frame
from structure.geometry.lattice import FACE_CORNERS, Lattice
from structure.mechanics.beams import SectionProperties
from structure.mechanics.model import StructuralModel
from structure.solvers.static import solve_static

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]

SCENE = "inflate_sheet"
#: The inflated state [s]: after the 4 s inflation, before the first pump at 100 s.
INFLATED_TIME = 50.0
#: The border and centre cells (i, j) compared, in every layer.
BORDER, CENTRE = (0, 5), (5, 5)
#: The edge-wall laws compared (module docstring).
WALLS = ("thesis", "own walls", "single walls")


def eq_3_39(gas_mass: FloatArray, gas_constant: float, temperature: FloatArray,
            half_edge: FloatArray) -> FloatArray:
    """Thesis Eq. 3-39: ``F_node = 3/8 m R_s T / r`` [N] per cell, ``r`` half its edge [m]."""
    return 0.375 * gas_mass * gas_constant * temperature / half_edge


def thesis_loads(lattice: Lattice, f_node: FloatArray) -> FloatArray:
    """Eq. 3-40 per cell, summed at shared nodes (Eq. 3-41): (n, 3) nodal forces [N].

    Each of a cell's 8 nodes gets ``F_node`` of its cell in each axis, signed away from the
    cell's centre (the sign read from the geometry, not from a table)."""
    x = lattice.frame.node_xyz
    corners = x[lattice.cell_nodes]                                     # (c, 8, 3)
    sign = np.sign(corners - corners.mean(axis=1, keepdims=True))
    forces = np.zeros_like(x)
    np.add.at(forces, lattice.cell_nodes.ravel(), (f_node[:, None, None] * sign).reshape(-1, 3))
    return forces


def exterior_pressure_loads(lattice: Lattice, pressure: float) -> FloatArray:
    """Consistent nodal loads (n, 3) [N] of a pressure [Pa] on the exterior faces only: a
    quarter of each face's force ``p A n`` at each of its corners (the check of
    :func:`thesis_loads`: a wall between two cells is not loaded)."""
    x = lattice.frame.node_xyz
    a, b, c = (x[lattice.face_nodes[:, k]] for k in (0, 1, 3))
    area = np.linalg.norm(np.cross(b - a, c - a), axis=1)
    quarter = 0.25 * pressure * area[:, None] * lattice.face_normal0
    loads = np.zeros_like(x)
    for k in range(4):
        np.add.at(loads, lattice.face_nodes[:, k], quarter)
    return loads


def edge_walls(lattice: Lattice, law: str) -> tuple[IntArray, FloatArray]:
    """The lattice's distinct edges (one element index each) and their wall factor under
    ``law`` (:data:`WALLS`): 1; the cells sharing the edge; the distinct cell faces on it ÷ 2."""
    pairs = np.sort(lattice.frame.element_nodes, axis=1)
    _, first, edge_of = np.unique(pairs, axis=0, return_index=True, return_inverse=True)
    edge_of = edge_of.ravel()
    if law == "thesis":
        return first, np.ones(first.size)
    if law == "own walls":
        return first, np.bincount(edge_of).astype(float)
    faces = lattice.cell_nodes[:, FACE_CORNERS].reshape(-1, 4)          # every cell's 6 faces
    _, face_first = np.unique(np.sort(faces, axis=1), axis=0, return_index=True)
    face_edges = np.sort(np.stack([faces[face_first], np.roll(faces[face_first], -1, axis=1)],
                                  axis=-1).reshape(-1, 2), axis=1)     # each distinct face's 4 edges
    lookup = {tuple(p): e for e, p in enumerate(pairs[first].tolist())}
    count = np.bincount([lookup[tuple(p)] for p in face_edges.tolist()], minlength=first.size)
    return first, count / 2.0


def lattice_sections(lattice: Lattice, props: CellProperties, first: IntArray,
                     walls: FloatArray) -> SectionProperties:
    """The sections of the edges ``first`` (element indices): their cell's beam, E, G and mass
    times the edge's wall factor, the rest length the lattice's edge (stress-free there)."""
    cell = lattice.element_cell[first]
    return SectionProperties(E=props.youngs_modulus[cell] * walls, G=props.shear_modulus[cell] * walls,
                             A=props.area[cell], Iy=props.inertia_y[cell], Iz=props.inertia_z[cell],
                             J=props.torsion_constant[cell],
                             L0=lattice.frame.reference_lengths[first],
                             mass=props.element_mass[cell] * walls)


def grown_from_a_point(lattice: Lattice, props: CellProperties, loads: FloatArray, law: str,
                       held: bool = True) -> FloatArray:
    """The thesis's cells grown from one point: displacements (n, 3) [m] ``u = K⁻¹ F`` of the
    linear frame of :func:`edge_walls` ``law`` under self-balanced nodal ``loads`` (n, 3) [N].

    The frame is free; ``held``: its node ``(⌈nx/2⌉, ⌈ny/2⌉, ⌈nz/2⌉)`` is held, whose rotation
    vanishes by symmetry on the lattices here (square in plane; the mid-plane for nz = 2, the
    far corner of one cell), so ``u`` is the free solution up to a translation, at a fifth of
    the cost of the six rigid-motion constraints (``held=False``) it is tested against."""
    first, walls = edge_walls(lattice, law)
    frame = Frame(lattice.frame.node_xyz, lattice.frame.element_nodes[first],
                  lattice.frame.element_frame0[first])
    sections = lattice_sections(lattice, props, first, walls)
    nodal = np.zeros((frame.n_nodes, 6))
    nodal[:, :3] = loads

    def load(t: float, x: FloatArray, v: FloatArray) -> FloatArray:
        return nodal

    nx, ny, nz = lattice.shape
    centre = [int(lattice.node_id([(nx + 1) // 2, (ny + 1) // 2, (nz + 1) // 2]))] if held else []
    model = StructuralModel(frame, lambda t: sections, formulation="linear", damping_beta=0.0,
                            loads=[load], held_nodes=centre)
    state = solve_static(model, 0.0, model.initial_state(), tol=1e-12).state
    displacement: FloatArray = state.x - frame.node_xyz
    return displacement


def cell_sizes(lattice: Lattice, x: FloatArray) -> FloatArray:
    """(c, 3) [m]: per cell and axis, the mean component along that axis of its 4 edges
    along it (``x`` node positions, or displacements from a point)."""
    n = lattice.cell_nodes
    low = np.array([[0, 2, 4, 6], [0, 1, 4, 5], [0, 1, 2, 3]])          # corners with offset 0
    step = np.array([1, 2, 4])                                           # + offset 1 on that axis
    sizes: FloatArray = np.stack([(x[n[:, low[k] + step[k]], k] - x[n[:, low[k]], k]).mean(axis=1)
                                  for k in range(3)], axis=1)
    return sizes


@dataclass(frozen=True)
class Ratios:
    """Border ÷ centre cell (:data:`BORDER`, :data:`CENTRE`) height and widths along x and y,
    the larger of the layers' deviations from 1 (the layers are mirror images); and the
    centre cell's height ÷ its x width (1: a cube)."""

    height: float
    width_x: float
    width_y: float
    centre_aspect: float


def border_over_centre(lattice: Lattice, sizes: FloatArray) -> Ratios:
    """:class:`Ratios` of the cell sizes (c, 3) of :func:`cell_sizes`."""
    per_layer = []
    for k in range(lattice.shape[2]):
        border, centre = lattice.cell_id([*BORDER, k]), lattice.cell_id([*CENTRE, k])
        per_layer.append(sizes[border] / sizes[centre])
    r = np.array(per_layer)
    width_x, width_y, height = (float(v) for v in r[np.argmax(np.abs(r - 1.0), axis=0), np.arange(3)])
    centre = sizes[lattice.cell_id([*CENTRE, 0])]
    return Ratios(height, width_x, width_y, float(centre[2] / centre[0]))


@dataclass(frozen=True)
class Sheet:
    """``inflate_sheet``'s cells at :data:`INFLATED_TIME`: their properties, the lattice at the
    inflated edge, the thesis's Eq. 3-41 loads on it, the project's structure (stowed)."""

    props: CellProperties
    lattice: Lattice
    loads: FloatArray
    structure: Structure


def inflated_sheet() -> Sheet:
    """Build ``inflate_sheet`` (missions) and its cells' state at :data:`INFLATED_TIME`."""
    from missions.api import load_scene
    from missions.simulate.build import build_structure

    built = build_structure(load_scene(SCENE))
    props = built.cells.cell_state(INFLATED_TIME)
    lattice = Lattice(built.lattice.shape, float(props.rest_length.mean()))
    f_node = eq_3_39(props.gas_mass, built.design.gas_constant, props.temperature,
                     0.5 * props.rest_length)
    return Sheet(props, lattice, thesis_loads(lattice, f_node), built)


def thesis_ratios(sheet: Sheet, law: str) -> Ratios:
    """:class:`Ratios` of the cells grown from a point by Eq. 3-41 under wall ``law``."""
    u = grown_from_a_point(sheet.lattice, sheet.props, sheet.loads, law)
    return border_over_centre(sheet.lattice, cell_sizes(sheet.lattice, u))


def project_ratios(sheet: Sheet, increments: int = 4) -> Ratios:
    """:class:`Ratios` of the project's own model: ``inflate_sheet``'s structure solved
    statically from its stowed lattice to its sections at :data:`INFLATED_TIME`."""
    model = sheet.structure.model
    stowed = model.sections(0.0)
    state = solve_static(model, INFLATED_TIME, model.initial_state(), start_sections=stowed,
                         increments=increments, tol=1e-12).state
    lattice = sheet.structure.lattice
    return border_over_centre(lattice, cell_sizes(lattice, state.x))


def measured() -> dict[str, Ratios]:
    """Every model's :class:`Ratios` (module docstring)."""
    sheet = inflated_sheet()
    out = {law: thesis_ratios(sheet, law) for law in WALLS}
    out["project"] = project_ratios(sheet)
    return out


def main() -> int:
    """Print each model's border ÷ centre ratios."""
    print(f"{SCENE} at {INFLATED_TIME:g} s: cell {BORDER} ÷ {CENTRE}, every layer")
    print(f"{'model':14s} {'height':>9s} {'width x':>9s} {'width y':>9s}   centre height ÷ width")
    for name, r in measured().items():
        print(f"{name:14s} {r.height:9.4f} {r.width_x:9.4f} {r.width_y:9.4f}   {r.centre_aspect:.4f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
