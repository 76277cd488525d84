"""The Python API (``missions.run``, ``load_scene``, ``open_run``) and the README's
example of it, run as written."""

import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import missions
from missions.scenario.errors import ScenarioError

README = Path(__file__).resolve().parents[1] / "README.md"


def readme_block(heading):
    """The first ```python block after ``## heading`` in the README."""
    text = README.read_text()
    section = text.split(f"## {heading}\n", 1)[1]
    return re.search(r"```python\n(.*?)```", section, re.S).group(1)


def test_readme_api_example_runs_as_written(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    namespace = {}
    exec(compile(readme_block("Python API"), "README.md", "exec"), namespace)
    ds, again, ds_z = namespace["ds"], namespace["again"], namespace["ds_z"]
    assert (tmp_path / "beam_x.nc").is_file()
    # what was written is what was returned
    np.testing.assert_array_equal(again.node_position.values, ds.node_position.values)
    np.testing.assert_array_equal(again.elapsed_time.values, ds.elapsed_time.values)
    assert list(again.xyz.values) == ["x", "y", "z"] and "xyz_label" not in again.variables
    assert again.attrs["scene_name"] == "leo_beam_x" and ds_z.attrs["scene_name"] == "leo_beam_z"
    # 600 s of a 50-cell beam: the structure stays about 0.24 m thick in z (cell size)
    printed = float(capsys.readouterr().out.split()[-1])
    assert 0.0 < printed < 0.3


def test_run_without_output_writes_nothing(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    ds = missions.run("leo_beam_x", overrides=['scene.duration="40 s"'])
    assert not list(tmp_path.iterdir())
    np.testing.assert_allclose(ds.elapsed_time.values, [0.0, 20.0, 40.0])
    assert ds.attrs["complete"] == "true"
    # the orbit frame is named (GCRS for an Earth scene) and so is the time scale
    assert ds.attrs["frame_orbit"].startswith("GCRS")
    assert "TT" in ds.attrs["time_scale"]


def test_a_loaded_scene_refuses_overrides():
    scene = missions.load_scene("leo_beam_x")
    assert missions.load_scene(scene) is scene
    with pytest.raises(ScenarioError, match="overrides"):
        missions.run(scene, overrides=['scene.duration="1 s"'])


def test_import_missions_is_light_and_lists_its_api():
    code = ("import sys, missions; print(sorted(missions.__all__)); "
            "print(any(m in sys.modules for m in ('xarray', 'numpy', 'missions.api')))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout.splitlines()
    assert out[1] == "False"
    for name in ("run", "load_scene", "open_run"):
        assert name in out[0]
    with pytest.raises(AttributeError, match="no attribute 'nonexistent'"):
        _ = missions.nonexistent


def readme_commands(heading):
    """The commands of the first ```bash block after ``## heading``, comments dropped."""
    import shlex

    section = README.read_text().split(f"## {heading}\n", 1)[1]
    block = re.search(r"```bash\n(.*?)```", section, re.S).group(1)
    return [shlex.split(line, comments=True) for line in block.splitlines() if line.strip()]


def test_readme_report_export_and_sweep_commands_run_as_written(tmp_path):
    """Each command of the README's block, with ``missions`` run as ``python -m
    missions.cli`` (the checkout is not installed here)."""
    import xarray as xr

    commands = readme_commands("Reports, ParaView, sweeps")
    assert [c[:2] for c in commands] == [["missions", "run"]] * 2 + [["missions", "report"]] * 2 \
        + [["missions", "export"], ["missions", "sweep"]]
    root = Path(__file__).resolve().parents[1]
    for command in commands:
        done = subprocess.run([sys.executable, "-m", "missions.cli", *command[1:]], cwd=tmp_path,
                              capture_output=True, text=True, timeout=600,
                              env={**__import__("os").environ, "PYTHONPATH": str(root)})
        assert done.returncode == 0, (command, done.stderr)
    html = (tmp_path / "beams.html").read_text()
    assert html.count("<img") >= 5 and "http" not in html.split("<body>")[1]
    assert (tmp_path / "beam_x_vtk" / "faces.pvd").is_file()
    with xr.open_dataset(tmp_path / "beam_sweep" / "sweep.nc") as ds:
        assert (ds.sizes["solver_tolerance"], ds.sizes["sample"]) == (2, 2)   # the sweep's grid
        assert ds.complete.values.tolist() == [[1, 1], [1, 1]]
        assert len(set(ds.seed.values)) == 2
