"""The animated structure view of ``missions report`` (issue 23 §2; docs/outputs.md,
"Animated structure view"): the lattice of one run moving over the run (deployment,
control cycles, the flyby) as a self-contained HTML fragment, its frames embedded as PNG
in matplotlib's small JavaScript player (``FuncAnimation.to_jshtml``), so that the report
needs no network.

Each frame holds

- a 3-D view of the structure in a fixed cubic box over the whole run (limits from every
  sample of ``node_position``, equal aspect): the beam elements (``element_nodes``) as
  grey lines, or the nodes as points without them, and a marker at each cell's centre
  (the mean of its ``cell_nodes`` corners) coloured by :data:`COLOURINGS` — the
  shape-control error (m) in a run with shape control, else the cell pressure (Pa) — on
  one colour scale over the run, with its colour bar;
- beneath it a timeline strip: the coloured quantity against time, the shadow intervals
  shaded as the flight panels shade them (:func:`missions.output.flight_panels.shade_shadow`)
  and a cursor at the frame's time.

The frames are the output samples taken evenly over the run
(:func:`missions.output.figures.snapshot_indices`), at most ``frames`` of them. One figure
is built and each frame only moves its artists (segments, marker offsets and colours,
cursor, clock) in a fixed layout, then Agg renders it.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, NamedTuple, cast

import numpy as np

from missions.output.figures import elapsed, snapshot_indices, time_axis
from missions.output.flight_panels import shade_shadow
from missions.output.plot_style import (
    applied,
    constant_to,
    fit_3d_labels,
    plot_or_note,
    stated_accuracy,
)

if TYPE_CHECKING:
    import xarray as xr
    from matplotlib.cm import ScalarMappable
    from matplotlib.figure import Figure
    from mpl_toolkits.mplot3d import Axes3D

#: Largest number of frames of :func:`structure_animation` by default: leo_beam_x (301
#: samples) then takes every 6th sample, a fragment of 1.9 MB (apophis_flyby over 600 s,
#: 2.6 MB).
DEFAULT_FRAMES = 50

#: Figure size (in) and resolution (dpi) of a frame: 512 × 416 px. The lattice and the
#: cells are drawn without antialiasing: its blended edge colours doubled a frame's PNG.
FIGSIZE, DPI = (6.4, 5.2), 80

#: Where the axes of a frame sit, (left, bottom, width, height) in figure fractions: a
#: fixed layout (no layout engine run per frame).
PLACES = {"structure": (0.0, 0.28, 0.8, 0.72), "colour bar": (0.83, 0.42, 0.025, 0.5),
          "timeline": (0.12, 0.1, 0.5, 0.13)}

#: Settings over the report's style (:data:`missions.output.plot_style.RC`) while the
#: frames are drawn: tick labels in plain text, not mathtext (a frame has ~70 tick labels,
#: more than mathtext's parse cache holds: parsing them doubled the cost of a frame), and
#: no constrained layout (the fixed :data:`PLACES`; matplotlib 3.11's ``savefig`` would
#: restore the rc default layout engine after the first frame).
FRAME_RC: dict[Any, Any] = {"axes.formatter.use_mathtext": False,   # keys: RcKeyType
                             "figure.constrained_layout.use": False}

#: Frames per second the player starts at (its + and − buttons change it).
FPS = 8


class Colouring(NamedTuple):
    """How the cells are coloured by a (time, cell) variable: its quantity and unit (the
    colour bar's label), colormap, whether the scale is symmetric about 0, and the
    timeline's summary over the cells with its legend."""

    quantity: str
    unit: str
    cmap: str
    symmetric: bool
    summary: Callable[[np.ndarray], np.ndarray]
    summary_legend: str


#: The variables the cells are coloured by, the first the run holds (module docstring).
COLOURINGS = {
    "control_error": Colouring("shape-control error", "m", "RdBu_r", True,
                               lambda v: np.nanmax(np.abs(v), axis=1), "max |error| over cells"),
    "cell_pressure": Colouring("cell pressure", "Pa", "viridis", False,
                               lambda v: np.nanmean(v, axis=1), "mean over cells"),
}

#: Matplotlib's player draws its buttons with Font Awesome icons from a CDN: each icon is
#: replaced by plain text in the page's own font (:func:`self_contained`).
GLYPHS = {"fa fa-minus": "−", "fa fa-fast-backward": "|◀◀", "fa fa-step-backward": "◀|",
          "fa fa-play fa-flip-horizontal": "◀", "fa fa-pause": "▮▮", "fa fa-play": "▶",
          "fa fa-step-forward": "|▶", "fa fa-fast-forward": "▶▶|", "fa fa-plus": "+"}


@dataclass
class StructureView:
    """The animated figure: ``update(k)`` draws frame ``k``, the time sample
    ``indices[k]``; ``colour`` maps the cell values to colours (``None``: not coloured)."""

    figure: Figure
    update: Callable[[int], None]
    indices: list[int]
    colour: ScalarMappable | None


def _colouring(ds: xr.Dataset) -> tuple[str, np.ndarray] | None:
    """The variable of :data:`COLOURINGS` the cells are coloured by and its values
    (time, cell), or ``None`` (no cells, or no finite value)."""
    if "cell_nodes" not in ds:
        return None
    for name in COLOURINGS:
        if name in ds:
            values = np.asarray(ds[name].values, float)
            if np.isfinite(values).any():
                return name, values
    return None


def _limits(values: np.ndarray, symmetric: bool) -> tuple[float, float]:
    """Colour-scale limits: ±max |v| or (min, max) over the run; a constant series
    (:func:`missions.output.plot_style.constant_to`) gets ±0.1 % about its value."""
    if symmetric:
        top = float(np.nanmax(np.abs(values)))
        return (-top, top) if top > 0 else (-1.0, 1.0)
    low, high = float(np.nanmin(values)), float(np.nanmax(values))
    if constant_to(values) is not None:
        half = 1e-3 * abs(low) or 1.0
        return low - half, high + half
    return low, high


def _box(ax: Any, x_all: np.ndarray) -> None:
    """A cubic box holding every node at every sample, equal aspect, axes in m; no grid
    lines (the panes show the box, and the grid nearly doubled each frame's PNG)."""
    low, high = np.nanmin(x_all, axis=(0, 1)), np.nanmax(x_all, axis=(0, 1))
    centre, half = 0.5 * (low + high), 0.5 * float(np.max(high - low)) or 1.0
    ax.set(xlim=(centre[0] - half, centre[0] + half), ylim=(centre[1] - half, centre[1] + half),
           zlim=(centre[2] - half, centre[2] + half), xlabel="x (m)", ylabel="y (m)",
           zlabel="z (m)")
    fit_3d_labels(ax)
    ax.set_aspect("equal")
    ax.grid(False)


def structure_view(ds: xr.Dataset, indices: list[int]) -> StructureView:
    """The figure of :func:`structure_animation` for the time samples ``indices`` of
    ``ds`` (which holds ``node_position``), laid out by :data:`PLACES`; made and drawn
    inside :func:`missions.output.plot_style.applied` and :data:`FRAME_RC`."""
    from matplotlib.cm import ScalarMappable
    from matplotlib.colors import Normalize
    from matplotlib.figure import Figure
    from mpl_toolkits.mplot3d.art3d import Line3DCollection

    x_all = np.asarray(ds.node_position.values, float)
    scale, unit = time_axis([("", ds)])
    t = elapsed(ds)
    fig = Figure(figsize=FIGSIZE, dpi=DPI)
    ax = cast("Axes3D", fig.add_axes(PLACES["structure"], projection="3d"))
    strip = fig.add_axes(PLACES["timeline"])
    _box(ax, x_all)
    x = x_all[indices[0]]
    elements = np.asarray(ds.element_nodes.values) if "element_nodes" in ds else None
    lattice: Any = (ax.add_collection3d(Line3DCollection(x[elements], colors="0.55",
                                                         linewidths=0.6, antialiased=False))
                    if elements is not None
                    else ax.scatter(x[:, 0], x[:, 1], x[:, 2], s=4, c="0.4", depthshade=False,
                                    antialiased=False))
    shade_shadow(strip, ds, scale)
    colouring = _colouring(ds)
    colour, centres, values = None, np.empty((0, 0, 3)), np.empty((0, 0))
    cells: Any = None        # a Path3DCollection (typed as its 2-D base by Axes3D.scatter)
    if colouring is not None:
        name, values = colouring
        how = COLOURINGS[name]
        centres = x_all[:, np.asarray(ds.cell_nodes.values)].mean(axis=2)
        norm = Normalize(*_limits(values, how.symmetric))
        colour = ScalarMappable(norm, how.cmap)
        c = centres[indices[0]]
        cells = ax.scatter(c[:, 0], c[:, 1], c[:, 2], c=values[indices[0]], cmap=colour.cmap,
                           norm=norm, s=30, depthshade=False, edgecolors="none",
                           antialiased=False)
        bar = fig.colorbar(colour, cax=fig.add_axes(PLACES["colour bar"]),
                           label=f"{how.quantity} ({how.unit})")
        if constant_to(values) is not None:
            bar.set_ticks([float(np.nanmean(values))])
        plot_or_note(strip, [(how.summary_legend, t / scale, how.summary(values),
                              stated_accuracy(ds, how.unit))], how.unit)
        strip.set_ylabel(f"{how.quantity.split()[-1]} ({how.unit})")
    else:
        strip.set_yticks([])
    if strip.get_legend_handles_labels()[0]:
        strip.legend(loc="lower left", bbox_to_anchor=(1.01, 0.0), fontsize="x-small")
    strip.set_xlim(t[0] / scale, max(t[-1], t[0] + 1e-9) / scale)
    strip.set_xlabel(f"time since epoch ({unit})")
    cursor = strip.axvline(t[indices[0]] / scale, color="C3", lw=1.5)
    clock = fig.text(0.02, 0.97, "", va="top")

    def update(k: int) -> None:
        index = indices[k]
        x = x_all[index]
        if elements is not None:
            lattice.set_segments(x[elements])
        else:
            lattice.set_offsets(x[:, :2])
            lattice.set_3d_properties(x[:, 2], "z")
        if cells is not None:
            cells.set_offsets(centres[index, :, :2])
            cells.set_3d_properties(centres[index, :, 2], "z")
            cells.set_array(values[index])
        cursor.set_xdata([t[index] / scale] * 2)
        clock.set_text(f"t = {t[index]:.6g} s")

    update(0)
    return StructureView(fig, update, indices, colour)


def self_contained(html: str, first_frame: str) -> str:
    """Matplotlib's player HTML without anything fetched: the Font Awesome stylesheet link
    dropped and its icons replaced by :data:`GLYPHS` (an icon not listed there by "·"); the
    ``<img>`` given the first frame (``data:`` URI) as its ``src``, so that it shows before
    and without the script."""
    html = re.sub(r"<link[^>]*>", "", html)
    html = re.sub(r'<i class="([^"]*)"></i>', lambda m: GLYPHS.get(m[1], "·"), html)
    return re.sub(r'<img id="([^"]*)">',
                  lambda m: f'<img id="{m[1]}" src="{first_frame}" alt="animated structure">',
                  html)


def frame_uris(html: str) -> list[str]:
    """The frames of a player fragment, as ``data:`` URIs in frame order."""
    found = re.findall(r'frames\[(\d+)\] = "(data:image/png;base64,[^"]*)"', html)
    return [uri.replace("\\\n", "") for _, uri in sorted(found, key=lambda f: int(f[0]))]


def structure_animation(ds: xr.Dataset, *, frames: int = DEFAULT_FRAMES) -> str | None:
    """The animated structure view of a run (module docstring) as a self-contained HTML
    fragment (a ``<div class="animation">`` with its ``<img>``, slider and buttons, the
    player's script and style, every frame a PNG ``data:`` URI; nothing fetched).

    Needs ``node_position`` (time, node, xyz) with at least one sample; uses, when present,
    ``element_nodes`` (lines), ``cell_nodes`` with ``control_error`` or ``cell_pressure``
    (colours), and ``shadow_event_*`` or ``face_illumination`` (shadow shading).
    ``frames`` (≥ 1) caps the number of frames: min(frames, samples), evenly spread.
    Returns ``None`` when there are no node positions to draw (the variable absent, no
    sample, or none finite)."""
    import matplotlib
    from matplotlib.animation import FuncAnimation

    if frames < 1:
        raise ValueError(f"frames must be at least 1, got {frames}")
    if ("node_position" not in ds or not ds.sizes.get("time")
            or not np.isfinite(ds.node_position.values).any()):
        return None
    count = int(ds.sizes["time"])
    with applied(), matplotlib.rc_context(FRAME_RC):
        view = structure_view(ds, snapshot_indices(count, min(frames, count)))
        animation = FuncAnimation(view.figure, view.update, frames=len(view.indices),
                                  interval=1000.0 / FPS, repeat=True, cache_frame_data=False)
        html = animation.to_jshtml(embed_frames=True, default_mode="loop")
    return self_contained(html, frame_uris(html)[0])
