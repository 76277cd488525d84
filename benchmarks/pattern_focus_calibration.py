"""The folding patterns against the thesis's Fig. 4-14, calibrated (docs/control.md, "Folding
patterns against Fig. 4-14, calibrated"; thesis §4.2.2: T. Sinn, *Smart Deployable Space
Structures*, PhD thesis, University of Strathclyde, 2016).

    python benchmarks/pattern_focus_calibration.py      # 14 runs of 7-15 s: about 3 min on 2 shared cores

The thesis gives the patterns' shapes (Fig. 4-12) but not how much gas the actuation moves.
``pattern_cross`` and ``pattern_circle`` move the fraction ``schedule.0.amount`` (0.3) of each
top cell's gas, times the pattern's weight, into the cell below; that fraction is the one free
amplitude.  The script

1. measures how the normals' least-RMS plane ``d`` (``normal_best_focus_distance``,
   missions.output.optics) of the cross scales with the fraction ``a``: ``d ∝ a^p``, ``p`` the
   local exponent between runs (``p = −1`` when the curvature is linear in the gas moved);
2. finds the fraction that puts the cross's plane at the thesis's 4.6 m (a secant root find
   in log a – log d, where the relation is a straight line);
3. predicts the circle at that same fraction (distance, RMS and largest radius on the plane)
   against the thesis's 5.2 m and ~0.7 m, and the ratio circle/cross of the distances, which
   does not depend on the calibration while ``p = −1`` (thesis 5.2/4.6 = 1.13);
4. finds the circle's fall-off radius (``schedule.0.cells.radius``, cells; ours defaults to
   hypot(13, 13)/2 = 9.19, zero at the corners) that gives the thesis's ratio, since the
   thesis draws the rings but does not give their weights.

Every run is ``missions.run`` of the shipped scene with ``--set`` overrides; nothing is written.
"""

from __future__ import annotations

import itertools
import math
import sys
import time
import tomllib
from pathlib import Path
from typing import Any

import numpy as np
from scipy.optimize import root_scalar

import missions
from structure.control.optics import Focus, normal_best_focus, smallest_max_radius
from structure.control.shape_control import dish_centre
from structure.geometry.faces import face_centres, face_normals

ROOT = Path(__file__).resolve().parents[1]
CROSS, CIRCLE = "pattern_cross", "pattern_circle"
#: The free amplitude: the fraction of each top cell's gas moved below (times the weight).
AMOUNT = "schedule.0.amount"
#: The circle pattern's fall-off radius [cells] (structure.cells.patterns).
RADIUS = "schedule.0.cells.radius"
#: Thesis §4.2.2, Fig. 4-14: least focal area, distance [m] and radius [m], cross and circle.
THESIS = {CROSS: (4.6, 0.5), CIRCLE: (5.2, 0.7)}
#: The fraction that puts the cross's least-RMS normal plane at 4.6 m: found by :func:`main`
#: (step 2), quoted by the rows 4-14* of benchmarks/thesis_chapter4.py, which re-measure it.
CALIBRATED_AMOUNT = 0.4642
#: The circle's fall-off radius [cells] giving the thesis's distance ratio at that fraction
#: (step 4 of :func:`main`, to 0.1 cell).
THESIS_RATIO_RADIUS = 12.7
#: The factor on a final shape's sag whose least-RMS plane gives the optics' own exponent.
SAG_SCALE = 1.5


def scene_amount(scene: str) -> float:
    """The shipped scene's pumped fraction (its TOML's ``[[schedule]] amount``)."""
    text = (ROOT / "scenarios" / f"{scene}.toml").read_text()
    return float(tomllib.loads(text)["schedule"][0]["amount"])


def amount_overrides(amount: float, radius: float | None = None) -> list[str]:
    """The ``--set`` strings of a pumped fraction (and a circle fall-off radius [cells])."""
    return [f"{AMOUNT}={amount:.6g}"] + ([] if radius is None else [f"{RADIUS}={radius:.6g}"])


def top_faces(ds: Any) -> tuple[np.ndarray, np.ndarray]:
    """The node positions (t, n, 3) [m] of a run and its +z faces' nodes (f, 4)."""
    faces = np.asarray(ds["face_nodes"].values)[np.asarray(ds["face_surface"].values) == "+z"]
    return np.asarray(ds["node_position"].values, dtype=float), faces


