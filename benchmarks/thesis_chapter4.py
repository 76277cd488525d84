"""The thesis's numbered results of chapter 4 (T. Sinn, *Smart Deployable Space Structures*,
PhD thesis, University of Strathclyde, 2016): rows of ``docs/thesis.md``; see
:mod:`benchmarks.thesis_chapter3` for the conventions."""

from __future__ import annotations

import numpy as np

from benchmarks.pattern_focus_calibration import (
    CALIBRATED_AMOUNT,
    CIRCLE,
    CROSS,
    THESIS_RATIO_RADIUS,
    amount_overrides,
    exponent,
    focus,
    scene_amount,
    swing,
)
from benchmarks.thesis_chapter3 import com_deviation, isede, valve
from benchmarks.thesis_runs import (
    Measured,
    Row,
    Runs,
    extent,
    final_error_largest,
    initial_error_thesis_convention,
    lit_area,
    optics_at,
    shadow_times,
)
from missions.output.report import orbit_period
from missions.scenario.loading import load_scene
from missions.simulate import orbit_scene
from orbit.srp import SOLAR_PRESSURE_1AU
from structure.cells.design import mylar_balloon

_FLY = "`missions run apophis_flyby`"
_NM = "no scene: issue 21 §3 (the bench prototypes)"
_EXP = "an experiment's record, not a model result"
_DEV = ("the thesis's 'deviation' is an artefact of its integration: RK45 at ode45's rtol 1e-3 on "
        "absolute coordinates (6.8e6 m) admits kilometres per step, and its rounded 7.6723 km/s alone "
        "gives a kilometre-sized radial excursion (docs/orbit_coupling.md; `python -m "
        "benchmarks.thesis_leo_rk45`); ours is the beam's real extended-body effect, against the "
        "same orbit without it")
_TABLE3 = ("the thesis's stroke and unit are not stated (we assume a 10 % stroke); its table does "
           "not superpose (1+2: 6.14 against 3.39 + 1.93 = 5.32) while our statics does to "
           "{superposition:.1%}, so only the ranking agrees")


def pattern_focus(runs: Runs, scene: str, radius: bool) -> Measured:
    """The normals' least-RMS plane [m] of a pattern scene's final shape, or its largest radius
    there; the facts: the cross's over the circle's largest and RMS radii, and both patterns at
    the pump fraction calibrated on the cross (benchmarks/pattern_focus_calibration.py): the
    distances, the exponent of d ∝ a^p, the largest radii, and the circle of the thesis's ratio."""
    cross, circle = (focus(runs(name)) for name in (CROSS, CIRCLE))
    cal = {name: focus(runs(name, amount_overrides(CALIBRATED_AMOUNT))) for name in (CROSS, CIRCLE)}
    wide = focus(runs(CIRCLE, amount_overrides(CALIBRATED_AMOUNT, THESIS_RATIO_RADIUS)))
    a = scene_amount(CROSS)
    value = (circle if scene == CIRCLE else cross)["largest" if radius else "distance"]
    return value, {
        "largest": cross["largest"] / circle["largest"], "rms": cross["rms"] / circle["rms"],
        "scene_amount": a, "amount": CALIBRATED_AMOUNT, "cal_cross": cal[CROSS]["distance"],
        "exponent": exponent(a, cross["distance"], CALIBRATED_AMOUNT, cal[CROSS]["distance"]),
        "cal_circle": cal[CIRCLE]["distance"], "cal_circle_diff": cal[CIRCLE]["distance"] / 5.2 - 1.0,
        "ratio": cal[CIRCLE]["distance"] / cal[CROSS]["distance"],
        "scene_ratio": circle["distance"] / cross["distance"],
        "shape_exponent": cross["shape_exponent"], **{f"swing_{k}": v for k, v in swing(runs(CROSS)).items()},
        "cal_spot_cross": cal[CROSS]["largest"], "cal_minmax_cross": cal[CROSS]["minmax"],
        "cal_spot_circle": cal[CIRCLE]["largest"], "wide_radius": THESIS_RATIO_RADIUS,
        "wide_ratio": wide["distance"] / cal[CROSS]["distance"], "wide_spot": wide["largest"]}


