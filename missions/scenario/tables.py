"""The scenario-file tables: one declarative :class:`~missions.scenario.fields.Table`
per section (docs/scenario_format.md is generated from them).

Every choice and default that a model implements is read from the module that
implements it (cell kinds from :mod:`structure.geometry.lattice`, formulations and mass
models from :mod:`structure.mechanics.model`, integrator settings from
:class:`structure.solvers.generalized_alpha.AlphaSettings`, shadow models from
:mod:`orbit.shadow`, ...), so validation, documentation and the models cannot
disagree.  Relations *between* fields are checked in
:mod:`missions.scenario.relations`.
"""

from __future__ import annotations

import inspect
from collections.abc import Callable
from typing import Any

# the [control] tables, re-exported with the rest of the schema
from missions.scenario.control_tables import CONTROL
from missions.scenario.control_tables import GAINS as GAINS
from missions.scenario.control_tables import POINTING as POINTING
from missions.scenario.errors import FieldPath, ScenarioError
from missions.scenario.fields import (
    REQUIRED,
    Boolean,
    Choice,
    Either,
    Field,
    FieldType,
    Integer,
    IntList,
    ListOf,
    Quantity,
    Table,
    Variants,
    Vector,
    found_text,
)
from missions.scenario.libration_table import LIBRATION
from missions.scenario.limits import MIN_DENSITY, MIN_YOUNGS_MODULUS
from missions.scenario.quantities import parse_quantity
from missions.scenario.selections import CELLS, KIND_CELLS
from missions.scenario.text_fields import SceneName, Text, Timestamp
from orbit.bodies import BODY_NAMES
from orbit.propagator import DEFAULT_INTEGRATOR as ORBIT_INTEGRATOR
from orbit.propagator import DEFAULT_STEP_PERIOD_FRACTION
from orbit.propagator import INTEGRATORS as ORBIT_INTEGRATORS
from orbit.shadow import SHADOWS
from orbit.srp import SOLAR_PRESSURE_1AU
from structure.cells.array import CellArray
from structure.cells.design import AIR_GAS_CONSTANT, DEFAULT_RIGID_FACTOR, CellDesign
from structure.cells.gas_components import Inflation
from structure.cells.ramps import PROFILES
from structure.kinds import KINDS as CELL_KINDS
from structure.mechanics.formulations import FORMULATIONS
from structure.mechanics.mass import MASS_MODELS
from structure.mechanics.model import StructuralModel
from structure.solvers.generalized_alpha import AlphaSettings
from structure.solvers.ode_reference import METHODS as REFERENCE_METHODS


def _default(implementation: Callable[..., object], name: str) -> Any:
    """The default of parameter ``name`` of ``implementation`` (a class or function)."""
    return inspect.signature(implementation).parameters[name].default


_MODEL_DEFAULT = {k: _default(StructuralModel, k) for k in
                  ("formulation", "mass", "damping_alpha", "damping_beta")}
#: Time integrators of ``[solver] integrator``: generalised-α (structure.solvers.generalized_alpha), the
#: static solver (structure.solvers.static), and the solve_ivp methods of structure.solvers.ode_reference.
INTEGRATORS = ("generalized-alpha", "static", *REFERENCE_METHODS)
#: Drag density models: the exponential table and the NRLMSIS versions of orbit.atmosphere
#: (read when a scene has drag: scenes without it never import the atmosphere models).
DRAG_MODELS = Choice.declared_in("orbit.atmosphere", "MSIS_VERSIONS", prefix="msis",
                                 extra=("exponential",))
#: Coupling schemes of missions.simulate.com_schemes (read by name: the scenario layer does not
#: import the run layer; a missing ``solver.coupling_scheme`` is its DEFAULT_COUPLING_SCHEME).
COUPLING_SCHEMES = Choice.declared_in("missions.simulate.com_schemes", "COUPLING_SCHEMES")
MATERIAL = Table("structure.material", {
    "youngs_modulus": Field(Quantity("pressure", MIN_YOUNGS_MODULUS[0], why=MIN_YOUNGS_MODULUS[1]),
                            REQUIRED,
                            "Young's modulus of the wall material"),
    "shear_modulus": Field(Quantity("pressure", 0, exclusive=True), None,
                           "shear modulus; give it or poisson_ratio, not both"),
    "poisson_ratio": Field(Quantity("dimensionless", -1, 0.5, exclusive=True), None,
                           "Poisson's ratio; G = E / (2 (1 + nu))"),
    "density": Field(Quantity("density", MIN_DENSITY[0], why=MIN_DENSITY[1]), REQUIRED,
                     "wall material density"),
    "thermal_expansion": Field(Quantity("thermal_expansion"), 0,
                               "coefficient of thermal expansion C_TE"),
})

