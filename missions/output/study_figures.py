"""The figures of the studies (docs/accuracy.md): the work–precision plot of
``missions accuracy`` and the effect budget of ``missions effects``, drawn from the study's
rows (by the studies, for the PNG beside their dataset) or from its dataset (by
``missions report``, which draws a study's own figure instead of treating it as a run).

Work–precision: wall time against the error from the reference, log–log, each rung
labelled, the reference named in the title, the scene's tolerance as a vertical line, and
the rung that is the thesis's method annotated with what it is (:func:`thesis_note`).

Effect budget: each measured effect's largest change of the result (the COM position,
the final shape, and the attitude change × the extent L, m) against the ratio of the wall
times with and without it (positive by construction; the difference of two single timings
can be negative, it measures the machine's noise), the tolerance as a horizontal line;
effects the scene does not include are not drawn.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from typing import TYPE_CHECKING, NamedTuple

import numpy as np

if TYPE_CHECKING:
    import xarray as xr
    from matplotlib.figure import Figure


class Rung(NamedTuple):
    """One point of a work–precision plot: its label, error (in the plot's unit), wall
    time (s) and family (a curve joins the rungs of one family)."""

    label: str
    error: float
    wall: float
    family: str = ""


#: Rung labels of the thesis's method (docs/accuracy.md): the structure ladder's RK45 at
#: MATLAB ode45's default rtol, and the orbit ladder's point-mass beam rung.
THESIS_RUNGS = {"RK45 rtol=1e-03": "thesis method: RK45 (MATLAB ode45) at its default rtol 1e-3",
                "thesis": "thesis method: point-mass beam, absolute coordinates, RK45 rtol 1e-3"}

#: Error variables of the accuracy datasets, in order of preference, and their axis labels.
ERROR_VARIABLES = {"node_position_error_max": "max node position error (m)",
                   "com_position_error": "max COM position error (m)",
                   "final_shape_error": "final shape error (m)"}


def thesis_note(label: str) -> str | None:
    """What a rung of the thesis's method is (:data:`THESIS_RUNGS`), else ``None``."""
    for start, note in THESIS_RUNGS.items():
        if label.startswith(start):
            return note
    return None


def work_precision_figure(rungs: Sequence[Rung], *, xlabel: str, title: str, reference: str,
                          tolerance: float | None = None,
                          legend_title: str | None = None) -> Figure:
    """The work–precision plot (module docstring) of ``rungs``; rungs without a positive
    finite error are left out (the reference, budget-stopped rungs)."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(8.0, 5.5), layout="constrained")
    ax = fig.subplots()
    done = [r for r in rungs if np.isfinite(r.error) and r.error > 0.0]
    for family in dict.fromkeys(r.family for r in done):
        pts = sorted((r for r in done if r.family == family), key=lambda r: r.error)
        ax.plot([r.error for r in pts], [r.wall for r in pts], "o-", label=family or None)
    for r in done:
        note = thesis_note(r.label)
        ax.annotate(r.label, (r.error, r.wall), fontsize=6.5, xytext=(4, 3),
                    textcoords="offset points")
        if note:
            ax.annotate(note, (r.error, r.wall), xytext=(0.03, 0.93), textcoords="axes fraction",
                        fontsize=8, color="C3", arrowprops={"arrowstyle": "->", "color": "C3"})
    if tolerance:
        ax.axvline(tolerance, color="grey", linestyle="--", label=f"scene tolerance {tolerance:g} m")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.margins(0.15)
    ax.set(xlabel=xlabel, ylabel="wall time (s)", title=f"{title}\nerrors against {reference}")
    ax.grid(True, which="both", alpha=0.3)
    if ax.get_legend_handles_labels()[0]:
        ax.legend(title=legend_title, fontsize="small")
    return fig


class Effect(NamedTuple):
    """One measured effect of a budget: its name, largest change (m), wall times with and
    without it (s), and whether it is below the tolerance."""

    name: str
    change: float
    wall_with: float
    wall_without: float
    below_tolerance: bool


def effect_budget_figure(effects: Sequence[Effect], *, tolerance: float, title: str) -> Figure:
    """The effect budget (module docstring); changes below 1e-16 m are drawn at 1e-16 m."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(8.0, 5.0), layout="constrained")
    ax = fig.subplots()
    for e in effects:
        ratio, size = e.wall_with / e.wall_without, max(e.change, 1e-16)
        ax.scatter(ratio, size, color="C3" if e.below_tolerance else "C0")
        ax.annotate(e.name, (ratio, size), fontsize=7, xytext=(3, 3), textcoords="offset points")
    ax.axhline(tolerance, color="grey", linestyle="--", label=f"tolerance {tolerance:g} m")
    ax.axvline(1.0, color="0.7", linewidth=0.8)
    ax.set_yscale("log")
    ax.margins(x=0.3)
    ax.set(xlabel="wall time with the effect ÷ without (1)",
           ylabel="largest change of the result (m)", title=title)
    ax.legend()
    return fig


def study_kind(ds: xr.Dataset) -> str | None:
    """``"accuracy"`` or ``"effects"`` for a study's dataset (dimension ``setting`` or
    ``effect``, no time), else ``None`` (a run)."""
    if ds.sizes.get("time"):
        return None
    return "accuracy" if "setting" in ds.dims else "effects" if "effect" in ds.dims else None


def _settings(ds: xr.Dataset) -> dict[str, float]:
    settings: dict[str, float] = json.loads(ds.attrs.get("solver_settings", "{}") or "{}")
    return settings


def study_figure(ds: xr.Dataset) -> Figure | None:
    """The study's own figure from its dataset (:func:`study_kind`), ``None`` for a run or
    an accuracy dataset without a known error variable."""
    kind = study_kind(ds)
    scene = ds.attrs.get("scene_name", "")
    settings = _settings(ds)
    if kind == "accuracy":
        name = next((n for n in ERROR_VARIABLES if n in ds), None)
        if name is None:
            return None
        labels = [str(s) for s in ds.setting.values]
        rungs = [Rung(label, float(e), float(w)) for label, e, w in
                 zip(labels, ds[name].values, ds.accuracy_wall_time.values, strict=True)]
        return work_precision_figure(rungs[1:], xlabel=ERROR_VARIABLES[name], title=scene,
                                     reference=labels[0], tolerance=settings.get("tolerance"))
    if kind == "effects":
        extent = float(settings.get("extent_m", 0.0))
        changes = np.nanmax(np.stack([ds.effect_com_position_change.values,
                                      ds.effect_final_shape_change.values,
                                      ds.effect_attitude_change.values * extent]), axis=0)
        # an effect the scene lacks (or requires) has no overrides either way: not measured
        measured = [Effect(str(n), float(c), float(w), float(wo), bool(b))
                    for n, c, w, wo, b, on, off in
                    zip(ds.effect.values, changes, ds.effect_wall_time_with.values,
                        ds.effect_wall_time_without.values, ds.effect_below_tolerance.values,
                        ds.effect_with.values, ds.effect_without.values, strict=True)
                    if np.isfinite(w) and np.isfinite(wo) and str(on) != str(off)]
        return effect_budget_figure(measured, tolerance=float(settings.get("tolerance_m", 0.0)),
                                    title=f"effect budget: {scene}")
    return None

