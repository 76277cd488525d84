"""What the accuracy studies share (docs/accuracy.md): a rung's peak memory, the
dataset along the dimension ``setting``, the work–precision plot, the markdown table
and the one line of the cheapest setting within a requested error.

A study's rows are dicts, the reference first, each with ``label``, ``wall_time_s``,
``simulated_s``, ``projected_wall_time_s``, ``peak_memory_bytes``, ``note`` and the
study's metrics (NaN where a rung has none).  The structure, orbit and control studies
(:mod:`missions.studies.accuracy`, :mod:`missions.studies.orbit_accuracy`,
:mod:`missions.studies.control_accuracy`) fill them and call these.
"""

from __future__ import annotations

import math
import os
import sys
import threading
import time as _time
from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from types import SimpleNamespace
from typing import Any, TypeVar

import numpy as np

from missions.output import tables
from missions.scenario.loading import Scene, load_scene

T = TypeVar("T")

#: Sampling interval of the resident-set size while a rung runs (s).
MEMORY_SAMPLE_INTERVAL = 0.05


class OverBudget(Exception):
    """A rung's run used up its wall-time budget."""


def budget_check(budget: float | None) -> Callable[[float | None], None]:
    """A progress callback ``check(t)`` that raises :class:`OverBudget` once ``budget`` s
    of wall time have passed since this call (``None``: never)."""
    deadline = _time.perf_counter() + budget if budget else math.inf

    def check(_t: float | None = None) -> None:
        if _time.perf_counter() > deadline:
            raise OverBudget

    return check


class SamplesOnly:
    """Base of the studies' recorders: they keep the samples their metrics need, and the
    static variables a simulation hands them play no part."""

    def add_static(self, name: str, array: object, /) -> None:
        """Ignored (see the class)."""


