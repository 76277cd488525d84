"""Relations between the fields of a scenario, and the values they determine.

:mod:`missions.scenario.tables` checks each field on its own; this module
checks what only holds between fields (exactly one of two, ids within the
lattice, effects that need an orbit, a gas schedule the cells and the tank can
supply, a start above the primary's surface and within the Sun's ephemeris, ...)
and derives the values the run needs
(the shear modulus from Poisson's ratio, the inflated gas mass, the cell kinds;
the schedule's weights and amounts are :mod:`missions.scenario.schedule`'s).  Each
``derive_*`` or ``check_*`` function of one section takes it as validation built it (a
dict of SI values keyed as in the file), leaves it unchanged, and returns its frozen
section of :mod:`missions.scenario.sections`; :func:`check_start` reads the frozen ones.
"""

from __future__ import annotations

import math
from collections.abc import Collection, Mapping
from typing import Any

import numpy as np

from missions.scenario.errors import ScenarioError
from missions.scenario.fields import Table
from missions.scenario.limits import MAX_FIXED_STEPS, MAX_WALL_RATIO, STEP_RESOLUTION, check_lattice
from missions.scenario.sections import (
    ControlSection,
    DragTable,
    EffectsSection,
    GainsTable,
    KindEntry,
    LibrationTable,
    MaterialTable,
    OrbitSection,
    OutputSection,
    PointingTable,
    PrimaryTable,
    SceneSection,
    SolverSection,
    SrpTable,
    StructureSection,
    SunTable,
    build,
)
from missions.scenario.selections import selection, selection_weights
from orbit.bodies import body_named
from orbit.errors import EphemerisRangeError
from orbit.sun import EPHEMERIS_PRIMARIES
from structure.cells.design import gas_mass_for_volume

#: A validated section: the table's keys, SI values (:mod:`missions.scenario.tables`).
Validated = Mapping[str, Any]


def derive_structure(structure: Validated, file: str) -> StructureSection:
    """``[structure]`` with the elastic constants completed, ``reference_radius``,
    ``beam_area``, ``inflated_gas_mass`` (kg, Eq. 3-1 at ``cell_radius``) and
    ``cell_kinds`` (one name per cell) filled in."""
    shape = structure["cells"]
    check_lattice(shape, file, ("structure", "cells"))
    nx, ny, nz = shape
    material = dict(structure["material"])
    given = [k for k in ("shear_modulus", "poisson_ratio") if material[k] is not None]
    if len(given) != 1:
        what = "both are given" if given else "neither is given"
        raise ScenarioError(file, ("structure", "material", "shear_modulus"),
                            f"expected exactly one of shear_modulus and poisson_ratio; {what}")
    if material["shear_modulus"] is None:
        material["shear_modulus"] = material["youngs_modulus"] / (2 * (1 + material["poisson_ratio"]))
    else:
        material["poisson_ratio"] = material["youngs_modulus"] / (2 * material["shear_modulus"]) - 1
    out = {**structure, "material": build(MaterialTable, material),
           "kinds": tuple(KindEntry(entry["kind"], selection(entry["cells"]))
                          for entry in structure["kinds"])}
    if out["reference_radius"] is None:
        out["reference_radius"] = out["cell_radius"]
    if out["beam_area"] is None:
        out["beam_area"] = math.pi / 2 * out["reference_radius"] * out["wall_thickness"]
    ratio = out["wall_thickness"] / out["reference_radius"]
    if ratio > MAX_WALL_RATIO:
        raise ScenarioError(file, ("structure", "wall_thickness"), f"expected a thin wall, "
                            f"t_ref <= {MAX_WALL_RATIO:g} r_ref (the cell law is the thin "
                            f"shell's, docs/modelling.md); found {out['wall_thickness']:g} m on "
                            f"a reference radius of {out['reference_radius']:g} m (ratio {ratio:.3g})")
    if out["cell_radius"] > out["rupture_radius"]:
        raise ScenarioError(file, ("structure", "cell_radius"), f"expected cell_radius <= "
                            f"rupture_radius = {out['rupture_radius']:g} m (the inflated cell "
                            f"would rupture); found {out['cell_radius']:g} m")
    volume = 4 / 3 * math.pi * out["cell_radius"] ** 3
    out["inflated_gas_mass"] = float(gas_mass_for_volume(out["pressure"], volume,
                                                         out["gas_constant"], out["temperature"]))
    nodes = (nx + 1) * (ny + 1) * (nz + 1)
    if isinstance(out["held_nodes"], tuple):
        for index, node in enumerate(out["held_nodes"]):
            if node >= nodes:
                raise ScenarioError(file, ("structure", "held_nodes", index),
                                    f"expected a node id 0..{nodes - 1}; found {node}")
    kinds = ["flexible"] * (nx * ny * nz)
    for index, entry in enumerate(out["kinds"]):
        parts = ("structure", "kinds", index, "cells")
        weights = selection_weights(entry.cells, shape, kinds, file, parts)
        kinds = [entry.kind if w > 0 else old for old, w in zip(kinds, weights, strict=False)]
    out["cell_kinds"] = tuple(kinds)
    return build(StructureSection, out)