KIND_ENTRY = Table("structure.kinds entry", {
    "kind": Field(Choice(*CELL_KINDS), REQUIRED, "the kind given to the cells"),
    "cells": Field(KIND_CELLS, REQUIRED, "`\"all\"`, a list of cell ids or a pattern table "
                   "(cells of weight > 0)"),
})

STRUCTURE = Table("structure", {
    "cells": Field(IntList(3, minimum=1), REQUIRED, "`[nx, ny, nz]` cells along x, y, z"),
    "formulation": Field(Choice(*FORMULATIONS), _MODEL_DEFAULT["formulation"],
                         "beam kinematics (docs/modelling.md)"),
    "mass": Field(Choice(*MASS_MODELS), _MODEL_DEFAULT["mass"],
                  "mass model: corotational (objective, frequencies within 3 % of a "
                  "converged frame), lumped or consistent in the initial axes (docs/modelling.md)"),
    "initial": Field(Choice("stowed", "inflated"), "stowed",
                     "initial gas state: no gas, or every non-broken cell at its inflated mass"),
    "cell_radius": Field(Quantity("length", 0, exclusive=True), REQUIRED,
                         "inflated target inner radius of a cell"),
    "pressure": Field(Quantity("pressure", 0, exclusive=True), REQUIRED, "set gas pressure p"),
    "temperature": Field(Quantity("temperature", 0, exclusive=True), "293 K", "gas temperature T"),
    "gas_constant": Field(Quantity("specific_gas_constant", 0, exclusive=True), AIR_GAS_CONSTANT,
                          "specific gas constant R_s (air)"),
    "wall_thickness": Field(Quantity("length", 0, exclusive=True), REQUIRED,
                            "wall thickness t_ref at the reference radius"),
    "reference_radius": Field(Quantity("length", 0, exclusive=True), None,
                              "reference inner radius r_ref; default cell_radius"),
    "beam_area": Field(Quantity("area", 0, exclusive=True), None,
                       "beam cross-section A; default (π/2)·r_ref·t_ref"),
    "damping_alpha": Field(Quantity("rate", 0), _MODEL_DEFAULT["damping_alpha"],
                           "Rayleigh mass factor α"),
    "damping_beta": Field(Quantity("time", 0), _MODEL_DEFAULT["damping_beta"],
                          "Rayleigh stiffness factor β"),
    "rupture_radius": Field(Quantity("length", 0, exclusive=True), CellDesign.rupture_radius,
                            "inner radius r_max above which a cell ruptures"),
    "stop_on_rupture": Field(Boolean(), _default(CellArray, "stop_on_rupture"), "end the run "
                             "(incomplete) at a rupture; false: record the events, warn, go on"),
    "held_nodes": Field(Either(Choice("none", "bottom_face", "top_face"), IntList(minimum=0)),
                        "none", "nodes with all six DOF fixed: none, the nodes of the -z or +z "
                        "face, or a list of node ids"),
    "rigid_stiffness_factor": Field(Quantity("dimensionless", 0, exclusive=True),
                                    DEFAULT_RIGID_FACTOR,
                                    "stiffness of rigid cells relative to inflated flexible ones"),
    "tank_mass": Field(Quantity("mass", 0), None,
                       "gas in the central tank at the start; needed by pumps from the tank"),
    "kinds": Field(ListOf(KIND_ENTRY), [], "cell kinds; cells not listed are flexible, later "
                   "entries win"),
    "material": Field(MATERIAL, REQUIRED, "wall material"),
})

class Amount(FieldType):
    """A gas amount: a plain number (or ``"50 %"``) is a fraction of the inflated gas
    mass of a cell, a string with a mass unit (``"2 ug"``) is a mass.

    Returns ``("fraction", x)`` or ``("mass", kg)``; validation
    turns both into kilograms (:mod:`missions.scenario.relations`). ``signed`` allows negative amounts.
    """

    def __init__(self, signed: bool = False) -> None:
        self.signed = signed

    def accepts(self, value: object) -> bool:
        return isinstance(value, (int, float, str)) and not isinstance(value, bool)

    def convert(self, value: Any, file: str, parts: FieldPath) -> tuple[str, float]:
        expected = ("expected a fraction of the inflated gas mass (a plain number such as 0.5, "
                    "or '50 %') or a mass such as '2 ug'")
        if not self.accepts(value):
            raise ScenarioError(file, parts, f"{expected}; {found_text(value)}")
        if isinstance(value, str) and not _is_dimensionless(value):
            result = ("mass", parse_quantity(value, "mass", file=file, field=parts))
        else:
            result = ("fraction", parse_quantity(value, "dimensionless", file=file, field=parts))
        if result[1] < 0 and not self.signed:
            raise ScenarioError(file, parts, f"expected a non-negative amount; {found_text(value)}")
        return result

    def describe(self) -> str:
        sign = "signed " if self.signed else ""
        return f"{sign}fraction of the inflated gas mass, or mass [kg]"


