"""Run datasets (docs/datasets.md): a :class:`Recorder` collects samples, and writes one
CF-1.11 / ACDD-1.3 netCDF4 file per run through xarray.

Usage::

    recorder = Recorder({"node_reference_position": x0, "element_nodes": elements})
    recorder.record(0.0, node_position=x, cell_gas_mass=m)
    ...
    recorder.write("run.nc", scene, complete=False, reason="cell rupture at t = 12 s")

Every variable must be in :data:`missions.output.variables.VARIABLES`.
Variables never recorded are absent; a variable missing from some samples is
filled with NaN there. With ``[output] variables`` a list, only those time
series are written (the static lattice description always is).
"""

from __future__ import annotations

import dataclasses
import datetime
import json
import os
from collections.abc import Hashable, Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from missions import DISTRIBUTION, __version__
from missions.output.destination import write_atomically
from missions.output.variables import (
    COMPONENT_LABELS,
    INDEX_DIMS,
    KEYWORDS,
    TIME_SCALE,
    coverage_content_type,
    frame_descriptions,
    variable,
)

if TYPE_CHECKING:
    import xarray as xr


#: A :class:`missions.scenario.loading.Scene`: what a dataset takes from it is its name,
#: epoch, resolved TOML, effects, ``[scene]`` title and summary, ``[output] variables``,
#: solver settings and orbit primary.  It belongs to the layer above, which this module may
#: not import (docs/architecture.md, tests/test_layers.py), so mypy sees it as ``Any``.
DatasetScene = Any

#: The ``source`` attribute of every dataset: how :mod:`missions.output.destination` knows ours.
SOURCE = f"{DISTRIBUTION} {__version__}"


def _utc_now() -> datetime.datetime:
    return datetime.datetime.now(datetime.UTC).replace(microsecond=0, tzinfo=None)


def _iso(moment: datetime.datetime) -> str:
    return moment.isoformat() + "Z"


def _epoch(scene: DatasetScene) -> datetime.datetime:
    return datetime.datetime.fromisoformat(scene.epoch.removesuffix("Z"))


def time_units(epoch_iso: str) -> str:
    """CF time units for an ISO UTC epoch: ``"seconds since 2026-01-01 00:00:00"``."""
    return "seconds since " + epoch_iso.removesuffix("Z").replace("T", " ")


