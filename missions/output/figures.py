"""The figures of ``missions report``: matplotlib figures of one or more run
datasets, runs overlaid, each built only from variables the runs hold.

Every figure function takes ``runs``, a list of ``(label, dataset)`` pairs
(xarray datasets as :func:`missions.output.dataset.restore_labels` gives
them), and returns a :class:`matplotlib.figure.Figure`, or ``None`` when no run
holds what it draws. :data:`SECTIONS` lists them by report section. Figures are
made without pyplot (no global state, no display needed).

The plain time series (energies, surface forces, air density) are xarray's
``DataArray.plot.line(ax=...)`` against the elapsed time (:func:`_on_time`), the axis
labels ours (units in parentheses, time in s, min or h). Kept on matplotlib, each for
one reason: the vector components (:func:`_component_panels`) may draw a note instead
of a line (:func:`missions.output.plot_style.plot_or_note`); the cell radii shade the
min–max band (``fill_between``); the face illumination is an image with a scaled time
extent; the control error maps are per-cell values placed on the (i, j) grid by
``cell_index``; the deformed shapes are 3D line collections and the focal spots derived
ray crossings, neither a dataset variable xarray could plot.
"""

from __future__ import annotations

import io
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from missions.output.plot_style import fit_3d_labels, plot_or_note, stated_accuracy

if TYPE_CHECKING:
    import xarray as xr
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

#: The runs a figure draws: (label, dataset) pairs.
Runs = Sequence[tuple[str, "xr.Dataset"]]

#: Largest |cos| between a beam's long axis and the radius that still counts as radial.
RADIAL_COS = 0.99


def time_axis(runs: Runs) -> tuple[float, str]:
    """(scale, unit) for the time axes: s below 10 min, min below 3 h, else h."""
    longest = max([float(elapsed(ds)[-1]) for _, ds in runs if ds.sizes.get("time")] or [0.0])
    if longest >= 3 * 3600.0:
        return 3600.0, "h"
    return (60.0, "min") if longest >= 600.0 else (1.0, "s")


def elapsed(ds: xr.Dataset) -> np.ndarray:
    """Seconds since the scene epoch, whether or not the time coordinate was CF-decoded."""
    if "elapsed_time" in ds.coords:
        return np.asarray(ds.elapsed_time.values, float)
    return np.asarray(ds.time.values, float)


def _on_time(da: xr.DataArray, t: np.ndarray) -> xr.DataArray:
    """``da`` with the coordinate ``elapsed`` (``t``, the time axis's unit) along ``time``,
    the x of ``da.plot.line(x="elapsed")``."""
    return da.assign_coords(elapsed=("time", t))


def _holding(runs: Runs, *names: str) -> list[tuple[str, xr.Dataset]]:
    return [(label, ds) for label, ds in runs if all(n in ds for n in names)]


def _figure(rows: int = 1, cols: int = 1, height: float = 2.6, width: float = 9.0,
            **kwargs: Any) -> tuple[Figure, np.ndarray]:
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width, height * rows), layout="constrained")
    return fig, fig.subplots(rows, cols, squeeze=False, **kwargs)


def _component_panels(runs: Runs, name: str, labels: Sequence[str], ylabel: str, unit: str,
                      value: Callable[[xr.Dataset], np.ndarray] | None = None) -> Figure | None:
    """One panel per vector component of ``name`` (``value(ds)``, default the variable, in
    ``unit``), runs overlaid; a component constant to round-off or to the run's stated
    accuracy in every run is a note, not a noise plot (:mod:`missions.output.plot_style`)."""
    held = _holding(runs, name)
    if not held:
        return None
    values = [np.asarray(ds[name].values if value is None else value(ds)) for _, ds in held]
    scale, time_unit = time_axis(held)
    fig, axes = _figure(len(labels), sharex=True)
    for k, title in enumerate(labels):
        ax = axes[k, 0]
        plot_or_note(ax, [(label, elapsed(ds) / scale, v[:, k], stated_accuracy(ds, unit))
                          for v, (label, ds) in zip(values, held, strict=True)], unit)
        ax.set_ylabel(f"{title}\n{ylabel} ({unit})")
    axes[-1, 0].set_xlabel(f"time since epoch ({time_unit})")
    return fig


