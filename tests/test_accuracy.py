"""The accuracy-versus-cost study (missions/accuracy.py, docs/accuracy.md) on a tiny scene."""

import csv

import numpy as np
import pytest
from scenes import silicone_scene

from missions import cli
from missions.studies.accuracy import COLUMNS, Rung, Trajectory, errors, rigid_fit, run_study

SCENE = silicone_scene("tiny", "2 s", (2, 2, 2), output_interval="0.25 s",
                       structure='damping_beta = "0.05 s"', rest="""
[[schedule]]
kind = "inflate"
duration = "1 s"
profile = "linear"

[[schedule]]
kind = "vent"
start = "1.5 s"
duration = "0.5 s"
amount = 0.1

[solver]
adaptive = true
tolerance = "1 mm"
step = "1 ms"
""")


@pytest.fixture
def tiny(tmp_path):
    path = tmp_path / "tiny.toml"
    path.write_text(SCENE)
    return path


def test_error_decreases_as_the_tolerance_tightens(tiny):
    ladder = [Rung(f"tol {t:g}", (f"solver.tolerance={t!r}",)) for t in (1e-3, 1e-4, 1e-5)]
    # a 1 ms budget: stopped on any machine (no RK45 run of the stowed cells is that fast),
    # not a wall-time margin
    ladder.append(Rung("RK45 stopped", ("solver.integrator=RK45", "solver.adaptive=false"),
                       budget=1e-3))
    seen = []
    study = run_study(tiny, duration=1.25, ladder=ladder, budget=600.0, on_rung=seen.append)
    assert study.reference.rung.overrides == ("solver.tolerance=1e-07",)
    assert len(seen) == 5 and study.duration == 1.25
    # the vent entry starts after 1.25 s and was dropped; 0.25 s outputs (at least 10 times)
    assert np.allclose(study.reference.trajectory.t, np.linspace(0.0, 1.25, 11))
    err = [row.errors["position_max_m"] for row in study.rows[:3]]
    assert err[0] > err[1] > err[2] > 0
    for row in study.rows[:3]:
        assert row.errors["position_rms_m"] <= row.errors["position_max_m"]
        assert row.errors["final_shape_m"] <= row.errors["position_max_m"] + 1e-15
    stopped = study.rows[3]
    assert not stopped.trajectory.completed and "budget" in stopped.note and not stopped.errors


def test_cli_writes_the_table_with_its_columns(tiny, tmp_path, capsys, monkeypatch):
    monkeypatch.setattr("missions.studies.accuracy.default_ladder", lambda scene: [
        Rung("loose", ("solver.tolerance=0.01",)), Rung("tight", ("solver.tolerance=1e-4",))])
    out = tmp_path / "table.csv"
    code = cli.main(["accuracy", str(tiny), "-o", str(out), "--duration", "0.5 s"])
    assert code == cli.EXIT_OK
    with open(out) as handle:
        rows = list(csv.DictReader(handle))
    assert tuple(rows[0]) == COLUMNS
    assert [r["label"] for r in rows] == ["reference alpha tol=1e-06 m", "loose", "tight"]
    assert float(rows[0]["position_max_m"]) == 0.0
    assert float(rows[1]["position_max_m"]) > float(rows[2]["position_max_m"])
    printed = capsys.readouterr().out
    assert "| loose |" in printed and f"wrote {out}" in printed


def test_duration_beyond_the_scene_is_a_usage_error(tiny, capsys):
    assert cli.main(["accuracy", str(tiny), "--duration", "5 s"]) == cli.EXIT_BAD_INPUT
    assert "--duration" in capsys.readouterr().err


def test_final_shape_ignores_rigid_motion():
    rng = np.random.default_rng(0)
    x = rng.standard_normal((20, 3))
    c, s = np.cos(0.7), np.sin(0.7)
    moved = x @ np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]]).T + [1.0, 2.0, 3.0]
    assert np.allclose(rigid_fit(x, moved), moved, atol=1e-12)
    t = np.array([0.0, 1.0])
    run = Trajectory(t, np.stack([x, moved]), 0.0, {}, {})
    ref = Trajectory(t, np.stack([x, x]), 0.0, {}, {})
    e = errors(run, ref)
    assert e["final_shape_m"] < 1e-12 and e["position_max_m"] > 1.0


# --------------------------------------------------------------------------- orbit-coupled scenes

SMALL_DISH = ("structure.cells=[2, 2, 1]", 'orbit.position=["-164 m", "0 m", "172.5 m"]',
              'scene.duration="120 s"', 'scene.output_interval="10 s"', 'solver.max_step="0.25 s"')