class Recorder:
    """Collects the static description and the time samples of a run.

    Parameters
    ----------
    static : dict, optional
        name -> array of variables without a time dimension (lattice topology,
        reference positions).
    """

    def __init__(self, static: Mapping[str, ArrayLike] | None = None) -> None:
        self._static: dict[str, np.ndarray] = {}
        self._times: list[float] = []
        #: name -> [(sample index, array)], the samples that have the variable.
        self._samples: dict[str, list[tuple[int, np.ndarray]]] = {}
        for name, array in (static or {}).items():
            self.add_static(name, array)

    def add_static(self, name: str, array: ArrayLike) -> None:
        """Add a variable without a time dimension."""
        definition = variable(name)
        array = np.asarray(array)
        if "time" in definition.dims:
            raise ValueError(f"variable {name!r} has dims {definition.dims}: record it with "
                             f"record(), not as static")
        self._check_rank(name, array, definition.dims)
        self._static[name] = array.copy()

    @staticmethod
    def _check_rank(name: str, array: np.ndarray, dims: tuple[str, ...]) -> None:
        if array.ndim != len(dims):
            raise ValueError(f"variable {name!r} has dims {dims}; got an array of shape "
                             f"{array.shape}")

    def record(self, t: float, /, **arrays: ArrayLike) -> None:
        """Record the sample at time ``t`` (s since the epoch) of the named variables.

        Times must increase strictly. Each array has the registered dims
        without the leading ``time``, and keeps its shape from sample to sample.
        """
        t = float(t)
        if self._times and t <= self._times[-1]:
            raise ValueError(f"sample times must increase: t = {t!r} s after "
                             f"{self._times[-1]!r} s")
        checked = {}
        for name, value in arrays.items():
            definition = variable(name)
            if definition.dims[:1] != ("time",):
                raise ValueError(f"variable {name!r} has dims {definition.dims}: add it with "
                                 f"add_static(), not record()")
            array = np.array(value)
            self._check_rank(name, array, definition.dims[1:])
            previous = self._samples.get(name)
            if previous and previous[-1][1].shape != array.shape:
                raise ValueError(f"variable {name!r} changed shape from "
                                 f"{previous[-1][1].shape} to {array.shape} at t = {t!r} s")
            checked[name] = array
        index = len(self._times)
        self._times.append(t)
        for name, array in checked.items():
            self._samples.setdefault(name, []).append((index, array))

    @property
    def times(self) -> np.ndarray:
        """The sample times recorded so far (s since the epoch), a float64 array."""
        return np.array(self._times, dtype=np.float64)

    def __len__(self) -> int:
        return len(self._times)

    def _series(self, name: str) -> np.ndarray:
        samples = self._samples[name]
        count = len(self._times)
        if len(samples) == count:
            return np.stack([array for _, array in samples])
        first = samples[0][1]
        if not np.issubdtype(first.dtype, np.number):
            raise ValueError(f"variable {name!r} is missing from some samples and is not "
                             f"numeric, so it cannot be filled with NaN")
        filled = np.full((count, *first.shape), np.nan)
        for index, array in samples:
            filled[index] = array
        return filled

    def to_dataset(self, scene: DatasetScene, settings: dict[str, Any] | None = None,
                   complete: bool = True, reason: str | None = None) -> xr.Dataset:
        """The run as an :class:`xarray.Dataset` with CF/ACDD attributes.

        Parameters
        ----------
        scene : missions.scenario.loading.Scene
        settings : dict, optional
            The solver settings actually used (default ``scene.solver``),
            written as JSON in the ``solver_settings`` attribute.
        complete : bool
            ``False`` when the run ended early; ``reason`` says why.
        """
        import xarray as xr

        wanted = scene.output.variables
        data_vars = {}
        for name, array in self._static.items():
            data_vars[name] = self._variable(name, array)
        for name in self._samples:
            if wanted == "all" or name in wanted:
                data_vars[name] = self._variable(name, self._series(name))
        dims = {d for v in data_vars.values() for d in v.dims}
        coords = {"time": self._variable("time", self.times)}
        coords["time"].attrs.update(units=time_units(scene.epoch), calendar="proleptic_gregorian",
                                    axis="T")
        coords["elapsed_time"] = self._variable("elapsed_time", self.times)
        for dim, labels in COMPONENT_LABELS.items():
            if dim in dims:
                coords[dim] = self._variable(dim, np.array(labels, dtype=object))
        sizes = {d: n for v in data_vars.values() for d, n in zip(v.dims, v.shape, strict=False)}
        for dim in INDEX_DIMS:
            if dim in sizes:
                coords[dim] = self._variable(dim, np.arange(sizes[dim], dtype=np.int32))
        if "cell_index" in data_vars:
            coords["cell_index"] = data_vars.pop("cell_index")
        dataset = xr.Dataset(data_vars, coords=coords)
        dataset.attrs = self._attributes(scene, settings, complete, reason)
        frames = {v.attrs["frame"] for v in dataset.variables.values() if "frame" in v.attrs}
        primary = None if scene.orbit is None else scene.orbit.primary
        primary = primary if isinstance(primary, str) or primary is None else primary.name
        for name, text in frame_descriptions(primary).items():
            if name in frames:
                dataset.attrs[f"frame_{name}"] = text
        dataset.attrs["time_scale"] = TIME_SCALE
        return dataset

    @staticmethod
    def _variable(name: str, array: np.ndarray) -> xr.Variable:
        import xarray as xr

        definition = variable(name)
        # no units for a label, an index or a flag (CF §3.1)
        attrs: dict[str, Any] = {} if definition.units is None else {"units": definition.units}
        attrs["long_name"] = definition.long_name
        if definition.flag_meanings is not None:   # CF §3.5
            attrs.update(flag_values=np.array([0, 1], dtype=array.dtype),
                         flag_meanings=definition.flag_meanings)
        if definition.frame is not None:
            attrs["frame"] = definition.frame
        if definition.standard_name is not None:
            attrs["standard_name"] = definition.standard_name
        if array.dtype.kind == "U":
            array = array.astype(object)
        return xr.Variable(definition.dims, array, attrs)

    def _attributes(self, scene: DatasetScene, settings: dict[str, Any] | None, complete: bool,
                    reason: str | None) -> dict[str, str]:
        if complete and reason:
            raise ValueError("a complete run has no reason; pass complete=False with the reason")
        if not complete and not reason:
            raise ValueError("an incomplete run needs a reason")
        created = _iso(_utc_now())
        epoch = _epoch(scene)
        attrs = {
            "Conventions": "CF-1.11, ACDD-1.3",
            "title": scene.meta.title,
            "summary": scene.meta.summary or f"Simulation of the scene {scene.name!r} "
                                                f"with {SOURCE}.",
            "history": f"{created} {SOURCE}: run of scene {scene.name!r}"
                       + ("" if complete else f" (incomplete: {reason})"),
            "source": SOURCE,
            "keywords": KEYWORDS,
            "date_created": created,
            "scene_name": scene.name,
            "scene_epoch": scene.epoch,
            "scenario": scene.resolved_text,
            "effects": ", ".join(scene.effects_list) or "none",
            "solver_settings": json.dumps(dataclasses.asdict(scene.solver) if settings is None else settings,
                                          sort_keys=True, default=str),
            "complete": "true" if complete else f"false: {reason}",
        }
        if self._times:
            start = epoch + datetime.timedelta(seconds=self._times[0])
            end = epoch + datetime.timedelta(seconds=self._times[-1])
            attrs["time_coverage_start"] = _iso(start)
            attrs["time_coverage_end"] = _iso(end)
        return attrs

    def write(self, path: str | os.PathLike[str], scene: DatasetScene,
              settings: dict[str, Any] | None = None, complete: bool = True,
              reason: str | None = None) -> Path:
        """Write the dataset to ``path`` (:func:`write_dataset`). Returns the path."""
        return write_dataset(self.to_dataset(scene, settings, complete, reason), path)


