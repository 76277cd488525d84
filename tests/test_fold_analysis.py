"""Self-folding strips against the plane-section estimate (thesis §3.2.4, Fig. 3-8/3-9)."""

import numpy as np

from missions.output.dataset import Recorder
from missions.studies.fold import FoldSweep
from missions.scenario.loading import load_scene


def test_fold_angle_against_plane_section_estimate():
    scene = load_scene("fold_strip", ["analysis.strains=[0.05, 0.1, 0.2]",
                                      "analysis.cell_counts=[8, 16]"])
    sweep = FoldSweep(scene)
    sweep.run(Recorder())
    r = sweep.result
    ratio = r["fold_angle"] / r["fold_angle_estimate"]
    # the simulated fold follows the estimate's linear law in the strain (to 4 %) ...
    assert np.ptp(ratio, axis=1).max() < 0.04 * ratio.mean()
    # ... at a measured fraction of it: 0.54 (8 cells) and 0.58 (16 cells) of the
    # plane-section angle, since the cells' edges bend rather than stay plane (docs/control.md)
    assert np.all((ratio > 0.45) & (ratio < 0.7))
    assert np.all(np.diff(ratio[:, 0]) > 0)              # end effects fade with length
    np.testing.assert_allclose(r["fold_angle_estimate"][1, 2], 16 * 0.4 / 2)
    # estimate: 180 degrees at 20 % needs 2 pi / 0.4 = 15.7 cells (the thesis's 16)
    assert 2 * np.pi / 0.4 < 16
    assert np.all(r["fold_height"] > r["fold_height_estimate"])
