"""Malformed scenario files and ``--set`` overrides: each is refused with one
:class:`ScenarioError` line naming the file (or override), the field and what was
expected — never a traceback, never minutes of work (docs/faults.md).

The cases are checked through :func:`load_scene` (what ``missions check`` and
``missions run`` call first); a few are run through the command line as a
subprocess to show exit code 2 and a single stderr line.
"""

import subprocess
import sys
from pathlib import Path

import pytest
from scenes import BASE

from missions.scenario.errors import ScenarioError
from missions.scenario.limits import MAX_FILE_BYTES, check_lattice, lattice_dof
from missions.scenario.loading import load_scene


def edit(old, new):
    """BASE with ``old`` replaced by ``new`` (which must occur)."""
    assert old in BASE
    return BASE.replace(old, new, 1)


def add(section_text):
    return BASE + "\n" + section_text + "\n"


TANK_PUMP = ('\n[[schedule]]\nkind = "pump"\nfrom = "tank"\nto = "cells"\nstart = "6 s"\n'
             'duration = "1 s"\namount = {amount}\n')
ORBIT = '[orbit]\nprimary = "earth"\n{state}\n\n[effects]\ngravity = "point"\n'
SRP = "srp = true\n"

DEEP = "x = " + "[" * 3000 + "]" * 3000 + "\n"