def test_orbit_study_errors_fall_with_the_coupling_step_and_the_cheapest_line(tmp_path):
    """The small Apophis dish through its shadow entry: with the default (events) scheme
    the COM error falls ≥ 1.8× from a 4 s to a 2 s coupling step (measured 2.1; the
    benchmark benchmarks/bench_shadow_events.py gives the ladder down to 0.5 s),
    the constant-force rung is worse than its events twin; a budget-stopped rung reports
    where it got to and a projected wall time; the dataset has one row per setting."""
    import xarray as xr

    from missions.scenario.loading import load_scene
    from missions.studies.accuracy import Rung
    from missions.studies.orbit_accuracy import cheapest, run_orbit_study, write_study

    def step(h):
        return (f'solver.coupling_step="{h} s"',)

    ladder = [Rung(f"coupling {h} s", step(h)) for h in (4.0, 2.0)]
    ladder += [Rung("coupling 2 s constant", (*step(2.0), 'solver.coupling_scheme="constant"')),
               Rung("tiny budget", step(0.05), budget=1e-3)]
    rows = run_orbit_study("apophis_flyby", SMALL_DISH, ladder=ladder,
                           reference=Rung("reference", step(0.25)))
    ref, h4, h2, const, stopped = rows
    assert ref["com_position_error"] == 0.0 and ref["note"] == "reference"
    assert 1.8 < h4["com_position_error"] / h2["com_position_error"] < 6.0
    assert const["com_position_error"] > 10 * h2["com_position_error"]
    assert h2["shadow_event_time_error"] < 0.01 and h2["srp_impulse_error"] >= 0.0
    assert 0.0 <= h2["attitude_error"] < 1.0
    # a 1 ms budget: stopped on any machine (no step of the coupled run is that fast)
    assert "stopped by the 0.001 s budget" in stopped["note"]
    assert stopped["simulated_s"] < 120.0 and stopped["projected_wall_time_s"] > stopped["wall_time_s"]
    line = cheapest(rows, "com_position_error", 1.1 * h2["com_position_error"], "dish")
    # the only rung within 1.1x the 2 s rung's error is that rung
    assert line.startswith(f"for {1.1 * h2['com_position_error']:g} m com position error on "
                           f"dish: coupling 2.0 s (events) — ")
    assert cheapest(rows, "com_position_error", 1e-9, "dish").startswith("no setting")
    path = write_study(rows, load_scene("apophis_flyby", SMALL_DISH), tmp_path / "acc.nc")
    ds = xr.open_dataset(path)
    assert ds.sizes["setting"] == 5 and ds.com_position_error.attrs["units"] == "m"


# --------------------------------------------------------------------------- shared study output

def test_peak_memory_sees_an_allocation_of_known_size():
    """A 200 MB array written through (so its pages are resident) inside the block: the
    measured peak is at least 90 % of it and not more than twice it (the sampling thread
    sees the array held for 0.3 s, six sampling intervals)."""
    import time

    from missions.studies.work_precision import peak_memory

    with peak_memory() as memory:
        block = np.ones(25_000_000)          # 8 bytes each: 200 MB
        time.sleep(0.3)
        del block
    assert 0.9 * 200e6 <= memory.peak <= 400e6


def test_structure_study_dataset_has_the_table(tiny, tmp_path):
    """``missions accuracy`` on a structure scene writes a dataset along ``setting``
    with the same errors as the table, and wall time and peak memory for every rung."""
    import xarray as xr

    from missions.scenario.loading import load_scene
    from missions.studies.accuracy import table, write_study

    ladder = [Rung("loose", ("solver.tolerance=0.01",)), Rung("tight", ("solver.tolerance=1e-4",))]
    study = run_study(tiny, duration=0.5, ladder=ladder, budget=600.0)
    ds = xr.open_dataset(write_study(study, load_scene(tiny), tmp_path / "acc.nc"))
    rows = table(study)
    assert list(ds.setting.values) == [r["label"] for r in rows]
    assert np.allclose(ds.node_position_error_max.values, [r["position_max_m"] for r in rows],
                       rtol=0, atol=0)
    assert ds.node_position_error_max.attrs["units"] == "m"
    assert (ds.accuracy_wall_time > 0).all() and np.isfinite(ds.accuracy_peak_memory).all()
    assert list(ds.accuracy_integrator.values) == ["generalized-alpha"] * 3


def test_a_budget_stopped_explicit_rung_projects_its_wall_time(tiny):
    """RK45 on the stowed cells is held to tiny steps by the stiffness damping's stability
    limit h ≲ 3/(β ω_max²) (docs/accuracy.md): a 1 s budget stops it before its first
    output (0.25 s), and the table still says how far it got (the furthest time its
    right-hand side was evaluated at) and how long the whole span would take at that rate."""
    rung = Rung("RK45", ("solver.integrator=RK45", "solver.adaptive=false"), budget=1.0)
    study = run_study(tiny, duration=1.25, ladder=[rung], budget=600.0)
    row = study.rows[0]
    reached = row.trajectory.reached
    assert not row.trajectory.completed and len(row.trajectory.t) <= 1
    assert 0.0 < reached < 0.25
    projected = row.trajectory.wall_time * 1.25 / reached
    assert projected > 1.25 / 0.25            # more than five budgets for the five outputs
    assert row.note == (f"stopped by the 1 s budget at t = {reached:.3g} s; "
                        f"projected {projected:.3g} s")
