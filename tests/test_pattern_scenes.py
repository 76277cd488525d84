"""The cross and circle actuation patterns produce a dish with a best focus (smoke, shortened:
7 x 7 x 2 cells, 4 s pump, 6 s run; the full scenes are 13 x 13 x 2 over 40 s)."""

import numpy as np
import pytest
import xarray as xr

from missions.api import run_scene
from missions.output.optics import dataset_optics
from missions.scenario.loading import load_scene


@pytest.mark.parametrize("name", ["pattern_cross", "pattern_circle"])
def test_pattern_scene_has_a_focus(tmp_path, name):
    scene = load_scene(name, ["structure.cells=[7,7,2]", "scene.duration=6 s",
                              "schedule.0.duration=4 s"])
    result = run_scene(scene, tmp_path / "p.nc", quiet=True)
    assert result.complete, result.reason
    with xr.open_dataset(tmp_path / "p.nc") as ds:
        optics = dataset_optics(ds)
    for kind in ("normal", "ray"):
        assert 0 < optics[f"{kind}_best_focus_distance"] < np.inf
        assert optics[f"{kind}_best_focus_rms"] < np.min(optics[f"{kind}_spot_rms"][1:]) + 1e-12
