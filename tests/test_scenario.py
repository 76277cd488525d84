"""Scenario files: quantities, strict validation, extends, --set overrides, TOML round trip."""

import math
import tomllib
from dataclasses import asdict
from pathlib import Path

import pytest
from scenes import APOPHIS_ORBIT, BASE

from missions.scenario.errors import ScenarioError
from missions.scenario.files import list_scenes
from missions.scenario.format_reference import reference_markdown
from missions.scenario.loading import load_scene
from missions.scenario.overrides import parse_override
from missions.scenario.quantities import parse_quantity, parse_vector
from missions.scenario.selections import pattern_weights, selection
from missions.scenario.toml_writer import dumps_toml


def write(directory, name, text):
    path = Path(directory) / name
    path.write_text(text)
    return path


def error_of(path, overrides=()):
    with pytest.raises(ScenarioError) as caught:
        load_scene(path, overrides)
    return str(caught.value)


# --------------------------------------------------------------------------- quantities

@pytest.mark.parametrize("text, kind, expected", [
    ("15 cm", "length", 0.15),
    ("200 uN/m2", "pressure", 2e-4),
    ("1 au", "length", 1.495978707e11),
    ("4e10 kg", "mass", 4e10),
    ("0.05 s", "time", 0.05),
    ("20 deg_C", "temperature", 293.15),
    ("287.05 J/(kg K)", "specific_gas_constant", 287.05),
    ("50 %", "dimensionless", 0.5),
    ("90 deg", "angle", math.pi / 2),
    (0.3, "length", 0.3),
    (7, "mass", 7.0),
])
def test_quantities_convert_to_si(text, kind, expected):
    assert parse_quantity(text, kind) == pytest.approx(expected, rel=1e-12)


def test_astronomical_unit_is_the_iau_2012_definition():
    assert parse_quantity("1 au", "length") == 149597870700.0


@pytest.mark.parametrize("value, words", [
    ("3 kg", ["a length", "'3 kg'", "mass"]),
    ("15", ["without a unit", "15 m"]),
    ("fifteen cm", ["'fifteen cm'"]),
    (True, ["a length", "True"]),
    ("inf m", ["not finite"]),
])
def test_bad_quantities_name_the_file_field_and_expectation(value, words):
    with pytest.raises(ScenarioError) as caught:
        parse_quantity(value, "length", file="demo.toml", field=("structure", "cell_radius"))
    message = str(caught.value)
    assert message.startswith("demo.toml: structure.cell_radius: expected a length")
    for word in words:
        assert word in message


def test_vector_errors_name_the_element():
    assert parse_vector(["1 km", 2, "3 m"], "length", 3) == (1000.0, 2.0, 3.0)
    with pytest.raises(ScenarioError, match=r"x.toml: orbit.velocity\[1\]: expected a speed"):
        parse_vector([1, "2 m", 3], "speed", 3, file="x.toml", field=("orbit", "velocity"))
    with pytest.raises(ScenarioError, match="list of 3"):
        parse_vector([1, 2], "speed", 3, file="x.toml", field=("orbit", "velocity"))


# --------------------------------------------------------------------------- a valid scene