def _resident_bytes() -> float:
    """This process's resident-set size (bytes) from ``/proc/self/statm`` (Linux);
    NaN where that file does not exist."""
    try:
        with open("/proc/self/statm") as handle:
            return float(handle.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")
    except (OSError, ValueError, IndexError):
        return math.nan


@contextmanager
def peak_memory() -> Iterator[SimpleNamespace]:
    """Measure the peak resident memory a block adds (bytes), sampled every
    :data:`MEMORY_SAMPLE_INTERVAL` s by a thread: yields a namespace whose ``peak`` is
    ``max RSS − RSS at entry`` once the block ends (NaN off Linux).  Memory freed and
    reused inside the process is not counted again, so the figure is a lower bound of
    what the block would need alone."""
    start = _resident_bytes()
    result = SimpleNamespace(peak=math.nan)
    highest = [start]
    done = threading.Event()

    def sample() -> None:
        while not done.wait(MEMORY_SAMPLE_INTERVAL):
            highest[0] = max(highest[0], _resident_bytes())

    thread = threading.Thread(target=sample, daemon=True)
    thread.start()
    try:
        yield result
    finally:
        done.set()
        thread.join()
        result.peak = max(highest[0], _resident_bytes()) - start


def measured_row(label: str, run: Callable[[], T], note: str = "") -> tuple[T, dict[str, Any]]:
    """``run()`` timed and its peak memory measured: returns ``(value, row)`` with the
    row's ``label``, ``wall_time_s``, ``peak_memory_bytes`` and ``note`` filled."""
    start = _time.perf_counter()
    with peak_memory() as memory:
        value = run()
    return value, {"label": label, "wall_time_s": _time.perf_counter() - start,
                   "peak_memory_bytes": memory.peak, "note": note}


def setting_variables(rows: Sequence[Mapping[str, Any]], metrics: Iterable[str] | Mapping[str, str],
                      text_columns: Mapping[str, str] | Iterable[tuple[str, str]] = ()
                      ) -> dict[str, np.ndarray]:
    """The rows as dataset variables along ``setting``: the label, note, wall time,
    simulated and projected wall time, peak memory, the metrics (variable names that are
    also the rows' keys, or a mapping ``{row key: variable name}``) and the text columns
    ``{row key: variable name}``."""
    def column(key: str, dtype: type = float) -> np.ndarray:
        return np.array([r.get(key, math.nan) for r in rows], dtype)

    metrics = metrics if isinstance(metrics, Mapping) else {m: m for m in metrics}

    return {"setting": column("label", str), "accuracy_note": column("note", str),
            "accuracy_wall_time": column("wall_time_s"),
            "accuracy_simulated_time": column("simulated_s"),
            "accuracy_projected_wall_time": column("projected_wall_time_s"),
            "accuracy_peak_memory": column("peak_memory_bytes"),
            **{name: column(key, str) for key, name in dict(text_columns).items()},
            **{name: column(key) for key, name in metrics.items()}}


def write_setting_dataset(rows: Sequence[Mapping[str, Any]],
                          metrics: Iterable[str] | Mapping[str, str], scene: Scene,
                          path: str | os.PathLike[str],
                          text_columns: Mapping[str, str] | Iterable[tuple[str, str]] = ()) -> str:
    """Write the rows as a netCDF dataset (dimension ``setting``); returns the path."""
    from missions.output.dataset import Recorder

    recorder = Recorder()
    for name, array in setting_variables(rows, metrics, text_columns).items():
        recorder.add_static(name, array)
    recorder.write(path, scene)
    return str(path)


def cheapest(rows: Sequence[Mapping[str, Any]], metric: str, unit: str, limit: float,
             scene_name: str,
             describe: Callable[[Mapping[str, Any]], str] = lambda r: str(r["label"])) -> str:
    """One line: the completed rung of least wall time whose ``metric`` is at most
    ``limit`` (the reference, row 0, excluded)."""
    good = [r for r in rows[1:] if r[metric] <= limit]
    if not good:
        return f"no setting reaches {limit:g} {unit} {metric.replace('_', ' ')} on {scene_name}"
    best = min(good, key=lambda r: r["wall_time_s"])
    return (f"for {limit:g} {unit} {metric.replace('_', ' ')} on {scene_name}: {describe(best)} "
            f"— {best['wall_time_s']:.1f} s")


def markdown_table(title: str, rows: Iterable[Mapping[str, Any]],
                   columns: Sequence[tuple[str, str, str]]) -> str:
    """``rows`` as a markdown table under ``title``: ``columns`` is a list of
    ``(header, key, format)`` with format ``"text"``, ``"time"`` (2 decimals), ``"error"``
    (3 significant digits, "—" for NaN) or ``"memory"`` (MB)."""
    def cell(row: Mapping[str, Any], key: str, kind: str) -> str:
        value = row.get(key, "")
        if kind == "text":
            return str(value)
        if isinstance(value, str) or value is None or math.isnan(value):
            return "—"
        return {"time": f"{value:.2f}", "error": f"{value:.2e}",
                "memory": f"{value / 1e6:.0f}"}[kind]

    table = tables.markdown_table([h for h, _, _ in columns],
                                  [[cell(r, key, kind) for _, key, kind in columns] for r in rows],
                                  align=["left" if kind == "text" else "right"
                                         for _, _, kind in columns])
    return f"{title}\n\n{table}"


def plot_work_precision(rows: Sequence[Mapping[str, Any]], metric: str, xlabel: str,
                        group: Callable[[Mapping[str, Any]], str], title: str, path: str,
                        legend_title: str | None = None, tolerance: float | None = None) -> str:
    """Work–precision plot as PNG (:func:`missions.output.study_figures.work_precision_figure`:
    wall time against ``metric``, log–log, rungs labelled, the reference ``rows[0]`` named,
    ``tolerance`` (m) marked, the thesis's rung annotated), one curve per value of
    ``group(row)`` (a method family).  Returns the line ``wrote PATH``."""
    from missions.output import plot_style
    from missions.output.study_figures import Rung, work_precision_figure

    rungs = [Rung(str(r["label"]), float(r[metric]), float(r["wall_time_s"]), group(r))
             for r in rows[1:]]
    with plot_style.applied():
        fig = work_precision_figure(rungs, xlabel=xlabel, title=title,
                                    reference=str(rows[0]["label"]), tolerance=tolerance,
                                    legend_title=legend_title)
        fig.savefig(path, dpi=120)
    return f"wrote {path}"


def show_rung(row: Mapping[str, Any]) -> None:
    """The progress line of a finished rung, on stderr."""
    print(f"  {row['label']}: {row['wall_time_s']:.1f} s wall {row['note']}", file=sys.stderr,
          flush=True)


@dataclass(frozen=True)
class RowStudy:
    """A study whose rows are dicts (the orbit and control studies), as ``missions
    accuracy`` runs it (:func:`run_and_present`).

    ``run(name_or_path, overrides, duration, budget=, on_rung=)`` returns the rows;
    ``format_rows(rows, scene_name)`` the markdown table; ``write_study(rows, scene,
    path)`` writes the dataset and returns its path; ``plot_rows(rows, scene_name,
    path)`` the plot (``wrote PATH``); ``cheapest(rows, limit, scene_name)`` the line of
    the cheapest setting within ``limit`` (m), the error given by the command-line
    option ``error_option`` (e.g. ``"--com-error"``).
    """

    run: Callable[..., list[dict[str, Any]]]
    format_rows: Callable[[list[dict[str, Any]], str], str]
    write_study: Callable[[list[dict[str, Any]], Any, str], str]
    plot_rows: Callable[[list[dict[str, Any]], str, str], str]
    cheapest: Callable[[list[dict[str, Any]], float, str], str]
    error_option: str


def run_and_present(study: RowStudy, scene_name: str, overrides: Sequence[str],
                    duration: float | None, budget: float | None, output: str | None,
                    error_limit: str | None, quick: bool = False) -> int:
    """``missions accuracy`` on a scene of ``study``: run it (a progress line per rung),
    print its table, write its dataset (``output``, default ``NAME_accuracy.nc``) and its
    plot beside it (``.png``) saying what was written, and with ``error_limit`` (a length
    such as ``"1 mm"``) print the cheapest setting within it; ``quick`` is ``--quick``
    (the study shortened, :func:`missions.studies.accuracy.quick_limits`).  Returns 0."""
    from missions.scenario.quantities import parse_quantity

    scene = load_scene(scene_name, overrides)
    rows = study.run(scene_name, overrides, duration, budget=budget, on_rung=show_rung,
                     quick=quick)
    print(study.format_rows(rows, scene.name))
    path = study.write_study(rows, scene, output or f"{scene.name}_accuracy.nc")
    print("wrote", path)
    print(study.plot_rows(rows, scene.name, str(Path(path).with_suffix(".png"))))
    if error_limit is not None:
        limit = parse_quantity(error_limit, "length", file=study.error_option, field=())
        print(study.cheapest(rows, limit, scene.name))
    return 0