#: (id, file content (str or bytes), overrides, field or "" for the whole file, fragment)
FILES = [
    # -- the bytes of the file ---------------------------------------------------------
    ("binary-garbage", bytes(range(128, 256)) * 3, (), "", "not UTF-8 text"),
    ("latin1-comment", b"# caf\xe9\n" + BASE.encode(), (), "", "byte 0xe9 on line 1"),
    ("latin1-value", edit('title = "Base scene"', 'title = "Base sc\u00e8ne"').encode("latin-1"),
     (), "", "not UTF-8 text"),
    ("utf16", BASE.encode("utf-16"), (), "", "not UTF-8 text"),
    ("empty", "", (), "", "the file is empty"),
    ("only-comments", "# nothing here\n\n   \n# still nothing\n", (), "", "the file is empty"),
    ("nested-3000", DEEP, (), "", "nested more than 16 deep"),
    ("nested-100", "x = " + "[" * 100 + "]" * 100 + "\n", (), "", "nested more than 16 deep"),
    ("too-large", BASE + "#" * (MAX_FILE_BYTES + 1), (), "", "a scenario is at most"),
    ("not-toml", "this is not toml\n", (), "", "not valid TOML"),
    ("unclosed-table", "[scene\nduration = 1\n", (), "", "not valid TOML"),
    ("duplicate-key", BASE.replace('duration = "10 s"', 'duration = "10 s"\nduration = "2 s"', 1),
     (), "", "not valid TOML"),
    # -- lattice size ------------------------------------------------------------------
    ("cells-1e9", edit("cells = [3, 3, 2]", "cells = [1000000000, 3, 2]"), (),
     "structure.cells", "GB available"),
    ("cells-10000^2", edit("cells = [3, 3, 2]", "cells = [10000, 10000, 2]"), (),
     "structure.cells", "GB available"),
    ("cells-float", edit("cells = [3, 3, 2]", "cells = [1e9, 3, 2]"), (),
     "structure.cells", "expected list of 3 integers"),
    ("cells-zero", edit("cells = [3, 3, 2]", "cells = [0, 3, 2]"), (),
     "structure.cells", "integers >= 1"),
    ("cells-two", edit("cells = [3, 3, 2]", "cells = [3, 3]"), (),
     "structure.cells", "list of 3 integers"),
    ("cells-negative", edit("cells = [3, 3, 2]", "cells = [3, -3, 2]"), (),
     "structure.cells", "integers >= 1"),
    ("cells-string", edit("cells = [3, 3, 2]", 'cells = "3x3x2"'), (),
     "structure.cells", "list of 3 integers"),
    # -- physical ranges ---------------------------------------------------------------
    ("radius-parsec", edit('cell_radius = "5 cm"', 'cell_radius = "15 parsec"'), (),
     "structure.cell_radius", "at most 1e+14 m"),
    ("radius-huge-int", edit('cell_radius = "5 cm"', "cell_radius = " + "9" * 400), (),
     "structure.cell_radius", "not finite"),
    ("radius-negative", edit('cell_radius = "5 cm"', 'cell_radius = "-5 cm"'), (),
     "structure.cell_radius", "> 0"),
    ("radius-zero", edit('cell_radius = "5 cm"', "cell_radius = 0"), (),
     "structure.cell_radius", "> 0"),
    ("radius-wrong-unit", edit('cell_radius = "5 cm"', 'cell_radius = "5 kg"'), (),
     "structure.cell_radius", "physical type: mass"),
    ("radius-no-unit", edit('cell_radius = "5 cm"', 'cell_radius = "5"'), (),
     "structure.cell_radius", "without a unit"),
    ("radius-nan", edit('cell_radius = "5 cm"', "cell_radius = nan"), (),
     "structure.cell_radius", "not finite"),
    ("radius-inf", edit('cell_radius = "5 cm"', "cell_radius = inf"), (),
     "structure.cell_radius", "not finite"),
    ("radius-bool", edit('cell_radius = "5 cm"', "cell_radius = true"), (),
     "structure.cell_radius", "expected a length"),
    ("radius-list", edit('cell_radius = "5 cm"', 'cell_radius = ["5 cm"]'), (),
     "structure.cell_radius", "expected a length"),
    ("radius-garbage-unit", edit('cell_radius = "5 cm"', 'cell_radius = "5 furlongz"'), (),
     "structure.cell_radius", "not a number with units"),
    ("pressure-1e15", edit('pressure = "100 Pa"', 'pressure = "1e15 Pa"'), (),
     "structure.pressure", "at most 1e+12 Pa"),
    ("density-neutron-star", edit('density = "1390 kg/m3"', 'density = "4e17 kg/m3"'), (),
     "structure.material.density", "at most 100000 kg/m3"),
    ("duration-millennium", edit('duration = "10 s"', 'duration = "1000 yr"'), (),
     "scene.duration", "at most 5e+09 s"),
    ("duration-negative", edit('duration = "10 s"', 'duration = "-10 s"'), (),
     "scene.duration", "> 0"),
    ("duration-missing", edit('duration = "10 s"\n', ""), (),
     "scene.duration", "missing required field"),
    ("poisson-0.6", edit("poisson_ratio = 0.25", "poisson_ratio = 0.6"), (),
     "structure.material.poisson_ratio", "<= 0.5"),
    ("temperature-1e6", edit('pressure = "100 Pa"', 'pressure = "100 Pa"\ntemperature = "1e6 K"'),
     (), "structure.temperature", "at most 100000 K"),
    # -- keys, types, tables -------------------------------------------------------------
    ("unknown-key", edit('title = "Base scene"', 'title = "Base scene"\ncolour = "red"'), (),
     "scene.colour", "unknown key 'colour'"),
    ("typo-key", edit('wall_thickness = "50 um"', 'wall_thicknes = "50 um"'), (),
     "structure.wall_thicknes", "did you mean 'wall_thickness'"),
    ("unknown-section", add("[bogus]\nx = 1"), (), "bogus", "unknown key 'bogus'"),
    ("scene-not-table", 'scene = 3\n', (), "scene", "expected a table"),
    ("structure-missing", "[scene]\nduration = \"1 s\"\n", (), "structure", "missing required"),
    ("schedule-not-list", "schedule = 3\n" + edit('[[schedule]]\nkind = "inflate"\n'
                                                   'duration = "5 s"\n', ""), (),
     "schedule", "expected a list"),
    ("schedule-kind-missing", add('[[schedule]]\nduration = "1 s"'), (),
     "schedule[1].kind", "missing required field"),
    ("schedule-kind-typo", add('[[schedule]]\nkind = "inflat"\nduration = "1 s"'), (),
     "schedule[1].kind", "did you mean 'inflate'"),
    ("schedule-cell-out-of-range", add('[[schedule]]\nkind = "inflate"\nduration = "1 s"\n'
                                       "cells = [99]"), (), "schedule[1].cells[0]",
     "cell id 0..17"),
    ("schedule-cell-huge", add('[[schedule]]\nkind = "inflate"\nduration = "1 s"\n'
                               "cells = [99999999999999999999999]"), (),
     "schedule[1].cells[0]", "cell id 0..17"),
    ("held-node-out-of-range", edit('wall_thickness = "50 um"',
                                    'wall_thickness = "50 um"\nheld_nodes = [999]'), (),
     "structure.held_nodes[0]", "node id 0..47"),
    ("epoch-garbage", edit('duration = "10 s"', 'duration = "10 s"\nepoch = "yesterday"'), (),
     "scene.epoch", "ISO 8601"),
    ("epoch-offset", edit('duration = "10 s"', 'duration = "10 s"\nepoch = "2026-01-01T00:00:00+02:00"'),
     (), "scene.epoch", "offset zero"),
    ("formulation-typo", edit('wall_thickness = "50 um"',
                              'wall_thickness = "50 um"\nformulation = "corotationl"'), (),
     "structure.formulation", "did you mean"),
    ("extends-missing", 'extends = "no_such_scene"\n', (), "extends", "no built-in scene"),
    ("extends-number", "extends = 3\n", (), "extends", "expected a built-in scene name"),
    ("both-elastic", edit("poisson_ratio = 0.25", 'poisson_ratio = 0.25\nshear_modulus = "1 GPa"'),
     (), "structure.material.shear_modulus", "exactly one"),
    # -- failures the run used to find (exit 1 after computing), now refused by check ----
    # BASE inflates every cell to its inflated gas mass by t = 5 s; venting 2 × that mass
    # drives it to -1 × at the vent's end (structure.cells.gas.GasSchedule's exact check).
    ("vent-more-than-held", add('[[schedule]]\nkind = "vent"\nstart = "6 s"\n'
                                'duration = "1 s"\namount = 2.0'), (),
     "schedule[1].amount", "below 0"),
    ("tank-overdrawn", edit('wall_thickness = "50 um"', 'wall_thickness = "50 um"\n'
                            'tank_mass = "1 ug"') + TANK_PUMP.format(amount=0.5), (),
     "schedule[1].amount", "tank_mass = 1e-09 kg"),
    ("tank-empty", edit('wall_thickness = "50 um"', 'wall_thickness = "50 um"\n'
                        'tank_mass = "0 kg"') + TANK_PUMP.format(amount=0.5), (),
     "schedule[1].amount", "empties at t = 6 s"),
    ("tank-pump-negative", edit('wall_thickness = "50 um"', 'wall_thickness = "50 um"\n'
                                'tank_mass = "1 mg"') + TANK_PUMP.format(amount=-0.5), (),
     "schedule[1].amount", "no return valve"),
    # WGS-84 equatorial radius 6378.137 km: a COM at 6000 km is 378 km inside the Earth,
    # at 6378.137 km + 2 cm the stowed 3 x 3 x 2 lattice (edge 2·∛(3·r²·t) = 1.44 cm for
    # r = 5 cm, t = 50 um: half-diagonal 0.72 cm·√22 = 3.4 cm) reaches below the surface.
    ("start-inside-earth", add(ORBIT.format(state='circular_radius = "6000 km"')), (),
     "orbit.circular_radius", "the centre of mass is 3.78e+05 m below"),
    ("start-node-below-surface", add(ORBIT.format(state='circular_radius = "6378137.02 m"')),
     (), "orbit.circular_radius", "the lattice reaches"),
    ("start-position-inside", add(ORBIT.format(state='position = ["1000 km", 0, 0]\n'
                                                     'velocity = [0, "7 km/s", 0]')), (),
     "orbit.position", "below"),
    # DE421 (skyfield-data) spans 1899-07-29 .. 2053-10-08 (orbit/sun.py reads the span).
    ("epoch-before-de421", add(ORBIT.format(state='circular_altitude = "400 km"') + SRP).replace(
        'duration = "10 s"', 'duration = "10 s"\nepoch = "1850-01-01T00:00:00Z"'), (),
     "scene.epoch", "outside the DE421 ephemeris"),
    ("epoch-after-de421", add(ORBIT.format(state='circular_altitude = "400 km"') + SRP).replace(
        'duration = "10 s"', 'duration = "10 s"\nepoch = "2060-01-01T00:00:00Z"'), (),
     "scene.epoch", "outside the DE421 ephemeris"),
    ("end-after-de421", add(ORBIT.format(state='circular_altitude = "400 km"') + SRP).replace(
        'duration = "10 s"', 'duration = "3 d"\nepoch = "2053-10-07T00:00:00Z"'), (),
     "scene.epoch", "outside the DE421 ephemeris"),
]

