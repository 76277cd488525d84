"""The thesis's numbered results of chapters 3 and 4 (T. Sinn, *Smart Deployable Space
Structures*, PhD thesis, University of Strathclyde, 2016), each with the measure that gives
the project's value (:mod:`benchmarks.thesis_runs`): the rows of ``docs/thesis.md``
(:mod:`benchmarks.thesis_table`).

The thesis values are typed here with their reference (figure, table, equation or
section); the project's values are never typed: each row's ``measure`` runs a scene (or
calls the code) and reads the number.  A reason with ``{name}`` fields is filled with the
facts the measure returns.  Rows marked ``expensive`` run scenes of more than about 10 s
and are computed only with ``--expensive``.
"""

from __future__ import annotations

import numpy as np
from scipy.integrate import quad

from benchmarks.edge_effect import measured
from benchmarks.thesis_runs import (
    Measured,
    Row,
    Runs,
    final_error_largest,
    initial_error_thesis_convention,
    optics_at,
)
from structure.cells.design import AIR_GAS_CONSTANT, gas_mass_for_volume, mylar_balloon
from structure.geometry.lattice import Lattice


def balloon_volume(a: float) -> float:
    """Volume [m³] of the Mylar balloon of disc radius ``a`` [m] (structure.cells.design):
    the meridian z'(x) = x²/√(r⁴ − x⁴) (Paulsen 1994) gives V = 2π r³ ∫₀¹ u⁴/√(1 − u⁴) du."""
    r = float(mylar_balloon(a)[0])
    integral = quad(lambda u: u ** 4 / np.sqrt(1.0 - u ** 4), 0.0, 1.0)[0]
    return 2.0 * np.pi * r ** 3 * integral


def balloon_diameter(runs: Runs) -> Measured:
    """Inflated diameter [cm] of the 14.5 cm disc pair, and what the thesis's pair implies."""
    r, tau = (float(v) for v in mylar_balloon(0.0725))
    return 2e2 * r, {"literal": 7.25 * 1.3110, "thesis_ratio": 6.46 / 10.78, "ratio": tau / (2 * r),
                     "deficit": 1.0 - 0.1078 / (2 * r)}


def single_cell_gas(runs: Runs) -> Measured:
    """Gas [kg] at the 0.25 m radius, and the pressure that 0.01 kg would need there [kPa]."""
    ds = runs("single_cell")
    mass = float(np.interp(0.25, ds.sample_cell_radius.values, ds.sample_gas_mass.values))
    implied = 0.01 * AIR_GAS_CONSTANT * 293.0 / (4.0 / 3.0 * np.pi * 0.25 ** 3)
    return mass, {"implied_kpa": implied / 1e3, "ratio": implied / 100.0}


def single_cell_frequency(runs: Runs, radius: float | None) -> Measured:
    """First eigenfrequency [Hz] at ``radius`` (None: stowed); the wall modulus [kPa] that would
    give the thesis's 0.35 Hz there (f ∝ √E at fixed geometry and mass)."""
    ds = runs("single_cell")
    f = ds.sample_first_frequency.values
    value = float(f[0] if radius is None else np.interp(radius, ds.sample_cell_radius.values, f))
    return value, {"modulus_kpa": 1.5e3 * (0.35 / value) ** 2}


def fold(runs: Runs, estimate: bool) -> Measured:
    """Cells for a 180° fold at ±20 % on the 16-cell strip: simulated, or the plane-section one;
    the simulated fold angle ÷ the plane-section one."""
    ds = runs("fold_strip").sel(cell_count=16, strain=0.2)
    if estimate:
        return float(16 * np.pi / ds.fold_angle_estimate)
    return float(ds.cells_for_half_turn), {"factor": float(ds.fold_angle / ds.fold_angle_estimate)}


def isede(runs: Runs, combination: str, relative: bool = True) -> float:
    """|y| of the free end for an actuator combination, ÷ actuator 1's (or in mm)."""
    ds = runs("isede_beam")
    y = dict(zip(ds.actuators.values, np.abs(ds.tip_displacement.values[:, 1]), strict=True))
    return float(y[combination] / y["100"] if relative else y[combination] * 1e3)


