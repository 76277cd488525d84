"""Run datasets: registry, CF/ACDD attributes, partial runs, netCDF round trip."""

import json
import tomllib

import numpy as np
import pytest
import xarray as xr

from missions.output import variables
from missions.output.dataset import Recorder
from missions.output.destination import WriteFailed
from missions.output.variables import VARIABLES
from missions.scenario.loading import load_scene

SCENE = """\
[scene]
name = "tiny"
title = "Tiny test scene"
epoch = "2026-03-20T12:00:00Z"
duration = "1 s"

[structure]
cells = [1, 1, 1]
cell_radius = "5 cm"
pressure = "100 Pa"
wall_thickness = "50 um"

[structure.material]
youngs_modulus = "4 GPa"
poisson_ratio = 0.3
density = "1390 kg/m3"

[orbit]
circular_altitude = "500 km"

[effects]
gravity = "point"
srp = true

[solver]
step = "0.1 s"
"""


@pytest.fixture
def scene(tmp_path):
    path = tmp_path / "tiny.toml"
    path.write_text(SCENE)
    return load_scene(path)


def filled_recorder():
    rng = np.random.default_rng(1)
    reference = rng.random((8, 3))
    recorder = Recorder({"node_reference_position": reference,
                         "element_nodes": np.array([[0, 1], [2, 3]]),
                         "face_surface": np.array(["-x", "+x"])})
    for step in range(3):
        t = 0.1 * step
        recorder.record(t, node_position=reference + t, cell_gas_mass=np.array([1e-7 * step]),
                        com_position=np.array([6.878e6, 0.0, 0.0]),
                        attitude_quaternion=np.array([1.0, 0, 0, 0]),
                        srp_force=np.zeros(3), kinetic_energy=0.5 * step)
    return recorder


def test_every_registered_variable_has_units_long_name_and_known_dims():
    assert set(variables.COMPONENT_LABELS) <= set(VARIABLES)
    for name, definition in VARIABLES.items():
        # CF-1.11 §3.1: units of a quantity; none of a label, an index or a flag
        assert (definition.units is None) == (definition.kind in variables.UNITLESS_KINDS), name
        assert definition.long_name and (definition.units is None or definition.units), name
        assert all(isinstance(d, str) for d in definition.dims), name
    assert VARIABLES["air_density"].standard_name == "air_density"
    assert VARIABLES["com_position"].frame == "orbit"
    assert VARIABLES["node_position"].dims == ("time", "node", "xyz")


def test_dataset_has_cf_and_acdd_attributes(scene):
    ds = filled_recorder().to_dataset(scene)
    attrs = ds.attrs
    assert attrs["Conventions"] == "CF-1.11, ACDD-1.3"
    assert attrs["title"] == "Tiny test scene"
    assert attrs["source"].startswith("cellular-inflatables ")
    assert attrs["scene_name"] == "tiny"
    assert attrs["complete"] == "true"
    assert attrs["effects"] == "gravity=point, srp"
    assert tomllib.loads(attrs["scenario"]) == scene.raw
    assert json.loads(attrs["solver_settings"])["step"] == 0.1
    for key in ("summary", "history", "date_created", "time_coverage_start",
                "time_coverage_end"):
        assert attrs[key], key
    assert attrs["date_created"].endswith("Z")
    assert attrs["time_coverage_start"] == "2026-03-20T12:00:00Z"
    assert attrs["time_coverage_end"] == "2026-03-20T12:00:00.200000Z"


def test_time_units_and_variable_attributes(scene):
    ds = filled_recorder().to_dataset(scene)
    assert ds.time.dtype == np.float64
    assert ds.time.attrs["units"] == "seconds since 2026-03-20 12:00:00"
    assert ds.time.attrs["calendar"] == "proleptic_gregorian"
    for name, var in ds.variables.items():
        assert ("units" in var.attrs) == (VARIABLES[name].units is not None), name
        assert "long_name" in var.attrs, name
    assert ds.node_position.attrs["frame"] == "structure"
    assert ds.node_position.dims == ("time", "node", "xyz")
    assert list(ds.xyz.values) == ["x", "y", "z"]
    assert list(ds.quat.values) == ["w", "x", "y", "z"]
    # variables never recorded are absent, not zero-filled
    assert "air_density" not in ds and "drag_force" not in ds and "rsw" not in ds


