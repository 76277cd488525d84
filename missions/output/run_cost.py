"""The compute cost of runs, as ``missions report`` shows it (issue 19: the cost of control
in flight; benchmarks/bench_flight.py measures the same from fresh processes).

Per run: the simulated time, the wall time (the last ``wall_time`` sample, s), the wall time
per simulated second (s/s), the solver's steps, Newton iterations and factorisations, and
the control cycles of each controller the run flew — shape control (``control_cycles``),
reaction-wheel pointing (``pointing_cycles``) and libration damping
(``libration_control_cycles``), as the run's statistics recorded them
(``solver_settings.statistics``); a run that did not record its shape-control cycles
gets the count its embedded scenario sets (``[control] cycles``), marked "from the
scenario" (this layer reads no quantities: a period with its unit is not converted here,
so the other controllers' counts are only shown where recorded). Across runs, the wall time per simulated
second relative to the run with the fewest control cycles (the uncontrolled baseline of a
controlled/passive pair).
"""

from __future__ import annotations

import json
import tomllib
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    import xarray as xr

#: Controllers: statistics key → (row name, scenario table whose ``cycles`` field sets the
#: count, or ``None``).
CONTROLLERS: dict[str, tuple[str, tuple[str, ...] | None]] = {
    "control_cycles": ("shape-control cycles", ("control",)),
    "pointing_cycles": ("pointing cycles", None),
    "libration_control_cycles": ("libration-control cycles", None),
}

#: Solver statistics shown: key → row name.
SOLVER_COUNTS = {"steps": "steps", "newton_iterations": "Newton iterations",
                 "factorizations": "factorisations"}

#: Row name of the wall time per simulated second.
PER_SECOND = "wall time per simulated second (s/s)"


def _table(scenario: Mapping[str, Any], path: Sequence[str]) -> Mapping[str, Any] | None:
    """The scenario's table at the dotted ``path`` (``None`` if absent)."""
    table: Any = scenario
    for key in path:
        table = table.get(key) if isinstance(table, Mapping) else None
    return table if isinstance(table, Mapping) else None


def control_cycles(ds: xr.Dataset) -> dict[str, tuple[int, bool]]:
    """Row name → (cycles, recorded?) for each controller the run flew (module docstring)."""
    stats = json.loads(ds.attrs.get("solver_settings", "{}") or "{}").get("statistics", {})
    scenario = tomllib.loads(ds.attrs.get("scenario", "") or "")
    out: dict[str, tuple[int, bool]] = {}
    for key, (name, path) in CONTROLLERS.items():
        table = None if path is None else _table(scenario, path)
        if key in stats:
            out[name] = (int(stats[key]), True)
        elif table is not None and "cycles" in table:
            out[name] = (int(table["cycles"]), False)
    return out


def cost(ds: xr.Dataset) -> dict[str, str]:
    """The cost rows of one run: name → formatted value (only what the run holds)."""
    out: dict[str, str] = {}
    stats = json.loads(ds.attrs.get("solver_settings", "{}") or "{}").get("statistics", {})
    simulated = float(np.ptp(np.asarray(ds.time.values, float))) if ds.sizes.get("time") else 0.0
    if simulated:
        out["simulated time (s)"] = f"{simulated:.6g}"
    if "wall_time" in ds:
        wall = float(ds.wall_time.values[-1])
        out["wall time (s)"] = f"{wall:.4g}"
        if simulated:
            out[PER_SECOND] = f"{wall / simulated:.4g}"
    for key, name in SOLVER_COUNTS.items():
        if key in stats:
            out[name] = str(stats[key])
    for name, (cycles, recorded) in control_cycles(ds).items():
        out[name] = str(cycles) if recorded else f"{cycles} (from the scenario)"
    return out


def cost_columns(datasets: Sequence[xr.Dataset], names: Sequence[str]) -> list[dict[str, str]]:
    """:func:`cost` of each run, and with several runs the wall time per simulated second
    ÷ that of the run with the fewest control cycles (the first of equals)."""
    columns = [cost(ds) for ds in datasets]
    if len(datasets) < 2:
        return columns
    cycles = [sum(c for c, _ in control_cycles(ds).values()) for ds in datasets]
    base = int(np.argmin(cycles))
    if PER_SECOND not in columns[base]:
        return columns
    reference = float(columns[base][PER_SECOND])
    row = f"wall per simulated second ÷ {names[base]}'s (fewest control cycles)"
    for column in columns:
        if PER_SECOND in column and reference > 0:
            column[row] = f"{float(column[PER_SECOND]) / reference:.3g}"
    return columns
