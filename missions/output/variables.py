"""The registry of dataset variables (docs/datasets.md): names are a contract with
notebooks and reports.

The rows live in the data file ``missions/output/variables.toml`` (one table per
variable, grouped by the run or study that writes them); this module reads it once
at import into :data:`VARIABLES`, in the file's order, and checks every row: a
missing or unknown field, a dimension outside :data:`DIMENSIONS` or a frame outside
:func:`frame_descriptions` is a ``ValueError`` naming the variable and the field.

Each :class:`Variable` gives its dimensions, CF ``units`` (UDUNITS syntax),
``long_name``, the ``frame`` of vector components (or ``None``) and the CF
``standard_name`` where the CF table has one. Frames: ``"structure"`` (non-
rotating, origin at the structure's centre of mass, axes parallel to the orbit
frame), ``"orbit"`` (inertial, centred on the primary), ``"rsw"`` (radial,
along-track, cross-track of the reference orbit), ``"structure_body_to_orbit"``
(the rotation taking the initial lattice to the current one).

netCDF gives each dimension one size, so the corner dimensions are
``element_end`` (2), ``cell_corner`` (8) and ``face_corner`` (4).
"""

import tomllib
from collections.abc import Hashable, Mapping
from dataclasses import MISSING, dataclass, fields
from importlib import resources
from typing import NoReturn

from orbit.shadow import EVENT_KINDS


@dataclass(frozen=True)
class Variable:
    """One dataset variable: dims, CF units (``None`` for a kind in :data:`UNITLESS_KINDS`),
    long_name, frame, standard_name, kind (one of :data:`KINDS`) and, for a flag, the CF
    ``flag_meanings`` of the values 0 and 1 (CF-1.11 section 3.5)."""

    dims: tuple[str, ...]
    units: str | None
    long_name: str
    frame: str | None = None
    standard_name: str | None = None
    kind: str = "quantity"
    flag_meanings: str | None = None


#: What a variable holds (the registry's ``kind`` field) → what that means for its units.
#: CF-1.11 section 3.1 requires ``units`` only of dimensional quantities; a dimensionless
#: ratio may keep ``"1"``, and counts keep it too, as the CF standard-name table gives
#: counts (``number_of_observations``) the canonical unit ``1``.
KINDS = {
    "quantity": 'a physical quantity: CF units ("1" for a dimensionless ratio)',
    "count": 'a number of things (steps, valves, cells, gas units): units "1"',
    "label": "a string naming a component, a kind, a setting or an effect: no units",
    "index": "a 0-based id or lattice index: no units",
    "flag": "1 or 0 (yes or no) per item: no units",
}
#: The kinds that have no ``units`` attribute (CF-1.11 section 3.1: not a quantity).
UNITLESS_KINDS = ("label", "index", "flag")


#: Every dimension a registered variable may have.
DIMENSIONS = (
    # the runs': time, vector components, lattice, corners, events, optics
    "time", "xyz", "rsw", "quat", "ijk", "node", "element", "cell", "face",
    "element_end", "cell_corner", "face_corner", "rupture", "shadow_event", "focus_distance",
    # the studies'
    "sample", "strain", "cell_count", "cell_size", "combination", "setting",
    "architecture", "damaged_cell", "colony_i", "colony_j", "effect", "repeat",
)

#: Valve-network study columns (``[analysis] kind = "valve_network"``), one value per
#: architecture, in the order the study writes them.
VALVE_COLUMNS = ("cell_valves", "outlet_valves", "valves", "gas_drawn", "gas_vented", "operations",
                 "valve_openings", "thesis_valves", "thesis_gas")


#: Labels of the component dimensions, written as coordinates.
COMPONENT_LABELS = {
    "xyz": ("x", "y", "z"),
    "rsw": ("radial", "along_track", "cross_track"),
    "quat": ("w", "x", "y", "z"),
    "ijk": ("i", "j", "k"),
}


#: Variables that describe the model or the solver rather than a simulated quantity:
#: ACDD-1.3 ``coverage_content_type = "auxiliaryInformation"`` (the rest are
#: ``"modelResult"``, and coordinates ``"coordinate"``).
AUXILIARY = ("node_reference_position", "element_nodes", "cell_nodes", "face_nodes",
             "face_surface", "cell_kind", "node_mass", "newton_iterations", "wall_time")


def coverage_content_type(name: Hashable, is_coordinate: bool = False) -> str:
    """The ACDD-1.3 ``coverage_content_type`` of the variable ``name``."""
    if is_coordinate:
        return "coordinate"
    return "auxiliaryInformation" if name in AUXILIARY else "modelResult"


#: ACDD ``keywords`` of every run dataset.
KEYWORDS = ("inflatable structures, cellular structures, multibody dynamics, orbit dynamics, "
            "attitude dynamics, solar radiation pressure, shape control, simulation")

