"""The runs of a sweep combined into one labelled grid (``sweep.nc``, docs/outputs.md).

The grid has one dimension per swept field (:class:`missions.sweep.axes.Axis`: numeric
values with ``units``, the dotted name in ``attrs["field"]``) and, for a Monte Carlo
sweep, ``sample``, with each sample's ``seed`` and drawn numbers as coordinates along
it: the shape of :meth:`xarray.Dataset.unstack`. The runs' time series are joined
outward in time (a run ended early is NaN after its last sample, a run without a
dataset NaN throughout); a variable without time that every run shares (the lattice)
is written once. ``complete``, ``reason``, ``warnings`` and ``run_file`` (the run's
``run-0007.nc``) are coordinates over the grid.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from missions.sweep.planning import SweepPlan
from missions.sweep.random_fields import Draw
from missions.sweep.runs import RunResult

if TYPE_CHECKING:
    import xarray as xr


def _stacked(held: dict[int, xr.Dataset], count: int) -> xr.Dataset:
    """The held datasets along a ``run`` dimension of ``count`` (NaN where no dataset):
    the variables with time, or that differ between the runs, along ``run``; the others once."""
    import xarray as xr

    bare = {d for ds in held.values() for d in ds.dims if d not in ds.indexes}
    datasets = [ds.drop_vars("elapsed_time", errors="ignore").assign_coords(
        {d: np.arange(ds.sizes[d]) for d in bare if d in ds.dims}) for ds in held.values()]
    names = list(dict.fromkeys(n for ds in datasets for n in ds.data_vars))
    for name in names:           # a variable some runs lack (an effect swept off): NaN there
        template = next(ds[name] for ds in datasets if name in ds)
        for k, ds in enumerate(datasets):
            if name not in ds:
                blank = template.where(False).reindex({d: ds[d] for d in template.dims if d in ds.dims})
                datasets[k] = ds.assign({name: blank})
    first = datasets[0]
    varying = [n for n in names if any(n not in ds or "time" in ds[n].dims
                                       or not ds[n].equals(first[n]) for ds in datasets)]
    stacked = xr.concat(datasets, dim="run", data_vars=varying, coords="minimal",
                        compat="override", join="outer", combine_attrs="drop_conflicts")
    stacked = stacked.assign_coords(run=list(held)).drop_vars([d for d in bare if d in stacked.coords])
    for name in ("warnings", "complete"):      # one run's: the grid's coordinates have them
        stacked.attrs.pop(name, None)
    return stacked.reindex(run=np.arange(count))


def _run_coordinates(plan: SweepPlan, results: Sequence[RunResult]) -> dict[str, Any]:
    """``complete``, ``reason``, ``warnings`` and ``run_file`` along ``run``."""
    warnings = [r[0].attrs.get("warnings", "") if r[0] is not None else "" for r in results]
    return {
        "complete": ("run", np.array([r[1] for r in results], dtype=np.int8),
                     {"long_name": "1 if the run reached its end, 0 if it failed",
                      "flag_values": np.array([0, 1], np.int8), "flag_meanings": "failed complete"}),
        "reason": ("run", np.array([r[2] or "" for r in results], dtype=object),
                   {"long_name": "why the run failed (empty if complete)"}),
        "warnings": ("run", np.array(warnings, dtype=object),
                     {"long_name": "the run's warnings (empty if none)"}),
        "run_file": ("run", np.array([run.file for run in plan.runs], dtype=object),
                     {"long_name": "the run's own dataset, in the sweep's folder"}),
    }


def _draw_coordinates(plan: SweepPlan) -> dict[str, Any]:
    """Each drawn field's numbers along ``sample`` (and along the axes too where the
    combinations drew differently, e.g. broken cells of different lattices)."""
    first: Sequence[Draw] = plan.runs[0].draws
    coords: dict[str, Any] = {}
    for j, template in enumerate(first):
        values = np.stack([run.draws[j].value for run in plan.runs])
        grid = values.reshape(*plan.shape, *values.shape[1:])
        dims = plan.dims
        if plan.axes and (grid == grid[(0,) * len(plan.axes)]).all():
            grid, dims = grid[(0,) * len(plan.axes)], ("sample",)
        coords[template.name] = ((*dims, *template.dims), grid, template.attrs)
    return coords


def combine(plan: SweepPlan, results: Sequence[RunResult]) -> xr.Dataset:
    """The sweep's labelled grid (module docstring) from its runs' ``results``."""
    import xarray as xr

    held = {k: ds for k, (ds, _, _) in enumerate(results) if ds is not None}
    if held:
        combined = _stacked(held, len(plan.runs))
    else:           # nothing to show but which runs failed and why
        combined = xr.Dataset(coords={"run": np.arange(len(plan.runs)), "time": np.zeros(0)})
    combined = combined.assign_coords(_run_coordinates(plan, results)).drop_vars("run")
    positions = np.array([run.position for run in plan.runs]).reshape(len(plan.runs), -1)
    combined = combined.assign_coords({dim: ("run", positions[:, j])
                                       for j, dim in enumerate(plan.dims)})
    if len(plan.dims) > 1:        # the runs are in C order: their positions index the grid
        combined = combined.set_index(run=list(plan.dims)).unstack("run")
    elif plan.dims:
        combined = combined.swap_dims(run=plan.dims[0])
    else:
        combined = combined.squeeze("run")
    combined = combined.transpose(*plan.dims, ...)
    combined = combined.assign_coords(
        {name: (name, values, attrs) for name, values, attrs in (a.coordinate() for a in plan.axes)})
    if plan.seeds is not None:
        combined = combined.assign_coords(
            sample=("sample", np.arange(len(plan.seeds)), {"long_name": "Monte Carlo sample "
                                                             "(0-based)"}),
            seed=("sample", np.array(plan.seeds, dtype=np.int64),
                  {"long_name": "seed of the sample's random fields (numpy.random.default_rng), "
                                "spawned by numpy.random.SeedSequence from the sweep_seed attribute"}),
            **_draw_coordinates(plan))
        combined.attrs["sweep_seed"] = np.int64(plan.seed or 0)
    combined = combined.assign_coords(elapsed_time=(
        "time", np.asarray(combined.time.values, dtype=float),
        {"units": "s", "long_name": "time elapsed since the scene epoch"}))
    failed = sum(not r[1] for r in results)
    combined.attrs["complete"] = "true" if not failed else \
        f"false: {failed} of {len(results)} runs failed"
    if plan.axes:
        combined.attrs["sweep_fields"] = " ".join(a.field for a in plan.axes)
    return combined