#: (id, overrides, source fragment, field, message fragment) — on the valid BASE file.
OVERRIDES = [
    ("set-cells-1e9", ("structure.cells=[1000000000, 3, 2]",), "--set structure.cells",
     "structure.cells", "GB available"),
    ("set-cells-10000^2", ("structure.cells=[10000, 10000, 2]",), "--set structure.cells",
     "structure.cells", "GB available"),
    ("set-cells-overflow", ("structure.cells=[1, 1, 99999999999999999999999]",),
     "--set structure.cells", "structure.cells", "GB available"),
    ("set-nested-3000", ("structure.cells=" + "[" * 3000 + "]" * 3000,), "characters)",
     "", "more than 16 deep"),
    ("set-new-section", ("orbit.primary=earth",), "--set orbit.primary", "orbit",
     "exactly one initial state"),
    ("set-new-control", ("control.kp=1",), "--set control.kp", "control.kp", "unknown key"),
    ("set-no-equals", ("structure.cells",), "--set structure.cells", "", "expected KEY=VALUE"),
    ("set-bad-key", ("structure..cells=[1,1,1]",), "--set", "", "dotted key"),
    ("set-no-entry", ("schedule.5.start=1 s",), "--set schedule.5.start", "schedule[5]",
     "no entry 5"),
    ("set-into-scalar", ("scene.duration.x=1",), "--set scene.duration.x", "scene.duration",
     "not a table"),
    ("set-parsec", ("structure.cell_radius=15 parsec",), "--set structure.cell_radius",
     "structure.cell_radius", "at most 1e+14 m"),
    ("set-step-1e-30", ("solver.step=1e-30 s",), "--set solver.step", "solver.step",
     "does not advance"),
    ("set-min-step-1e-30", ("solver.min_step=1e-30 s",), "--set solver.min_step",
     "solver.min_step", "does not advance"),
    # 10 s / 1e-8 s = 1e9 fixed steps > 1e8
    ("set-step-1e9-steps", ("solver.adaptive=false", "solver.step=1e-8 s"), "--set solver.step",
     "solver.step",
     "1e+09 fixed steps"),
    ("set-duration-inf", ("scene.duration=1e400",), "--set scene.duration", "scene.duration",
     "not finite"),
]


@pytest.mark.parametrize("content, overrides, field, fragment",
                         [c[1:] for c in FILES], ids=[c[0] for c in FILES])
def test_malformed_file_is_one_line_naming_file_and_field(tmp_path, content, overrides, field,
                                                          fragment):
    path = tmp_path / "bad.toml"
    (path.write_bytes if isinstance(content, bytes) else path.write_text)(content)
    with pytest.raises(ScenarioError) as caught:
        load_scene(path, overrides)
    error = caught.value
    assert error.path == str(path)
    assert error.field == field
    assert fragment in error.message
    assert "\n" not in str(error)


@pytest.mark.parametrize("overrides, source, field, fragment",
                         [c[1:] for c in OVERRIDES], ids=[c[0] for c in OVERRIDES])
def test_malformed_override_blames_the_override(tmp_path, overrides, source, field, fragment):
    path = tmp_path / "base.toml"
    path.write_text(BASE)
    with pytest.raises(ScenarioError) as caught:
        load_scene(path, overrides)
    error = caught.value
    assert error.path.startswith("--set") and source in error.path
    assert error.field == field
    assert fragment in error.message
    assert "\n" not in str(error) and len(str(error)) < 400