def com_deviation(runs: Runs) -> Figure | None:
    """COM deviation from the reference orbit in R, S, W (m) against time."""
    return _component_panels(runs, "com_deviation", ("radial", "along-track", "cross-track"),
                             "COM deviation", "m")


def rsw_angles(runs: Runs) -> Figure | None:
    """Attitude angles about R, S, W (deg) against time, unwrapped (``np.unwrap``)."""
    return _component_panels(
        runs, "attitude_rsw_angles", ("about R", "about S", "about W"), "angle", "deg",
        lambda ds: np.degrees(np.unwrap(np.asarray(ds.attitude_rsw_angles.values), axis=0)))


def face_illumination(runs: Runs) -> Figure | None:
    """Illuminated fraction of each exterior face, a face × time image per run."""
    held = _holding(runs, "face_illumination")
    if not held:
        return None
    scale, unit = time_axis(held)
    fig, axes = _figure(len(held), height=2.4)
    for (label, ds), ax in zip(held, axes[:, 0], strict=False):
        t = elapsed(ds) / scale
        nu = np.asarray(ds.face_illumination.values).T
        image = ax.imshow(nu, aspect="auto", origin="lower", vmin=0.0, vmax=1.0, cmap="cividis",
                          extent=(t[0], t[-1], -0.5, nu.shape[0] - 0.5), interpolation="nearest")
        ax.set_ylabel("exterior face id")
        ax.set_title(label, fontsize="medium")
        fig.colorbar(image, ax=ax, label="illuminated fraction (1)")
    axes[-1, 0].set_xlabel(f"time since epoch ({unit})")
    return fig


def _stacked(runs: Runs, names: Sequence[str],
             value: Callable[[xr.Dataset, str], xr.DataArray],
             ylabel: Callable[[str], str]) -> Figure | None:
    """One panel per variable of ``names`` the runs hold, runs overlaid: ``value(ds, name)``
    against time (xarray's line plot), labelled ``ylabel(name)``; ``None`` when no run
    holds any."""
    held = [n for n in names if _holding(runs, n)]
    if not held:
        return None
    scale, unit = time_axis(runs)
    fig, axes = _figure(len(held), sharex=True)
    for ax, name in zip(axes[:, 0], held, strict=False):
        for label, ds in _holding(runs, name):
            _on_time(value(ds, name), elapsed(ds) / scale).plot.line(ax=ax, x="elapsed", label=label)
        ax.set(xlabel="", ylabel=ylabel(name), title="")
        ax.grid(alpha=0.3)
        ax.legend(fontsize="small")
    axes[-1, 0].set_xlabel(f"time since epoch ({unit})")
    return fig


def surface_forces(runs: Runs) -> Figure | None:
    """Magnitude of the SRP and drag forces (N) against time."""
    return _stacked(runs, ("srp_force", "drag_force"),
                    lambda ds, name: (ds[name] ** 2).sum("xyz", skipna=False) ** 0.5,
                    lambda name: f"|{'SRP' if name == 'srp_force' else 'drag'} force| (N)")


def _time_panel(runs: Runs, name: str, draw: Callable[[Axes, np.ndarray, xr.Dataset, str], object],
                ylabel: str) -> Figure | None:
    """One panel against time: ``draw(ax, t, ds, label)`` for each run holding ``name``
    (``t`` in the unit of :func:`time_axis`); ``None`` when no run holds it."""
    held = _holding(runs, name)
    if not held:
        return None
    scale, unit = time_axis(held)
    fig, axes = _figure()
    ax = axes[0, 0]
    for label, ds in held:
        draw(ax, elapsed(ds) / scale, ds, label)
    ax.set(xlabel=f"time since epoch ({unit})", ylabel=ylabel, title="")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize="small")
    return fig


