"""``missions report`` and ``missions sweep``."""

import csv
import subprocess
import sys

import numpy as np
import pytest
from scenes import silicone_scene

from missions.output.dataset import Recorder
from missions.output.report import summary
from missions.scenario.loading import load_scene

TINY = silicone_scene("tiny", "2 s", (2, 2, 1), output_interval="0.5 s",
                      rest='[[schedule]]\nkind = "inflate"\nduration = "1 s"\n')


def test_report_reads_orbit_attitude_and_shadow_figures(tmp_path):
    scene = load_scene(str(_write(tmp_path)))
    rec = Recorder()
    t = np.arange(5.0)
    angle = np.radians([0.0, 10.0, 20.0, 30.0, 40.0])   # rotation about z, growing
    for k in range(5):
        q = [np.cos(angle[k] / 2), 0.0, 0.0, np.sin(angle[k] / 2)]
        nu = np.array([1.0, 1.0]) if k < 2 else np.array([0.0, 0.0])   # umbra from t = 2 s
        rec.record(t[k], com_deviation=[0.1 * k, -2.0 * k, 0.0], attitude_quaternion=q,
                   face_illumination=nu)
    path = tmp_path / "orbit.nc"
    rec.write(path, scene)
    s = summary(path)
    assert float(s["max |COM deviation| along-track (m)"]) == pytest.approx(8.0)
    assert s["attitude change max / final (deg)"] == "40 / 40"
    assert float(s["time in umbra (s)"]) == pytest.approx(2.0)      # intervals [2,3] and [3,4]
    assert "mean |SRP force| (N)" not in s                          # absent effect, absent row


def test_sweep_runs_every_combination_and_indexes_them(tmp_path):
    path = _write(tmp_path)
    out = tmp_path / "sweep"
    done = subprocess.run([sys.executable, "-m", "missions.cli", "sweep", str(path),
                           "--over", "solver.tolerance=1 mm|0.1 mm",
                           "--over", "structure.damping_beta=0.05 s|0.1 s",
                           "-o", str(out), "--quiet"], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    with open(out / "sweep.csv") as handle:
        rows = list(csv.DictReader(handle))
    assert len(rows) == 4 and all(r["complete"] == "True" for r in rows)
    assert {(r["solver.tolerance"], r["structure.damping_beta"]) for r in rows} == {
        ("1 mm", "0.05 s"), ("1 mm", "0.1 s"), ("0.1 mm", "0.05 s"), ("0.1 mm", "0.1 s")}
    header = (out / "report.md").read_text().splitlines()[2]
    assert header.count(".nc") == 4                                 # one column per run


def test_sweep_refuses_a_bad_value_before_running(tmp_path):
    path = _write(tmp_path)
    done = subprocess.run([sys.executable, "-m", "missions.cli", "sweep", str(path),
                           "--over", "solver.tolerance=1 mm|fast", "-o", str(tmp_path / "s")],
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 2 and "solver.tolerance" in done.stderr
    assert not (tmp_path / "s").exists()


def _write(tmp_path):
    path = tmp_path / "tiny.toml"
    path.write_text(TINY)
    return path