def _as_file(dataset: xr.Dataset) -> tuple[xr.Dataset, dict[Hashable, dict[str, Any]]]:
    """``dataset`` as it goes into the file, and its netCDF encoding: component labels as
    CF label variables (:func:`label_variables`), strings as character arrays, ACDD
    ``coverage_content_type`` on every variable, numeric data compressed, time in float64 s."""
    dataset = label_variables(dataset.copy())      # new attrs: the caller's are left alone
    for name, var in dataset.variables.items():
        var.attrs["coverage_content_type"] = coverage_content_type(
            name, is_coordinate=name in dataset.coords)
    # the time values count SI seconds: no leap second is inserted (CF-1.11 section 4.4.3)
    dataset["time"].attrs["units_metadata"] = "leap_seconds: none"
    encoding: dict[Hashable, dict[str, Any]] = {}
    for name, var in dataset.variables.items():
        if var.dtype == object:       # strings as CF character arrays
            encoding[name] = {"_FillValue": None, "dtype": "S1"}
        elif name in dataset.dims:
            encoding[name] = {"_FillValue": None}
        else:
            encoding[name] = {"zlib": True, "complevel": 4}
    encoding["time"]["dtype"] = "float64"
    return dataset, encoding


def write_dataset(dataset: xr.Dataset, path: str | os.PathLike[str]) -> Path:
    """Write a run (or sweep) dataset to ``path`` as netCDF4 (:func:`_as_file`), through a
    temporary file in the same folder renamed over ``path``
    (:func:`missions.output.destination.write_atomically`: never half-written, stop signals
    held, a failed write raises ``WriteFailed``).  Returns the path."""
    prepared, encoding = _as_file(dataset)
    return write_atomically(path, lambda temporary: prepared.to_netcdf(
        temporary, engine="netcdf4", encoding=encoding))


def as_read_back(dataset: xr.Dataset) -> xr.Dataset:
    """``dataset`` as :func:`missions.api.open_run` reads it back from :func:`write_dataset`'s
    file: CF-decoded (``time`` as ``datetime64``), with the file's attributes and labels."""
    import xarray as xr

    prepared, _ = _as_file(dataset)
    return restore_labels(xr.decode_cf(prepared))


def label_variables(dataset: xr.Dataset) -> xr.Dataset:
    """``dataset`` with the string index coordinates of the component dimensions
    (``xyz``, ``rsw``, ``quat``, ``ijk``) replaced by CF string-valued label
    variables ``xyz_label`` etc. (CF-1.11 section 6.1.1: an auxiliary coordinate
    variable of character type, named in each data variable's ``coordinates``).
    A netCDF coordinate variable named like its dimension must be numeric in CF,
    and checkers fail on string ones. :func:`restore_labels` undoes this."""
    for dim in COMPONENT_LABELS:
        if dim in dataset.coords and dataset[dim].dtype == object:
            label = Recorder._variable(f"{dim}_label", dataset[dim].values)
            dataset = dataset.drop_vars(dim).assign_coords({f"{dim}_label": label})
    return dataset


def restore_labels(dataset: xr.Dataset) -> xr.Dataset:
    """The component labels of a written dataset back as index coordinates, so
    that ``ds.node_position.sel(xyz="z")`` works (the inverse of
    :func:`label_variables`; datasets written before the label variables pass
    through unchanged)."""
    for dim in COMPONENT_LABELS:
        name = f"{dim}_label"
        if name in dataset.variables:
            labels = np.asarray(dataset[name].values).astype(str).astype(object)
            attrs = {**dataset[name].attrs}
            attrs.pop("coordinates", None)
            dataset = dataset.drop_vars(name).assign_coords({dim: (dim, labels, attrs)})
    return dataset