def test_lattice_bound_is_the_stated_per_dof_estimate():
    # 6 DOF per node, (nx+1)(ny+1)(nz+1) nodes: 3 x 3 x 2 cells -> 4·4·3 = 48 nodes, 288 DOF.
    assert lattice_dof((3, 3, 2)) == 288
    # The estimate: 0.3 GB + 10 kB per DOF (missions.scenario.limits, measured up to 1 M DOF).
    need = 300_000_000 + 288 * 10_000
    check_lattice((3, 3, 2), "f", ("structure", "cells"), memory=need)
    with pytest.raises(ScenarioError, match=r"needs about 0\.303 GB \(0\.3 GB and 10 kB per"):
        check_lattice((3, 3, 2), "f", ("structure", "cells"), memory=need - 1)
    # the 236 x 236 x 2 sheet (1,011,042 DOF; docs/scaling.md): 10.4 GB, run here in 6.58 GB
    check_lattice((236, 236, 2), "f", ("structure", "cells"), memory=10_500_000_000)


def missions(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "missions.cli", *map(str, args)],
                          capture_output=True, text=True, timeout=120, cwd=cwd)


@pytest.mark.parametrize("content", [b"# caf\xe9\n" + BASE.encode(), DEEP.encode(),
                                     bytes(range(256)), b""],
                         ids=["latin1", "nested-3000", "binary", "empty"])
def test_check_refuses_unreadable_files_with_exit_2(tmp_path, content):
    path = tmp_path / "bad.toml"
    path.write_bytes(content)
    done = missions("check", path)
    assert done.returncode == 2, done.stderr
    assert len(done.stderr.strip().splitlines()) == 1 and str(path) in done.stderr


def test_check_refuses_a_huge_lattice_override_at_once(tmp_path):
    path = tmp_path / "base.toml"
    path.write_text(BASE)
    done = missions("check", path, "--set", "structure.cells=[1, 1, 99999999999999999999999]")
    assert done.returncode == 2 and "Traceback" not in done.stderr
    assert done.stderr.startswith("missions: --set structure.cells=") and "GB" in done.stderr


# ============================================================================ issue 20
# Field x bad-value tables: each value is refused by the field's own type check
# (missions/scenario/fields.py, text_fields.py), written into a file through tomli_w.

def put(path_parts, value, base=BASE):
    """BASE as a dict with ``path_parts`` set to ``value``, written back as TOML text."""
    import tomllib

    import tomli_w

    data = tomllib.loads(base)
    node = data
    for key in path_parts[:-1]:
        node = node.setdefault(key, {})
    node[path_parts[-1]] = value
    return tomli_w.dumps(data)


#: (dotted field, a value with the right unit, a value of the wrong physical type,
#: whether the field must be > 0)
QUANTITY_FIELDS = [
    ("scene.duration", "10 s", "10 kg", True),
    ("scene.output_interval", "1 s", "1 m", True),
    ("structure.cell_radius", "5 cm", "5 kg", True),
    ("structure.pressure", "100 Pa", "100 m", True),
    ("structure.wall_thickness", "50 um", "50 Pa", True),
    ("structure.temperature", "293 K", "293 s", True),
    ("structure.reference_radius", "5 cm", "5 s", True),
    ("structure.rupture_radius", "25 cm", "25 K", True),
    ("structure.gas_constant", "287 J/(kg K)", "287 J", True),
    ("structure.tank_mass", "1 mg", "1 m", False),
    ("structure.damping_beta", "0.01 s", "0.01 m", False),
    ("structure.material.youngs_modulus", "4 GPa", "4 GN", True),
    ("structure.material.density", "1390 kg/m3", "1390 kg", True),
    ("solver.step", "0.01 s", "0.01 Hz", True),
    ("solver.tolerance", "1 mm", "1 mg", True),
    ("solver.max_step", "1 s", "1 N", True),
]
#: (id, bad value, message fragment); "{unit}" is the field's own unit.
QUANTITY_VALUES = [
    ("wrong-type", None, "physical type"),
    ("no-unit", "7", "without a unit"),
    ("nan", float("nan"), "not finite"),
    ("inf", float("inf"), "not finite"),
    ("negative", "-{good}", "expected"),
    ("boolean", True, "expected"),
    ("list", ["{good}"], "expected"),
    ("garbage", "seven {unit}s", "not a number with units"),
    ("overflow", "1e400 {unit}", "not finite"),
]


def _quantity_cases():
    cases = []
    for field, good, wrong, _positive in QUANTITY_FIELDS:
        unit = good.split(" ", 1)[1]
        for name, value, fragment in QUANTITY_VALUES:
            if value is None:
                value = wrong
            elif isinstance(value, str):
                value = value.format(good=good, unit=unit)
            elif isinstance(value, list):
                value = [good]
            cases.append(pytest.param(field, value, fragment, id=f"{field}-{name}"))
    return cases


#: (dotted field, bad values): choices, integers and booleans, each refused by its type.
CHOICE_FIELDS = [
    ("structure.formulation", ["corotationl", "", 3, True]),
    ("structure.mass", ["heavy", 1.0, [], "LUMPED"]),
    ("structure.initial", ["half", 0, "Stowed", False]),
    ("structure.held_nodes", ["left_face", 3, [1.5], [-1], True]),
    ("solver.integrator", ["euler", 4, "RK45x", {}]),
    ("effects.gravity", ["newton", 9.81, "J2", True]),
    ("effects.shadow", ["umbra", 1, "Conical", []]),
    ("solver.newton_max_iter", [0, -1, 1.5, "3", True]),
    ("solver.adaptive", ["yes", 1, "true", 0.0]),
    ("structure.stop_on_rupture", ["no", 0, "false", []]),
]