def _is_dimensionless(text: str) -> bool:
    import astropy.units as u

    try:
        return bool(u.Quantity(text.strip()).unit.physical_type == "dimensionless")
    except (TypeError, ValueError):
        return False


_START = Field(Quantity("time", 0), 0, "start time, seconds after the epoch")
_DURATION = Field(Quantity("time", 0, exclusive=True), REQUIRED, "length of the ramp")
_PROFILE = Field(Choice(*PROFILES), _default(Inflation, "profile"),
                 "ramp shape: linear in mass, or triangular inflow (an s-curve in mass)")


def _cells(default: str) -> Field:
    return Field(CELLS, default, "`\"all\"`, a cell kind, a list of cell ids or a pattern table")


SCHEDULE_ENTRY = Variants("schedule entry", {
    "inflate": {
        "start": _START, "duration": _DURATION, "profile": _PROFILE, "cells": _cells("all"),
        "amount": Field(Amount(), 1.0, "target gas mass per cell (× the cell's weight)"),
    },
    "pump": {
        "start": _START, "duration": _DURATION, "profile": _PROFILE, "cells": _cells("all"),
        "from": Field(Choice("top", "bottom", "tank"), REQUIRED,
                      "source: the top or bottom layer, or the central tank"),
        "to": Field(Choice("below", "above", "cells"), REQUIRED,
                    "destination: the cell below (from top), above (from bottom), or the "
                    "selected cells (from tank)"),
        "amount": Field(Amount(signed=True), REQUIRED,
                        "mass moved per source cell (× its weight); negative reverses"),
    },
    "vent": {
        "start": _START, "duration": _DURATION, "profile": _PROFILE, "cells": _cells("all"),
        "amount": Field(Amount(), REQUIRED, "mass vented to space per cell (× its weight)"),
    },
    "leak": {
        "start": _START,
        "duration": Field(Quantity("time", 0, exclusive=True), None,
                          "how long the leak lasts; default until the end"),
        "cells": _cells("all"),
        "rate": Field(Quantity("rate", 0), REQUIRED,
                      "exponential loss rate (× the cell's weight): dm/dt = -rate·m"),
    },
    "actuator": {
        "start": _START, "duration": _DURATION, "profile": _PROFILE, "cells": _cells("actuator"),
        "axis": Field(Choice("x", "y", "z"), REQUIRED, "the edges the actuator acts on"),
        "strain": Field(Quantity("dimensionless", -1, exclusive=True), REQUIRED,
                        "final strain of those edges (× the cell's weight); -0.2 shortens by 20 %"),
    },
    "impact": {
        "start": Field(Quantity("time", 0), REQUIRED, "time of the impact"),
        "node": Field(Integer(minimum=0), REQUIRED, "node id hit"),
        "impulse": Field(Vector("impulse", 3), REQUIRED, "impulse in the structure frame"),
    },
    "thermal": {
        "start": _START, "duration": _DURATION, "profile": _PROFILE, "cells": _cells("all"),
        "delta_temperature": Field(Quantity("temperature_difference"), REQUIRED,
                                   "final temperature change of the cells' beams (× weight)"),
    },
}, doc="one gas, actuation, impact or thermal event")

SCENE = Table("scene", {
    "name": Field(SceneName(), None, "scene name; default the file name without .toml"),
    "title": Field(Text(), None, "one-line title; default the name"),
    "summary": Field(Text(multiline=True), None, "a paragraph for the dataset's summary attribute"),
    "epoch": Field(Timestamp(), "2026-01-01T00:00:00Z", "time zero of the scene (UTC)"),
    "duration": Field(Quantity("time", 0, exclusive=True), REQUIRED, "simulated time span"),
    "output_interval": Field(Quantity("time", 0, exclusive=True), None,
                             "time between dataset samples; default every step"),
})

