"""The ``missions`` command line: exit codes, one-line errors, list/show/check/doctor."""

import os
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest
from helpers import RecordingStream
from scenes import BASE

from missions import cli
from missions.scenario import files

MISSIONS = [sys.executable, "-m", "missions.cli"]


def run(*args, cwd=None):
    return subprocess.run([*MISSIONS, *map(str, args)], capture_output=True, text=True,
                          cwd=cwd, timeout=120)


@pytest.fixture
def builtins(tmp_path, monkeypatch):
    """A temporary built-in scene folder holding ``base`` and ``child``."""
    folder = tmp_path / "builtin"
    folder.mkdir()
    (folder / "base.toml").write_text(BASE)
    (folder / "child.toml").write_text('extends = "base"\n[scene]\ntitle = "Child"\n')
    monkeypatch.setattr(files, "_builtin_dir", lambda: folder)
    return folder


def test_check_bad_file_exits_2_with_one_line_and_no_traceback(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text(BASE.replace('cells = [3, 3, 2]', 'cells = [3, 3, 2]\nmass = "heavy"'))
    result = run("check", path)
    assert result.returncode == 2
    assert result.stdout == ""
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    assert "Traceback" not in result.stderr
    assert f"{path}: structure.mass: expected one of 'corotational', 'lumped', 'consistent'; found 'heavy'" \
        in lines[0]


def test_check_good_file_prints_ok(tmp_path):
    path = tmp_path / "good.toml"
    path.write_text(BASE)
    result = run("check", path)
    assert result.returncode == 0, result.stderr
    assert result.stdout == "ok: base\n"


def test_bad_override_exits_2_naming_the_override(tmp_path):
    path = tmp_path / "good.toml"
    path.write_text(BASE)
    result = run("check", path, "--set", "solver.step=5 kg")
    assert result.returncode == 2
    assert result.stderr.startswith("missions: --set solver.step=5 kg: solver.step: expected a time")


def test_run_with_a_bad_scenario_exits_2(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text(BASE + "\n[effects]\ngravity = \"strong\"\n")
    result = run("run", path, "-o", tmp_path / "out.nc", "--quiet")
    assert result.returncode == 2
    assert "effects.gravity: expected one of 'none', 'point', 'j2', 'uniform'" in result.stderr
    assert "Traceback" not in result.stderr
    assert not (tmp_path / "out.nc").exists()


def test_usage_errors_exit_2():
    assert run().returncode == 2
    assert run("fly").returncode == 2
    assert run("check").returncode == 2


def test_list_exits_0():
    result = run("list")
    assert result.returncode == 0, result.stderr
    assert "Traceback" not in result.stderr


def test_list_and_show_builtin_scenes(builtins, capsys):
    assert cli.main(["list"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out == ["base   Base scene", "child  Child"]
    assert cli.main(["show", "child", "--set", "structure.cells=[2,2,2]"]) == 0
    shown = tomllib.loads(capsys.readouterr().out)
    assert shown["scene"]["name"] == "child"
    assert shown["scene"]["title"] == "Child"
    assert shown["structure"]["cells"] == [2, 2, 2]
    assert shown["structure"]["pressure"] == "100 Pa"


def test_unknown_builtin_lists_the_names(builtins, capsys):
    assert cli.main(["show", "chlid"]) == 2
    err = capsys.readouterr().err
    assert "no built-in scene named 'chlid'; built-in scenes: base, child" in err


def test_doctor_reports_versions_and_de421_coverage():
    # every runtime dependency of pyproject.toml, each with its installed version (it used
    # to miss numba, matplotlib, meshio, threadpoolctl and pypardiso)
    import importlib.metadata
    import re

    result = run("doctor")
    assert result.returncode == 0, result.stdout + result.stderr
    # the installed metadata (pyproject.toml's dependencies as of the last pip install)
    names = [re.match(r"[A-Za-z0-9._-]+", d).group()
             for d in importlib.metadata.requires("cellular-inflatables") if "extra ==" not in d]
    assert {"numba", "matplotlib", "meshio", "pypardiso"} <= set(names)
    lines = result.stdout.splitlines()
    assert lines[1].startswith("python ")
    for name in names:
        try:
            expected = f"{name} {importlib.metadata.version(name)}"
        except importlib.metadata.PackageNotFoundError:
            expected = f"{name}: not needed here"
        assert any(line.startswith(expected) for line in lines), (expected, lines)
    (line,) = [text for text in result.stdout.splitlines() if text.startswith("DE421")]
    assert "de421.bsp" in line and "covers 1899-07-28 to 2053-10-08" in line


def test_missions_console_script_is_installed():
    script = Path(sys.executable).parent / "missions"
    if not script.exists():
        pytest.skip(f"no console script next to {sys.executable}")
    result = subprocess.run([str(script), "--version"], capture_output=True, text=True)
    assert result.returncode == 0 and result.stdout.startswith("cellular-inflatables ")




@pytest.mark.parametrize("tty, quiet, drawn", [(True, False, True), (True, True, False),
                                               (False, False, False)])
def test_progress_bar_only_on_a_terminal_and_not_quiet(tty, quiet, drawn):
    from missions.simulate.progress import progress

    stream = RecordingStream(tty)
    with progress(10.0, quiet, stream=stream) as bar:
        for t in (0.0, 2.5, 10.0, 12.0):
            bar.update_to(t)
    assert ("/10 s simulated" in stream.text) == drawn
    assert bool(stream.text) == drawn


def _unwritable_outputs(tmp_path):
    """(id, -o argument or None, extra --set) of dataset paths that cannot be written."""
    return [("missing-folder", tmp_path / "no" / "such" / "out.nc", ()),
            # a folder now means NAME.nc inside it (tests/test_output_safety.py); a FIFO
            # would have been replaced by the final rename
            ("fifo", tmp_path / "pipe", ()),
            ("scenario-itself", tmp_path / "base.toml", ()),
            ("read-only-folder", Path("/proc/out.nc"), ()),
            ("name-escapes", None, ("scene.name=../../x",))]


@pytest.mark.parametrize("case", range(5), ids=[c[0] for c in _unwritable_outputs(Path("."))])
def test_run_refuses_an_unwritable_output_before_computing(tmp_path, case):
    # Each of these used to compute the whole run and then print a traceback (or overwrite
    # the scenario with netCDF).  Now: exit 2, one line naming the path, nothing written.
    name, output, overrides = _unwritable_outputs(tmp_path)[case]
    if name == "read-only-folder" and not Path("/proc/self").exists():
        pytest.skip("needs Linux /proc as a folder no one can write to")
    path = tmp_path / "base.toml"
    path.write_text(BASE)
    if name == "fifo":
        os.mkfifo(output)
    args = ["run", path, "--quiet", *(a for o in overrides for a in ("--set", o))]
    if output is not None:
        args += ["-o", output]
    root = str(Path(__file__).resolve().parents[1])
    result = subprocess.run([*MISSIONS, *map(str, args)], capture_output=True, text=True,
                            cwd=tmp_path, timeout=120,
                            env={**os.environ, "PYTHONPATH": root})
    assert result.returncode == 2, result.stderr
    assert len(result.stderr.strip().splitlines()) == 1 and "Traceback" not in result.stderr
    assert path.read_text() == BASE
    assert not list(tmp_path.rglob("*.nc"))


def test_run_scene_checks_the_path_before_building(tmp_path, monkeypatch):
    from missions import api
    from missions.scenario.errors import ScenarioError
    from missions.scenario.loading import load_scene

    path = tmp_path / "base.toml"
    path.write_text(BASE)

    def build(scene):
        raise AssertionError("built the simulation before checking the output path")

    monkeypatch.setattr(api, "build_simulation", build)
    with pytest.raises(ScenarioError, match="does not exist"):
        api.run_scene(load_scene(path), tmp_path / "missing" / "out.nc", quiet=True)