def _choice_cases():
    return [pytest.param(field, value, id=f"{field}-{index}")
            for field, values in CHOICE_FIELDS for index, value in enumerate(values)]


def _assert_one_line(error, path, field):
    assert error.path == str(path)
    assert error.field == field
    text = str(error)
    assert "\n" not in text and f": {field}: " in text and len(text) < 600


@pytest.mark.parametrize("field, value, fragment", _quantity_cases())
def test_a_bad_quantity_names_its_field(tmp_path, field, value, fragment):
    path = tmp_path / "bad.toml"
    path.write_text(put(field.split("."), value))
    with pytest.raises(ScenarioError) as caught:
        load_scene(path)
    _assert_one_line(caught.value, path, field)
    assert fragment in caught.value.message


@pytest.mark.parametrize("field, value", _choice_cases())
def test_a_bad_choice_integer_or_boolean_names_its_field(tmp_path, field, value):
    path = tmp_path / "bad.toml"
    path.write_text(put(field.split("."), value))
    with pytest.raises(ScenarioError) as caught:
        load_scene(path)
    _assert_one_line(caught.value, path, field)
    assert caught.value.message.startswith("expected")


ESC, LS = "\x1b", "\u2028"
ORBIT_400 = ORBIT.format(state='circular_altitude = "400 km"')
#: 1 + 2.0·t/5 s is the linear inflation ramp of BASE with amount 2.0: the ideal-gas radius
#: r = cell_radius·(m/m_inf)^(1/3) (thesis Eq. 3-25) reaches 6 cm at m/m_inf = 1.2³ = 1.728,
#: t = 5 s · 1.728 / 2 = 4.32 s.
RUPTURE_6CM = edit('wall_thickness = "50 um"', 'wall_thickness = "50 um"\nrupture_radius = "6 cm"'
                   ).replace('duration = "5 s"\n', 'duration = "5 s"\namount = 2.0\n')

