"""Units of the registered variables as written to files (issue 23 §3).

Source: CF-1.11 section 3.1: "The units attribute is required for all variables that
represent dimensional quantities"; a label, an index or a flag is no quantity, so the
registry gives it no units (kind "label", "index", "flag") and the file has no ``units``
attribute; a dimensionless ratio (an illuminated fraction, a quaternion component, a
strain) or a count keeps the dimensionless unit "1", which section 3.1 allows.
The attributes are read from the netCDF file itself (netCDF4, no CF decoding)."""

import netCDF4
import numpy as np
import pytest

import missions
from missions.output import variables
from missions.output.variables import UNITLESS_KINDS, VARIABLES
from missions.scenario.loading import load_scene
from missions.studies import effects, work_precision


def file_units(path):
    """{variable name: its ``units`` attribute or None} of a netCDF file."""
    with netCDF4.Dataset(path) as nc:
        return {name: getattr(var, "units", None) for name, var in nc.variables.items()}


def assert_registry_units(units):
    """Every registered variable of the file has exactly the registry's units (``time``'s
    are CF time units, "seconds since <epoch>")."""
    for name, written in units.items():
        if name == "time":
            assert written.startswith("seconds since "), written
            continue
        assert written == VARIABLES[name].units, (name, written)


@pytest.fixture(scope="module")
def flyby_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("units") / "apophis_flyby.nc"
    missions.run("apophis_flyby", overrides=['scene.duration="20 s"'], output=path)
    return file_units(path)


def test_labels_indices_and_flags_of_a_run_have_no_units(flyby_file):
    assert_registry_units(flyby_file)
    unitless = {n for n in flyby_file if n != "time" and VARIABLES[n].kind in UNITLESS_KINDS}
    # the lattice ids, the connectivity, the component labels and the rupture flags
    assert {"node", "element", "cell", "face", "element_nodes", "cell_nodes", "face_nodes",
            "cell_index", "face_surface", "cell_kind", "xyz_label", "rsw_label", "quat_label",
            "ijk_label", "rupture_cells"} <= unitless
    assert all(flyby_file[name] is None for name in unitless)


def test_dimensionless_ratios_and_counts_of_a_run_keep_units_one(flyby_file):
    for name in ("face_illumination", "attitude_quaternion", "newton_iterations",
                 "rupture_count"):
        assert flyby_file[name] == "1", name
    assert flyby_file["node_position"] == "m"


def test_the_study_columns_have_no_units_where_they_are_labels(tmp_path):
    """An effect budget and an accuracy table, written from given rows (no run)."""
    scene = load_scene("leo_beam_x")
    line = effects.Line(effects.Effect("J2", ("effects.gravity=\"j2\"",),
                                       ("effects.gravity=\"point\"",)),
                        changes={"com_position_change": 1.0, "com_deviation_change": np.zeros(3),
                                 "attitude_change": 0.0, "final_shape_change": 0.0},
                        walls_with=(2.0, 1.0, 3.0), walls_without=(1.0, 1.0, 1.0))
    budget = effects.Budget(scene, "leo_beam_x", 10.0, 1e-3, 1.0, [line])
    budget_units = file_units(effects.write_dataset(budget, tmp_path / "effects.nc"))
    rows = [{"label": "reference", "note": "reference", "wall_time_s": 1.0, "steps": 3}]
    accuracy_units = file_units(work_precision.write_setting_dataset(
        rows, {"steps": "accuracy_steps"}, scene, tmp_path / "accuracy.nc",
        {"label": "accuracy_integrator"}))
    for units in (budget_units, accuracy_units):
        assert_registry_units(units)
    for name in ("effect", "effect_with", "effect_without", "effect_below_tolerance"):
        assert budget_units[name] is None, name
    for name in ("setting", "accuracy_note", "accuracy_integrator"):
        assert accuracy_units[name] is None, name
    assert accuracy_units["accuracy_steps"] == "1" and budget_units["effect_attitude_change"] == "rad"


def test_every_registry_variable_has_units_exactly_when_its_kind_is_a_quantity_or_count():
    for name, v in VARIABLES.items():
        assert v.kind in variables.KINDS, name
        assert (v.units is None) == (v.kind in UNITLESS_KINDS), name
    assert VARIABLES["face_illumination"].units == "1" and VARIABLES["strain"].units == "1"


@pytest.mark.parametrize(("row", "message"), [
    ({"dims": ["node"], "kind": "index", "units": "1", "long_name": "id"},
     "variable 'v', field 'units': a variable of kind 'index' has no units"),
    ({"dims": ["node"], "kind": "id", "long_name": "id"}, "variable 'v', field 'kind': unknown kind 'id'"),
])
def test_a_unitless_kind_with_units_or_an_unknown_kind_is_an_error(row, message):
    with pytest.raises(ValueError, match=message):
        variables.parse_variable("v", row)


def test_a_label_row_without_units_parses():
    v = variables.parse_variable("v", {"dims": ["node"], "kind": "label", "long_name": "kind"})
    assert v.units is None and v.kind == "label"