def test_netcdf_round_trip(scene, tmp_path):
    recorder = filled_recorder()
    path = recorder.write(tmp_path / "run.nc", scene)
    assert not list(tmp_path.glob(".*tmp"))
    with xr.open_dataset(path, engine="netcdf4", decode_times=False) as ds:
        assert ds.attrs["complete"] == "true"
        np.testing.assert_allclose(ds.time.values, [0.0, 0.1, 0.2])
        np.testing.assert_allclose(ds.node_position.values[2],
                                   recorder._static["node_reference_position"] + 0.2)
        assert ds.kinetic_energy.attrs["units"] == "J"
        assert list(ds.face_surface.values) == ["-x", "+x"]
        assert ds.element_nodes.dims == ("element", "element_end")
    with xr.open_dataset(path, engine="netcdf4") as ds:      # CF time decoding works
        assert str(ds.time.values[1]) == "2026-03-20T12:00:00.100000000"


def test_partial_dataset_says_why(scene, tmp_path):
    path = filled_recorder().write(tmp_path / "partial.nc", scene, complete=False,
                                   reason="cell rupture at t = 0.2 s")
    with xr.open_dataset(path, engine="netcdf4") as ds:
        assert ds.attrs["complete"] == "false: cell rupture at t = 0.2 s"
        assert "incomplete" in ds.attrs["history"]
    with pytest.raises(ValueError, match="needs a reason"):
        filled_recorder().to_dataset(scene, complete=False)


def test_failed_write_leaves_the_previous_file(scene, tmp_path, monkeypatch):
    path = filled_recorder().write(tmp_path / "run.nc", scene)
    before = path.read_bytes()

    def broken_to_netcdf(self, target, **kwargs):
        with open(target, "wb") as handle:
            handle.write(b"half a file")
        raise OSError("disk full")

    monkeypatch.setattr(xr.Dataset, "to_netcdf", broken_to_netcdf)
    # one line naming the file (missions.output.destination.WriteFailed), the old file kept
    with pytest.raises(WriteFailed, match=r"^cannot write .*run\.nc: disk full$"):
        filled_recorder().write(path, scene, complete=False, reason="test")
    assert path.read_bytes() == before
    assert not list(tmp_path.glob(".*tmp"))


def test_unregistered_and_misshapen_variables_are_errors():
    recorder = Recorder()
    with pytest.raises(KeyError, match=r"tip_displacment.*not registered"):
        recorder.record(0.0, tip_displacment=1.0)
    with pytest.raises(ValueError, match="dims"):
        recorder.record(0.0, node_position=np.zeros(3))
    recorder.record(0.0, kinetic_energy=1.0)
    with pytest.raises(ValueError, match="increase"):
        recorder.record(0.0, kinetic_energy=1.0)
    with pytest.raises(ValueError, match="add_static"):
        recorder.record(1.0, element_nodes=np.zeros((2, 2)))


def test_variable_missing_from_a_sample_is_nan_filled(scene):
    recorder = Recorder()
    recorder.record(0.0, kinetic_energy=0.0)
    recorder.record(1.0, kinetic_energy=1.0, newton_iterations=3)
    ds = recorder.to_dataset(scene)
    assert np.isnan(ds.newton_iterations.values[0]) and ds.newton_iterations.values[1] == 3
    assert ds.newton_iterations.attrs == {"units": "1",
                                          "long_name": "Newton iterations of the last step"}


def test_registry_is_the_same_whatever_is_imported_first():
    """The registry is static: a study's variables validate in a fresh interpreter (issue 7)."""
    import subprocess
    import sys

    code = ("import sys; from missions.scenario.loading import load_scene; {first}"
            "s = load_scene('fold_strip', ['output.variables=[\"fold_angle\"]']); "
            "from missions.output.variables import VARIABLES; print(len(VARIABLES), s.output.variables)")
    outputs = [subprocess.run([sys.executable, "-c", code.format(first=first)], capture_output=True,
                              text=True, check=True).stdout
               for first in ("", "import missions.studies.fold; ", "import missions.studies.valve_network; ")]
    assert outputs[0] == outputs[1] == outputs[2]
    assert "fold_angle" in outputs[0]


def test_output_variables_select_the_time_series(tmp_path):
    path = tmp_path / "sel.toml"
    path.write_text(SCENE + '\n[output]\nvariables = ["kinetic_energy"]\n')
    ds = filled_recorder().to_dataset(load_scene(path))
    assert "kinetic_energy" in ds and "node_position" not in ds
    assert "node_reference_position" in ds        # the static description stays