def sam_flat_diameter(runs: Runs) -> float:
    """Flat membrane diameter [cm] of strathsat_sam: its cells across times the disc diameter
    2a whose Mylar balloon has the scene's cell radius r (a = r ÷ (r/a))."""
    structure = load_scene("strathsat_sam").structure
    r_over_a = float(mylar_balloon(1.0)[0])
    return float(structure.cells[0] * 2.0 * structure.cell_radius / r_over_a * 1e2)


def srp_per_area(runs: Runs) -> Measured:
    """SRP force [µN/m²] per sunlit (-z face) area of apophis_flyby at the start, and its ratio
    to the physical 2P of a totally reflecting face at 1 au (orbit.srp)."""
    ds = runs("apophis_flyby")
    value = float(np.linalg.norm(ds.srp_force.values[0]) / lit_area(ds) * 1e6)
    return value, {"physical": value * 1e-6 / (2.0 * SOLAR_PRESSURE_1AU)}


def _flyby_facts(runs: Runs) -> dict[str, float]:
    """apophis_flyby's shadow times, and how far SRP has moved and turned the dish by then."""
    ds = runs("apophis_flyby")
    times = shadow_times(ds)
    t = np.asarray(ds.elapsed_time.values, float)
    z = np.asarray(ds.com_position.values)[:, 2]
    q = np.asarray(ds.attitude_quaternion.values)
    turned = np.degrees(2.0 * np.arccos(np.clip(np.abs(q @ q[0]), 0.0, 1.0)))
    gm = orbit_scene.primary_body(load_scene("apophis_flyby").orbit).gm
    mass = float(ds.node_mass.values.sum())
    r0 = float(np.linalg.norm(ds.com_position.values[0]))
    return {**times, "rise": float(np.interp(times["first_shaded"], t, z) - z[0]),
            "srp_over_gravity": float(np.linalg.norm(ds.srp_force.values[0])) / mass / (gm / r0 ** 2),
            "mass": mass, "turned": float(np.interp(times["umbra_from"], t, turned)),
            "exit_km": float(np.interp(times["umbra_to"], t, z)) / 1e3}


def shadow_entry(runs: Runs) -> Measured:
    """First shaded sample [s] of apophis_flyby, with the facts of :func:`_flyby_facts`."""
    facts = _flyby_facts(runs)
    return facts["first_shaded"], facts


def shadow_entry_span(runs: Runs) -> Measured:
    """From the first shaded face to the full umbra [s]."""
    facts = _flyby_facts(runs)
    return facts["umbra_from"] - facts["first_shaded"], facts


def shadow_exit(runs: Runs) -> Measured:
    """The last fully dark sample [s]."""
    facts = _flyby_facts(runs)
    return facts["umbra_to"], facts


def ray_spot(runs: Runs, scene: str, focal_length: float) -> Measured:
    """Largest face-centre ray radius [m] on the plane at the focal length, with its RMS."""
    ds = runs(scene)
    return (optics_at(ds, focal_length, "ray_spot_max"),
            {"rms": optics_at(ds, focal_length, "ray_spot_rms")})


def leo_cell(runs: Runs, what: str) -> float:
    """leo_single_cell's orbit period [min] or speed [km/s] from its first COM state."""
    ds = runs("leo_single_cell")
    r, v = ds.com_position.values[0], ds.com_velocity.values[0]
    return orbit_period(r, v) / 60.0 if what == "period" else float(np.linalg.norm(v) / 1e3)


def isede_measured(runs: Runs, combination: str, relative: bool = True) -> Measured:
    """:func:`benchmarks.thesis_chapter3.isede`, with the largest departure of the direct solves
    from the superposed single actuators."""
    ds = runs("isede_beam")
    direct, superposed = ds.tip_displacement.values[1:, 1], ds.tip_displacement_superposed.values[1:, 1]
    return isede(runs, combination, relative), {"superposition": float(np.abs(superposed / direct - 1).max())}


def _isede_ratio(cycle: int, combination: str, thesis: float) -> Row:
    return Row(f"T3-{cycle}", "Table 3, §4.3.3", f"y-displacement of act. cycle {cycle} ({combination}) "
               "÷ cycle 2's (actuator 1)", "", thesis / 3.39, f"{thesis:.2f} / 3.39", "isede_beam",
               "`missions run isede_beam`: |`tip_displacement` y|, ratio",
               lambda runs: isede_measured(runs, combination), _TABLE3)