#: (id, file content, field, fragment): the cases of issue 20 caught by check.
ISSUE20 = [
    # -- 1. scene names: one plain path component, <= 100 characters
    ("name-300-chars", edit('name = "base"', f'name = "{"a" * 300}"'), "scene.name",
     "found 300 characters"),
    ("name-101-chars", edit('name = "base"', f'name = "{"a" * 101}"'), "scene.name",
     "at most 100 characters"),
    ("name-dotdot-slash", edit('name = "base"', 'name = "../../x"'), "scene.name", "'/'"),
    ("name-slash", edit('name = "base"', 'name = "runs/x"'), "scene.name", "'/'"),
    ("name-backslash", edit('name = "base"', 'name = "..\\\\x"'), "scene.name", "'\\\\'"),
    ("name-dotdot", edit('name = "base"', 'name = ".."'), "scene.name", "a leading '.'"),
    ("name-dot", edit('name = "base"', 'name = "."'), "scene.name", "a leading '.'"),
    ("name-hidden", edit('name = "base"', 'name = ".base"'), "scene.name", "a leading '.'"),
    ("name-nul", edit('name = "base"', 'name = "a\\u0000b"'), "scene.name", "\\x00"),
    ("name-newline", edit('name = "base"', 'name = "a\\nb"'), "scene.name", "\\n"),
    ("name-ansi", edit('name = "base"', 'name = "a\\u001b[31m"'), "scene.name", "\\x1b"),
    ("name-blank-edge", edit('name = "base"', 'name = " base"'), "scene.name",
     "leading or trailing blanks"),
    ("name-empty", edit('name = "base"', 'name = "  "'), "scene.name", "non-empty"),
    ("name-number", edit('name = "base"', "name = 3"), "scene.name", "non-empty string"),
    # -- 7. control characters in text
    ("title-ansi", edit('title = "Base scene"', 'title = "a\\u001b[31mred"'), "scene.title",
     "\\x1b"),
    ("title-u2028", edit('title = "Base scene"', 'title = "a\\u2028b"'), "scene.title",
     "\\u2028"),
    ("title-u2029", edit('title = "Base scene"', 'title = "a\\u2029b"'), "scene.title",
     "\\u2029"),
    ("title-nel", edit('title = "Base scene"', 'title = "a\\u0085b"'), "scene.title", "\\x85"),
    ("title-newline", edit('title = "Base scene"', 'title = "two\\nlines"'), "scene.title",
     "one line"),
    ("title-cr", edit('title = "Base scene"', 'title = "a\\rb"'), "scene.title", "\\r"),
    ("title-del", edit('title = "Base scene"', 'title = "a\\u007fb"'), "scene.title", "\\x7f"),
    ("summary-ansi", edit('title = "Base scene"', 'title = "Base scene"\n'
                          'summary = "x\\u001b[2J"'), "scene.summary", "\\x1b"),
    ("summary-bell", edit('title = "Base scene"', 'title = "Base scene"\nsummary = "x\\u0007"'),
     "scene.summary", "\\x07"),
    ("output-path-ansi", add('[output]\npath = "a\\u001b[31m.nc"'), "output.path", "\\x1b"),
    ("variable-name-ansi", add('[output]\nvariables = ["a\\u001b"]'), "output.variables[0]",
     "\\x1b"),
    # -- 2. [output] path stays in the scenario's folder
    ("output-dotdot", add('[output]\npath = "../evil.nc"'), "output.path", "inside the"),
    ("output-deep-dotdot", add('[output]\npath = "sub/../../evil.nc"'), "output.path",
     "inside the"),
    ("output-absolute", add('[output]\npath = "/etc/evil.nc"'), "output.path", "inside the"),
    ("output-home", add('[output]\npath = "/root/.bashrc"'), "output.path", "inside the"),
    ("output-folder-itself", add('[output]\npath = "."'), "output.path", "inside the"),
    ("output-trailing-slash", add('[output]\npath = "runs/"'), "output.path", "inside the"),
    ("output-empty", add('[output]\npath = ""'), "output.path", "non-empty"),
    # -- 4. bounds foreseen from the scene
    ("interval-1e-12", edit('duration = "10 s"', 'duration = "10 s"\noutput_interval = "1e-12 s"'),
     "scene.output_interval", "this run needs ~1e+13 samples"),
    ("output-interval-1e-6", add('[output]\ninterval = "1e-6 s"'), "output.interval",
     "~1e+07 samples"),
    ("interval-1e-5-year", edit('duration = "10 s"', 'duration = "1 yr"\noutput_interval = "10 s"'),
     "scene.output_interval", "~3.16e+06 samples"),
    ("density-1e-30", edit('density = "1390 kg/m3"', 'density = "1e-30 kg/m3"'),
     "structure.material.density", "aerographene"),
    ("density-0.01", edit('density = "1390 kg/m3"', 'density = "0.01 kg/m3"'),
     "structure.material.density", ">= 0.1"),
    ("epoch-9999", edit('duration = "10 s"', 'duration = "10 s"\nepoch = "9999-01-01T00:00:00Z"'),
     "scene.epoch", "between 1677-09-22 and 2262-04-11"),
    ("epoch-1600", edit('duration = "10 s"', 'duration = "10 s"\nepoch = 1600-01-01T00:00:00Z'),
     "scene.epoch", "datetime64[ns]"),
    ("epoch-end-after-2262", edit('duration = "10 s"', 'duration = "30 d"\n'
                                  'epoch = "2262-04-01T00:00:00Z"'), "scene.duration",
     "ends after 2262-04-11"),
    ("epoch-year-10000", edit('duration = "10 s"', 'duration = "10 s"\n'
                              'epoch = "10000-01-01T00:00:00Z"'), "scene.epoch", "ISO 8601"),
    ("coupling-step-1e9", edit('step = "0.01 s"', 'step = "0.01 s"\ncoupling_step = "1e-9 s"'),
     "solver.coupling_step", "~1e+10 steps"),
    ("orbit-step-1e9", add(ORBIT.format(state='circular_altitude = "400 km"\n'
                                        'integrator_step = "1e-9 s"')),
     "orbit.integrator_step", "~1e+10 steps"),
    # -- 5. absurd values
    ("fixed-step-1e6", edit('step = "0.01 s"', 'step = "1e6 s"\nadaptive = false'), "solver.step",
     "<= the duration 10 s"),
    ("fixed-step-11s", edit('step = "0.01 s"', 'step = "11 s"\nadaptive = false'), "solver.step",
     "<= the duration"),
    ("wall-1m", edit('wall_thickness = "50 um"', 'wall_thickness = "1 m"'),
     "structure.wall_thickness", "ratio 20"),
    ("wall-1cm", edit('wall_thickness = "50 um"', 'wall_thickness = "1 cm"'),
     "structure.wall_thickness", "t_ref <= 0.1 r_ref"),
    ("youngs-1e-30", edit('youngs_modulus = "4 GPa"', 'youngs_modulus = "1e-30 Pa"'),
     "structure.material.youngs_modulus", "softest gels"),
    ("youngs-0.5Pa", edit('youngs_modulus = "4 GPa"', 'youngs_modulus = "0.5 Pa"'),
     "structure.material.youngs_modulus", ">= 1 Pa"),
    ("radius-above-rupture", edit('cell_radius = "5 cm"', 'cell_radius = "30 cm"'),
     "structure.cell_radius", "rupture_radius = 0.25 m"),
    ("radius-above-own-rupture", edit('wall_thickness = "50 um"', 'wall_thickness = "50 um"\n'
                                      'rupture_radius = "4 cm"'), "structure.cell_radius",
     "rupture_radius = 0.04 m"),
    ("amount-1000", edit('duration = "5 s"\n', 'duration = "5 s"\namount = 1000\n'),
     "schedule[0].amount", "the run would stop there"),
    ("amount-mass-1g", edit('duration = "5 s"\n', 'duration = "5 s"\namount = "1 g"\n'),
     "schedule[0].amount", "passes rupture_radius"),
    ("rupture-radius-6cm", RUPTURE_6CM, "schedule[0].amount", "at t = 4.32 s"),
    ("pump-overfills", edit('wall_thickness = "50 um"', 'wall_thickness = "50 um"\n'
                            'tank_mass = "10 g"') + TANK_PUMP.format(amount=500), "schedule[1].amount",
     "passes rupture_radius"),
]


@pytest.mark.parametrize("content, field, fragment", [c[1:] for c in ISSUE20],
                         ids=[c[0] for c in ISSUE20])
def test_issue20_case_is_refused_in_one_line(tmp_path, content, field, fragment):
    path = tmp_path / "bad.toml"
    path.write_text(content)
    with pytest.raises(ScenarioError) as caught:
        load_scene(path)
    _assert_one_line(caught.value, path, field)
    assert fragment in caught.value.message
    assert ESC not in str(caught.value) and LS not in str(caught.value)