def normal_focus(x: np.ndarray, faces: np.ndarray) -> Focus:
    """The face-normal lines' least-RMS plane of the +z faces at nodes ``x`` (n, 3) [m] about
    the dish centre, with its RMS and largest radius: ``normal_best_focus_*`` of
    missions.output.optics (the same functions, without its spot curves)."""
    centres = face_centres(x, faces)
    return normal_best_focus(centres, face_normals(x, faces, towards=(0.0, 0.0, 1.0)),
                             dish_centre(centres))


def sag_scaled(x0: np.ndarray, x: np.ndarray, scale: float) -> np.ndarray:
    """Node positions ``x`` (n, 3) [m] with the sag, z less that of the flat ``x0``, times
    ``scale``: the same shape, curved ``scale`` times as much."""
    out = x.copy()
    out[:, 2] = x0[:, 2] + scale * (x[:, 2] - x0[:, 2])
    return out


def focus(ds: Any) -> dict[str, float]:
    """The final shape's normals (thesis measure): least-RMS plane ``distance`` [m], the RMS and
    largest radius there [m], the smallest largest radius over the planes (``minmax``, the
    plane of least area, at ``minmax_distance``) [m], and ``shape_exponent``, the exponent of
    d ∝ s^p of the same shape's sag scaled by s = 1 … :data:`SAG_SCALE` (the optics' own share
    of the exponent: docs/control.md)."""
    x, faces = top_faces(ds)
    final = normal_focus(x[-1], faces)
    centres = face_centres(x[-1], faces)
    normals = face_normals(x[-1], faces, towards=(0.0, 0.0, 1.0))
    minmax = smallest_max_radius(centres, normals, 0.2 * final.distance, 3.0 * final.distance,
                                 dish_centre(centres), kind="normal")
    scaled = normal_focus(sag_scaled(x[0], x[-1], SAG_SCALE), faces).distance
    return {"distance": final.distance, "rms": final.rms_radius, "largest": final.max_radius,
            "minmax": minmax.max_radius, "minmax_distance": minmax.distance,
            "shape_exponent": exponent(1.0, final.distance, SAG_SCALE, scaled)}


