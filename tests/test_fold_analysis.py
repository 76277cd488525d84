"""Self-folding strips against the plane-section estimate (thesis §3.2.4, Fig. 3-8/3-9)."""

import numpy as np
import pytest

from missions.output.dataset import Recorder
from missions.scenario.loading import load_scene
from missions.studies.fold import FoldSweep


def test_fold_angle_against_plane_section_estimate():
    scene = load_scene("fold_strip", ["analysis.strains=[0.05, 0.1, 0.2]",
                                      "analysis.cell_counts=[8, 16]"])
    sweep = FoldSweep(scene)
    sweep.run(Recorder())
    r = sweep.result
    ratio = r["fold_angle"] / r["fold_angle_estimate"]
    # the simulated fold follows the estimate's linear law in the strain (to 4 %) ...
    assert np.ptp(ratio, axis=1).max() < 0.04 * ratio.mean()
    # ... at a measured fraction of it: 0.63-0.65 of the pin-jointed plane-section angle,
    # since the edges bend as well as stretch (docs/modelling.md, "Fold strips")
    assert np.all((ratio > 0.45) & (ratio < 0.7))
    # the rigid-joint plane-section estimate N (eps_t - eps_b)/2 / (1 + 2I/(AL^2))
    # (derived in tests/test_fold.py) holds to 2.1 %: measured +1.2/+0.7/-1.2 % (8 cells),
    # +0.5/0.0/-2.1 % (16 cells) at 5/10/20 %
    rigid = r["fold_angle"] / r["fold_angle_rigid_estimate"]
    np.testing.assert_allclose(rigid, 1.0, atol=0.025)
    # the free end cells' excess fades with length (small strain: +1.2 % -> +0.5 %)
    assert abs(rigid[1, 0] - 1) < abs(rigid[0, 0] - 1)
    # one definition (rotation between the end faces): the same 115.4 degrees as
    # tests/test_fold.py's strip at +-20 %
    assert np.degrees(r["fold_angle"][1, 2]) == pytest.approx(115.4, abs=0.1)
    np.testing.assert_allclose(r["fold_angle_estimate"][1, 2], 16 * 0.4 / 2)
    # estimate: 180 degrees at 20 % needs 2 pi / 0.4 = 15.7 cells (the thesis's 16)
    assert 2 * np.pi / 0.4 < 16
    assert np.all(r["fold_height"] > r["fold_height_estimate"])
