"""The studies among ``missions report``'s inputs (docs/accuracy.md): a ``missions
accuracy`` CSV table, or an accuracy or effect-budget dataset (:func:`is_study`). The
report shows a study's table and its own figure (:mod:`missions.output.study_figures`),
never treats it as a run.
"""

from __future__ import annotations

import csv
import os
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from missions.output.study_figures import ERROR_VARIABLES, study_figure, study_kind

if TYPE_CHECKING:
    import xarray as xr

#: A path the report reads (a dataset, or a ``missions accuracy`` CSV table).
PathLike = str | os.PathLike[str]
#: Table rows: (row name, [one cell per column]).
Rows = list[tuple[str, list[str]]]

#: Columns of a ``missions accuracy`` table shown in the report, with their headings.
ACCURACY_COLUMNS = (("label", "setting"), ("wall_time_s", "wall time (s)"),
                    ("position_max_m", "max position error (m)"),
                    ("final_shape_m", "final shape error (m)"), ("note", "note"))


def accuracy_rows(path: PathLike) -> Rows:
    """The rows of a ``missions accuracy`` CSV table (the reference first), as
    (setting, [wall time, errors, note]); numbers to 3 significant digits."""
    def cell(text: str) -> str:
        try:
            return f"{float(text):.3g}"
        except ValueError:
            return text

    with open(path, newline="") as handle:
        rows = list(csv.DictReader(handle))
    return [(row["label"], [cell(row[key]) for key, _ in ACCURACY_COLUMNS[1:]]) for row in rows]


def _csv(path: PathLike) -> bool:
    return Path(path).suffix.lower() == ".csv"


def is_study(path: PathLike) -> bool:
    """Whether ``path`` is an accuracy CSV or a study dataset (not a run)."""
    from missions.output.report import open_dataset

    if _csv(path):
        return True
    with open_dataset(path) as ds:
        return study_kind(ds) is not None


def study_rows(ds: xr.Dataset) -> tuple[list[str], Rows]:
    """The study's table from its dataset: (header, rows) — per rung its wall time and
    error; per measured effect its largest change and wall times (absent effects left out)."""
    if study_kind(ds) == "accuracy":
        name = next((n for n in ERROR_VARIABLES if n in ds), None)
        header = ["setting", "wall time (s)", ERROR_VARIABLES[name] if name else "error"]
        errors = ds[name].values if name else np.full(ds.sizes["setting"], np.nan)
        return header, [(str(s), [f"{w:.3g}", f"{e:.3g}"]) for s, w, e in
                        zip(ds.setting.values, ds.accuracy_wall_time.values, errors, strict=True)]
    header = ["effect", "ΔCOM (m)", "Δshape (m)", "Δattitude (rad)",
              "wall with (s, median (min–max))", "wall without (s)"]
    rows = [(str(n), [f"{c:.3g}", f"{s:.3g}", f"{a:.3g}", w, wo])
            for n, c, s, a, w, wo, on, off in zip(
                ds.effect.values, ds.effect_com_position_change.values,
                ds.effect_final_shape_change.values, ds.effect_attitude_change.values,
                _walls(ds, "with"), _walls(ds, "without"),
                ds.effect_with.values, ds.effect_without.values, strict=True)
            if str(on) != str(off)]
    return header, rows


def _walls(ds: xr.Dataset, side: str) -> list[str]:
    """An effect budget's median wall times (s) with or without the effects, each with
    the min–max of its repeats where the dataset has them (missions/studies/effects.py)."""
    medians, name = ds[f"effect_wall_time_{side}"].values, f"effect_wall_time_{side}_repeats"
    runs = ds[name].values if name in ds else np.full((len(medians), 1), np.nan)
    return [f"{m:.3g}" if np.isnan(r).all() else f"{m:.3g} ({np.nanmin(r):.3g}–{np.nanmax(r):.3g})"
            for m, r in zip(medians, runs, strict=True)]


def study_table(path: PathLike) -> tuple[list[str], Rows]:
    """The header and rows of an accuracy CSV or a study dataset."""
    from missions.output.report import open_dataset

    if _csv(path):
        return [h for _, h in ACCURACY_COLUMNS], accuracy_rows(path)
    with open_dataset(path) as ds:
        return study_rows(ds)


def study_png(path: PathLike) -> bytes | None:
    """The study's figure as PNG: the one ``missions accuracy`` wrote beside a CSV, or the
    one drawn from a study dataset."""
    from missions.output import figures, plot_style
    from missions.output.report import open_dataset

    if _csv(path):
        plot = Path(path).with_suffix(".png")
        return plot.read_bytes() if plot.is_file() else None
    with open_dataset(path) as ds, plot_style.applied():
        fig = study_figure(ds)
        return None if fig is None else figures.png(fig)
