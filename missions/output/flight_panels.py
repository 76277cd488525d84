"""The controlled-flight panels of ``missions report`` (issue 19; docs/control.md
"Controlled flight"): the sunlight spot, Sun incidence, focus power, pointing error,
gas moved and wheel momentum of one or more runs against time, runs overlaid on the
same axes with a legend naming each scene, and the shadow intervals shaded.

The shadow intervals come from the run's shadow events (``shadow_event_time``,
``shadow_event_face``, ``shadow_event_kind``; docs/orbit_coupling.md): sweeping them in
time, each exterior face is sunlit, in penumbra or in umbra, and the structure is

- *in partial shadow* while any face is in the penumbra or umbra (light shading),
- *in umbra* while every exterior face is in the umbra (dark shading).

A run without events but with ``face_illumination`` gets the same from its samples
(partial: some face below 1; umbra: every face at 0), to the output interval.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING

import numpy as np

from missions.output.figures import Runs, _figure, _holding, elapsed, time_axis
from missions.output.plot_style import plot_or_note, stated_accuracy

if TYPE_CHECKING:
    import xarray as xr
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

#: Intervals (start, end) in s since the epoch.
Intervals = list[tuple[float, float]]

#: Face states of the shadow sweep, and the state each event kind leads to.
SUNLIT, PENUMBRA, UMBRA = 0, 1, 2
EVENT_STATE = {"penumbra_entry": PENUMBRA, "umbra_entry": UMBRA, "umbra_exit": PENUMBRA,
               "penumbra_exit": SUNLIT}

#: Shading of the two kinds of interval: (face colour, opacity, legend label).
SHADING = {"partial": ("0.6", 0.18, "partial shadow (a face in penumbra)"),
           "umbra": ("0.2", 0.28, "umbra (every face)")}

#: The flight panels: variable → (axis label with unit, value from the dataset, unit of
#: the "constant to" note). The spot RMS spans decades (metres unfocused, microns held):
#: its axis is logarithmic (:data:`LOG_PANELS`).
PANELS: dict[str, tuple[str, Callable[[xr.Dataset], np.ndarray], str]] = {
    "sun_spot_rms": ("sunlight spot RMS (mm)", lambda ds: 1e3 * ds.sun_spot_rms.values, "mm"),
    "sun_incidence_angle": ("Sun incidence angle (deg)",
                            lambda ds: np.degrees(ds.sun_incidence_angle.values), "deg"),
    "focus_power": ("focus power (W)", lambda ds: ds.focus_power.values, "W"),
    "pointing_error": ("pointing error (deg)", lambda ds: np.degrees(ds.pointing_error.values),
                       "deg"),
    "gas_moved_total": ("gas moved (g)", lambda ds: 1e3 * ds.gas_moved_total.values, "g"),
    "wheel_momentum": ("|wheel momentum| (mN m s)",
                       lambda ds: 1e3 * np.linalg.norm(ds.wheel_momentum.values, axis=1),
                       "mN m s"),
}

LOG_PANELS = frozenset({"sun_spot_rms"})


def _runs_of(mask: np.ndarray, t: np.ndarray) -> Intervals:
    """The (start, end) of each run of consecutive True entries of ``mask`` over ``t``."""
    edges = np.diff(np.concatenate([[0], mask.astype(int), [0]]))
    starts, ends = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1) - 1
    return [(float(t[a]), float(t[b])) for a, b in zip(starts, ends, strict=True)]


def shadow_intervals(ds: xr.Dataset) -> dict[str, Intervals]:
    """``{"partial": [...], "umbra": [...]}``: the intervals (s since the epoch) of partial
    shadow and of full umbra of the run (module docstring); empty lists without shadow."""
    if "shadow_event_time" in ds and ds.sizes.get("shadow_event", 0):
        order = np.argsort(ds.shadow_event_time.values, kind="stable")
        times = np.asarray(ds.shadow_event_time.values, float)[order]
        faces = np.asarray(ds.shadow_event_face.values, int)[order]
        kinds = np.asarray(ds.shadow_event_kind.values).astype(str)[order]
        count = int(ds.sizes.get("face", faces.max() + 1))
        state = np.zeros(count, int)
        shaded, umbra = np.zeros(len(times), bool), np.zeros(len(times), bool)
        for k, (face, kind) in enumerate(zip(faces, kinds, strict=True)):
            state[face] = EVENT_STATE[kind]
            shaded[k], umbra[k] = bool((state > SUNLIT).any()), bool((state == UMBRA).all())
        end = float(elapsed(ds)[-1]) if ds.sizes.get("time") else float(times[-1])
        return {"partial": _event_runs(times, shaded, end),
                "umbra": _event_runs(times, umbra, end)}
    if "face_illumination" in ds and ds.sizes.get("time"):
        nu, t = np.asarray(ds.face_illumination.values), elapsed(ds)
        return {"partial": _runs_of(nu.min(axis=1) < 1.0, t),
                "umbra": _runs_of(nu.max(axis=1) == 0.0, t)}
    return {"partial": [], "umbra": []}


def _event_runs(times: np.ndarray, state_after: np.ndarray, end: float) -> Intervals:
    """Intervals where ``state_after`` (the state after each event, in time order) holds:
    from the event that sets it to the next event that clears it, or to ``end`` (s)."""
    out: Intervals = []
    start = None
    for t, on in zip(times, state_after, strict=True):
        if on and start is None:
            start = float(t)
        elif not on and start is not None:
            out.append((start, float(t)))
            start = None
    if start is not None:
        out.append((start, max(start, end)))
    return out


def shade_shadow(ax: Axes, ds: xr.Dataset, scale: float, labelled: bool = True) -> None:
    """Shade the shadow intervals of ``ds`` on a time axis in units of ``scale`` s."""
    for kind, intervals in shadow_intervals(ds).items():
        colour, alpha, label = SHADING[kind]
        for k, (a, b) in enumerate(intervals):
            ax.axvspan(a / scale, b / scale, color=colour, alpha=alpha, lw=0,
                       label=label if labelled and k == 0 else None)


def scene_label(label: str, ds: xr.Dataset) -> str:
    """The legend entry of a run: its scene name (and the file, when named otherwise)."""
    scene = str(ds.attrs.get("scene_name", ""))
    stem = label.rsplit(".", 1)[0]
    return label if not scene else scene if scene == stem else f"{scene} ({label})"


def flight_panels(runs: Runs) -> Figure | None:
    """One panel per variable of :data:`PANELS` any run holds, against time, runs overlaid
    and named by scene, the first run's shadow intervals shaded on every panel (the
    runs of one comparison fly the same pass); a panel constant to round-off in every
    run says so instead of plotting it. ``None`` when no run holds any."""
    held = [name for name in PANELS if _holding(runs, name)]
    if not held:
        return None
    scale, unit = time_axis(runs)
    fig, axes = _figure(len(held), height=2.2, sharex=True)
    shadow_of = next((ds for _, ds in runs if any(shadow_intervals(ds).values())), None)
    for row, name in enumerate(held):
        ax = axes[row, 0]
        ylabel, value, note_unit = PANELS[name]
        if shadow_of is not None:
            shade_shadow(ax, shadow_of, scale, labelled=row == 0)
        plot_or_note(ax, [(scene_label(label, ds), elapsed(ds) / scale, value(ds),
                           stated_accuracy(ds, note_unit)) for label, ds in _holding(runs, name)],
                     note_unit)
        if name in LOG_PANELS and ax.lines:
            ax.set_yscale("log")
        ax.set_ylabel(ylabel)
    axes[-1, 0].set_xlabel(f"time since epoch ({unit})")
    return fig


def flight_summary(ds: xr.Dataset) -> dict[str, str]:
    """Headline figures of a controlled-flight run over its sunlit samples (no face in
    shadow): medians of the spot RMS and focus power, and the shadow intervals."""
    out: dict[str, str] = {}
    if not {"sun_spot_rms", "focus_power"} <= set(ds.variables):
        return out
    t = elapsed(ds)
    intervals = shadow_intervals(ds)
    lit = np.ones(t.size, bool)
    for a, b in intervals["partial"] + intervals["umbra"]:
        lit &= ~((t >= a) & (t <= b))
    if lit.any():
        out["sunlit median spot RMS (m)"] = f"{np.nanmedian(ds.sun_spot_rms.values[lit]):.4g}"
        out["sunlit median focus power (W)"] = f"{np.nanmedian(ds.focus_power.values[lit]):.4g}"
    if "pointing_error" in ds and lit.any():
        out["sunlit median pointing error (deg)"] = (
            f"{np.degrees(np.nanmedian(ds.pointing_error.values[lit])):.4g}")
    for kind, name in (("partial", "partial shadow"), ("umbra", "umbra, every face")):
        if intervals[kind]:
            out[f"{name} (s)"] = intervals_text(intervals[kind])
    return out


def intervals_text(intervals: Sequence[tuple[float, float]]) -> str:
    """Intervals as ``a…b`` in s, comma-separated."""
    return ", ".join(f"{a:.1f}…{b:.1f}" for a, b in intervals)