def valve(runs: Runs, architecture: str, field: str) -> float:
    """A valve_colony count (``valves`` or ``gas_drawn``) of one architecture."""
    return float(runs("valve_colony")[field].sel(architecture=architecture))


def edge_effect(runs: Runs) -> Measured:
    """Border ÷ centre cell height of inflate_sheet's structure solved statically at its gas at
    50 s (benchmarks/edge_effect.py), and the thesis's nodal-force model's on the same lattice."""
    ratios = measured()
    return ratios["project"].height, {"thesis": ratios["thesis"].height,
                                      "single": ratios["single walls"].height}


def com_deviation(runs: Runs, scene: str) -> float:
    """Largest |COM deviation| [m] from the reference orbit over the run."""
    return float(np.linalg.norm(runs(scene).com_deviation.values, axis=1).max())


def lattice_counts(shape: tuple[int, int, int], what: str) -> float:
    """Nodes or distinct edges (node pairs) of a lattice (structure.geometry.lattice)."""
    frame = Lattice(shape, 1.0).frame
    if what == "nodes":
        return float(frame.n_nodes)
    return float(len(np.unique(np.sort(frame.element_nodes, axis=1), axis=0)))


def fourth_cell(_: Runs) -> float:
    """Corners of cell 4 (1-based) of the 2×2×2 lattice among the thesis's nodes 5, 6, 8, 9,
    14, 15, 17, 18 (1-based)."""
    ours = set((Lattice((2, 2, 2), 1.0).cell_nodes[3] + 1).tolist())
    return float(len(ours & {5, 6, 8, 9, 14, 15, 17, 18}))


_SC = "`missions run single_cell`"
#: inflate_sheet cut to the thesis's LS-DYNA array: 5×5×2 cells inflated in 4 s, 10 s in all.
_SMALL = ("structure.cells=[5,5,2]", 'scene.duration="10 s"',
          'schedule=[{kind="inflate", duration="4 s", profile="linear"}]')
_FAR = ("the thesis's 'deviation' is an artefact of its integration (RK45 at rtol 1e-3 on "
        "absolute coordinates, `benchmarks/thesis_leo_rk45.py`); ours is the beam's real "
        "extended-body effect against the same orbit without it")
_NM = "no scene: issue 21 §3 (fixed-surface film cells are not built)"

