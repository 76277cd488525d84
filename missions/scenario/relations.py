"""Relations between the fields of a scenario, and the values they determine.

:mod:`missions.scenario.tables` checks each field on its own; this module
checks what only holds between fields (exactly one of two, ids within the
lattice, effects that need an orbit, ...) and derives the values the run needs
(the shear modulus from Poisson's ratio, the inflated gas mass, the cell kinds,
each schedule entry's cell weights and amount in kg).  Every function returns
new sections and leaves its input as validation built it.
"""

import math

from orbit.sun import EPHEMERIS_PRIMARIES
from structure.cells import gas_mass_for_volume

from missions.scenario.errors import ScenarioError
from missions.scenario.limits import MAX_FIXED_STEPS, STEP_RESOLUTION, check_lattice
from missions.scenario.selections import selection_weights


def derive_structure(structure, file):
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
    out = {**structure, "material": material}
    if out["reference_radius"] is None:
        out["reference_radius"] = out["cell_radius"]
    if out["beam_area"] is None:
        out["beam_area"] = math.pi / 2 * out["reference_radius"] * out["wall_thickness"]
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
        weights = selection_weights(entry["cells"], shape, kinds, file, parts)
        kinds = [entry["kind"] if w > 0 else old for old, w in zip(kinds, weights)]
    out["cell_kinds"] = tuple(kinds)
    return out


def derive_schedule(schedule, structure, duration, file):
    """The schedule entries with ``weights`` (per cell), ``pairs`` (pumps) and
    ``amount`` in kg (a ``fraction`` of the inflated gas mass converted)."""
    nx, ny, nz = structure["cells"]
    nodes = (nx + 1) * (ny + 1) * (nz + 1)
    derived = []
    for index, given in enumerate(schedule):
        entry = dict(given)
        where = ("schedule", index)
        if entry["start"] > duration:
            raise ScenarioError(file, where + ("start",), f"expected a start within the scene "
                                f"(duration {duration:g} s); found {entry['start']:g} s")
        if entry["kind"] == "impact":
            if entry["node"] >= nodes:
                raise ScenarioError(file, where + ("node",), f"expected a node id 0..{nodes - 1}; "
                                    f"found {entry['node']}")
            derived.append(entry)
            continue
        weights = selection_weights(entry["cells"], structure["cells"], structure["cell_kinds"],
                                    file, where + ("cells",))
        if entry["kind"] == "inflate":
            weights = [0.0 if kind == "broken" else w
                       for w, kind in zip(weights, structure["cell_kinds"])]
        if entry["kind"] == "pump":
            weights, entry["pairs"] = pump_pairs(entry, weights, structure, file, where)
        if not any(weights):
            raise ScenarioError(file, where + ("cells",), f"selects no cells "
                                f"(cells = {entry['cells']!r})")
        entry["weights"] = tuple(weights)
        if "amount" in entry:
            unit, value = entry["amount"]
            entry["amount"] = value * structure["inflated_gas_mass"] if unit == "fraction" else value
        derived.append(entry)
    return derived


#: Pump routes: ``from`` -> (the ``to`` it needs, layer step from source to destination).
PUMP_ROUTES = {"top": ("below", -1), "bottom": ("above", 1), "tank": ("cells", 0)}


def pump_pairs(entry, weights, structure, file, where):
    """(weights used, ((source, destination, weight), ...)) of a pump entry.

    The source is ``None`` for the central tank.
    """
    nx, ny, nz = structure["cells"]
    layer = nx * ny
    route, step = PUMP_ROUTES[entry["from"]]
    if entry["to"] != route:
        raise ScenarioError(file, where + ("to",), f"expected to = {route!r} with from = "
                            f"{entry['from']!r}; found {entry['to']!r}")
    if entry["from"] == "tank":
        if structure["tank_mass"] is None:
            raise ScenarioError(file, where + ("from",), "a pump from the tank needs "
                                "structure.tank_mass")
        return weights, tuple((None, c, w) for c, w in enumerate(weights) if w)
    if nz < 2:
        raise ScenarioError(file, where + ("from",), f"a pump between layers needs nz >= 2; "
                            f"structure.cells has nz = {nz}")
    k = nz - 1 if entry["from"] == "top" else 0
    used = [w if c // layer == k else 0.0 for c, w in enumerate(weights)]
    return used, tuple((c, c + step * layer, w) for c, w in enumerate(used) if w)


def check_control(control, file):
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
    return control


def derive_orbit(orbit, file):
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
        out["sun"] = {**sun, "direction": tuple(x / norm for x in sun["direction"])}
    return out


def derive_effects(effects, orbit, srp_table, drag_table, file):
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
    primary = None if orbit is None else orbit["primary"]
    for key, on in (("gravity", out["gravity"] == "j2"), ("drag", out["drag"] is not None)):
        if on and primary != "earth":
            name = primary["name"] if isinstance(primary, dict) else primary
            raise ScenarioError(file, ("effects", key), f"{'J2' if key == 'gravity' else 'drag'} "
                                f"is modelled for primary = 'earth' only; found {name!r}")
    return out


def check_solver(solver, duration, file):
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
    return solver


def derive_output(output, meta, variables, file):
    """``[output]`` with ``interval`` defaulted to the scene's and every listed
    variable checked against the registry ``variables``."""
    out = dict(output)
    if out["interval"] is None:
        out["interval"] = meta["output_interval"]
    if out["variables"] != "all":
        for index, name in enumerate(out["variables"]):
            if name not in variables:
                raise ScenarioError(file, ("output", "variables", index), f"unknown variable "
                                    f"{name!r}; valid names: {', '.join(variables)}")
        out["variables"] = tuple(out["variables"])
    return out