def air_density(runs: Runs) -> Figure | None:
    """Atmospheric density at the COM (kg m⁻³) against time, log scale."""
    return _time_panel(runs, "air_density",
                       lambda ax, t, ds, label: _on_time(ds.air_density, t).plot.line(
                           ax=ax, x="elapsed", yscale="log", label=label),
                       "air density (kg m-3)")


def energies(runs: Runs) -> Figure | None:
    """Kinetic, strain and dissipated energy (J) against time."""
    return _stacked(runs, ("kinetic_energy", "strain_energy", "dissipated_energy"),
                    lambda ds, name: ds[name], lambda name: name.replace("_", " ") + " (J)")


def cell_radii(runs: Runs) -> Figure | None:
    """Mean inner cell radius (m) against time, with the band from the smallest to the largest."""
    def draw(ax: Axes, t: np.ndarray, ds: xr.Dataset, label: str) -> None:
        r = np.asarray(ds.cell_radius.values)
        line, = ax.plot(t, np.nanmean(r, axis=1), label=f"{label} (mean)")
        ax.fill_between(t, np.nanmin(r, axis=1), np.nanmax(r, axis=1), alpha=0.25,
                        color=line.get_color())

    return _time_panel(runs, "cell_radius", draw, "cell inner radius (m)")


def snapshot_indices(count: int, snapshots: int = 3) -> list[int]:
    """Time-sample indices of the shape snapshots: first, evenly between, last."""
    return sorted(set(np.linspace(0, count - 1, snapshots).round().astype(int).tolist()))


def deformed_shapes(runs: Runs, snapshots: int = 3) -> Figure | None:
    """The lattice (beam elements as lines) at the first, middle and last samples, 3D."""
    held = _holding(runs, "node_position", "element_nodes")
    if not held:
        return None
    from mpl_toolkits.mplot3d.art3d import Line3DCollection

    fig, axes = _figure(len(held), snapshots, height=3.2, width=10.0,
                        subplot_kw={"projection": "3d"})
    for row, (label, ds) in enumerate(held):
        x_all, elements = np.asarray(ds.node_position.values), np.asarray(ds.element_nodes.values)
        t = elapsed(ds)
        for col, index in enumerate(snapshot_indices(len(t), snapshots)):
            ax = axes[row, col]
            x = x_all[index]
            ax.add_collection3d(Line3DCollection(x[elements], linewidths=0.5))
            centre, half = x.mean(axis=0), 0.5 * np.ptp(x, axis=0).max() or 1.0
            ax.set(xlim=(centre[0] - half, centre[0] + half),
                   ylim=(centre[1] - half, centre[1] + half),
                   zlim=(centre[2] - half, centre[2] + half),
                   xlabel="x (m)", ylabel="y (m)", zlabel="z (m)")
            fit_3d_labels(ax)
            ax.set_title(f"{label}\nt = {t[index]:.6g} s", fontsize="small")
        for col in range(len(snapshot_indices(len(t), snapshots)), snapshots):
            axes[row, col].set_axis_off()
    return fig


def _cell_grid(ds: xr.Dataset, values: np.ndarray) -> np.ndarray:
    """Per-cell values on the (i, j) grid of the top layer (largest k) of the lattice."""
    ijk = np.asarray(ds.cell_index.values)
    grid = np.full((ijk[:, 0].max() + 1, ijk[:, 1].max() + 1), np.nan)
    top = ijk[:, 2] == ijk[:, 2].max()
    grid[ijk[top, 0], ijk[top, 1]] = np.asarray(values)[top]
    return grid


def control_error_maps(runs: Runs) -> Figure | None:
    """Shape-control error (m) of the top cells, first and last sample, on the (i, j) grid
    (each map with its own symmetric colour scale: the last error is typically far smaller)."""
    held = _holding(runs, "control_error", "cell_index")
    if not held:
        return None
    fig, axes = _figure(len(held), 2, height=3.4, width=8.0)
    for row, (label, ds) in enumerate(held):
        e = np.asarray(ds.control_error.values)
        t = elapsed(ds)
        for col, index in enumerate((0, -1)):
            ax = axes[row, col]
            limit = np.nanmax(np.abs(e[index])) or 1.0     # each map on its own scale
            image = ax.imshow(_cell_grid(ds, e[index]).T, origin="lower", cmap="RdBu_r",
                              vmin=-limit, vmax=limit)
            ax.set(xlabel="cell i", ylabel="cell j",
                   title=f"{label}, t = {t[index]:.6g} s")
            fig.colorbar(image, ax=ax, label="control error (m)")
    return fig