def check_control(control: Validated, file: str) -> ControlSection:
    """``[control]``: the target's own size given, the other not; a period for dynamic settling."""
    wanted, other = ("radius", "focal_length") if control["target"] == "sphere" else (
        "focal_length", "radius")
    if control[wanted] is None:
        raise ScenarioError(file, ("control", wanted), f"missing required field for target = "
                            f"{control['target']!r}")
    if control[other] is not None:
        raise ScenarioError(file, ("control", other), f"not used with target = "
                            f"{control['target']!r}; give {wanted} instead")
    if control["settle"] == "dynamic" and control["period"] is None:
        raise ScenarioError(file, ("control", "period"),
                            "missing required field for settle = 'dynamic'")
    pointing = control["pointing"]
    if pointing is not None:
        if len(set(pointing["bus_nodes"])) < 3:
            raise ScenarioError(file, ("control", "pointing", "bus_nodes"),
                                "expected 3 or more distinct nodes (a rigid bus not on one line)")
        if not any(pointing["axis"]):
            raise ScenarioError(file, ("control", "pointing", "axis"), "expected a nonzero vector")
        pointing = build(PointingTable, pointing)
    return build(ControlSection, {**control, "gains": build(GainsTable, control["gains"]),
                                  "pointing": pointing})


def check_flight_control(control: ControlSection | None, orbit: OrbitSection | None,
                         analysis: object | None, structure: StructureSection, meta: SceneSection,
                         file: str) -> None:
    """Refuse a ``[control]`` that cannot run inside an ``[orbit]`` flight
    (:mod:`missions.simulate.shape_control_in_flight`): the flight settles dynamically, its
    cycles ``n τ`` (n = 1 … cycles) lie within the duration, and a study does not fly;
    ``[control.pointing]`` needs the flight and bus nodes of the lattice."""
    if control is None:
        return
    if orbit is None:
        if control.pointing is not None:
            raise ScenarioError(file, ("control", "pointing"), "the reaction wheels point the "
                                "dish in an [orbit] flight; add [orbit] or drop the table")
        return
    if control.pointing is not None:
        nx, ny, nz = structure.cells
        nodes = (nx + 1) * (ny + 1) * (nz + 1)
        for index, node in enumerate(control.pointing.bus_nodes):
            if node >= nodes:
                raise ScenarioError(file, ("control", "pointing", "bus_nodes", index),
                                    f"expected a node id 0..{nodes - 1}; found {node}")
    if analysis is not None:
        raise ScenarioError(file, ("analysis",), "an [analysis] study does not fly [control] "
                            "with [orbit]; drop one of them")
    if control.settle != "dynamic":
        raise ScenarioError(file, ("control", "settle"), "the structure settles dynamically "
                            "in an [orbit] flight; set settle = 'dynamic' (with a period)")
    assert control.period is not None       # check_control: a period for dynamic settling
    if control.cycles * control.period > meta.duration * (1 + 1e-12):
        raise ScenarioError(file, ("control", "cycles"), f"{control.cycles} cycles of "
                            f"{control.period:g} s end after the duration {meta.duration:g} s")


