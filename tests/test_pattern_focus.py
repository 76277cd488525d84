"""The least-RMS plane of the face-normal lines against the curvature amplitude: what the
calibration of the folding patterns (benchmarks/pattern_focus_calibration.py; docs/control.md,
"Folding patterns against Fig. 4-14, calibrated") rests on.

For a shape z = a·f(x, y) with exact normals (−a ∇f, 1), the normal line through a point X
crosses the plane at height d at X + a² f ∇f − a ∇f d: affine in d, so (derived here, not taken
from the code) the least-RMS plane is

    d* = (Σ X·∇f + a² Σ f |∇f|²) / (a Σ |∇f|²),

d ∝ 1/a only while a² Σ f|∇f|² ≪ Σ X·∇f, and the spot there tends to a constant as a → 0:
the spot measures the shape, not its amplitude.
"""

import math

import numpy as np
import pytest

from missions.api import run
from missions.output.optics import dataset_optics
from structure.control.optics import normal_best_focus

PITCH = 0.3       # m, about the scenes' cell pitch


def shape(n: int = 13):
    """A square grid of points (cell centres) and a non-spherical f with its gradient."""
    u = (np.arange(n) - (n - 1) / 2) * PITCH
    x, y = (v.ravel() for v in np.meshgrid(u, u, indexing="ij"))
    f = (x * x + y * y) / 2 + 0.1 * (x ** 4 + y ** 4) - 0.05 * x * x * y * y
    g = np.stack([x + 0.4 * x ** 3 - 0.1 * x * y * y, y + 0.4 * y ** 3 - 0.1 * x * x * y], axis=1)
    return np.stack([x, y], axis=1), f, g


def lines(a: float):
    """Points (X, a f) and their normals (−a ∇f, 1) of the shape z = a f."""
    xy, f, g = shape()
    points = np.column_stack([xy, a * f])
    normals = np.column_stack([-a * g, np.ones(len(f))])
    return points, normals / np.linalg.norm(normals, axis=1, keepdims=True)


@pytest.mark.parametrize("a", [0.01, 0.1, 0.3])
def test_least_rms_plane_of_a_scaled_shape_is_the_closed_form(a):
    """normal_best_focus against the closed form of the module docstring (relative 1e-12, float
    rounding), and its spot against the offsets X + a² f ∇f − a ∇f d* evaluated directly."""
    xy, f, g = shape()
    expected = (np.sum(xy * g) + a * a * np.sum(f * np.sum(g * g, axis=1))) / (a * np.sum(g * g))
    found = normal_best_focus(*lines(a))
    assert found.distance == pytest.approx(expected, rel=1e-12)
    offsets = xy + a * a * f[:, None] * g - a * g * expected
    assert found.rms_radius == pytest.approx(np.sqrt(np.mean(np.sum(offsets ** 2, axis=1))), rel=1e-10)


def test_spot_tends_to_the_shape_s_own_as_the_amplitude_vanishes():
    """The a → 0 spot is that of X − ∇f (Σ X·∇f / Σ |∇f|²) (the closed form's limit): at a = 1e-3
    the RMS radius is within 1e-5 of it (its correction is O(a²))."""
    xy, _, g = shape()
    limit = xy - g * np.sum(xy * g) / np.sum(g * g)
    rms0 = np.sqrt(np.mean(np.sum(limit ** 2, axis=1)))
    assert normal_best_focus(*lines(1e-3)).rms_radius == pytest.approx(rms0, rel=1e-5)
    assert rms0 > 0.01      # a non-spherical shape: a finite spot however small the amplitude


def test_simulated_cross_pattern_focus_scales_as_one_over_the_pump_fraction(tmp_path):
    """pattern_cross shortened (7 × 7 × 2, 4 s pump, 6 s run; integrator tolerance 0.05 mm on a
    sag of about 9–18 mm) at pump fractions 0.04 and 0.08: the exponent p of d ∝ a^p is −1
    within 0.025, and the RMS spot the same within 2 %.  The bound's parts: the optics' own term
    2a²C₂/(C₀ + a²C₂) < 1e-3 at d ≈ 50 m (closed form above with a = 1/d: C₂/C₀ ≈ L²/2 for the
    dish's half-width L = 0.9 m);
    the structure's first-order response, measured on the full scenes as 0.08–0.12 per unit
    fraction (docs/control.md), ≤ 0.007 here; the integrator's 0.5 % of the sag per run, ≤ 0.014
    in p.  The spot's change is O(a) too: 1.8 % per 0.15 of fraction on the full scenes."""
    base = ["structure.cells=[7,7,2]", "scene.duration=6 s", "schedule.0.duration=4 s",
            "solver.tolerance=0.05 mm"]
    fractions = (0.04, 0.08)
    found = []
    for a in fractions:
        ds = run("pattern_cross", overrides=[*base, f"schedule.0.amount={a}"])
        assert ds.attrs["complete"] == "true"
        optics = dataset_optics(ds)
        found.append((float(optics["normal_best_focus_distance"]), float(optics["normal_best_focus_rms"])))
    (d0, rms0), (d1, rms1) = found
    assert math.log(d1 / d0) / math.log(fractions[1] / fractions[0]) == pytest.approx(-1.0, abs=0.025)
    assert rms1 == pytest.approx(rms0, rel=0.02)
