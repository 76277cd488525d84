"""The Python API refuses arguments of the wrong type in one sentence naming the argument
(issue 20 §5: ``missions.run(42)`` was a raw TypeError deep inside, ``overrides="a=b"`` was
split into the characters 'a', '=', 'b'), before anything is computed; and
``missions.run()`` returns what ``xarray.open_dataset`` reads back (issue 23 §3).

The reference for the round trip is the written file itself, read with xarray."""

import numpy as np
import pytest
import xarray as xr
from scenes import TINY

import missions
from missions import api


@pytest.fixture
def never_built(monkeypatch):
    def build(scene):
        raise AssertionError("a refused call built the simulation")
    monkeypatch.setattr(api, "build_simulation", build)


CASES = {
    "scene-int": (lambda: missions.run(42),
                  "scene: expected a built-in scene name (str), a .toml path or a Scene from "
                  "missions.load_scene; got int 42"),
    "scene-none": (lambda: missions.load_scene(None),
                   "scene: expected a built-in scene name (str), a .toml path or a Scene from "
                   "missions.load_scene; got NoneType None"),
    "overrides-str": (lambda: missions.run("leo_beam_x", overrides="a=b"),
                      "overrides: expected a list of 'KEY=VALUE' strings, not one string; write "
                      "overrides=['a=b']"),
    "overrides-int": (lambda: missions.run("leo_beam_x", overrides=3),
                      "overrides: expected a list of 'KEY=VALUE' strings; got int 3"),
    "override-item": (lambda: missions.load_scene("leo_beam_x", [("scene.duration", "1 s")]),
                      "overrides: expected 'KEY=VALUE' strings in the list; got tuple "
                      "('scene.duration', '1 s')"),
    "output-int": (lambda: missions.run("leo_beam_x", output=7),
                   "output: expected a file path (str or os.PathLike) or None; got int 7"),
    "progress-str": (lambda: missions.run("leo_beam_x", progress="yes"),
                     "progress: expected True or False; got str 'yes'"),
    "open-run-int": (lambda: missions.open_run(3),
                     "path: expected the path (str or os.PathLike) of a dataset; got int 3"),
}


@pytest.mark.parametrize("case", CASES)
def test_a_wrong_type_is_one_sentence_naming_the_argument(case, never_built):
    call, expected = CASES[case]
    with pytest.raises(TypeError) as caught:
        call()
    assert str(caught.value) == expected


def test_an_override_list_still_works_as_documented(never_built):
    scene = missions.load_scene("leo_beam_x", ['scene.duration="40 s"'])
    assert scene.duration == 40.0


def test_run_returns_what_the_file_reads_back(tmp_path):
    # In memory the time coordinate used to be float seconds, read back it is datetime64:
    # now both are the file's (CF-decoded) form, with the same attributes.
    (tmp_path / "tiny.toml").write_text(TINY)
    ds = missions.run(tmp_path / "tiny.toml", output=tmp_path / "tiny.nc")
    with xr.open_dataset(tmp_path / "tiny.nc") as raw:
        assert ds.time.dtype == raw.time.dtype == np.dtype("datetime64[ns]")
        np.testing.assert_array_equal(ds.time.values, raw.time.values)
        np.testing.assert_array_equal(ds.elapsed_time.values, [0.0, 0.25, 0.5, 0.75, 1.0])
    xr.testing.assert_identical(ds, missions.open_run(tmp_path / "tiny.nc"))
    in_memory = missions.run(tmp_path / "tiny.toml")        # nothing written: the same form
    assert in_memory.time.dtype == ds.time.dtype
    np.testing.assert_array_equal(in_memory.time.values, ds.time.values)


def test_open_run_refuses_what_missions_did_not_write(tmp_path):
    """``open_run`` of a text file or of another program's netCDF file is one sentence naming
    the file (it used to be netCDF4's raw OSError, and a foreign file opened silently)."""
    import xarray as xr

    notes = tmp_path / "notes.txt"
    notes.write_text("my notes\n")
    foreign = tmp_path / "foreign.nc"
    xr.Dataset({"a": ("x", [1.0, 2.0])}, attrs={"source": "another model"}).to_netcdf(foreign)
    with pytest.raises(ValueError, match=r"notes\.txt: is not a netCDF file"):
        missions.open_run(notes)
    with pytest.raises(ValueError, match=r"foreign\.nc: is a netCDF file from another program"):
        missions.open_run(foreign)
    with pytest.raises(ValueError, match=r"missing\.nc: no such dataset"):
        missions.open_run(tmp_path / "missing.nc")
