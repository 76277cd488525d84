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
from contextlib import contextmanager
from pathlib import Path
from types import SimpleNamespace

import numpy as np

#: Sampling interval of the resident-set size while a rung runs (s).
MEMORY_SAMPLE_INTERVAL = 0.05


class OverBudget(Exception):
    """A rung's run used up its wall-time budget."""


def budget_check(budget: float | None):
    """A progress callback ``check(t)`` that raises :class:`OverBudget` once ``budget`` s
    of wall time have passed since this call (``None``: never)."""
    deadline = _time.perf_counter() + budget if budget else math.inf

    def check(_t=None):
        if _time.perf_counter() > deadline:
            raise OverBudget

    return check


class SamplesOnly:
    """Base of the studies' recorders: they keep the samples their metrics need, and the
    static variables a simulation hands them play no part."""

    def add_static(self, name, array):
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
def peak_memory():
    """Measure the peak resident memory a block adds (bytes), sampled every
    :data:`MEMORY_SAMPLE_INTERVAL` s by a thread: yields a namespace whose ``peak`` is
    ``max RSS − RSS at entry`` once the block ends (NaN off Linux).  Memory freed and
    reused inside the process is not counted again, so the figure is a lower bound of
    what the block would need alone."""
    start = _resident_bytes()
    result = SimpleNamespace(peak=math.nan)
    highest = [start]
    done = threading.Event()

    def sample():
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


def measured_row(label, run, note=""):
    """``run()`` timed and its peak memory measured: returns ``(value, row)`` with the
    row's ``label``, ``wall_time_s``, ``peak_memory_bytes`` and ``note`` filled."""
    start = _time.perf_counter()
    with peak_memory() as memory:
        value = run()
    return value, {"label": label, "wall_time_s": _time.perf_counter() - start,
                   "peak_memory_bytes": memory.peak, "note": note}


def setting_variables(rows, metrics, text_columns=()) -> dict:
    """The rows as dataset variables along ``setting``: the label, note, wall time,
    simulated and projected wall time, peak memory, the metrics (variable names that are
    also the rows' keys, or a mapping ``{row key: variable name}``) and the text columns
    ``{row key: variable name}``."""
    def column(key, dtype=float):
        return np.array([r.get(key, math.nan) for r in rows], dtype)

    metrics = metrics if isinstance(metrics, dict) else {m: m for m in metrics}

    return {"setting": column("label", str), "accuracy_note": column("note", str),
            "accuracy_wall_time": column("wall_time_s"),
            "accuracy_simulated_time": column("simulated_s"),
            "accuracy_projected_wall_time": column("projected_wall_time_s"),
            "accuracy_peak_memory": column("peak_memory_bytes"),
            **{name: column(key, str) for key, name in dict(text_columns).items()},
            **{name: column(key) for key, name in metrics.items()}}


def write_setting_dataset(rows, metrics, scene, path, text_columns=()) -> str:
    """Write the rows as a netCDF dataset (dimension ``setting``); returns the path."""
    from missions.output.dataset import Recorder

    recorder = Recorder()
    for name, array in setting_variables(rows, metrics, text_columns).items():
        recorder.add_static(name, array)
    recorder.write(path, scene)
    return str(path)


def cheapest(rows, metric, unit, limit, scene_name, describe=lambda r: r["label"]) -> str:
    """One line: the completed rung of least wall time whose ``metric`` is at most
    ``limit`` (the reference, row 0, excluded)."""
    good = [r for r in rows[1:] if r[metric] <= limit]
    if not good:
        return f"no setting reaches {limit:g} {unit} {metric.replace('_', ' ')} on {scene_name}"
    best = min(good, key=lambda r: r["wall_time_s"])
    return (f"for {limit:g} {unit} {metric.replace('_', ' ')} on {scene_name}: {describe(best)} "
            f"— {best['wall_time_s']:.1f} s")


def markdown_table(title, rows, columns) -> str:
    """``rows`` as a markdown table under ``title``: ``columns`` is a list of
    ``(header, key, format)`` with format ``"text"``, ``"time"`` (2 decimals), ``"error"``
    (3 significant digits, "—" for NaN) or ``"memory"`` (MB)."""
    def cell(row, key, kind):
        value = row.get(key, "")
        if kind == "text":
            return str(value)
        if isinstance(value, str) or value is None or math.isnan(value):
            return "—"
        return {"time": f"{value:.2f}", "error": f"{value:.2e}",
                "memory": f"{value / 1e6:.0f}"}[kind]

    align = " | ".join("---" if kind == "text" else "---:" for _, _, kind in columns)
    lines = [title, "", "| " + " | ".join(h for h, _, _ in columns) + " |", f"| {align} |"]
    lines += ["| " + " | ".join(cell(r, key, kind) for _, key, kind in columns) + " |"
              for r in rows]
    return "\n".join(lines)


def plot_work_precision(rows, metric, xlabel, group, title, path, legend_title=None) -> str:
    """Work–precision plot as PNG: wall time against ``metric`` (log–log), one curve per
    value of ``group(row)`` (a method family), the reference and rungs without a positive
    error left out.  Returns the line ``wrote PATH``."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 4.5))
    done = [r for r in rows[1:] if r[metric] > 0.0]       # NaN compares false
    for family in dict.fromkeys(group(r) for r in done):
        pts = sorted((r for r in done if group(r) == family), key=lambda r: r[metric])
        ax.loglog([r[metric] for r in pts], [r["wall_time_s"] for r in pts], "o-", label=family)
    ax.set_xlabel(xlabel)
    ax.set_ylabel("wall time (s)")
    ax.set_title(title)
    ax.grid(True, which="both", alpha=0.3)
    if done:
        ax.legend(title=legend_title)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return f"wrote {path}"


def show_rung(row) -> None:
    """The progress line of a finished rung, on stderr."""
    print(f"  {row['label']}: {row['wall_time_s']:.1f} s wall {row['note']}", file=sys.stderr,
          flush=True)


def present(rows, scene, output, format_rows, write_study, plot_rows) -> str:
    """Print a study's table, write its dataset (``output``, default ``NAME_accuracy.nc``)
    and its plot beside it (``.png``), saying what was written; returns the dataset path."""
    print(format_rows(rows, scene.name))
    path = write_study(rows, scene, output or f"{scene.name}_accuracy.nc")
    print("wrote", path)
    print(plot_rows(rows, scene.name, str(Path(path).with_suffix(".png"))))
    return path