def test_rupture_time_is_the_ideal_gas_crossing(tmp_path):
    # RUPTURE_6CM's comment: r = 5 cm·(2·t/5 s)^(1/3) = 6 cm at t = 4.32 s exactly; the
    # bisection locates it to within 1e-9 of the 5 s ramp (60 halvings of 5/16 s).
    path = tmp_path / "r.toml"
    path.write_text(RUPTURE_6CM)
    with pytest.raises(ScenarioError) as caught:
        load_scene(path)
    import re
    found = float(re.search(r"at t = ([0-9.e+-]+) s", caught.value.message).group(1))
    assert found == pytest.approx(4.32, abs=1e-3)


def test_a_rupture_with_stop_on_rupture_false_is_a_warning(tmp_path):
    path = tmp_path / "w.toml"
    path.write_text(RUPTURE_6CM.replace('rupture_radius = "6 cm"',
                                        'rupture_radius = "6 cm"\nstop_on_rupture = false'))
    scene = load_scene(path)
    assert len(scene.warnings) == 1 and "passes rupture_radius = 0.06 m at t = 4.32 s" in \
        scene.warnings[0]


def test_an_amount_just_below_rupture_passes(tmp_path):
    # amount 1.7 < 1.728 = (6/5)^3: the ramp ends at r = 5 cm·1.7^(1/3) = 5.968 cm < 6 cm.
    path = tmp_path / "ok.toml"
    path.write_text(RUPTURE_6CM.replace("amount = 2.0", "amount = 1.7"))
    assert load_scene(path).warnings == ()


@pytest.mark.parametrize("epoch, naive", [("2026-01-01T00:00:00", True),
                                          ("2026-01-01 00:00:00", True),
                                          ("2026-01-01T00:00:00Z", False),
                                          ("2026-01-01T00:00:00+00:00", False)])
def test_a_naive_epoch_is_taken_as_utc_with_a_warning(tmp_path, epoch, naive):
    path = tmp_path / "e.toml"
    path.write_text(edit('duration = "10 s"', f'duration = "10 s"\nepoch = "{epoch}"'))
    scene = load_scene(path)
    assert scene.epoch == "2026-01-01T00:00:00Z"
    assert [w for w in scene.warnings if "no time zone: taken as UTC" in w] == (
        [scene.warnings[0]] if naive else [])


def test_a_toml_datetime_without_offset_warns_too(tmp_path):
    path = tmp_path / "e.toml"
    path.write_text(edit('duration = "10 s"', 'duration = "10 s"\nepoch = 2026-01-01T00:00:00'))
    assert "taken as UTC" in load_scene(path).warnings[0]


def test_a_shadow_without_srp_warns_and_gets_the_ephemeris_check(tmp_path):
    path = tmp_path / "s.toml"
    path.write_text(add(ORBIT_400 + 'shadow = "conical"'))
    assert load_scene(path).warnings == (
        "effects.shadow = 'conical' without srp changes nothing: a shadow acts on solar "
        "radiation pressure (and the sunlight of [control])",)
    # DE421 (skyfield-data) ends 2053-10-08: the shadow needs the Sun there as SRP does.
    path.write_text(add(ORBIT_400 + 'shadow = "conical"').replace(
        'duration = "10 s"', 'duration = "10 s"\nepoch = "2060-01-01T00:00:00Z"'))
    with pytest.raises(ScenarioError, match="outside the DE421 ephemeris"):
        load_scene(path)


def test_the_base_scene_has_no_warnings(tmp_path):
    path = tmp_path / "base.toml"
    path.write_text(BASE)
    assert load_scene(path).warnings == ()


def test_epoch_range_lies_within_numpy_datetime64_ns():
    # numpy: datetime64[ns] is int64 nanoseconds since 1970-01-01, 1677-09-21 .. 2262-04-11.
    import numpy as np

    from missions.scenario.text_fields import EPOCH_RANGE
    low, high = (np.datetime64(t, "ns") for t in EPOCH_RANGE)
    limits = np.iinfo(np.int64)
    assert limits.min < low.astype(np.int64) and high.astype(np.int64) < limits.max
    assert str(np.datetime64(limits.max, "ns"))[:10] == "2262-04-11"
    assert str(np.datetime64(limits.min + 1, "ns"))[:10] == "1677-09-21"


# -- 2. [output] path: resolved against the folder of the file that wrote it

def test_output_path_is_resolved_in_the_scenario_folder(tmp_path, monkeypatch):
    folder = tmp_path / "colleague"
    folder.mkdir()
    (folder / "s.toml").write_text(add('[output]\npath = "runs/out.nc"'))
    monkeypatch.chdir(tmp_path)
    scene = load_scene("colleague/s.toml")
    assert Path(scene.output.path).resolve() == folder / "runs" / "out.nc"


def test_output_path_of_a_parent_is_confined_to_the_parent_folder(tmp_path):
    (tmp_path / "lib").mkdir()
    (tmp_path / "lib" / "parent.toml").write_text(add('[output]\npath = "../x.nc"'))
    child = tmp_path / "child.toml"
    child.write_text('extends = "lib/parent.toml"\n')
    with pytest.raises(ScenarioError) as caught:
        load_scene(child)
    assert caught.value.path == str(tmp_path / "lib" / "parent.toml")
    assert caught.value.field == "output.path"


