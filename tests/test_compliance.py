"""Run datasets read cleanly by a standard tool: the IOOS compliance-checker
(CF-1.11 and ACDD-1.3) on short runs of an Earth orbit, an asteroid flyby, a
shape-control and a study scene."""

import json

import pytest

import missions
from missions.output.variables import VARIABLES

runner = pytest.importorskip("compliance_checker.runner",
                             reason="compliance-checker is in the test extra")


def high_priority_failures(path, tmp_path):
    """{test name: [(check name, messages)]} of the failed high-priority checks."""
    suite = runner.CheckSuite()
    suite.load_all_available_checkers()
    report = tmp_path / f"{path.stem}.json"
    runner.ComplianceChecker.run_checker(str(path), ["cf:1.11", "acdd:1.3"], verbose=0,
                                         criteria="normal", output_filename=str(report),
                                         output_format="json")
    results = json.loads(report.read_text())
    return {test: [(c["name"], c["msgs"]) for c in r["high_priorities"]
                   if c["value"][0] < c["value"][1]]
            for test, r in results.items()}


@pytest.mark.parametrize("scene, overrides", [
    ("leo_beam_x", ['scene.duration="100 s"']),                       # Earth orbit, attitude
    ("apophis_flyby", ['scene.duration="50 s"']),                     # shadow, SRP
    ("sphere_control", ["control.cycles=2", 'scene.duration="2 s"']),  # control, optics
    ("isede_beam", []),                                               # a study's table
])
def test_compliance_checker_finds_no_high_priority_failure(scene, overrides, tmp_path):
    """No CF-1.11 high-priority failure. ACDD-1.3 rates standard_name "highly
    recommended" on every data variable, but the CF standard-name table has none
    for most of ours (cell gas mass, node position in the structure frame, ...)
    and an invented one would be a CF error: that is the only ACDD finding
    allowed, and only for variables the registry gives no standard_name, with "units" for
    an index variable (element_nodes...), which CF gives no units."""
    path = tmp_path / f"{scene}.nc"
    ds = missions.run(scene, overrides=overrides, output=path)
    failures = high_priority_failures(path, tmp_path)
    assert failures["cf:1.11"] == []
    for name, messages in failures["acdd:1.3"]:
        variable = name.split('"')[1]
        # ACDD-1.3 also rates units "highly recommended"; an id has none (CF-1.11 §3.1)
        unitless = ["units"] if VARIABLES[variable].kind == "index" else []
        assert messages in (["standard_name"], ["standard_name", *unitless]), (name, messages)
        assert VARIABLES[variable].standard_name is None, variable
    assert "face_illumination" in ds or scene != "apophis_flyby"