def test_base_scene_is_si_with_defaults_and_derived_values(tmp_path):
    scene = load_scene(write(tmp_path, "base.toml", BASE))
    assert scene.name == "base"
    assert asdict(scene.meta) == {"name": "base", "title": "Base scene", "summary": None,
                                  "epoch": "2026-01-01T00:00:00Z", "duration": 10.0,
                                  "output_interval": None}
    s = scene.structure
    assert s.cells == (3, 3, 2)
    assert s.cell_radius == pytest.approx(0.05)
    assert s.wall_thickness == pytest.approx(50e-6)
    assert s.reference_radius == s.cell_radius
    assert s.beam_area == pytest.approx(math.pi / 2 * 0.05 * 50e-6)
    assert s.temperature == 293.0 and s.gas_constant == 287.05
    assert s.damping_beta == 0.05 and s.damping_alpha == 0.0
    assert s.rupture_radius == 0.25 and s.held_nodes == "none"
    assert s.cell_kinds == ("flexible",) * 18
    # p V = m R T with V = 4/3 π r³
    volume = 4 / 3 * math.pi * 0.05 ** 3
    assert s.inflated_gas_mass == pytest.approx(100 * volume / (287.05 * 293.0))
    assert scene.material is s.material
    assert scene.material.shear_modulus == pytest.approx(4e9 / (2 * 1.25))
    (inflate,) = scene.schedule
    assert inflate.amount == pytest.approx(s.inflated_gas_mass)
    assert inflate.weights == (1.0,) * 18
    assert scene.control is None and scene.orbit is None
    assert scene.effects.srp is None and scene.effects.drag is None
    assert scene.effects.uniform_gravity == (0.0, 0.0, -9.80665)
    assert scene.effects_list == ()
    assert scene.solver.integrator == "generalized-alpha" and scene.solver.step == 0.01
    assert asdict(scene.output) == {"path": None, "interval": None, "variables": "all"}


def test_scene_name_defaults_to_the_file_stem(tmp_path):
    text = BASE.replace('name = "base"\n', "")
    assert load_scene(write(tmp_path, "plain_stem.toml", text)).name == "plain_stem"


# --------------------------------------------------------------------------- strict validation

def test_unknown_key_lists_the_valid_keys(tmp_path):
    path = write(tmp_path, "typo.toml", BASE.replace("pressure = ", "presure = "))
    message = error_of(path)
    assert message.startswith(f"{path}: structure.presure: unknown key 'presure'")
    assert "did you mean 'pressure'?" in message
    assert "valid keys: cells, formulation" in message
    assert "\n" not in message


def test_unknown_section_is_an_error(tmp_path):
    message = error_of(write(tmp_path, "s.toml", BASE + "\n[solvr]\nstep = 1\n"))
    assert "solvr: unknown key 'solvr' at the top level" in message
    assert "solver" in message


def test_wrong_choice_lists_the_choices(tmp_path):
    path = write(tmp_path, "c.toml", BASE.replace('cells = [3, 3, 2]',
                                                  'cells = [3, 3, 2]\nformulation = "nonlinear"'))
    message = error_of(path)
    assert message == (f"{path}: structure.formulation: expected one of 'corotational', "
                       "'linear'; found 'nonlinear' (did you mean 'linear'?)")


def test_missing_required_field_is_named(tmp_path):
    path = write(tmp_path, "m.toml", BASE.replace('density = "1390 kg/m3"\n', ""))
    assert error_of(path) == (f"{path}: structure.material.density: missing required field "
                              "(expected density [kg/m3], >= 0.1)")


def test_wrong_dimension_names_the_field(tmp_path):
    path = write(tmp_path, "d.toml", BASE.replace('"100 Pa"', '"100 kg"'))
    message = error_of(path)
    assert message.startswith(f"{path}: structure.pressure: expected a pressure")
    assert "'100 kg'" in message


def test_negative_length_is_rejected(tmp_path):
    path = write(tmp_path, "n.toml", BASE.replace('"5 cm"', '"-5 cm"'))
    assert "structure.cell_radius: expected a length > 0 m; found '-5 cm' = -0.05 m" in \
        error_of(path)


def test_both_shear_modulus_and_poisson_ratio_is_an_error(tmp_path):
    path = write(tmp_path, "g.toml", BASE.replace("poisson_ratio = 0.25",
                                                  'poisson_ratio = 0.25\nshear_modulus = "1 GPa"'))
    assert "structure.material.shear_modulus: expected exactly one of shear_modulus and " \
           "poisson_ratio; both are given" in error_of(path)