PRIMARY = Table("orbit.primary", {
    "name": Field(Text(), REQUIRED, "body name"),
    "mass": Field(Quantity("mass", 0, exclusive=True), REQUIRED, "body mass"),
    "radius": Field(Quantity("length", 0, exclusive=True), REQUIRED, "mean radius"),
})

SUN = Table("orbit.sun", {
    "direction": Field(Vector("dimensionless", 3), REQUIRED,
                       "direction to the Sun in the orbit frame (normalised on load)"),
    "distance": Field(Quantity("length", 0, exclusive=True), "1 au", "distance to the Sun"),
})

ORBIT = Table("orbit", {
    "primary": Field(Either(Choice(*BODY_NAMES), PRIMARY), "earth", "central body"),
    "position": Field(Vector("length", 3), None, "COM position at the epoch (orbit frame)"),
    "velocity": Field(Vector("speed", 3), None, "COM velocity at the epoch (orbit frame)"),
    "circular_radius": Field(Quantity("length", 0, exclusive=True), None,
                             "radius of a circular orbit, instead of position/velocity"),
    "circular_altitude": Field(Quantity("length", 0, exclusive=True), None,
                               "altitude of a circular orbit above the primary's radius"),
    "inclination": Field(Quantity("angle"), None,
                         "inclination of a circular orbit; default 0 (equatorial)"),
    "attitude": Field(Choice("inertial", "rsw"), "inertial",
                      "initial lattice axes: along the orbit-frame axes at rest, or along R, S, "
                      "W and turning with the orbit rate"),
    "attitude_offset": Field(Vector("angle", 3), None,
                             "rotation vector of the initial lattice about its own axes after "
                             "the attitude alignment, e.g. [0, 0, \"2 deg\"]"),
    "sun": Field(Either(Choice("ephemeris"), SUN), "ephemeris",
                 "the Sun from the primary's ephemeris (earth: DE421; apophis: Kepler) or fixed"),
    "integrator": Field(Choice(*ORBIT_INTEGRATORS), ORBIT_INTEGRATOR,
                        "REBOUND integrator of the centre of mass (docs/orbit_coupling.md)"),
    "integrator_step": Field(Quantity("time", 0, exclusive=True), None,
                             "step of the fixed-step orbit integrators (first trial step of the "
                             f"adaptive ones); default {DEFAULT_STEP_PERIOD_FRACTION:g} of the "
                             "circular period at the initial radius"),
    "libration": Field(LIBRATION, None, "pitch libration damped by the cells' gas (docs/control.md)"),
})

SRP = Table("effects.srp", {
    "pressure": Field(Quantity("pressure", 0, exclusive=True), None,
                      "radiation pressure P; default from the solar flux at the Sun distance "
                      f"({SOLAR_PRESSURE_1AU:.3g} N/m2 at 1 au)"),
    "specular": Field(Quantity("dimensionless", 0, 1), 0, "specular reflectivity ρs"),
    "diffuse": Field(Quantity("dimensionless", 0, 1), 0, "diffuse reflectivity ρd"),
})

DRAG = Table("effects.drag", {
    "model": Field(DRAG_MODELS, "exponential", "density model"),
    "activity": Field(Choice.declared_in("orbit.atmosphere", "ACTIVITY_PRESETS"), "moderate",
                      "solar and geomagnetic activity preset (NRLMSIS models)"),
    "cd": Field(Quantity("dimensionless", 0, exclusive=True), 2.2, "drag coefficient C_D"),
})

EFFECTS = Table("effects", {
    "gravity": Field(Choice("none", "point", "j2", "uniform"), "none", "gravity model"),
    "uniform_gravity": Field(Vector("acceleration", 3), [0, 0, -9.80665],
                             "acceleration of gravity = \"uniform\" (structure frame)"),
    "gravity_gradient": Field(Boolean(), False, "gravity gradient across the nodes"),
    "extended_body": Field(Boolean(), False, "mean gravity over the structure drives the COM"),
    "srp": Field(Either(Boolean(), SRP), False, "solar radiation pressure: true or a table"),
    "shadow": Field(Choice(*SHADOWS), SHADOWS[0], "shadow of the primary"),
    "drag": Field(Either(Boolean(), DRAG), False, "atmospheric drag: true or a table"),
})

