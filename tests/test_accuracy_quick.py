"""``--quick`` shortens every ``missions accuracy`` study (issue 23 §4: it was ignored for
orbit and control scenes): the structure study to at most QUICK_DURATION, the orbit study
to QUICK_COUPLING_STEPS coupling steps, the control study to QUICK_CYCLES cycles, each rung
then under the QUICK_BUDGET wall-time budget unless one is given.  Exact behaviour of the
shared rule (missions.studies.accuracy.quick_limits) and the simulated time of each row."""

import pytest

from missions.studies.accuracy import QUICK_BUDGET, Rung, quick_limits
from missions.studies.control_accuracy import QUICK_CYCLES, ControlRung, run_control_study
from missions.studies.orbit_accuracy import QUICK_COUPLING_STEPS, run_orbit_study


@pytest.mark.parametrize("quick, duration, budget, expected", [
    (False, None, None, (None, None)),             # without --quick nothing changes
    (False, 50.0, 7.0, (50.0, 7.0)),
    (True, None, None, (10.0, QUICK_BUDGET)),      # the scene's 600 s cut to 10 s
    (True, 4.0, None, (4.0, QUICK_BUDGET)),        # a shorter --duration is kept
    (True, 50.0, 60.0, (10.0, 60.0)),              # an explicit --budget is kept
])
def test_quick_limits(quick, duration, budget, expected):
    assert quick_limits(quick, duration, budget, full=600.0, short=10.0) == expected


def test_quick_orbit_study_covers_its_coupling_steps():
    # leo_beam_x: 6000 s at a 20 s coupling step -> 5 steps = 100 s; the reference at h/10
    rows = run_orbit_study("leo_beam_x", quick=True,
                           ladder=[Rung("coupling 20 s", ('solver.coupling_step="20 s"',))])
    assert [row["simulated_s"] for row in rows] == [QUICK_COUPLING_STEPS * 20.0] * 2
    assert rows[1]["note"] == "" and rows[1]["com_position_error"] >= 0.0


def test_quick_control_study_covers_its_cycles():
    # sphere_control: 100 cycles of 1 s -> 3 cycles = 3 s (a 3 x 3 x 2 dish to stay fast)
    dynamic = ("control.settle=dynamic", "solver.tolerance=1e-07")
    rows = run_control_study("sphere_control", ("structure.cells=[3, 3, 2]",), quick=True,
                             ladder=[ControlRung(Rung("static", ("control.settle=static",)))],
                             reference=ControlRung(Rung("dynamic", dynamic)))
    assert [row["simulated_s"] for row in rows] == [QUICK_CYCLES * 1.0] * 2
