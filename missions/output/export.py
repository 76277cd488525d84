"""``missions export RUN.nc --vtk DIR``: a run dataset as ParaView time series.

Three VTK unstructured-grid series (``.vtu`` files, one per time sample, written
with meshio, each indexed by a ``.pvd`` collection that ParaView opens as a
time series; VTK file formats, Kitware 2024):

- ``lattice.pvd``: the beam elements as line cells;
- ``faces.pvd``: the exterior faces as quads, with the face fields
  (illumination);
- ``cells.pvd``: the lattice cells as hexahedra, with the cell fields (gas
  mass, pressure, radius, control error...).

Every series carries the node fields as point data (every numeric variable over
``node``: velocity, mass, and the displacement from the initial lattice).

Points are the node positions in the structure frame (m), as in the dataset.

The ``.pvd`` collection is written here (:func:`write_pvd`, nine lines of XML), kept
rather than meshio's XDMF time series (issue 23 §4) because
``meshio.xdmf.TimeSeriesWriter`` writes the points once for every step (each step's
grid includes the first one's geometry), so a deforming lattice would show frozen,
and it needs h5py, which the project does not otherwise use; meshio has no PVD writer.
"""

from __future__ import annotations

import argparse
import functools
import os
from collections.abc import Iterable
from pathlib import Path
from typing import TYPE_CHECKING
from xml.sax.saxutils import quoteattr

import numpy as np

from missions import DISTRIBUTION, __version__
from missions.output.dataset import restore_labels
from missions.output.destination import RefusedPath, write_atomically, write_text

if TYPE_CHECKING:
    import xarray as xr

#: VTK hexahedron corner order from the dataset's cell_nodes order (0,0,0) (1,0,0)
#: (0,1,0) (1,1,0) (0,0,1) (1,0,1) (0,1,1) (1,1,1): VTK goes round each face.
HEXAHEDRON_ORDER = (0, 1, 3, 2, 4, 5, 7, 6)

#: series name -> (meshio cell type, dataset connectivity variable, dimension of its fields)
SERIES = {"lattice": ("line", "element_nodes", "node"),
          "faces": ("quad", "face_nodes", "face"),
          "cells": ("hexahedron", "cell_nodes", "cell")}

#: The comment that marks a ``.pvd`` file as written by ``missions export``.
PVD_MARKER = f"<!-- written by {DISTRIBUTION}"


def _fields(ds: xr.Dataset, dim: str, index: int) -> dict[str, np.ndarray]:
    """Numeric variables of ``ds`` over ``dim`` at time sample ``index`` (static ones as
    they are), the connectivity itself left out."""
    out: dict[str, np.ndarray] = {}
    connectivity = {c for _, c, _ in SERIES.values()}
    for name, var in ds.data_vars.items():
        if name in connectivity or not np.issubdtype(var.dtype, np.number):
            continue
        dims = var.dims[1:] if var.dims[:1] == ("time",) else var.dims
        if dims[:1] != (dim,) or len(dims) > 2:
            continue
        out[str(name)] = np.asarray(var.values[index] if var.dims[:1] == ("time",) else var.values,
                               float)
    return out


def write_pvd(path: str | os.PathLike[str], entries: Iterable[tuple[float, str]]) -> None:
    """A ParaView collection file listing ``(time, file name)`` entries (kept hand-written:
    meshio has no collection writer, and its XDMF series fixes the geometry; module
    docstring)."""
    rows = "\n".join(f'    <DataSet timestep="{t!r}" group="" part="0" file={quoteattr(name)}/>'
                     for t, name in entries)
    write_text(path, f'<?xml version="1.0"?>\n{PVD_MARKER} {__version__}: missions export -->\n'
                     '<VTKFile type="Collection" version="0.1">\n'
                     f"  <Collection>\n{rows}\n  </Collection>\n</VTKFile>\n")


def check_folder(directory: str | os.PathLike[str], force: bool = False) -> Path:
    """The folder ``export_vtk`` may write into: a new name (its parent must exist), or a
    folder whose ``lattice``/``faces``/``cells`` files, if any, a ``missions export``
    wrote (its ``.pvd`` carries :data:`PVD_MARKER`); else only with ``force``.  Raises
    :class:`~missions.output.destination.RefusedPath`."""
    folder = Path(directory)
    if not folder.exists():
        if not folder.parent.is_dir():
            raise RefusedPath(folder, f"the folder {folder.parent.resolve()} does not exist")
        return folder
    if not folder.is_dir():
        raise RefusedPath(folder, "is not a folder; --vtk expects a folder (new or from an "
                          "earlier missions export)")
    ours = [f for f in SERIES if (folder / f"{f}.pvd").is_file()
            and PVD_MARKER in (folder / f"{f}.pvd").read_text(errors="replace")[:200]]
    clashing = sorted(p.name for s in SERIES for p in folder.glob(f"{s}*")
                      if p.suffix in (".pvd", ".vtu"))
    if clashing and not ours and not force:
        raise RefusedPath(folder, f"holds {clashing[0]}, not written by missions export; give "
                          "--force to overwrite, or another folder")
    return folder


def export_vtk(dataset_path: str | os.PathLike[str], directory: str | os.PathLike[str],
               stride: int = 1) -> list[Path]:
    """Write the series of :data:`SERIES` the dataset holds into ``directory``, every
    ``stride``-th time sample; returns the ``.pvd`` paths."""
    import meshio
    import xarray as xr

    if stride < 1:
        raise ValueError(f"--stride: expected a whole number >= 1 (every N-th sample); "
                         f"found {stride}")
    folder = Path(directory)
    folder.mkdir(exist_ok=True)
    with xr.open_dataset(dataset_path, engine="netcdf4", decode_times=False) as raw:
        ds = restore_labels(raw)
        if "node_position" not in ds:
            raise ValueError(f"{dataset_path}: no node_position to export (record it with "
                             f"[output] variables)")
        times = np.asarray(ds.time.values, float)
        samples = range(0, len(times), stride)
        written = []
        for series, (cell_type, connectivity, dim) in SERIES.items():
            if connectivity not in ds:
                continue
            cells = np.asarray(ds[connectivity].values, dtype=np.int64)
            if cell_type == "hexahedron":
                cells = cells[:, HEXAHEDRON_ORDER]
            entries = []
            for index in samples:
                x = np.asarray(ds.node_position.values[index], float)
                point_data = _fields(ds, "node", index)
                point_data.pop("node_position", None)
                if "node_reference_position" in point_data:
                    point_data["node_displacement"] = x - point_data.pop("node_reference_position")
                cell_data = {} if dim == "node" else {k: [v] for k, v in
                                                      _fields(ds, dim, index).items()}
                name = f"{series}_{index:06d}.vtu"
                mesh = meshio.Mesh(x, [(cell_type, cells)], point_data=point_data,
                                   cell_data=cell_data)
                write_atomically(folder / name, functools.partial(meshio.write, mesh=mesh,
                                                                  file_format="vtu"))
                entries.append((float(times[index]), name))
            write_pvd(folder / f"{series}.pvd", entries)
            written.append(folder / f"{series}.pvd")
    if not written:
        raise ValueError(f"{dataset_path}: no element_nodes, face_nodes or cell_nodes to "
                         "export (nothing written)")
    return written


def main(args: argparse.Namespace) -> int:
    """``missions export RUN.nc --vtk DIR [--stride N] [--force]`` (the CLI has checked that
    RUN.nc is a dataset of ours)."""
    folder = check_folder(args.vtk, args.force)
    for path in export_vtk(args.dataset, folder, args.stride):
        print(f"wrote {path}")
    return 0