@pytest.mark.parametrize("entry, field, words", [
    ('kind = "inflate"\nduration = "1 s"\naxis = "x"', "schedule[1].axis",
     ["unknown key 'axis' for kind = 'inflate'", "valid keys: kind, start, duration"]),
    ('kind = "actuator"\nduration = "1 s"\naxis = "x"', "schedule[1].strain",
     ["missing required field"]),
    ('kind = "leak"\nrate = "1 kg"', "schedule[1].rate", ["expected a rate"]),
    ('kind = "impact"\nstart = "1 s"\nnode = 3\nimpulse = [1, 2]', "schedule[1].impulse",
     ["list of 3"]),
    ('kind = "impact"\nstart = "1 s"\nnode = 999\nimpulse = [0, 0, 1]', "schedule[1].node",
     ["node id 0..47"]),
    ('kind = "pump"\nduration = "1 s"\nfrom = "top"\nto = "above"\namount = 0.1',
     "schedule[1].to", ["expected to = 'below' with from = 'top'"]),
    ('kind = "pump"\nduration = "1 s"\nfrom = "tank"\nto = "cells"\namount = 0.1',
     "schedule[1].from", ["structure.tank_mass"]),
    ('kind = "teleport"', "schedule[1].kind", ["expected one of 'inflate', 'pump', 'vent'"]),
    ('kind = "vent"\nduration = "1 s"\namount = "2 m"', "schedule[1].amount",
     ["expected a mass"]),
    ('kind = "actuator"\nduration = "1 s"\naxis = "z"\nstrain = -0.1', "schedule[1].cells",
     ["selects no cells"]),
    ('kind = "thermal"\nduration = "1 s"\ndelta_temperature = "10 K"\ncells = [18]',
     "schedule[1].cells[0]", ["expected a cell id 0..17"]),
])
def test_schedule_entries_are_validated_per_kind(tmp_path, entry, field, words):
    path = write(tmp_path, "k.toml", BASE + f"\n[[schedule]]\n{entry}\n")
    message = error_of(path)
    assert message.startswith(f"{path}: {field}: "), message
    for word in words:
        assert word in message


def test_pump_pairs_each_top_cell_with_the_cell_below(tmp_path):
    entry = ('\n[[schedule]]\nkind = "pump"\nduration = "2 s"\nfrom = "top"\nto = "below"\n'
             'amount = "1 ug"\ncells = [9, 13, 2]\n')
    scene = load_scene(write(tmp_path, "p.toml", BASE + entry))
    pump = scene.schedule[1]
    assert pump.amount == pytest.approx(1e-9)
    # cell 2 is in the bottom layer, so it is not a source
    assert pump.pairs == ((9, 0, 1.0), (13, 4, 1.0))


def test_patterns_give_weights_per_cell():
    shape = (4, 4, 1)
    checker = pattern_weights(selection({"kind": "checkerboard", "parity": 1, "layer": "all",
                                         "scale": 1.0}), shape)
    assert checker[:4] == [0.0, 1.0, 0.0, 1.0]
    assert sum(checker) == 8
    line = pattern_weights(selection({"kind": "line", "axis": "y", "index": 1, "width": 1,
                                      "layer": "all", "scale": 2.0}), shape)
    assert [c for c, w in enumerate(line) if w] == [1, 5, 9, 13]
    assert set(line) == {0.0, 2.0}
    circle = pattern_weights(selection({"kind": "circle", "radius": None, "center": None,
                                        "layer": "all", "scale": 1.0}), shape)
    assert circle[5] == circle[6] == max(circle)       # the four centre cells
    assert circle[0] == min(circle)                      # a corner
    top = pattern_weights(selection({"kind": "uniform", "layer": "top", "scale": 1.0}), (2, 2, 2))
    assert top == [0.0] * 4 + [1.0] * 4


def test_cell_kinds_from_patterns(tmp_path):
    kinds = ('\n[[structure.kinds]]\nkind = "rigid"\ncells = "all"\n'
             '[[structure.kinds]]\nkind = "broken"\ncells = [4]\n')
    text = BASE.replace("\n[structure.material]", kinds + "\n[structure.material]")
    scene = load_scene(write(tmp_path, "kinds.toml", text))
    assert scene.structure.cell_kinds[4] == "broken"
    assert scene.structure.cell_kinds.count("rigid") == 17
    # broken cells take no gas
    assert scene.schedule[0].weights[4] == 0.0