ROWS: tuple[Row, ...] = (
    Row("3.2.1", "§3.2.1", "cell volume, inflated ÷ stored", "", 9.0, "300–900 %", "single_cell",
        f"{_SC}: `(sample_edge_length[-1]/sample_edge_length[0])³`",
        lambda runs: float((runs("single_cell").sample_edge_length.values[-1]
                            / runs("single_cell").sample_edge_length.values[0]) ** 3),
        "our stowed cell is a solid ball of its wall (1 mm at 15 cm): from it to the 0.25 m rupture "
        "radius the volume grows {value:.0f}×; the thesis's 300–900 % is the silicone's elongation "
        "(§4.2.3: 900 %), not a volume of our model", tolerance=0.5),
    Row("3-8", "Fig. 3-8, §3.2.4", "cells for a 180° fold at 20 % actuation", "cells", 16.0, "16",
        "fold_strip", "`missions run fold_strip`: `cells_for_half_turn` (16 cells, ±20 %)",
        lambda runs: fold(runs, False),
        "the thesis counts pin joints (plane sections, θ = N Δε/2); our edges also bend, and the strip "
        "folds {factor:.2f} of that, as the rigid-joint factor 1/(1 + 2I/AL²) says "
        "(docs/modelling.md#fold-strips)"),
    Row("3-8e", "Fig. 3-8, §3.2.4", "the same, plane-section estimate 2π/(2·0.2)", "cells", 16.0, "16",
        "fold_strip", "`missions run fold_strip`: 16 π / `fold_angle_estimate` (16 cells, ±20 %)",
        lambda runs: fold(runs, True), "the thesis rounds 15.7 up to whole cells"),
    Row("3-9", "Fig. 3-9", "180° fold height, colour scale", "mm", 200.0, "0–200 mm", "fold_strip",
        "`missions run fold_strip`: `fold_height_map`", None,
        "the figure's axes (actuation range, cell lengths) are not stated in the text, so its scale "
        "cannot be placed; fold_strip's `fold_height_map` gives the same map for 1–30 cm cells"),
    Row("3.3a", "§3.3", "diagonal of the 10 cm × 10 cm face", "cm", 14.5, "14.5 cm", "—",
        "`√2 × 10 cm`", lambda runs: float(np.sqrt(2.0) * 10.0),
        "the diagonal of a 10 cm square is {value:.1f} cm: the thesis rounds up"),
    Row("3-1", "Eq. 3-1, §3.3", "trapped gas for 500 cm³ at 100 Pa, 293 K", "kg", 595e-9, "595e-9 kg",
        "—", "`structure.cells.design.gas_mass_for_volume(100, 5e-4, 287.05, 293)`",
        lambda runs: float(gas_mass_for_volume(100.0, 5e-4, AIR_GAS_CONSTANT, 293.0)),
        "with the specific gas constant of air; the thesis calls R the Boltzmann constant",
        tolerance=0.01),
    Row("3-2", "Eq. 3-2", "Mylar balloon coefficient 1.3110", "", 1.3110, "d_MB = 1.3110 r_MB", "—",
        "`1/mylar_balloon(1)[0]` (disc radius over inflated radius)",
        lambda runs: float(1.0 / mylar_balloon(1.0)[0]),
        "reproduced as disc radius ÷ inflated radius (Mladenov & Oprea 2003): the thesis prints the "
        "relation inverted", tolerance=1e-4),
    Row("3-3", "Eq. 3-3", "Mylar balloon thickness coefficient 1.1981", "", 1.1981, "t_MB = 1.1981 r_MB",
        "—", "`tau/r` of `mylar_balloon(1)`",
        lambda runs: float(mylar_balloon(1.0)[1] / mylar_balloon(1.0)[0]),
        "reproduced as thickness ÷ inflated radius", tolerance=1e-4),
    Row("3.3b", "§3.3", "inflated diameter of the 14.5 cm disc pair", "cm", 10.78, "10.78 cm", "—",
        "`2 mylar_balloon(7.25 cm)[0]`", balloon_diameter,
        "10.78 cm follows from neither reading of Eq. 3-2 (7.25 cm × 1.3110 = {literal:.2f} cm); with "
        "t_MB = 6.46 cm it is self-consistent (τ/d = {thesis_ratio:.3f}, ours {ratio:.3f}) for an "
        "inflated radius {deficit:.1%} below Mladenov's", tolerance=0.02),
    Row("3.3c", "§3.3", "inflated thickness of the 14.5 cm disc pair", "cm", 6.46, "6.46 cm", "—",
        "`mylar_balloon(7.25 cm)[1]`", lambda runs: float(1e2 * mylar_balloon(0.0725)[1]),
        "as the diameter", tolerance=0.02),
    Row("3.3d", "§3.3", "volume of the inflated 14.5 cm cell (LS-DYNA)", "cm³", 500.0, "roughly 500 cm³",
        "—", "Mylar balloon volume of `mylar_balloon(7.25 cm)` (Paulsen 1994)",
        lambda runs: balloon_volume(0.0725) * 1e6, "'roughly': within 10 %", tolerance=0.1),
    Row("3-10", "Fig. 3-10, 3-11", "LS-DYNA single cell: mass, pressure, volume over the 1 s inflation",
        "", None, "triangular inflow, ~500 cm³", "—", "—", None, _NM),
    Row("3.3e", "§3.3", "LS-DYNA run time, 5×5×2 cells over 10 s", "s", 86400.0, "at least a full day",
        "inflate_sheet", "`missions run inflate_sheet` with `--set` " + ", ".join(f"`{o}`" for o in _SMALL)
        + ": `wall_time[-1]`",
        lambda runs: float(runs("inflate_sheet", _SMALL).wall_time.values[-1]),
        "a beam lattice on 2 shared cores against shell elements with control volumes; wall time "
        "varies with the machine's load", expensive=True),
    Row("3.3f", "§3.3", "nodes of a 5×5×5 array", "nodes", 108.0, "108", "—",
        "`Lattice((5, 5, 5)).frame.n_nodes`",
        lambda runs: (lattice_counts((5, 5, 5), "nodes"), {"small": lattice_counts((5, 5, 2), "nodes")}),
        "the thesis's own formula (n+1)³ gives {value:.0f}; its 108 is the 5×5×2 count ({small:.0f})"),
    Row("3-13n", "Fig. 3-13", "nodes of two joined cells", "nodes", 12.0, "12", "—",
        "`Lattice((2, 1, 1)).frame.n_nodes`", lambda runs: lattice_counts((2, 1, 1), "nodes")),
    Row("3-13b", "Fig. 3-13", "beam elements of two joined cells", "beams", 20.0, "20", "—",
        "distinct node pairs of `Lattice((2, 1, 1)).frame.element_nodes`",
        lambda runs: (lattice_counts((2, 1, 1), "beams"),
                      {"elements": float(Lattice((2, 1, 1), 1.0).frame.n_elements)}),
        "as distinct edges: the project keeps one element per cell edge, so the 4 shared edges are two "
        "parallel elements (each cell's own wall), {elements:.0f} in all"),
    Row("3-16n", "Fig. 3-16", "nodes of the 2×2×2 array", "nodes", 27.0, "27", "—",
        "`Lattice((2, 2, 2)).frame.n_nodes`", lambda runs: lattice_counts((2, 2, 2), "nodes")),
    Row("3-16c", "Fig. 3-16", "4th cell's nodes 5, 6, 8, 9, 14, 15, 17, 18 (matches)", "of 8", 8.0, "8",
        "—", "`Lattice((2, 2, 2)).cell_nodes[3] + 1`", fourth_cell),
    Row("3.3.1", "§3.3.1", "matrix size of one 8-node cell", "DOF", 48.0, "48 × 48", "—",
        "`Lattice((1, 1, 1)).frame.n_dof`", lambda runs: float(Lattice((1, 1, 1), 1.0).frame.n_dof)),
    Row("3-24", "Fig. 3-24", "gas mass at the 0.25 m cell radius", "kg", 0.01, "0.01 kg", "single_cell",
        f"{_SC}: `sample_gas_mass` at `sample_cell_radius` = 0.25 m", single_cell_gas,
        "0.01 kg of air fills a 0.25 m sphere at 293 K only at {implied_kpa:.1f} kPa, {ratio:.0f}× the "
        "thesis's own 100 Pa (Eq. 3-1). Its radius is the balance of the nodal force Eq. 3-39 "
        "(∝ m_gas/r) with its beam stiffness, not the constant pressure of its Eq. 3-25, so its gas "
        "scales with its unstated wall stiffness; we hold 100 Pa (Eq. 3-25)"),
    Row("3-24r", "Fig. 3-24, §3.3.2", "largest (rupture) cell radius", "m", 0.25, "0.25 m", "single_cell",
        f"{_SC}: `sample_cell_radius[-1]`",
        lambda runs: float(runs("single_cell").sample_cell_radius.values[-1]), tolerance=1e-6),
    Row("3-25i", "Fig. 3-25", "first eigenfrequency, inflated (0.25 m)", "Hz", 0.35, "~0.3–0.4 Hz",
        "single_cell", f"{_SC}: `sample_first_frequency` at 0.25 m",
        lambda runs: single_cell_frequency(runs, 0.25),
        "the thesis states no wall material; ours (E = 1.5 MPa silicone, 1 mm) would need "
        "E ≈ {modulus_kpa:.0f} kPa for 0.35 Hz; the trend, falling with inflation, is the same"),
    Row("3-25s", "Fig. 3-25", "first eigenfrequency, stored", "Hz", 1.5, "~1–2 Hz", "single_cell",
        f"{_SC}: `sample_first_frequency[0]`", lambda runs: single_cell_frequency(runs, None),
        "our stowed cell is a solid rubber ball of the wall volume, a short stiff cube"),
    Row("3-28", "Fig. 3-28, §3.3.3", "nodes of the 11×11×2 array", "nodes", 432.0, "432", "inflate_sheet",
        "`missions run inflate_sheet`: size of `node`",
        lambda runs: float(runs("inflate_sheet").sizes["node"]), expensive=True),
    Row("3-27", "Fig. 3-27", "border ÷ centre cell height after inflation", "", None,
        "border cells smaller (curved edge)", "inflate_sheet",
        "`python benchmarks/edge_effect.py`: height of cell (0, 5, ·) ÷ (5, 5, ·), the scene's "
        "structure solved statically from stowed at its gas at 50 s", edge_effect,
        "the thesis's loads (Eq. 3-40 summed at shared nodes, Eq. 3-41: a shared wall's cancel, the "
        "rest is π/2 (r/r_o)³ × the pressure on the outer faces) against one wall's beam on every "
        "edge, whatever the cells sharing it, give {thesis:.3f} on this lattice; the same loads on "
        "each cell's own 12 beams give 1, as our gas model does (each cell's own wall at the rest "
        "length 2 r_o of its gas: equal gas, equal cells); one shared wall of the outer walls' "
        "thickness, counted once, would give {single:.3f} "
        "(docs/modelling.md#edge-effect-of-shared-walls-fig-3-27)"),
    Row("3-34c", "Fig. 3-34", "initial z error, centre cell (zero-mean, % of range)", "%", 39.4, "+39.4 %",
        "sphere_control", "`missions run sphere_control`: `control_error_percent[0]`, top layer",
        lambda runs: initial_error_thesis_convention(runs("sphere_control"), "centre"),
        "our sheet starts flat and symmetric; the thesis's table is not symmetric (cells (4,4) 24.1 % "
        "against (6,6) 31.7 %): its start was not flat", expensive=True),
    Row("3-34k", "Fig. 3-34", "initial z error, corner cell (zero-mean, % of range)", "%", -60.6, "−60.6 %",
        "sphere_control", "`missions run sphere_control`: `control_error_percent[0]`, top layer",
        lambda runs: initial_error_thesis_convention(runs("sphere_control"), "corner"),
        "as the centre cell", expensive=True),
    Row("3-36", "Fig. 3-36", "largest final z error after 100 cycles (% of initial range)", "%", 8.2,
        "−8.2 % (corner)", "sphere_control",
        "`missions run sphere_control`: max |`control_error_percent[-1]`|",
        lambda runs: final_error_largest(runs("sphere_control")),
        "each of our cycles settles to equilibrium (static settle) and the PID converges further in "
        "100 cycles; the thesis's dynamic cycles leave its corners", expensive=True),
    Row("3-38", "Fig. 3-38", "normals' spot radius on the plane at r_focal = 5 m", "m", 0.2, "0.2 m",
        "sphere_control", "`missions run sphere_control`: largest normal-line radius on the 5 m plane "
        "(`missions.output.optics.dataset_optics`)",
        lambda runs: optics_at(runs("sphere_control"), 5.0, "normal_spot_max"),
        "our cells end closer to the sphere (see Fig. 3-36)", expensive=True),
    Row("3.4", "§3.4", "normals' focal length before control", "m", 30.0, "30 m", "sphere_control",
        "`missions run sphere_control`: `normal_best_focus_distance[0]`",
        lambda runs: float(np.nan_to_num(runs("sphere_control").normal_best_focus_distance.values[0],
                                          nan=np.inf)),
        "our sheet inflates flat (the normals are parallel: no finite focus); the thesis's sheet was "
        "already curved before control", expensive=True),
)