def _control(key: str, ref: str, scene: str, quantity: str, thesis: float, printed: str, how: str,
             measure: str, reason: str) -> Row:
    def value(runs: Runs) -> float:
        ds = runs(scene)
        if measure == "final":
            return final_error_largest(ds)
        return initial_error_thesis_convention(ds, measure)
    return Row(key, ref, quantity, "%", thesis, printed, scene, f"`missions run {scene}`: {how}",
               value, reason, expensive=True)


_FLAT = ("our sheet inflates flat, and the zero-mean error of a flat sheet against a paraboloid is "
         "5/12 of its range at the centre whatever f; the thesis's values change with F/D, so its "
         "start was not flat")
_SETTLE = ("each of our cycles settles to equilibrium (static settle): the PID converges further in "
           "100 cycles; F/D = 0.5 keeps more at the rim")
_SPOT = ("the thesis does not say whether its radius is the largest or a typical one: our face-centre "
         "rays there have RMS radius {rms:.3f} m; the height-sensing PID leaves the facets' zig-zag "
         "(docs/control.md)")

ROWS: tuple[Row, ...] = (
    Row("4-5a", "Fig. 4-5, §4.1", "valves, single path without outlets", "valves", 24.0, "24",
        "valve_colony", "`missions run valve_colony`: `valves` (single_path)",
        lambda runs: valve(runs, "single_path", "valves"), expensive=True),
    Row("4-5b", "Fig. 4-5, §4.1", "gas units for the checkerboard, single path without outlets", "units",
        156.0, "156", "valve_colony", "`missions run valve_colony`: `gas_drawn` (single_path)",
        lambda runs: valve(runs, "single_path", "gas_drawn"), expensive=True),
    Row("4-5c", "Fig. 4-5, §4.1", "valves, full path with outlets", "valves", 64.0, "64", "valve_colony",
        "`missions run valve_colony`: `valves` (full_path+outlets)",
        lambda runs: valve(runs, "full_path+outlets", "valves"),
        "the source's own vent is not counted (docs/valve_networks.md)", expensive=True),
    Row("4-5d", "Fig. 4-5, §4.1", "gas units, full path with outlets", "units", 18.0, "18", "valve_colony",
        "`missions run valve_colony`: `gas_drawn` (full_path+outlets)",
        lambda runs: valve(runs, "full_path+outlets", "gas_drawn"), expensive=True),
    Row("4-14a", "Fig. 4-14a", "cross pattern: least focal area, distance", "m", 4.6, "4.6 m",
        "pattern_cross", "`missions run pattern_cross`: `normal_best_focus_distance` of the last sample "
        "(`python -m missions.output.optics pattern_cross.nc`)",
        lambda runs: pattern_focus(runs, "pattern_cross", False),
        "calibrated (`python benchmarks/pattern_focus_calibration.py`): the thesis gives no pump "
        "fraction; ours is {scene_amount:g} and d ∝ a^{exponent:.2f} (measured; the same shape curved "
        "more gives a^{shape_exponent:.2f}, the normal lines' own geometry): a = {amount:g} puts the "
        "cross at {cal_cross:.3f} m", expensive=True),
    Row("4-14ar", "Fig. 4-14a", "cross pattern: spot radius there", "m", 0.5, "~0.5 m", "pattern_cross",
        "the same: largest normal-line radius on that plane",
        lambda runs: pattern_focus(runs, "pattern_cross", True),
        "the calibration does not move the spot ({cal_spot_cross:.3f} m at a = {amount:g}; to first "
        "order it is the shape's departure from a sphere, not its curvature), nor does the "
        "scene's oscillation ({swing_largest_min:.3f}–{swing_largest_max:.3f} m over the last 20 s, "
        "while the plane swings {swing_distance_min:.2f}–{swing_distance_max:.2f} m); the plane of "
        "least largest radius gives "
        "{cal_minmax_cross:.3f} m: the thesis's dots spread wider by every measure of ours, and "
        "Fig. 4-14 states none", expensive=True),
    Row("4-14b", "Fig. 4-14b", "circle pattern: least focal area, distance", "m", 5.2, "5.2 m",
        "pattern_circle", "`missions run pattern_circle`: `normal_best_focus_distance` of the last sample",
        lambda runs: pattern_focus(runs, "pattern_circle", False),
        "at the cross's calibrated a = {amount:g} the circle lands at {cal_circle:.2f} m "
        "({cal_circle_diff:+.1%}): the ratio circle/cross, {ratio:.3f} ({scene_ratio:.3f} at a = "
        "{scene_amount:g}; thesis 1.13), does not follow the calibration but the patterns' fall-off, "
        "which the thesis draws (Fig. 4-12) without weights: a circle reaching zero at {wide_radius:g} "
        "cells (ours 9.19) gives {wide_ratio:.3f}", expensive=True),
    Row("4-14br", "Fig. 4-14b", "circle pattern: spot radius there", "m", 0.7, "~0.7 m", "pattern_circle",
        "the same: largest normal-line radius on that plane",
        lambda runs: pattern_focus(runs, "pattern_circle", True),
        "as the cross's spot ({cal_spot_circle:.3f} m at a = {amount:g}); the ranking agrees by the "
        "largest radius (the cross's spot {largest:.2f} of the circle's, the thesis's 0.5/0.7 = 0.71) "
        "and is a tie by RMS ({rms:.3f}); the circle of the thesis's distance ratio has a spot of "
        "{wide_spot:.3f} m, below the cross's, so no fall-off matches both", expensive=True),
    Row("4.2.2d", "§4.2.2", "diameter of the 9×9×2 dish", "m", 3.0, "roughly 3 m", "paraboloid_fd066",
        "`missions run paraboloid_fd066`: x extent of the nodes, first sample",
        lambda runs: extent(runs("paraboloid_fd066"), 0), "'roughly': within 5 %", expensive=True),
    _control("4-16c66", "Fig. 4-16", "paraboloid_fd066", "F/D 0.66: initial z error, centre cell", 40.0,
             "+40.0 %", "`control_error_percent[0]` (zero-mean)", "centre", _FLAT),
    _control("4-16k66", "Fig. 4-16", "paraboloid_fd066", "F/D 0.66: initial z error, corner cell", -60.0,
             "−60.0 %", "`control_error_percent[0]` (zero-mean)", "corner", _FLAT),
    _control("4-16c50", "Fig. 4-16", "paraboloid_fd050", "F/D 0.5: initial z error, centre cell", 38.9,
             "+38.9 %", "`control_error_percent[0]` (zero-mean)", "centre", _FLAT),
    _control("4-16k50", "Fig. 4-16", "paraboloid_fd050", "F/D 0.5: initial z error, corner cell", -61.1,
             "−61.1 %", "`control_error_percent[0]` (zero-mean)", "corner", _FLAT),
    _control("4-18a", "Fig. 4-18", "paraboloid_fd066", "F/D 0.66: largest final error", 9.0,
             "−9.0 % (corner)", "max |`control_error_percent[-1]`|", "final", _SETTLE),
    _control("4-18b", "Fig. 4-18", "paraboloid_fd050", "F/D 0.5: largest final error", 13.5,
             "−13.5 % (corner)", "max |`control_error_percent[-1]`|", "final", _SETTLE),
    Row("4-20a", "Fig. 4-20, §4.2.2", "F/D 0.66: focal spot radius at f = 2 m", "m", 0.1, "0.1 m",
        "paraboloid_fd066", "`missions run paraboloid_fd066`: largest face-centre ray radius at 2 m",
        lambda runs: ray_spot(runs, "paraboloid_fd066", 2.0), _SPOT, expensive=True),
    Row("4-20b", "Fig. 4-20, §4.2.2", "F/D 0.5: focal spot radius at f = 1.5 m", "m", 0.2, "0.2 m",
        "paraboloid_fd050", "`missions run paraboloid_fd050`: largest face-centre ray radius at 1.5 m",
        lambda runs: ray_spot(runs, "paraboloid_fd050", 1.5), _SPOT, expensive=True),
    Row("4.2.2w", "§4.2.2 (asteroid)", "concentrator width, 10×10×1 cells of 15 cm", "m", 3.0, "3 m × 3 m",
        "apophis_flyby", f"{_FLY}: x extent of the nodes, first sample",
        lambda runs: extent(runs("apophis_flyby"), 0), expensive=True),
    Row("4.2.2a", "§4.2.2 (asteroid)", "concentrator area", "m²", 9.0, "9 m²", "apophis_flyby",
        f"{_FLY}: area of the sunlit (-z) faces, first sample",
        lambda runs: lit_area(runs("apophis_flyby")), expensive=True),
    Row("4.2.2p", "§4.2.2 (asteroid)", "solar radiation force per area", "µN/m²", 200.0, "200 µN/m²",
        "apophis_flyby", f"{_FLY}: |`srp_force[0]`| ÷ sunlit area", srp_per_area,
        "the thesis's value, {physical:.0f}× the physical 2P at 1 au (apophis_flyby_physical)",
        expensive=True),
    Row("4.2.2s", "§4.2.2 (asteroid)", "time in sunlight before the shadow", "s", 400.0, "400 s",
        "apophis_flyby", f"{_FLY}: first 10 s sample with a face shaded",
        shadow_entry,
        "our dish is blown {rise:.0f} m away from the Sun before it reaches the shadow (SRP "
        "{srp_over_gravity:.0f}× gravity with our {mass:.2f} kg Mylar dish; the thesis gives no mass), "
        "where the penumbra is wider",
        expensive=True),
    Row("4.2.2e", "§4.2.2 (asteroid)", "time from the first shaded face to full shadow", "s", 30.0, "30 s",
        "apophis_flyby", f"{_FLY}: first fully dark sample − first shaded one",
        shadow_entry_span,
        "as the entry; and the dish tumbles on the way in ({turned:.0f}° by the full shadow)",
        expensive=True),
    Row("4-26", "Fig. 4-26", "half of the concentrator in the shadow (thickest spread)", "s", 415.0,
        "~415 s", "apophis_flyby", f"{_FLY}: mean illumination of the -z faces crosses 0.5",
        lambda runs: shadow_times(runs("apophis_flyby"))["half_shaded"], "as the entry", expensive=True),
    Row("4-23", "Fig. 4-23, 4-27", "leaving the shadow", "s", 3600.0, "3500–3700 s", "apophis_flyby",
        f"{_FLY}: last fully dark sample", shadow_exit,
        "SRP, not gravity, dominates our dish (the thesis narrates gravity 'almost compensating'): it "
        "crosses the shadow cone {exit_km:.1f} km out, where it is narrower", expensive=True),
    Row("4.2.3m", "§4.2.3", "StrathSat-R SAM membrane diameter (flat)", "cm", 72.5, "72.5 cm",
        "strathsat_sam", "`missions show strathsat_sam`: cells across × 2 a, the disc radius a of the "
        "cells' Mylar balloon (`mylar_balloon`)", sam_flat_diameter,
        "by construction: the scene's cells are the thesis's 14.5 cm discs, 5 across"),
    Row("4-39a", "Fig. 4-39", "SAM structure radius at the start (LS-DYNA, flat)", "cm", 35.0, "~35 cm",
        "strathsat_sam", "—", None, "strathsat_sam starts packed (Fig. 4-41's state), not flat"),
    Row("4-39b", "Fig. 4-39", "SAM structure radius after 0.5 s (LS-DYNA, flat)", "cm", 27.5, "~27.5 cm",
        "strathsat_sam", "—", None, "as Fig. 4-39's start; the packed deployment is row 4-41"),
    Row("4-41", "Fig. 4-41", "SAM structure radius deployed from the packed state (LS-DYNA)", "cm", 27.5,
        "27.5 cm", "strathsat_sam", "`missions run strathsat_sam`: half the x extent of the nodes, "
        "last sample (3 s)", lambda runs: extent(runs("strathsat_sam"), 0, -1) / 2.0 * 1e2,
        "a 5 × 5 × 1 square lattice of film cells in place of the 18-cell hexagon rings "
        "(scenarios/strathsat_sam.toml)", expensive=True),
    Row("4-30", "Fig. 4-30", "5×2×1 Mylar prototype cell, 20 cm × 15 cm, 12 µm", "cm", 20.0, "20 × 15 cm",
        "—", "—", None, _NM),
    Row("4-33", "Fig. 4-32, 4-33", "4×2×1 silicone prototype, diameter increase", "%", 250.0, "200–300 %",
        "—", "—", None, _NM),
    Row("4.2.3p", "§4.2.3", "SAM packing efficiency (inflatable 40 % of the cube)", "%", 30.0, "30 %",
        "strathsat_sam", "—", None, "a property of the folded film in the box: strathsat_sam's stowed "
        "cells are balls of their own film, not folds"),
    Row("4.3.2T", "§4.3.2, Fig. 4-44", "orbit period of the single cell at 6771 km", "min", 92.0, "92 min",
        "leo_single_cell", "`missions run leo_single_cell`: 2π/n from the first COM state",
        lambda runs: leo_cell(runs, "period"), "the thesis rounds 92.4 min", tolerance=0.01),
    Row("4.3.2v", "§4.3.2", "circular speed at 6771 km", "km/s", 7.6723, "7.6723 km/s", "leo_single_cell",
        "`missions run leo_single_cell`: |`com_velocity[0]`|",
        lambda runs: (leo_cell(runs, "speed"), {"short": (leo_cell(runs, "speed") - 7.6723) * 1e3}),
        "we start on the exact √(μ/r); the thesis's rounding is {short:.2f} m/s short", tolerance=1e-4),
    Row("4.3.2L", "§4.3.2, Fig. 4-49", "beam length", "m", 12.0, "12 m", "leo_beam_x",
        "`missions run leo_beam_x`: x extent of the nodes, first sample",
        lambda runs: extent(runs("leo_beam_x"), 0)),
    Row("4.3.2w", "§4.3.2, Fig. 4-49", "beam cross-section", "m", 0.4, "0.4 m × 0.4 m", "leo_beam_x",
        "`missions run leo_beam_x`: y extent of the nodes, first sample",
        lambda runs: extent(runs("leo_beam_x"), 1),
        "our 12 cm cells at 100 Pa give 0.24 m; the thesis: 'in the order of'"),
    Row("4-48", "Fig. 4-48, §4.3.2", "x beam: COM displacement from the circular orbit", "m", 400.0,
        "~400 m", "leo_beam_x", "`missions run leo_beam_x`: max |`com_deviation`|",
        lambda runs: com_deviation(runs, "leo_beam_x"), _DEV),
    Row("4-50", "Fig. 4-50, §4.3.2", "y beam: COM displacement", "m", 2000.0, "> 2000 m", "leo_beam_y",
        "`missions run leo_beam_y`: max |`com_deviation`|",
        lambda runs: com_deviation(runs, "leo_beam_y"), _DEV, expensive=True),
    Row("4-52", "Fig. 4-52, §4.3.2", "z beam: COM displacement", "m", 2000.0, "> 2000 m", "leo_beam_z",
        "`missions run leo_beam_z`: max |`com_deviation`|",
        lambda runs: com_deviation(runs, "leo_beam_z"), _DEV, expensive=True),
    Row("T3-2", "Table 3, §4.3.3", "y-displacement of act. cycle 2 (actuator 1)", "mm", 3.39,
        "3.39 (no unit)", "isede_beam", "`missions run isede_beam`: |`tip_displacement` y| (100)",
        lambda runs: isede_measured(runs, "100", relative=False), _TABLE3),
    _isede_ratio(3, "010", 1.93),
    _isede_ratio(4, "001", 0.87),
    _isede_ratio(5, "101", 3.56),
    _isede_ratio(6, "110", 6.14),
    _isede_ratio(7, "011", 2.05),
    _isede_ratio(8, "111", 5.28),
    Row("4-61", "Fig. 4-60, 4-61", "soft-robotic actuator: 7 ml/min for 45 s", "s", 45.0, "45 s",
        "isede_beam", "—", None,
        "the actuator's shortening is given only as a plot; isede_beam assumes a 10 % stroke over the "
        "45 s (docs/control.md)"),
    Row("4.3.3b", "§4.3.3", "BEXUS 16 float altitude", "km", 27.3, "27.3 km", "—", "—", None, _EXP),
)