def derive_orbit(orbit: Validated, file: str) -> OrbitSection:
    """``[orbit]`` with one initial state checked, ``inclination`` defaulted for
    circular orbits and a fixed Sun direction normalised."""
    ways = {"position/velocity": orbit["position"] is not None or orbit["velocity"] is not None,
            "circular_radius": orbit["circular_radius"] is not None,
            "circular_altitude": orbit["circular_altitude"] is not None}
    chosen = [name for name, given in ways.items() if given]
    if len(chosen) != 1:
        what = " and ".join(chosen) if chosen else "none of them"
        raise ScenarioError(file, ("orbit",), "expected exactly one initial state: position and "
                            f"velocity, circular_radius or circular_altitude; found {what}")
    out = dict(orbit)
    if chosen[0] == "position/velocity":
        for key in ("position", "velocity"):
            if orbit[key] is None:
                raise ScenarioError(file, ("orbit", key),
                                    "missing required field (position and velocity go together)")
        if orbit["inclination"] is not None:
            raise ScenarioError(file, ("orbit", "inclination"),
                                "only for circular orbits; position/velocity fix the plane")
    elif orbit["inclination"] is None:
        out["inclination"] = 0.0
    sun = orbit["sun"]
    if sun == "ephemeris" and orbit["primary"] not in EPHEMERIS_PRIMARIES:
        raise ScenarioError(file, ("orbit", "sun"), "an ephemeris gives the Sun for primary = "
                            f"{' or '.join(map(repr, EPHEMERIS_PRIMARIES))} only; give sun = "
                            "{direction = [x, y, z], distance = \"1 au\"}")
    if isinstance(sun, dict):
        norm = math.sqrt(sum(x * x for x in sun["direction"]))
        if norm == 0:
            raise ScenarioError(file, ("orbit", "sun", "direction"),
                                "expected a non-zero direction; found [0, 0, 0]")
        out["sun"] = build(SunTable, {**sun, "direction": tuple(x / norm for x in sun["direction"])})
    primary, libration = orbit["primary"], orbit["libration"]
    return build(OrbitSection, {**out, "primary": build(PrimaryTable, primary)
                                if isinstance(primary, dict) else primary,
                                "libration": None if libration is None else build(LibrationTable, libration)})


def lattice_extent(structure: StructureSection) -> float:
    """Largest distance (m) of a lattice node from the lattice centre at t = 0: half the
    diagonal ``(L/2)·√(nx² + ny² + nz²)`` of the lattice of rest edge ``L = 2 r_out``
    (thesis Eq. 3-28), ``r_out = ∛(r³ + 3 V_s/4π)`` the outer radius of a shell of wall
    volume ``V_s = 4π r_ref² t_ref`` (Eq. 3-26) around the gas radius ``r``
    (``cell_radius`` inflated, 0 stowed)."""
    gas_radius = structure.cell_radius if structure.initial == "inflated" else 0.0
    wall = 4 * math.pi * structure.reference_radius ** 2 * structure.wall_thickness
    edge: float = 2 * (gas_radius ** 3 + 3 * wall / (4 * math.pi)) ** (1 / 3)
    return edge / 2 * math.sqrt(sum(n * n for n in structure.cells))


def check_start(structure: StructureSection, orbit: OrbitSection | None, effects: EffectsSection,
                meta: SceneSection, file: str) -> None:
    """Refuse an ``[orbit]`` scene that cannot start: its lattice (centred on the COM,
    :func:`lattice_extent`) reaching below the primary's surface, or a Sun from DE421
    (``sun = "ephemeris"`` on the Earth, used by SRP and shadows) outside the span of
    the shipped kernel between the epoch and the end (for SRP or a shadow).  The sections are the derived
    ones; what the run itself would raise later is raised here, naming the field."""
    if orbit is None:
        return
    primary = orbit.primary
    name, radius = ((primary, body_named(primary).radius) if isinstance(primary, str)
                    else (primary.name, primary.radius))
    if orbit.position is not None:
        key, com = "position", math.sqrt(sum(x * x for x in orbit.position))
    elif orbit.circular_radius is not None:
        key, com = "circular_radius", orbit.circular_radius
    else:
        assert orbit.circular_altitude is not None     # derive_orbit: exactly one initial state
        key, com = "circular_altitude", radius + orbit.circular_altitude
    extent = lattice_extent(structure)
    if com - extent <= radius:
        where, depth = (("the centre of mass is", radius - com) if com <= radius else
                        ("the lattice reaches", radius - com + extent))
        raise ScenarioError(file, ("orbit", key), f"expected a start above the surface of "
                            f"{name} (radius {radius:.6g} m): {where} {depth:.3g}"
                            f" m below it (COM at {com:.6g} m from its centre, lattice nodes "
                            f"up to {extent:.3g} m from the COM)")
    uses_sun = effects.srp is not None or effects.shadow != "none"
    if uses_sun and orbit.sun == "ephemeris" and primary == "earth":
        from orbit.sun import SunEphemeris

        try:
            SunEphemeris(meta.epoch).position(np.array([0.0, meta.duration]))
        except EphemerisRangeError as error:
            raise ScenarioError(file, ("scene", "epoch"), f"expected an epoch whose scene "
                                f"(duration {meta.duration:g} s) lies within the Sun's "
                                f"ephemeris, interpolated between its hourly nodes: {error}"
                                ) from None


