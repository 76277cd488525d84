"""``missions sweep`` on an executor: a failed run is recorded and the sweep goes on,
the runs are combined into a grid with one dimension per swept field, a Dask
LocalCluster gives the same results as the local process pool, and random fields
are reproducible from their seeds."""

import csv
import subprocess
import sys

import numpy as np
import pytest
import xarray as xr
from scenes import silicone_scene

import missions
from missions.sweep import parse_random, plan, random_overrides

#: 2 x 2 x 1 silicone cells (15 cm inflated radius) inflated in 1 s to their inflated gas
#: mass. Swept over ``solver.newton_max_iter = 30|1`` with a 10 ms smallest step: the
#: default 30 iterations converge, one iteration cannot (the first step fails at the
#: 10 ms floor), so the second run ends early with a partial dataset.
INFLATE = '[[schedule]]\nkind = "inflate"\nduration = "1 s"\namount = 1.0\n'
INFLATING = silicone_scene("burst", "1.5 s", (2, 2, 1), output_interval="0.25 s",
                           rest=INFLATE + '\n[solver]\nmin_step = "0.01 s"\n')
#: The same scene with the solver's defaults, for the random fields.
DEFAULTS = silicone_scene("burst", "1.5 s", (2, 2, 1), output_interval="0.25 s", rest=INFLATE)


def sweep(tmp_path, *extra):
    tmp_path.mkdir(parents=True, exist_ok=True)
    path = tmp_path / "burst.toml"
    path.write_text(INFLATING)
    out = tmp_path / "out"
    done = subprocess.run([sys.executable, "-m", "missions.cli", "sweep", str(path),
                           "--over", "solver.newton_max_iter=30|1", "-o", str(out), "--quiet",
                           *extra], capture_output=True, text=True, timeout=600)
    return done, out


def test_a_failed_run_is_recorded_and_the_sweep_goes_on(tmp_path):
    done, out = sweep(tmp_path, "--workers", "2")
    assert done.returncode == 1, done.stderr                  # one run failed
    assert "1 of 2 runs failed" in done.stdout
    with open(out / "sweep.csv") as handle:
        rows = list(csv.DictReader(handle))
    assert [r["solver.newton_max_iter"] for r in rows] == ["30", "1"]
    assert [r["run_file"] for r in rows] == ["run-0000.nc", "run-0001.nc"]
    assert rows[0]["complete"] == "True" and rows[1]["complete"] == "False"
    assert "Newton did not converge" in rows[1]["reason"]
    ds = missions.open_run(out / "sweep.nc")
    # an Integer field of the schema: numbers of unit 1, the dotted name in attrs
    assert ds.sizes["solver_newton_max_iter"] == 2 and list(ds.complete.values) == [1, 0]
    assert list(ds.solver_newton_max_iter.values) == [30, 1]
    assert ds.solver_newton_max_iter.attrs["units"] == "1"
    assert ds.solver_newton_max_iter.attrs["field"] == "solver.newton_max_iter"
    radius = ds.cell_radius.max("cell")
    # the complete run ends inflated at its 15 cm radius (the scene's cell_radius)
    assert float(radius.sel(solver_newton_max_iter=30).isel(time=-1)) == pytest.approx(0.15, rel=0.02)
    # the failed run holds its t = 0 sample and is NaN after it (outer join in time)
    failed = radius.sel(solver_newton_max_iter=1)
    assert float(failed.elapsed_time[failed.notnull()][-1]) == 0.0
    assert int(failed.isnull().sum()) == radius.sizes["time"] - 1


def test_dask_local_cluster_gives_the_process_pool_results(tmp_path):
    pytest.importorskip("distributed", reason="dask.distributed is the optional 'dask' extra")
    pool_done, pool_out = sweep(tmp_path / "pool", "--workers", "2")
    dask_done, dask_out = sweep(tmp_path / "dask", "--scheduler", "local", "--workers", "2")
    assert pool_done.returncode == dask_done.returncode == 1, dask_done.stderr
    a, b = missions.open_run(pool_out / "sweep.nc"), missions.open_run(dask_out / "sweep.nc")
    np.testing.assert_array_equal(a.complete.values, b.complete.values)
    for name in ("node_position", "cell_radius", "cell_gas_mass"):
        np.testing.assert_allclose(a[name].values, b[name].values, rtol=1e-12)


def test_random_fields_are_drawn_from_recorded_seeds(tmp_path):
    path = tmp_path / "burst.toml"
    path.write_text(DEFAULTS)
    randoms = [parse_random("broken_cells=1")]
    runs = plan(path, [], samples=3, seed=7, randoms=randoms).runs
    assert len({r.seed for r in runs}) == 3
    scene = missions.load_scene(path)
    for run in runs:      # the same seed draws the same broken cell
        assert run.values == random_overrides(scene, randoms, run.seed)
    out = tmp_path / "mc"
    done = subprocess.run([sys.executable, "-m", "missions.cli", "sweep", str(path), "--samples",
                           "3", "--seed", "7", "--random", "broken_cells=1", "--set",
                           'scene.duration="0.5 s"', "-o", str(out), "--quiet"],
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    ds = xr.open_dataset(out / "sweep.nc")
    assert ds.sizes["sample"] == 3 and list(ds.seed.values) == [r.seed for r in runs]
    assert int(ds.attrs["sweep_seed"]) == 7
    for k, run in enumerate(runs):
        broken = int(run.values["structure.kinds"].split("[")[2].split("]")[0])
        assert list(ds.broken_cells.sel(sample=k).values) == [broken]
        one = xr.open_dataset(out / f"run-{k:04d}.nc")
        assert list(one.cell_kind.values).count("broken") == 1
        assert one.cell_kind.values[broken] == "broken"


def test_attitude_error_and_srp_spread_give_valid_scenes():
    scene = missions.load_scene("apophis_flyby")
    draws = random_overrides(scene, [parse_random("attitude_error=2 deg"),
                                     parse_random("srp_spread=0.1")], 3)
    loaded = missions.load_scene("apophis_flyby", [f"{k}={v}" for k, v in draws.items()])
    assert np.linalg.norm(loaded.orbit.attitude_offset) < np.radians(2.0) * 6
    assert loaded.effects.srp.pressure != scene.effects.srp.pressure
    with pytest.raises(Exception, match="attitude_error: needs a scene with \\[orbit\\]"):
        random_overrides(missions.load_scene("single_cell"), [parse_random("attitude_error=1 deg")], 1)


def test_each_runs_warnings_are_kept_along_run(tmp_path):
    """A sweep of the radial fall (r ∥ v: the RSW axes are undefined, docs/faults.md):
    every run's warning is in the ``warnings`` run coordinate, and none is left in the
    combined file's global attributes, where it would be one run's alone."""
    from test_failures import radial_fall

    from missions.sweep import combine, run_one

    path = radial_fall(tmp_path, "60 s")
    sweep = plan(path, ['scene.duration="30 s"|"60 s"'])
    results = [run_one(str(path), run.overrides) for run in sweep.runs]
    combined = combine(sweep, results)
    assert list(combined.scene_duration.values) == [30.0, 60.0]
    texts = [str(w) for w in combined.warnings.values]
    assert "4 sample(s), the first at t = 0 s" in texts[0]       # 0, 10, 20, 30 s
    assert "7 sample(s), the first at t = 0 s" in texts[1]
    assert "warnings" not in combined.attrs