def test_output_path_through_a_symlink_out_is_refused(tmp_path):
    (tmp_path / "scenes").mkdir()
    (tmp_path / "scenes" / "out").symlink_to(tmp_path)
    path = tmp_path / "scenes" / "s.toml"
    path.write_text(add('[output]\npath = "out/escaped.nc"'))
    with pytest.raises(ScenarioError, match="inside the scenario's folder"):
        load_scene(path)


def test_output_path_override_is_confined_to_the_scenario_folder(tmp_path):
    path = tmp_path / "s.toml"
    path.write_text(BASE)
    with pytest.raises(ScenarioError) as caught:
        load_scene(path, ["output.path=../../evil.nc"])
    assert caught.value.path == "--set output.path=../../evil.nc"
    assert Path(load_scene(path, ["output.path=x.nc"]).output.path) == tmp_path / "x.nc"


# -- 3. extends chains

def _chain(folder, depth):
    (folder / "f0.toml").write_text(BASE)
    for i in range(1, depth + 1):
        (folder / f"f{i}.toml").write_text(f'extends = "f{i - 1}.toml"\n')
    return folder / f"f{depth}.toml"


def test_a_chain_of_32_extends_loads_and_33_is_refused(tmp_path):
    from missions.scenario.limits import MAX_EXTENDS_DEPTH

    top = _chain(tmp_path, MAX_EXTENDS_DEPTH + 1)
    assert load_scene(tmp_path / f"f{MAX_EXTENDS_DEPTH}.toml").structure.cells == (3, 3, 2)
    with pytest.raises(ScenarioError, match="a chain of more than 32 extends") as caught:
        load_scene(top)
    assert caught.value.field == "extends"


def test_a_1200_deep_extends_chain_is_one_line_not_a_recursion_error(tmp_path):
    with pytest.raises(ScenarioError) as caught:
        load_scene(_chain(tmp_path, 1200))
    assert "\n" not in str(caught.value) and caught.value.field == "extends"


def test_the_file_limit_holds_over_the_extends_chain(tmp_path):
    # two files of 0.6 MB each: each within MAX_FILE_BYTES, together above it
    (tmp_path / "a.toml").write_text(BASE + "#" * 600_000)
    (tmp_path / "b.toml").write_text('extends = "a.toml"\n' + "#" * 600_000)
    with pytest.raises(ScenarioError, match="at most 1,000,000 bytes in all"):
        load_scene(tmp_path / "b.toml")
    assert load_scene(tmp_path / "a.toml").name == "base"


@pytest.mark.parametrize("files", [{"a": "a"}, {"a": "b", "b": "a"}, {"a": "b", "b": "c", "c": "b"}],
                         ids=["self", "two", "tail"])
def test_an_extends_cycle_is_refused(tmp_path, files):
    for name, parent in files.items():
        (tmp_path / f"{name}.toml").write_text(f'extends = "{parent}.toml"\n' + BASE)
    with pytest.raises(ScenarioError, match="extends forms a cycle") as caught:
        load_scene(tmp_path / "a.toml")
    assert caught.value.field == "extends"


# -- 7. control characters never reach the terminal raw

def test_error_messages_escape_control_characters(tmp_path):
    path = tmp_path / "bad\x1b[31m.toml"
    path.write_text(edit('title = "Base scene"', 'title = "Base scene"\n"\\u001b[2Jkey" = 1'))
    with pytest.raises(ScenarioError) as caught:
        load_scene(path)
    text = str(caught.value)
    assert ESC not in text and text.count("\\x1b") == 3, text    # path, field and message


def test_an_override_with_control_characters_is_refused_or_escaped(tmp_path):
    import tomllib

    from missions.scenario.toml_writer import dumps_toml
    path = tmp_path / "s.toml"
    path.write_text(BASE)
    with pytest.raises(ScenarioError) as caught:
        load_scene(path, ["scene.title=red\x1b[31m"])
    assert ESC not in str(caught.value) and caught.value.field == "scene.title"
    # a summary may hold a newline: the override's comment line stays valid TOML
    scene = load_scene(path, ["scene.summary=line one\nline two"])
    assert tomllib.loads(scene.resolved_text) == scene.raw
    # a comment with control characters is written with escapes (TOML comments hold none)
    text = dumps_toml({"a": 1}, f"from bad{ESC}[31m.toml{LS}x\x85y")
    assert tomllib.loads(text) == {"a": 1} and ESC not in text and LS not in text
    assert text.startswith("# from bad\\x1b[31m.toml\\u2028x\\x85y\n")


@pytest.mark.parametrize("case", ["name-300-chars", "output-dotdot", "interval-1e-12", "title-ansi"])
def test_check_refuses_issue20_cases_with_exit_2(tmp_path, case):
    content, field = next((c[1], c[2]) for c in ISSUE20 if c[0] == case)
    path = tmp_path / "bad.toml"
    path.write_text(content)
    done = missions("check", path)
    assert done.returncode == 2, done.stderr
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and str(path) in lines[0] and f" {field}: " in lines[0]
    assert "Traceback" not in done.stderr and ESC not in done.stderr


def test_check_refuses_a_1200_deep_extends_chain_with_exit_2(tmp_path):
    done = missions("check", _chain(tmp_path, 1200))
    assert done.returncode == 2 and "RecursionError" not in done.stderr
    assert len(done.stderr.strip().splitlines()) == 1 and "more than 32 extends" in done.stderr
