"""Concentrator optics: faceted paraboloid and sphere (docs/control.md; thesis Fig. 3-38, 4-15, 4-20)."""

import numpy as np
import pytest

from structure.faces import face_centres, face_normals
from structure.optics import (normal_best_focus, normal_spread, ray_best_focus, ray_spread, reflect, smallest_max_radius)


def faceted(surface, diameter, n):
    """n×n quadrilateral facets with corners on z = surface(x, y), cyclic corner order."""
    xs = np.linspace(-diameter / 2, diameter / 2, n + 1)
    X, Y = np.meshgrid(xs, xs, indexing="ij")
    nodes = np.stack([X.ravel(), Y.ravel(), surface(X.ravel(), Y.ravel())], axis=1)
    node = np.arange((n + 1) ** 2).reshape(n + 1, n + 1)
    faces = np.stack([node[:-1, :-1], node[1:, :-1], node[1:, 1:], node[:-1, 1:]], axis=-1).reshape(-1, 4)
    return nodes, faces, diameter / n


def test_reflect_and_normals():
    # Reference: mirror law r = d − 2(d·n)n; exact.
    np.testing.assert_allclose(reflect([0.0, 0.0, -1.0], [0.0, 0.0, 1.0]), [0.0, 0.0, 1.0])
    n45 = np.array([0.0, 1.0, 1.0]) / np.sqrt(2.0)
    np.testing.assert_allclose(reflect([0.0, 0.0, -1.0], n45), [0.0, 1.0, 0.0], atol=1e-15)
    nodes = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0.0]])
    np.testing.assert_allclose(face_normals(nodes, [[0, 1, 2, 3]]), [[0, 0, 1.0]])
    np.testing.assert_allclose(face_normals(nodes, [[0, 3, 2, 1]], towards=[0, 0, 1]), [[0, 0, 1.0]])
    np.testing.assert_allclose(face_normals(nodes, [[0, 1, 3, 2]], corner_order="tensor"), [[0, 0, 1.0]])
    np.testing.assert_allclose(face_centres(nodes, [[0, 1, 2, 3]]), [[0.5, 0.5, 0.0]])


@pytest.mark.parametrize("n", [3, 9, 27])
def test_faceted_paraboloid_reflects_to_f(n):
    # Reference: paraboloid z = r²/4f (Eq. 4-1) sends axial rays through (0,0,f).  With
    # corners on the surface, a facet's diagonal normal is the exact normal at its centre
    # (central differences are exact on a quadratic) and its centre sits h²/(8f) above the
    # surface, so every reflected ray crosses the axis at f + h²/(8f): the best focus
    # error shrinks as h² and the spot at d = f shrinks with it.  Tolerance: round-off.
    f, D = 1.5, 3.0
    nodes, faces, h = faceted(lambda x, y: (x * x + y * y) / (4 * f), D, n)
    c, nrm = face_centres(nodes, faces), face_normals(nodes, faces, towards=[0, 0, 1])
    focus = ray_best_focus(c, nrm)
    assert focus.distance - f == pytest.approx(h * h / (8 * f), rel=1e-9)
    assert focus.rms_radius < 1e-12 and focus.max_radius < 1e-12
    # on the nominal focal plane d = f a ray from radius r, height z, through (0, 0, f + δ)
    # lies at r·δ/(f + δ − z): the largest of these is the spot's max radius
    delta = h * h / (8 * f)
    r = np.hypot(c[:, 0], c[:, 1])
    expected = np.max(r * delta / (f + delta - c[:, 2]))
    assert ray_spread(c, nrm, [f]).max_radius[0] == pytest.approx(expected, rel=1e-9)
    # the thesis's normal measure does not focus at f: a normal at radius r meets the
    # axis at 2f + r²/(4f), so its best "focus" lies beyond 2f
    assert normal_best_focus(c, nrm).distance > 2 * f


def test_paraboloid_spot_shrinks_with_facet_size():
    # Reference: the h²/(8f) offset above — the RMS spot at d = f scales as h² (ratio 9 per
    # threefold refinement), within 10 %.
    f, D = 1.5, 3.0
    spots = []
    for n in (9, 27):
        nodes, faces, _ = faceted(lambda x, y: (x * x + y * y) / (4 * f), D, n)
        c, nrm = face_centres(nodes, faces), face_normals(nodes, faces, towards=[0, 0, 1])
        spots.append(ray_spread(c, nrm, [f]).rms_radius[0])
    assert spots[0] / spots[1] == pytest.approx(9.0, rel=0.1)


@pytest.mark.parametrize("n", [5, 15])
def test_sphere_normals_meet_at_R_rays_focus_at_half_R(n):
    # Reference: normals of a sphere pass through its centre (z = R); a ray at height r
    # reflects through the axis at R − R/(2 cos θ), sin θ = r/R (paraxial limit R/2).
    R, D = 5.0, 0.5
    nodes, faces, h = faceted(lambda x, y: R - np.sqrt(R * R - x * x - y * y), D, n)
    c, nrm = face_centres(nodes, faces), face_normals(nodes, faces, towards=[0, 0, 1])
    nf = normal_best_focus(c, nrm)
    assert nf.distance == pytest.approx(R, rel=(h / R) ** 2)        # facet error O((h/R)²)
    assert nf.max_radius < (h / R) ** 2 * D
    rf = ray_best_focus(c, nrm)
    r = np.hypot(c[:, 0], c[:, 1])
    crossing = R - R / (2 * np.sqrt(1 - (r / R) ** 2))
    assert crossing.min() - 1e-3 < rf.distance < R / 2               # between marginal and paraxial
    assert rf.distance == pytest.approx(R / 2, rel=(D / R) ** 2)     # aberration O((D/R)²)


def test_spread_curves_and_max_radius_focus():
    # The RMS/max spread against d has its minimum at the best focus (sphere normals at R);
    # the minimax plane agrees with it for a symmetric dish.  Tolerance 1e-6 relative.
    R, D = 5.0, 1.0
    nodes, faces, _ = faceted(lambda x, y: R - np.sqrt(R * R - x * x - y * y), D, 10)
    c, nrm = face_centres(nodes, faces), face_normals(nodes, faces, towards=[0, 0, 1])
    d = np.linspace(1.0, 9.0, 81)
    s = normal_spread(c, nrm, d)
    assert d[np.argmin(s.rms_radius)] == pytest.approx(R, abs=0.05)
    assert np.all(s.count == len(c))
    assert np.all(s.centroid_rms_radius <= s.rms_radius + 1e-15)
    mm = smallest_max_radius(c, nrm, 1.0, 9.0, kind="normal")
    assert mm.distance == pytest.approx(R, rel=1e-5)
    rays = ray_spread(c, nrm, [-1.0, R / 2])
    assert rays.count[0] == 0 and rays.count[1] == len(c)   # rays only travel forward
