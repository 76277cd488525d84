"""The scene runs behind ``docs/thesis.md`` (:mod:`benchmarks.thesis_table`): each scene run
once with ``missions.run`` and kept, and the quantities read from the datasets.

Every function here returns the project's value of one thesis result (see
:mod:`benchmarks.thesis_rows` for the thesis side) in the unit the row names, or a
``(value, facts)`` pair whose ``facts`` (numbers measured on the way) fill the row's
reason.  Nothing here is typed in from the thesis.
"""

from __future__ import annotations

import hashlib
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from scipy.special import ellipk

import missions
from missions.output.optics import dataset_optics
from missions.output.report import libration_period, orbit_period
from structure.control.shape_control import dish_centre
from structure.geometry.faces import face_centres, face_geometry, face_normals

#: What a measure returns: the value, or the value and the facts its reason quotes.
Measured = float | tuple[float, dict[str, float]]


class Runs:
    """The datasets of the scenes, each run once (``missions.run``, written to ``out``) and
    kept in memory; with ``reuse`` (a directory of ``<scene>.nc`` datasets of this code),
    a scene run without overrides is read from there instead."""

    def __init__(self, out: Path, reuse: Path | None = None) -> None:
        self.out, self.reuse = out, reuse
        self._cache: dict[tuple[str, tuple[str, ...]], Any] = {}

    def __call__(self, scene: str, overrides: Sequence[str] = ()) -> Any:
        """The dataset (xarray) of ``scene`` run with ``overrides`` (``--set`` strings)."""
        key = (scene, tuple(overrides))
        if key not in self._cache:
            if self.reuse is not None and not overrides and (self.reuse / f"{scene}.nc").exists():
                self._cache[key] = missions.open_run(self.reuse / f"{scene}.nc")
            else:
                tag = hashlib.sha1("\n".join(overrides).encode()).hexdigest()[:8] if overrides else ""
                path = self.out / f"{scene}{'_' + tag if tag else ''}.nc"
                self._cache[key] = missions.run(scene, overrides=list(overrides), output=path,
                                                force=True)
        return self._cache[key]


#: The verdicts of a row.
VERDICTS = ("reproduced", "differs-explained", "not modelled")


@dataclass(frozen=True)
class Row:
    """One thesis result: ``key`` (stable id), ``ref`` (thesis figure/table/equation/section),
    ``quantity``, ``unit`` (of both values), ``thesis`` (the value, ``None`` if the thesis gives
    none), ``printed`` (as the thesis prints it), ``scene`` and ``how`` (the command and what is
    read), ``measure`` (``None``: not modelled), ``reason`` (why it differs, or why it is not
    modelled; a note when reproduced), ``tolerance`` (relative: reproduced within it)."""

    key: str
    ref: str
    quantity: str
    unit: str
    thesis: float | None
    printed: str
    scene: str
    how: str
    measure: Callable[[Runs], Measured] | None
    reason: str = ""
    tolerance: float = 0.05
    expensive: bool = False



def top_layer(ds: Any) -> np.ndarray:
    """Mask (c,) of the cells in the top layer of a dataset's lattice."""
    k = np.asarray(ds["cell_index"].values)[:, 2]
    return np.asarray(k == k.max())