def derive_effects(effects: Validated, orbit: OrbitSection | None, srp_table: Table,
                   drag_table: Table, file: str) -> EffectsSection:
    """``[effects]`` with ``srp``/``drag`` as a table (``true``: the table's defaults) or
    ``None``, and the effects checked against the orbit they need."""
    out = dict(effects)
    for key, table in (("srp", srp_table), ("drag", drag_table)):
        if effects[key] is True:
            out[key] = table.convert({}, file, ("effects", key))
        elif effects[key] is False:
            out[key] = None
    srp = out["srp"]
    if srp is not None and srp["specular"] + srp["diffuse"] > 1:
        raise ScenarioError(file, ("effects", "srp", "diffuse"), "expected specular + diffuse "
                            f"<= 1; found {srp['specular']:g} + {srp['diffuse']:g}")
    needs_orbit = {"gravity": out["gravity"] in ("point", "j2"),
                   "gravity_gradient": out["gravity_gradient"],
                   "extended_body": out["extended_body"], "srp": srp is not None,
                   "shadow": out["shadow"] != "none", "drag": out["drag"] is not None}
    for key, on in needs_orbit.items():
        if on and orbit is None:
            raise ScenarioError(file, ("effects", key), "needs an [orbit] section")
    for key in ("gravity_gradient", "extended_body"):
        if out[key] and out["gravity"] not in ("point", "j2"):
            raise ScenarioError(file, ("effects", key), "needs gravity = 'point' or 'j2'; "
                                f"found gravity = {out['gravity']!r}")
    if orbit is not None and out["gravity"] not in ("point", "j2"):
        raise ScenarioError(file, ("effects", "gravity"), "an [orbit] scene needs gravity = "
                            f"'point' or 'j2'; found {out['gravity']!r}")
    primary = None if orbit is None else orbit.primary
    for key, on in (("gravity", out["gravity"] == "j2"), ("drag", out["drag"] is not None)):
        if on and primary != "earth":
            name = primary.name if isinstance(primary, PrimaryTable) else primary
            raise ScenarioError(file, ("effects", key), f"{'J2' if key == 'gravity' else 'drag'} "
                                f"is modelled for primary = 'earth' only; found {name!r}")
    drag = out["drag"]
    return build(EffectsSection, {**out, "srp": None if srp is None else build(SrpTable, srp),
                                  "drag": None if drag is None else build(DragTable, drag)})


def check_solver(solver: Validated, duration: float, file: str) -> SolverSection:
    """``[solver]``: the step or tolerance the integrator needs, ``min_step <= max_step``,
    and steps that can finish the scene's ``duration`` (:mod:`missions.scenario.limits`)."""
    integrator = solver["integrator"]
    for key in ("step", "min_step"):
        if solver[key] is not None and solver[key] < STEP_RESOLUTION * duration:
            raise ScenarioError(file, ("solver", key), f"expected a step >= "
                                f"{STEP_RESOLUTION * duration:.3g} s: near t = {duration:g} s "
                                f"a float time does not advance by {solver[key]:g} s")
    if not solver["adaptive"] and integrator == "generalized-alpha" and solver["step"] and \
            duration / solver["step"] > MAX_FIXED_STEPS:
        raise ScenarioError(file, ("solver", "step"), f"{duration / solver['step']:.3g} fixed "
                            f"steps to cover {duration:g} s; at most {MAX_FIXED_STEPS:.0e} "
                            f"(a larger step, or adaptive = true)")
    if solver["adaptive"]:
        if integrator != "generalized-alpha":
            raise ScenarioError(file, ("solver", "adaptive"), f"only for generalized-alpha; "
                                f"{integrator} adapts its step to rtol/atol")
        if solver["tolerance"] is None:
            raise ScenarioError(file, ("solver", "tolerance"),
                                "missing required field for adaptive = true")
    elif integrator == "generalized-alpha" and solver["step"] is None:
        raise ScenarioError(file, ("solver", "step"),
                            "missing required field for a fixed-step generalized-alpha run "
                            "(or set adaptive = true and tolerance)")
    if solver["min_step"] is not None and solver["max_step"] is not None and \
            solver["min_step"] > solver["max_step"]:
        raise ScenarioError(file, ("solver", "min_step"), f"expected min_step <= max_step "
                            f"({solver['max_step']:g} s); found {solver['min_step']:g} s")
    return build(SolverSection, solver)


def derive_output(output: Validated, meta: SceneSection, variables: Collection[str],
                  file: str) -> OutputSection:
    """``[output]`` with ``interval`` defaulted to the scene's and every listed
    variable checked against the registry ``variables``."""
    out = dict(output)
    if out["interval"] is None:
        out["interval"] = meta.output_interval
    if out["variables"] != "all":
        for index, name in enumerate(out["variables"]):
            if name not in variables:
                raise ScenarioError(file, ("output", "variables", index), f"unknown variable "
                                    f"{name!r}; valid names: {', '.join(variables)}")
        out["variables"] = tuple(out["variables"])
    return build(OutputSection, out)