#: Dimensions that get a 0-based integer index coordinate when a dataset has them.
INDEX_DIMS = ("node", "element", "cell", "face")


def frame_descriptions(primary: str | None) -> dict[str, str]:
    """The ``frame`` attribute values → what each frame is, for a scene whose
    ``[orbit] primary`` is ``primary`` (a body name, or ``None`` without an orbit).

    The orbit frame is the primary-centred inertial frame with ICRF axes (the
    Sun ephemeris, :mod:`orbit.sun`, is given in these axes); for the Earth it is
    the GCRS (IERS Conventions 2010, ch. 2).
    """
    if primary is None:
        orbit = "no orbit: the structure frame is inertial"
    elif primary == "earth":
        orbit = "GCRS: geocentric inertial, axes of the ICRF"
    else:
        orbit = f"{primary}-centred inertial, axes of the ICRF"
    return {
        "orbit": orbit,
        "structure": "non-rotating, origin at the structure's centre of mass, axes parallel "
                     "to the orbit frame",
        "rsw": "radial, along-track, cross-track axes of the reference orbit at each time",
        "structure_body_to_orbit": "rotation from the initial lattice axes to the current "
                                   "lattice, expressed in the orbit frame",
    }


#: What the time coordinate counts (written as the ``time_scale`` attribute).
TIME_SCALE = ("SI seconds (TT-uniform) after the scene epoch; the epoch is a UTC calendar "
              "date")


#: The data file of the registry, in this package.
REGISTRY_FILE = "variables.toml"


def parse_variable(name: str, row: object) -> Variable:
    """The :class:`Variable` of the table ``[name]`` of the data file, checked.

    Fields are those of :class:`Variable` (the ones without a default are required);
    ``dims`` is a list of names from :data:`DIMENSIONS`, the others are strings,
    ``frame`` one of :func:`frame_descriptions`. ``{event_kinds}`` in ``long_name``
    becomes the list of shadow event kinds (:data:`orbit.shadow.EVENT_KINDS`).
    """

    def fail(field: str, problem: str) -> NoReturn:
        raise ValueError(f"{REGISTRY_FILE}: variable {name!r}, field {field!r}: {problem}")

    if not isinstance(row, Mapping):
        raise ValueError(f"{REGISTRY_FILE}: variable {name!r}: expected a table of fields, got {row!r}")
    known = {f.name: f for f in fields(Variable)}
    for field in row.keys() - known.keys():
        fail(field, f"unknown field (fields: {', '.join(known)})")
    kind = row.get("kind", "quantity")
    if kind not in KINDS:
        fail("kind", f"unknown kind {kind!r} (kinds: {', '.join(KINDS)})")
    unitless = kind in UNITLESS_KINDS
    if unitless and "units" in row:
        fail("units", f"a variable of kind {kind!r} has no units (CF-1.11 section 3.1)")
    for field, spec in known.items():
        if field not in row and spec.default is MISSING and not (field == "units" and unitless):
            fail(field, "missing")
        if field != "dims" and not isinstance(row.get(field, ""), str):
            fail(field, f"expected a string, got {row[field]!r}")
    if (kind == "flag") != ("flag_meanings" in row) or len(row.get("flag_meanings", "a b").split()) != 2:
        fail("flag_meanings", "a flag, and only a flag, needs two words: what 0 and 1 mean")
    dims = row["dims"]
    if not isinstance(dims, list) or not all(isinstance(dim, str) for dim in dims):
        fail("dims", f"expected a list of dimension names, got {dims!r}")
    for dim in dims:
        if dim not in DIMENSIONS:
            fail("dims", f"unknown dimension {dim!r} (dimensions: {', '.join(DIMENSIONS)})")
    if "frame" in row and row["frame"] not in frame_descriptions(None):
        fail("frame", f"unknown frame {row['frame']!r} (frames: {', '.join(frame_descriptions(None))})")
    long_name = row["long_name"].replace("{event_kinds}", ", ".join(EVENT_KINDS))
    return Variable(**{"units": None, **row, "dims": tuple(dims), "long_name": long_name})


def load_registry(text: str) -> dict[str, Variable]:
    """name → :class:`Variable` of every table of the TOML ``text``, in its order."""
    return {name: parse_variable(name, row) for name, row in tomllib.loads(text).items()}


#: name -> Variable: every variable any run or study writes (from :data:`REGISTRY_FILE`).
VARIABLES = load_registry(resources.files("missions.output").joinpath(REGISTRY_FILE)
                          .read_text(encoding="utf-8"))


def variable(name: str) -> Variable:
    """The registered :class:`Variable` ``name``; ``KeyError`` naming close matches."""
    try:
        return VARIABLES[name]
    except KeyError:
        import difflib

        close = difflib.get_close_matches(name, VARIABLES, n=3)
        hint = f"; did you mean {', '.join(close)}?" if close else ""
        raise KeyError(f"variable {name!r} is not registered{hint}") from None