def swing(ds: Any) -> dict[str, float]:
    """Over the second half of a run's samples: the least and largest least-RMS plane [m] and
    largest radius there [m] (the oscillation's share of the final sample's figures)."""
    x, faces = top_faces(ds)
    late = [normal_focus(x[k], faces) for k in range(len(x) // 2, len(x))]
    return {"distance_min": min(f.distance for f in late), "distance_max": max(f.distance for f in late),
            "largest_min": min(f.max_radius for f in late), "largest_max": max(f.max_radius for f in late)}


def exponent(a0: float, d0: float, a1: float, d1: float) -> float:
    """Local exponent p of d ∝ a^p between two runs."""
    return math.log(d1 / d0) / math.log(a1 / a0)


class Calibration:
    """The runs of :func:`main`, each done once (``missions.run``): the datasets and their
    :func:`focus`."""

    def __init__(self) -> None:
        self.done: dict[tuple[str, float, float | None], dict[str, float]] = {}
        self.datasets: dict[tuple[str, float, float | None], Any] = {}

    def __call__(self, scene: str, amount: float, radius: float | None = None) -> dict[str, float]:
        key = (scene, round(amount, 6), radius)
        if key not in self.done:
            start = time.perf_counter()
            self.datasets[key] = missions.run(scene, overrides=amount_overrides(amount, radius))
            self.done[key] = focus(self.datasets[key])
            f = self.done[key]
            print(f"  run {scene} a = {amount:.4f}{'' if radius is None else f', radius {radius:.4g}'}: "
                  f"d = {f['distance']:.4f} m, RMS {f['rms']:.4f} m, largest {f['largest']:.4f} m, "
                  f"least largest {f['minmax']:.4f} m at {f['minmax_distance']:.3f} m "
                  f"({time.perf_counter() - start:.0f} s)", flush=True)
        return self.done[key]


def log_secant(residual: Any, x0: float, x1: float, tolerance: float) -> float:
    """Root of ``residual(log x)`` by the secant method from x0, x1 (``tolerance``: relative, on x)."""
    found = root_scalar(residual, x0=math.log(x0), x1=math.log(x1), method="secant", xtol=tolerance)
    return math.exp(found.root)


def main() -> int:
    """Steps 1–4 of the module docstring, printed."""
    start = time.perf_counter()
    runs = Calibration()
    a_scene = scene_amount(CROSS)
    d_cross, spot_cross = THESIS[CROSS]
    d_circle, spot_circle = THESIS[CIRCLE]
    print("1. scaling of the cross's least-RMS normal plane with the pumped fraction a")
    scan = (a_scene / 2, a_scene, 1.5 * a_scene)
    for a0, a1 in itertools.pairwise(scan):
        p = exponent(a0, runs(CROSS, a0)["distance"], a1, runs(CROSS, a1)["distance"])
        print(f"   exponent p between a = {a0:.3f} and {a1:.3f}: {p:+.3f}; the shape at a = {a0:.3f}, "
              f"its sag scaled by {SAG_SCALE}: {runs(CROSS, a0)['shape_exponent']:+.3f}")
    late = swing(runs.datasets[(CROSS, round(a_scene, 6), None)])
    print(f"   over the last half of the scene's run: d {late['distance_min']:.3f}–"
          f"{late['distance_max']:.3f} m, largest radius {late['largest_min']:.3f}–"
          f"{late['largest_max']:.3f} m")
    print("2. the fraction that puts the cross at the thesis's 4.6 m")
    a_cal = log_secant(lambda u: math.log(runs(CROSS, math.exp(u))["distance"] / d_cross),
                       a_scene, 1.5 * a_scene, 1e-3)
    cross = runs(CROSS, a_cal)
    print(f"   a = {a_cal:.4f} ({a_cal / a_scene:.3f} × the scenes' {a_scene}): cross at "
          f"{cross['distance']:.4f} m; spot RMS {cross['rms']:.3f} m, largest {cross['largest']:.3f} m "
          f"(thesis ~{spot_cross} m), least largest {cross['minmax']:.3f} m")
    print("3. the circle at the same fraction")
    circle = runs(CIRCLE, a_cal)
    scene_ratio = runs(CIRCLE, a_scene)["distance"] / runs(CROSS, a_scene)["distance"]
    print(f"   circle at {circle['distance']:.4f} m (thesis {d_circle} m, "
          f"{circle['distance'] / d_circle - 1:+.1%}); spot RMS {circle['rms']:.3f} m, largest "
          f"{circle['largest']:.3f} m (thesis ~{spot_circle} m), least largest {circle['minmax']:.3f} m")
    print(f"   ratio circle/cross {circle['distance'] / cross['distance']:.3f} at a = {a_cal:.4f}, "
          f"{scene_ratio:.3f} at a = {a_scene} (thesis {d_circle / d_cross:.3f}); spot ratio "
          f"cross/circle largest {cross['largest'] / circle['largest']:.3f} (thesis "
          f"{spot_cross / spot_circle:.3f})")
    print("4. the circle's fall-off radius that gives the thesis's ratio at that fraction")
    default = float(np.hypot(13, 13) / 2)
    radius = log_secant(lambda u: math.log(runs(CIRCLE, a_cal, math.exp(u))["distance"]
                                           / cross["distance"] / (d_circle / d_cross)),
                        default * 1.5, default * 2.0, 3e-3)
    wide = runs(CIRCLE, a_cal, round(radius, 1))
    print(f"   radius {radius:.2f} cells (ours {default:.2f}): circle at {wide['distance']:.4f} m, "
          f"ratio {wide['distance'] / cross['distance']:.3f}; spot RMS {wide['rms']:.3f} m, largest "
          f"{wide['largest']:.3f} m, least largest {wide['minmax']:.3f} m")
    print(f"{len(runs.done)} runs, {time.perf_counter() - start:.0f} s")
    return 0


if __name__ == "__main__":
    sys.path.insert(0, str(ROOT))     # run as a script: the repository's packages
    raise SystemExit(main())
