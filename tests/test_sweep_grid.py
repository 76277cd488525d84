"""A sweep's ``sweep.nc`` as a labelled grid (issue 23 §1, docs/outputs.md "Sweeps"): one
dimension per swept field with an identifier name and the dotted name in attrs, numeric
values in SI with units (the project's quantity parser), static variables once, a
``sample`` dimension with the seeds and the draws for Monte Carlo, and short file names
mapped in the dataset. Exact behaviours; values checked against the units given."""

import subprocess
import sys

import numpy as np
import pytest
import xarray as xr

import missions
from missions.sweep.axes import axis, identifier

SHORT = ["--set", 'scene.duration="60 s"']


def sweep(out, *args):
    done = subprocess.run([sys.executable, "-m", "missions.cli", "sweep", "leo_single_cell",
                           *SHORT, *args, "-o", str(out), "--quiet"], capture_output=True,
                          text=True, timeout=900)
    assert done.returncode == 0, done.stderr
    return xr.open_dataset(out / "sweep.nc")


def test_a_2x3_grid_opens_with_one_dimension_per_field(tmp_path):
    ds = sweep(tmp_path / "grid", "--over", "solver.tolerance=1 mm|0.1 mm",
               "--over", "effects.srp=false|true|{specular = 0.5}", "--workers", "1")
    assert ds.sizes["solver_tolerance"] == 2 and ds.sizes["effects_srp"] == 3
    assert ds.com_position.dims[:3] == ("solver_tolerance", "effects_srp", "time")
    # "1 mm" and "0.1 mm" in SI metres, with the unit and the dotted field name
    np.testing.assert_allclose(ds.solver_tolerance.values, [1e-3, 1e-4], rtol=1e-15)
    assert ds.solver_tolerance.attrs["units"] == "m"
    assert ds.solver_tolerance.attrs["field"] == "solver.tolerance"
    assert list(ds.effects_srp.values) == ["false", "true", "{specular = 0.5}"]   # mixed: text
    assert ds.node_reference_position.dims == ("node", "xyz")       # static: written once
    assert ds.run_file.dims == ("solver_tolerance", "effects_srp")
    assert ds.run_file.values.tolist() == [[f"run-{k:04d}.nc" for k in range(3 * j, 3 * j + 3)]
                                           for j in range(2)]
    assert sorted(p.name for p in (tmp_path / "grid").glob("run-*.nc")) == \
        [f"run-{k:04d}.nc" for k in range(6)]
    assert ds.complete.values.tolist() == [[1, 1, 1], [1, 1, 1]]
    # no SRP when effects.srp = false: its force is NaN there, a number elsewhere
    srp = ds.srp_force.isel(time=-1, xyz=0)
    assert bool(srp.sel(effects_srp="false").isnull().all())
    assert bool(srp.sel(effects_srp="true").notnull().all())
    # one run of the grid is the run's own file
    one = xr.open_dataset(tmp_path / "grid" / str(ds.run_file.values[1, 2]))
    np.testing.assert_array_equal(one.com_position.values,
                                  ds.com_position.isel(solver_tolerance=1, effects_srp=2).values)


def test_a_monte_carlo_sweep_has_a_sample_dimension_with_seeds_and_draws(tmp_path):
    ds = sweep(tmp_path / "mc", "--samples", "2", "--seed", "3", "--random",
               "attitude_error=1 deg", "--workers", "1")
    assert ds.sizes["sample"] == 2 and ds.seed.dims == ("sample",)
    assert int(ds.attrs["sweep_seed"]) == 3
    assert ds.orbit_attitude_offset.dims == ("sample", "xyz")
    assert ds.orbit_attitude_offset.attrs["units"] == "rad"
    assert ds.orbit_attitude_offset.attrs["field"] == "orbit.attitude_offset"
    # the draw is what default_rng(seed) gives: three N(0, 1 deg) components
    for k, seed in enumerate(ds.seed.values):
        expected = np.random.default_rng(int(seed)).normal(0.0, np.radians(1.0), 3)
        np.testing.assert_allclose(ds.orbit_attitude_offset.values[k], expected, rtol=1e-15)
    assert ds.com_position.dims[:2] == ("sample", "time")


def test_values_are_typed_by_the_schema():
    """Quantities in SI with their unit (a plain number is SI), integers and booleans as
    themselves, a gas entry's amount as a fraction (unit 1) or a mass (kg), mixed as text."""
    raw = missions.load_scene("inflate_sheet").raw
    assert identifier("schedule.0.amount") == "schedule_0_amount"
    with pytest.raises(Exception, match="given twice"):          # 0.05 s is 50 ms
        axis("solver.step=0.05 s|50 ms", raw)
    step = axis('solver.step=0.05 s|"1 s"|2', raw)              # a plain number is SI
    assert step.units == "s" and step.values.tolist() == [0.05, 1.0, 2.0]
    iterations = axis("solver.newton_max_iter=3|5", raw)
    assert iterations.units == "1" and iterations.values.tolist() == [3, 5]
    adaptive = axis("solver.adaptive=true|false", raw)
    assert adaptive.units is None and adaptive.values.tolist() == [True, False]
    amount = axis("schedule.0.amount=0.5|1.0", raw)               # fractions of the inflated mass
    assert amount.units == "1" and amount.values.tolist() == [0.5, 1.0]
    mass = axis("schedule.0.amount=2 ug|3 ug", raw)
    assert mass.units == "kg"
    np.testing.assert_allclose(mass.values, [2e-9, 3e-9], rtol=1e-12)
    mixed = axis("schedule.0.amount=0.5|3 ug", raw)               # two units: kept as text
    assert mixed.units is None and mixed.values.tolist() == ["0.5", "3 ug"]
