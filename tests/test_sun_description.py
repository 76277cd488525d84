"""What an Apophis dataset says of its Sun (``solver_settings["sun"]``): the two-body orbit's
error is measured at one epoch (docs/thesis.md, the figures Q-sun-…: REBOUND IAS15 with DE421
against the two-body orbit on 2029-04-13); a run from another epoch is told it is not measured
there, with the distance in days (365 between 2029-04-13 and 2030-04-13, the calendar)."""

from missions.simulate.orbit_scene import KEPLER_SUN_ERROR, sun_description
from orbit.sun import FixedSun, KeplerSun


def test_the_measured_error_is_stated_at_its_own_epoch_only():
    at_measured = sun_description(KeplerSun("2029-04-13T00:00:00Z"), "2029-04-13T00:00:00Z")
    assert at_measured.endswith(KEPLER_SUN_ERROR)
    a_year_on = sun_description(KeplerSun("2030-04-13T00:00:00Z"), "2030-04-13T00:00:00Z")
    assert KEPLER_SUN_ERROR not in a_year_on
    assert "365 days from this run's epoch: here it is not measured" in a_year_on


def test_a_fixed_sun_is_said_to_be_the_scene_table():
    assert sun_description(FixedSun([1.0, 0.0, 0.0], 1.5e11), "2029-04-13T00:00:00Z") == \
        "fixed: the scene's [orbit.sun] direction and distance"
