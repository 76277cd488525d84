"""The effect budget's wall times are the median of repeated runs, with their spread
(issue 23 §2; missions/studies/effects.py).

Source: the median of an odd number of values is one of them and lies within their
min–max (order statistics); the repeats rerun the same deterministic scene, so the kept
final state is exactly that of a single run.  No wall time is asserted beyond being
positive and finite."""

import math
import subprocess
import sys

import numpy as np
import xarray as xr
from test_effects import plate

from missions.output.study_tables import study_rows
from missions.scenario.loading import load_scene
from missions.studies import effects


def test_run_final_keeps_every_repeat_and_the_single_run_state(tmp_path):
    scene = load_scene(plate(tmp_path, srp=False))
    once, thrice = effects.run_final(scene), effects.run_final(scene, repeats=3)
    assert len(once.wall_times) == 1 and len(thrice.wall_times) == 3
    assert all(math.isfinite(t) and t > 0 for t in thrice.wall_times)
    assert np.array_equal(once.x, thrice.x)


def test_the_budget_dataset_carries_the_repeats_their_median_and_count(tmp_path):
    budget = effects.run_budget(plate(tmp_path, srp=True), repeats=3)
    assert budget.repeats == 3
    path = effects.write_dataset(budget, tmp_path / "plate_effects.nc")
    with xr.open_dataset(path) as ds:
        assert ds.sizes["repeat"] == 3
        assert ds.attrs["solver_settings"].count('"repeats": 3') == 1
        for side in ("with", "without"):
            runs = ds[f"effect_wall_time_{side}_repeats"].values
            median = ds[f"effect_wall_time_{side}"].values
            measured = np.isfinite(runs).all(axis=1)
            srp = list(ds.effect.values).index("SRP")
            assert measured[srp]                         # the SRP line ran both ways
            np.testing.assert_array_equal(median[measured], np.median(runs[measured], axis=1))
            assert np.all(runs[measured].min(axis=1) <= median[measured])
            assert np.all(median[measured] <= runs[measured].max(axis=1))
            # point gravity is required, never measured: no repeats, no median
            gravity = list(ds.effect.values).index("point gravity")
            assert np.isnan(runs[gravity]).all() and np.isnan(median[gravity])
        header, rows = study_rows(ds)
    assert header[4] == "wall with (s, median (min–max))"
    srp_row = dict(rows)["SRP"]
    assert "–" in srp_row[3] and srp_row[3].startswith(f"{budget.lines[srp].wall_with:.3g} (")
    assert "| wall with (s, median (min–max)) |" in effects.format_table(budget)


def test_wall_text_shows_the_median_and_the_range():
    assert effects.wall_text((2.0, 1.0, 3.5)) == "2.00 (1.00–3.50)"
    assert effects.wall_text((1.25,)) == "1.25"
    assert effects.wall_text(()) == "nan"


def test_missions_effects_refuses_zero_repeats_in_one_line(tmp_path):
    """Bad input: one line naming the flag, exit 2 (the CLI rules, docs/faults.md)."""
    done = subprocess.run([sys.executable, "-m", "missions", "effects", "leo_single_cell",
                           "--repeats", "0", "-o", str(tmp_path / "x.nc")],
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 2
    assert done.stderr == "missions: --repeats: expected a number of runs >= 1; found 0\n"
    assert not (tmp_path / "x.nc").exists()