def reflected_ray_crossings(ds: xr.Dataset, index: int = -1) -> tuple[np.ndarray, float]:
    """Where light arriving along −z, reflected by the +z faces, crosses the plane of
    best focus: (m, 2) points (m) in the plane, relative to the dish axis, and that
    plane's distance (m). The crossing of the ray from face centre c along the
    reflected direction r = d − 2(d·n)n with the plane z = z₀ + f is
    c + r (z₀ + f − c_z)/r_z (rays parallel to the plane are left out)."""
    from missions.output.optics import dataset_optics
    from structure.control.optics import incident_reflections
    from structure.control.shape_control import dish_centre
    from structure.geometry.faces import face_centres, face_normals

    focus = float(dataset_optics(ds, index=index)["ray_best_focus_distance"])
    faces = np.asarray(ds.face_nodes.values)[np.asarray(ds.face_surface.values) == "+z"]
    x = np.asarray(ds.node_position.values[index])
    centres = face_centres(x, faces)
    rays = incident_reflections(face_normals(x, faces, towards=(0.0, 0.0, 1.0)))
    origin = dish_centre(centres)
    usable = np.abs(rays[:, 2]) > 1e-12
    c, r = centres[usable], rays[usable]
    points = c + r * ((origin[2] + focus - c[:, 2]) / r[:, 2])[:, None]
    return points[:, :2] - origin[:2], focus


def focal_spots(runs: Runs) -> Figure | None:
    """Reflected-ray crossings of the best-focus plane at the last sample, per run."""
    held = [(label, ds) for label, ds in _holding(runs, "node_position", "face_nodes",
                                                   "face_surface", "ray_best_focus_distance")]
    if not held:
        return None
    fig, axes = _figure(height=4.0, width=5.0)
    ax = axes[0, 0]
    for label, ds in held:
        points, focus = reflected_ray_crossings(ds)
        if np.isfinite(focus):
            ax.scatter(points[:, 0], points[:, 1], s=12, label=f"{label} (f = {focus:.3g} m)")
    ax.set(xlabel="x in the focal plane (m)", ylabel="y in the focal plane (m)",
           aspect="equal", title="reflected rays at best focus, last sample")
    ax.grid(alpha=0.3)
    ax.legend(fontsize="small")
    return fig


def _flight_panels(runs: Runs) -> Figure | None:
    """:func:`missions.output.flight_panels.flight_panels` (imported here: it builds on
    this module)."""
    from missions.output.flight_panels import flight_panels

    return flight_panels(runs)


#: Report sections → (figure caption, figure function), in report order.
SECTIONS: dict[str, list[tuple[str, Callable[[Runs], Figure | None]]]] = {
    "Orbit": [("Centre-of-mass deviation from the reference orbit, RSW axes", com_deviation)],
    "Attitude": [("Attitude angles of the body axes about R, S, W, unwrapped", rsw_angles)],
    "Environment": [("Face illumination (0 umbra, 1 full Sun)", face_illumination),
                    ("Solar radiation pressure and drag", surface_forces),
                    ("Air density at the centre of mass", air_density)],
    "Structure": [("Energies", energies), ("Cell radii", cell_radii),
                  ("Deformed shape", deformed_shapes)],
    "Control": [("Shape-control error, first and last sample", control_error_maps),
                ("Focal spot", focal_spots)],
    "Flight": [("Controlled flight: sunlight spot, incidence, focus power, pointing error, gas "
                "moved and wheel momentum; shadow shaded", _flight_panels)],
}


def png(fig: Figure, dpi: float = 90) -> bytes:
    """The figure as PNG bytes."""
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=dpi)
    return buffer.getvalue()