def test_effects_that_need_an_orbit(tmp_path):
    path = write(tmp_path, "e.toml", BASE + '\n[effects]\nsrp = true\n')
    assert error_of(path) == f"{path}: effects.srp: needs an [orbit] section"


def test_orbit_and_effects(tmp_path):
    text = BASE + APOPHIS_ORBIT + 'shadow = "cylindrical"\n'
    scene = load_scene(write(tmp_path, "o.toml", text))
    assert asdict(scene.orbit.primary) == {"name": "apophis", "mass": 4e10, "radius": 162.5}
    assert scene.orbit.sun.direction == pytest.approx((0.6, 0.0, 0.8))
    assert scene.orbit.sun.distance == 149597870700.0
    assert scene.orbit.inclination == 0.0
    assert asdict(scene.effects.srp) == {"pressure": pytest.approx(1e-4), "specular": 1.0,
                                         "diffuse": 0.0}
    assert scene.effects_list == ("gravity=point", "srp", "shadow=cylindrical")
    message = error_of(write(tmp_path, "o2.toml", text + '\ndrag = true\n'))
    assert "effects.drag: drag is modelled for primary = 'earth' only; found 'apophis'" in message


def test_orbit_needs_exactly_one_initial_state(tmp_path):
    text = BASE + '\n[orbit]\ncircular_radius = "7000 km"\nposition = [7e6, 0, 0]\n'
    assert "orbit: expected exactly one initial state" in error_of(write(tmp_path, "x.toml", text))


def test_control_target_needs_its_parameter(tmp_path):
    text = BASE + '\n[control]\ntarget = "paraboloid"\ncycles = 10\nradius = "2 m"\n'
    message = error_of(write(tmp_path, "ctl.toml", text))
    assert "control.focal_length: missing required field for target = 'paraboloid'" in message


def test_fixed_step_generalized_alpha_needs_a_step(tmp_path):
    path = write(tmp_path, "st.toml", BASE.replace('step = "0.01 s"', "adaptive = false"))
    assert "solver.step: missing required field for a fixed-step generalized-alpha run" in \
        error_of(path)


def test_invalid_toml_is_one_line(tmp_path):
    path = write(tmp_path, "bad.toml", "[scene]\nduration = 1 s\n")
    message = error_of(path)
    assert message.startswith(f"{path}: not valid TOML:") and "\n" not in message


# --------------------------------------------------------------------------- extends and --set

CHILD = """\
extends = "base.toml"

[scene]
title = "Child scene"

[structure]
cells = [4, 4, 2]
initial = "inflated"          # a vent needs gas to let out (checked on load)

[[schedule]]
kind = "vent"
duration = "1 s"
amount = 0.5
"""


def test_extends_merges_tables_and_replaces_schedule(tmp_path):
    write(tmp_path, "base.toml", BASE)
    scene = load_scene(write(tmp_path, "child.toml", CHILD))
    assert scene.name == "child"                      # not inherited from base
    assert scene.meta.title == "Child scene"
    assert scene.meta.duration == 10.0                # inherited
    assert scene.structure.cells == (4, 4, 2)         # child wins
    assert scene.structure.pressure == 100.0          # merged from base
    assert [e.kind for e in scene.schedule] == ["vent"]   # list replaced
    assert scene.sources == (str(tmp_path / "base.toml"), str(tmp_path / "child.toml"))
    assert "extends" not in scene.raw


def test_set_overrides_win_over_extends(tmp_path):
    write(tmp_path, "base.toml", BASE)
    child = write(tmp_path, "child.toml", CHILD)
    scene = load_scene(child, ['solver.step="0.05 s"', "structure.cells=[3,3,2]",
                               "schedule.0.amount=0.25", "scene.duration=20 s",
                               "effects.gravity=uniform"])
    assert scene.solver.step == 0.05
    assert scene.structure.cells == (3, 3, 2)
    assert scene.schedule[0].amount == pytest.approx(0.25 * scene.structure.inflated_gas_mass)
    assert scene.meta.duration == 20.0
    assert scene.effects.gravity == "uniform"
    assert scene.raw["solver"]["step"] == "0.05 s"
    assert scene.sources[-1] == "--set effects.gravity=uniform"


