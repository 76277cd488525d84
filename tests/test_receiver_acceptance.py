"""The receiver's acceptance in flight (missions.simulate.flight_optics; docs/control.md,
"Heliotropic shape control"; issue 19 item 4).

A fixed shape lit by a Sun at incidence θ sends its light to a spot displaced by f tan θ on
the receiver plane (the law of reflection at the vertex, whose normal is the axis), so a
receiver disc of radius r catches it while θ < atan(r / f).
"""

import numpy as np
import pytest

from missions.simulate.flight_optics import AcceptanceWatch, acceptance_half_angle
from structure.control.sunlight import sunlight_optics


def small_paraboloid(f: float, diameter: float, n: int = 9):
    """Face centres on z = (x² + y²)/(4f), their exact unit normals and equal areas."""
    xs = (np.arange(n) + 0.5) * diameter / n - diameter / 2
    x, y = (w.ravel() for w in np.meshgrid(xs, xs, indexing="ij"))
    centres = np.stack([x, y, (x * x + y * y) / (4 * f)], axis=1)
    normals = np.stack([-x / (2 * f), -y / (2 * f), np.ones_like(x)], axis=1)
    normals /= np.linalg.norm(normals, axis=1)[:, None]
    return centres, normals, np.full(x.size, (diameter / n) ** 2)


@pytest.mark.parametrize("fraction, caught", [(0.9, 1.0), (1.1, 0.0)])
def test_a_fixed_shape_focuses_only_inside_the_acceptance(fraction, caught):
    # f = 2 m, r = 5 cm: θ_a = atan(0.025) = 1.432°. A 4 cm dish blurs the spot by about
    # D θ²/… ≪ the 10 % margin in θ (0.1 θ_a f = 5 mm), so all or none of the light lands.
    f, r = 2.0, 0.05
    half = acceptance_half_angle(r, f)
    assert half == pytest.approx(np.arctan(0.025), rel=1e-15)
    centres, normals, areas = small_paraboloid(f, 0.04)
    theta = fraction * half
    sun = np.array([np.sin(theta), 0.0, np.cos(theta)])
    optics = sunlight_optics(centres, normals, areas, illuminated_fraction=np.ones(areas.size),
                             sun_direction=sun, solar_flux=1361.0, specular_reflectivity=1.0,
                             focus=[0.0, 0.0, f], axis=[0.0, 0.0, 1.0], receiver_radius=r)
    # all the light: S cos θ on each face's area (faces nearly normal to the axis)
    full = 1361.0 * float(np.sum(areas * (normals @ sun)))
    assert optics.focus_power == pytest.approx(caught * full, abs=1e-9 * full)
    assert optics.sun_incidence_angle == pytest.approx(theta, rel=1e-12)


def test_crossings_of_a_linear_ramp_are_placed_exactly():
    # The incidence ramps up at 1e-3 rad/s and back down: linear interpolation between the
    # samples is exact for a linear ramp, so the crossings are at θ_a / k on the way out and
    # symmetric on the way back.
    watch = AcceptanceWatch(0.04)
    k = 1e-3
    times = np.arange(0.0, 101.0, 7.0)
    for t in times:
        watch.update(float(t), k * min(t, 100.0 - t) + 0.0)
    assert watch.exits == 1
    (t_out, left_out), (t_back, left_back) = watch.crossings
    assert left_out and not left_back
    assert t_out == pytest.approx(40.0, abs=1e-9)
    assert t_back == pytest.approx(60.0, abs=1e-9)
    (line,) = watch.notes()
    assert "at t = 40 s" in line and "returned at t = 60 s" in line


def test_a_run_that_starts_outside_counts_an_exit_and_says_it_never_returned():
    watch = AcceptanceWatch(0.04)
    for t, a in [(0.0, 0.5), (10.0, 0.6)]:
        watch.update(t, a)
    assert watch.crossings == [(0.0, True)]
    assert watch.notes()[0].endswith("did not return; focus_power falls off outside it")