SOLVER = Table("solver", {
    "integrator": Field(Choice(*INTEGRATORS), "generalized-alpha",
                        "time integrator (docs/modelling.md)"),
    "step": Field(Quantity("time", 0, exclusive=True), None,
                  "time step (the initial step when adaptive)"),
    "adaptive": Field(Boolean(), AlphaSettings.adaptive, "adapt the generalized-α step to tolerance"),
    "tolerance": Field(Quantity("length", 0, exclusive=True), AlphaSettings.tolerance,
                       "local displacement error per step (adaptive stepping) and the scale "
                       "of Newton's stopping test"),
    "rtol": Field(Quantity("dimensionless", 0, exclusive=True), 1e-6, "solve_ivp relative tolerance"),
    "atol": Field(Quantity("dimensionless", 0, exclusive=True), 1e-9,
                  "solve_ivp absolute tolerance (SI units of the state)"),
    "rho_inf": Field(Quantity("dimensionless", 0, 1), AlphaSettings.rho_inf,
                     "generalized-α spectral radius ρ∞"),
    "newton_tol": Field(Quantity("dimensionless", 0, exclusive=True), AlphaSettings.newton_tol,
                        "Newton stops when its correction is below newton_tol × tolerance"),
    "newton_max_iter": Field(Integer(minimum=1), AlphaSettings.newton_max_iter, "Newton iterations per step"),
    "max_step": Field(Quantity("time", 0, exclusive=True), None, "largest step"),
    "min_step": Field(Quantity("time", 0, exclusive=True), None, "smallest step"),
    "coupling_step": Field(Quantity("time", 0, exclusive=True), None,
                           "structure-orbit exchange interval (the COM state and the surface "
                           "forces are exchanged at its ends; coupling_scheme says how the "
                           "COM's extra force varies over it); default the output interval, "
                           "else max_step"),
    "coupling_scheme": Field(COUPLING_SCHEMES, None, "the COM's non-gravitational acceleration "
                             "over a coupling interval (docs/orbit_coupling.md); default "
                             "DEFAULT_COUPLING_SCHEME of missions/simulate/com_schemes.py"),
})

OUTPUT = Table("output", {
    "path": Field(Text(), None, "dataset file; default NAME.nc (`-o` overrides)"),
    "interval": Field(Quantity("time", 0, exclusive=True), None,
                      "time between samples; default scene.output_interval"),
    "variables": Field(Either(Choice("all"), ListOf(Text())), "all",
                       "variable names to write (docs/scenario_format.md), or \"all\""),
})

ANALYSIS = Table("analysis", {
    "kind": Field(Choice("cell_inflation", "fold_sweep", "isede_combinations", "valve_network"),
                  REQUIRED, "the study the scene runs instead of a single time history"),
    "samples": Field(Integer(minimum=2), 50, "number of sample points of a sweep"),
    "strains": Field(ListOf(Quantity("dimensionless", -1, exclusive=True)), [],
                     "actuation strains of a fold sweep"),
    "cell_counts": Field(ListOf(Integer(minimum=1)), [], "strip lengths (cells) of a fold sweep"),
    "cell_sizes": Field(ListOf(Quantity("length", 0, exclusive=True)), [],
                        "initial cell sizes (edge lengths) of a fold sweep's 180° fold-height map"),
    "colony_size": Field(Integer(minimum=2), 5, "cells along each side of a valve colony"),
    "damaged_cells": Field(IntList(minimum=0), [], "cells of a valve colony to isolate (grid ids "
                           "i + n·j)"),
    "target_pattern": Field(Choice("checkerboard"), "checkerboard",
                            "target pattern of a valve network"),
})

#: The whole file, after :mod:`missions.scenario.loading` has resolved and removed ``extends``.
SCENARIO = Table("scenario", {
    "scene": Field(SCENE, {}, "name, title, epoch, duration"),
    "structure": Field(STRUCTURE, REQUIRED, "the cell lattice"),
    "schedule": Field(ListOf(SCHEDULE_ENTRY), [], "gas, actuation, impact, thermal events"),
    "control": Field(CONTROL, None, "shape control"),
    "analysis": Field(ANALYSIS, None, "a study (sweep, combinations) instead of one run"),
    "orbit": Field(ORBIT, None, "the orbit (absent: no orbit, e.g. a ground test)"),
    "effects": Field(EFFECTS, {}, "environment effects; all off by default"),
    "solver": Field(SOLVER, {}, "integration settings"),
    "output": Field(OUTPUT, {}, "the dataset"),
})


def validate(data: dict[str, Any], file: str) -> dict[str, Any]:
    """Validate a merged scenario ``data`` dict; returns the SI sections with defaults filled."""
    return SCENARIO.convert(data, file, ())
