"""The iSEDE beam's 8 actuator combinations (thesis §4.3.3, Table 3)."""

import numpy as np

from missions.output.dataset import Recorder
from missions.scenario.loading import load_scene
from missions.studies.isede import THESIS_TABLE_3, IsedeCombinations


def test_tip_displacements_and_superposition():
    study = IsedeCombinations(load_scene("isede_beam"))
    assert study.labels == ["000", "100", "010", "001", "110", "101", "011", "111"]
    tips = {label: study.tip(label) for label in study.labels}
    assert np.allclose(tips["000"], 0.0, atol=1e-12)
    y = {k: abs(v[1]) for k, v in tips.items()}
    # the actuator nearest the mount dominates, as in the thesis
    assert y["100"] > y["010"] > y["001"] > 1e-3
    assert THESIS_TABLE_3["100"] > THESIS_TABLE_3["010"] > THESIS_TABLE_3["001"]
    # superposition holds to 3 % in our model (the thesis's Table 3 departs by up to 20 %)
    for label in ("110", "101", "011", "111"):
        superposed = sum(tips["".join("1" if j == i else "0" for j in range(3))]
                         for i in range(3) if label[i] == "1")
        assert abs(tips[label][1] - superposed[1]) < 0.03 * abs(superposed[1])


def test_dataset_layout():
    study = IsedeCombinations(load_scene("isede_beam"))
    rec = Recorder()
    study.run(rec)
    assert rec._static["tip_displacement"].shape == (8, 3)
    assert list(rec._static["actuators"]) == study.labels
