"""Refusals of ``missions report``/``export``/``run`` that were tracebacks or silent before
(issue 20 §5–6): each is one line ``missions: FILE-OR-FLAG: what was expected``, exit 2,
and writes nothing.  Warnings of a scene are printed and kept in its dataset.

The expected texts are the contract of docs/faults.md; the rule (one line, exit 2) is the
CLI's (missions/cli.py docstring)."""

import os
import subprocess
import sys

import numpy as np
import pytest
import xarray as xr
from scenes import TINY

import missions
from missions import cli


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    """A scene, a dataset of ours, a foreign netCDF file, a text file and a FIFO."""
    folder = tmp_path_factory.mktemp("refusals")
    (folder / "tiny.toml").write_text(TINY)
    missions.run(folder / "tiny.toml", output=folder / "tiny.nc")
    xr.Dataset({"a": ("x", np.arange(3.0))}, attrs={"source": "another model"}).to_netcdf(
        folder / "foreign.nc")
    (folder / "notes.txt").write_text("my notes\n")
    os.mkfifo(folder / "fifo")
    return folder


def refused(folder, *args):
    """Run ``missions ARGS`` in ``folder``; assert exit 2 with one line and nothing new
    written; return the line."""
    before = sorted(p.name for p in folder.rglob("*"))
    result = subprocess.run([sys.executable, "-m", "missions", *map(str, args)],
                            capture_output=True, text=True, cwd=folder, timeout=300)
    lines = result.stderr.strip().splitlines()
    assert result.returncode == 2, result.stderr
    assert len(lines) == 1 and "Traceback" not in result.stderr, result.stderr
    assert sorted(p.name for p in folder.rglob("*")) == before
    assert (folder / "notes.txt").read_text() == "my notes\n" and (folder / "fifo").is_fifo()
    return lines[0]


FOREIGN = ("missions: foreign.nc: is a netCDF file from another program (source = 'another "
           "model'); expected a dataset written by missions run (source = "
           "'cellular-inflatables ...')")

CASES = {
    # report/export of a netCDF file from another program used to print a KeyError traceback
    "report-foreign": (("report", "foreign.nc"), FOREIGN),
    "export-foreign": (("export", "foreign.nc", "--vtk", "vtk"), FOREIGN),
    "report-not-netcdf": (("report", "notes.txt"), "missions: notes.txt: is not a netCDF file "
                          "(expected a dataset written by missions run)"),
    "export-missing": (("export", "none.nc", "--vtk", "vtk"), "missions: none.nc: no such "
                       "dataset (expected a .nc file written by missions run)"),
    # --stride 0 used to be taken as 1 without a word, a negative one too
    "stride-0": (("export", "tiny.nc", "--vtk", "vtk", "--stride", "0"),
                 "missions: --stride: expected a whole number >= 1 (every N-th sample); found 0"),
    "stride-negative": (("export", "tiny.nc", "--vtk", "vtk", "--stride", "-2"),
                        "missions: --stride: expected a whole number >= 1 (every N-th sample); "
                        "found -2"),
    "vtk-onto-a-file": (("export", "tiny.nc", "--vtk", "notes.txt"), "missions: notes.txt: is "
                        "not a folder; --vtk expects a folder (new or from an earlier missions "
                        "export)"),
    # a negative wall-time limit used to stop the run at once, "ended early"
    "wall-time-negative": (("run", "tiny.toml", "-o", "x.nc", "--max-wall-time", "-1 s"),
                           'missions: --max-wall-time: expected a finite time > 0, e.g. '
                           '"10 min"; found \'-1 s\''),
    "wall-time-zero": (("run", "tiny.toml", "-o", "x.nc", "--max-wall-time", "0 s"),
                       'missions: --max-wall-time: expected a finite time > 0, e.g. "10 min"; '
                       "found '0 s'"),
    "report-onto-notes": (("report", "tiny.nc", "-o", "notes.txt"), "missions: notes.txt: "
                          "exists and is not a report written by missions report; give --force "
                          "to overwrite it, or another name"),
    "report-onto-a-fifo": (("report", "tiny.nc", "-o", "fifo"), "missions: fifo: is a FIFO; "
                           "expected a regular file or a new name"),
    "run-onto-notes": (("run", "tiny.toml", "-o", "notes.txt"), "missions: notes.txt: exists "
                       "and is not a dataset written by missions; give --force to overwrite "
                       "it, or another name"),
    # the studies used to compute for minutes and then replace the FIFO or the notes
    "accuracy-onto-notes": (("accuracy", "tiny.toml", "--quick", "-o", "notes.txt"),
                            "missions: notes.txt: exists and is not a dataset written by "
                            "missions; give --force to overwrite it, or another name"),
    "effects-onto-a-fifo": (("effects", "tiny.toml", "-o", "fifo"), "missions: fifo: is a "
                            "FIFO; expected a regular file or a new name"),
}