def initial_error_thesis_convention(ds: Any, where: str) -> float:
    """The first control sample's error of the top cells as the thesis prints it (Fig. 3-34,
    4-16): zero-mean over the cells, in % of its range, signed so that the centre is
    positive as in the thesis's tables; ``where`` = ``"centre"`` (the middle cell) or
    ``"corner"`` (cell (0, 0))."""
    e = np.asarray(ds["control_error_percent"].values[0])[top_layer(ds)]
    shown = e.mean() - e                        # ours: 0 at the centre, +100 at a corner
    n = round(np.sqrt(e.size))
    grid = shown.reshape(n, n)
    return float(grid[n // 2, n // 2] if where == "centre" else grid[0, 0])


def final_error_largest(ds: Any) -> float:
    """Largest |error| of the top cells after the last control cycle, % of the initial range."""
    return float(np.abs(np.asarray(ds["control_error_percent"].values[-1])[top_layer(ds)]).max())


def optics_at(ds: Any, distance: float, key: str, index: int = -1) -> float:
    """One spot figure (``normal_spot_max``, ``ray_spot_max``, ...) [m] of a dataset's +z faces
    on the plane ``distance`` [m] above the dish centre (missions.output.optics)."""
    return float(np.asarray(dataset_optics(ds, [distance], index)[key])[0])


def best_normal_focus(ds: Any) -> tuple[float, float]:
    """The normals' least-RMS plane [m] of the final shape, and the largest radius there [m]."""
    d = float(dataset_optics(ds)["normal_best_focus_distance"])
    return d, optics_at(ds, d, "normal_spot_max")


def extent(ds: Any, axis: int, index: int = 0) -> float:
    """Extent [m] of the node positions along ``axis`` at time sample ``index``."""
    return float(np.ptp(np.asarray(ds["node_position"].values[index])[:, axis]))


def lit_area(ds: Any, surface: str = "-z") -> float:
    """Area [m²] of the faces on ``surface`` at the first sample."""
    faces = np.asarray(ds["face_nodes"].values)[np.asarray(ds["face_surface"].values) == surface]
    return float(face_geometry(np.asarray(ds["node_position"].values[0]), faces)[2].sum())


def shadow_times(ds: Any) -> dict[str, float]:
    """From the 10 s samples of ``face_illumination``: the first sample with a face shaded,
    the first and last fully dark (umbra) samples, the first fully lit one after, and the
    interpolated time at which half the lit (-z) faces' light is gone on the way in [s]."""
    t = np.asarray(ds["elapsed_time"].values, float)
    light = np.asarray(ds["face_illumination"].values)
    dark = np.flatnonzero(light.max(axis=1) == 0.0)
    shaded = np.flatnonzero(light.min(axis=1) < 1.0)
    lit_again = np.flatnonzero((t > t[dark[-1]]) & (light.min(axis=1) >= 1.0))
    lit = np.asarray(ds["face_surface"].values) == "-z"
    mean = light[:, lit].mean(axis=1)
    entry = slice(0, dark[0] + 1)
    half = float(np.interp(0.5, mean[entry][::-1], t[entry][::-1]))
    return {"first_shaded": float(t[shaded[0]]), "umbra_from": float(t[dark[0]]),
            "umbra_to": float(t[dark[-1]]), "lit_again": float(t[lit_again[0]]) if lit_again.size
            else float("nan"), "half_shaded": half}


def libration(ds: Any) -> dict[str, float]:
    """The radial beam's pitch libration (missions.output.report): the period fitted from the
    mid-range crossings of the angle about W; the pendulum period (T/√3)(2/π)K(k²) (Hughes 1986,
    §9.3) for the start (sin²θ_max = 1/3: inertially fixed, i.e. turning at −n in RSW) and
    for the measured amplitude θ_max; T/√3 [s]; θ_max [deg]."""
    t = np.asarray(ds["elapsed_time"].values, float)
    angle = np.asarray(ds["attitude_rsw_angles"].values)[:, 2]
    amplitude = float(np.abs(angle).max())
    small = orbit_period(ds["com_position"].values[0], ds["com_velocity"].values[0]) / np.sqrt(3.0)
    fitted = libration_period(t, angle)
    return {"fitted": float("nan") if fitted is None else fitted, "small": small,
            "pendulum": small * 2.0 / np.pi * float(ellipk(1.0 / 3.0)),
            "pendulum_measured": small * 2.0 / np.pi * float(ellipk(np.sin(amplitude) ** 2)),
            "amplitude_deg": float(np.degrees(amplitude))}


def sun_image_rms(centres: np.ndarray, normals: np.ndarray, distance: float,
                  angular_radius: float, samples: int = 400) -> float:
    """RMS radius [m] of the Sun's image on the plane ``distance`` [m] above the dish centre:
    from each face centre, rays from ``samples`` directions spread uniformly over the solar
    disc (half-angle ``angular_radius`` [rad], a Vogel spiral), reflected by the face, are
    crossed with the plane and measured from the crossing of the face's central ray; the RMS
    over all faces and directions.  A face on the axis gives ``distance·tan α/√2``; off the
    axis the rays travel further and cross the plane obliquely, so the image is larger."""
    i = np.arange(samples)
    rho = angular_radius * np.sqrt((i + 0.5) / samples)
    phi = i * np.pi * (3.0 - np.sqrt(5.0))
    incoming = np.stack([np.sin(rho) * np.cos(phi), np.sin(rho) * np.sin(phi), -np.cos(rho)], axis=1)
    z = dish_centre(centres)[2] + distance
    spread = []
    for p, n in zip(centres, normals, strict=True):
        def crossing(d: np.ndarray, p: np.ndarray = p, n: np.ndarray = n) -> np.ndarray:
            r = d - 2.0 * (d @ n)[:, None] * n
            return p + ((z - p[2]) / r[:, 2])[:, None] * r
        offsets = crossing(incoming) - crossing(np.array([[0.0, 0.0, -1.0]]))
        spread.append(np.sum(offsets[:, :2] ** 2, axis=1))
    return float(np.sqrt(np.mean(spread)))


def top_faces(ds: Any, index: int = -1) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Centres (f, 3), unit normals towards +z (f, 3) and mean side lengths (f,) [m] of the
    +z faces at time sample ``index``."""
    faces = np.asarray(ds["face_nodes"].values)[np.asarray(ds["face_surface"].values) == "+z"]
    x = np.asarray(ds["node_position"].values[index])
    corners = x[faces]
    sides = np.linalg.norm(corners - np.roll(corners, 1, axis=1), axis=2).mean(axis=1)
    return face_centres(x, faces), face_normals(x, faces, towards=(0.0, 0.0, 1.0)), sides