def test_errors_name_the_source_of_the_bad_value(tmp_path):
    write(tmp_path, "base.toml", BASE.replace('"100 Pa"', '"100 kg"'))
    child = write(tmp_path, "child.toml", CHILD)
    assert error_of(child).startswith(f"{tmp_path / 'base.toml'}: structure.pressure:")
    message = error_of(child, ["structure.pressure=100 Pa", "solver.step=fast"])
    assert message.startswith("--set solver.step=fast: solver.step: expected a time")


def test_extends_cycle_and_missing_parent(tmp_path):
    write(tmp_path, "a.toml", 'extends = "b.toml"\n' + BASE)
    write(tmp_path, "b.toml", 'extends = "a.toml"\n')
    assert "extends: extends forms a cycle" in error_of(tmp_path / "a.toml")
    path = write(tmp_path, "orphan.toml", 'extends = "no_such_builtin"\n')
    message = error_of(path)
    assert message.startswith(f"{path}: extends: no built-in scene named 'no_such_builtin'")


def test_parse_override_values():
    assert parse_override("structure.cells=[3,3,2]") == (("structure", "cells"), [3, 3, 2])
    assert parse_override('solver.step="0.05 s"') == (("solver", "step"), "0.05 s")
    assert parse_override("solver.step=0.05 s") == (("solver", "step"), "0.05 s")
    assert parse_override("orbit.primary=earth") == (("orbit", "primary"), "earth")
    assert parse_override("solver.adaptive=true") == (("solver", "adaptive"), True)
    assert parse_override("schedule.1.start=2") == (("schedule", 1, "start"), 2)
    with pytest.raises(ScenarioError, match="expected KEY=VALUE"):
        parse_override("solver.step")


# --------------------------------------------------------------------------- TOML text

def test_resolved_text_round_trips_to_the_merged_dict(tmp_path):
    write(tmp_path, "base.toml", BASE + '\n[[structure.kinds]]\nkind = "rigid"\n'
          'cells = {kind = "cross", width = 1.5}\n')
    scene = load_scene(write(tmp_path, "child.toml", CHILD), ["structure.cells=[3,3,2]"])
    assert tomllib.loads(scene.resolved_text) == scene.raw
    assert scene.raw["structure"]["cells"] == [3, 3, 2]
    assert scene.raw["scene"]["name"] == "child"
    assert scene.resolved_text.startswith("# scene 'child'")
    # the resolved text is itself a valid, equivalent scenario
    again = load_scene(write(tmp_path, "again.toml", scene.resolved_text))
    assert again.structure == scene.structure and again.schedule == scene.schedule


@pytest.mark.parametrize("name", list_scenes())
def test_show_text_of_every_built_in_scene_is_the_same_scenario(tmp_path, name):
    # what `missions show NAME` prints (Scene.resolved_text, written by tomli_w) parses with
    # tomllib to the merged file, and loads again to the same validated sections
    scene = load_scene(name)
    assert tomllib.loads(scene.resolved_text) == scene.raw
    again = load_scene(write(tmp_path, f"{name}.toml", scene.resolved_text))
    for section in ("meta", "structure", "schedule", "control", "analysis", "orbit", "effects",
                    "solver", "output"):
        assert getattr(again, section) == getattr(scene, section), section


def test_toml_emitter_handles_awkward_values():
    data = {"a": "quote \" backslash \\ tab \t newline \n del \x7f é",
            "odd key": 1, "f": [1.5, float("inf"), -0.0, 1e-300], "b": False,
            "nested": {"deep": {"x": []}, "list": [{"in": {"z": 1}}, {"in": {"z": 2}}]},
            "mixed": [1, "two", [3]], "inline": [{"p": 1}, 2]}
    assert tomllib.loads(dumps_toml(data, "two\nlines")) == data


# --------------------------------------------------------------------------- docs

def test_docs_hold_the_generated_field_reference():
    docs = Path(__file__).resolve().parents[1] / "docs" / "scenario_format.md"
    assert reference_markdown() in docs.read_text()