@pytest.mark.parametrize("case", CASES)
def test_refused_in_one_line(files, case):
    args, expected = CASES[case]
    assert refused(files, *args) == expected


def test_export_keeps_a_folder_of_foreign_vtk_files_unless_forced(tmp_path, files):
    folder = tmp_path / "vtk"
    folder.mkdir()
    (folder / "lattice.pvd").write_text("<VTKFile>someone else's</VTKFile>\n")
    args = [sys.executable, "-m", "missions", "export", files / "tiny.nc", "--vtk", folder]
    result = subprocess.run(list(map(str, args)), capture_output=True, text=True, timeout=300)
    assert result.returncode == 2 and result.stderr.strip() == (
        f"missions: {folder}: holds lattice.pvd, not written by missions export; give --force "
        "to overwrite, or another folder")
    assert (folder / "lattice.pvd").read_text() == "<VTKFile>someone else's</VTKFile>\n"
    again = subprocess.run(list(map(str, [*args, "--force"])), capture_output=True, text=True,
                           timeout=300)
    assert again.returncode == 0, again.stderr
    # an earlier export of ours is overwritten without --force; 5 samples, stride 2: 0, 2, 4
    third = subprocess.run(list(map(str, [*args, "--stride", "2"])), capture_output=True,
                           text=True, timeout=300)
    assert third.returncode == 0, third.stderr
    assert (folder / "lattice.pvd").read_text().count("<DataSet ") == 3


NAIVE = TINY.replace('output_interval = "0.25 s"',
                     'output_interval = "0.25 s"\nepoch = "2026-03-20T00:00:00"')


def test_scene_warnings_are_printed_and_kept_in_the_dataset(tmp_path, capsys):
    # A naive epoch is taken as UTC (the scene's own warning, missions.scenario.loading):
    # check and run print it, and the dataset keeps it in its warnings attribute.
    path = tmp_path / "naive.toml"
    path.write_text(NAIVE)
    assert cli.main(["check", str(path)]) == 0
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 1 and err[0].startswith("missions: warning: scene.epoch = "
                                               "2026-03-20T00:00:00 has no time zone: taken as UTC")
    assert cli.main(["run", str(path), "-o", str(tmp_path / "naive.nc"), "--quiet"]) == 0
    assert capsys.readouterr().err.splitlines() == err
    with xr.open_dataset(tmp_path / "naive.nc") as ds:
        assert ds.attrs["warnings"].splitlines() == [err[0].removeprefix("missions: warning: ")]


def test_a_schedule_entry_after_the_end_is_a_warning_and_the_run_is_its_first_seconds(tmp_path,
                                                                                      capsys):
    # docs/scenario_format.md, "Schedule semantics": a shortened scene runs its first
    # seconds; the entry that would start later is kept, does not act, and is said once.
    path = tmp_path / "later.toml"
    path.write_text(TINY + '[[schedule]]\nkind = "vent"\nstart = "20 s"\nduration = "1 s"\n'
                    'amount = 1e-9\n')
    assert cli.main(["check", str(path)]) == 0
    err = capsys.readouterr().err.splitlines()
    assert err == ["missions: warning: schedule[1].start = 20 s is after the scene's end "
                   "(duration 1 s): it does not act in this run"]
    out = tmp_path / "later.nc"
    assert cli.main(["run", str(path), "-o", str(out), "--quiet"]) == 0
    assert capsys.readouterr().err.splitlines() == err
    plain = tmp_path / "plain.toml"
    plain.write_text(TINY)
    assert cli.main(["run", str(plain), "-o", str(tmp_path / "plain.nc"), "--quiet"]) == 0
    with xr.open_dataset(out) as later, xr.open_dataset(tmp_path / "plain.nc") as alone:
        # the vent never acts: the gas is the run without it, to the last bit
        np.testing.assert_array_equal(later.cell_gas_mass.values, alone.cell_gas_mass.values)
