"""Mission layer: scenario files, the structure/orbit coupling loop, datasets,
reports, sweeps and the ``missions`` command line.

The Python entry points (imported on first use, so ``import missions`` stays light)::

    import missions
    ds = missions.run("leo_beam_x", overrides=['scene.duration="60 s"'])
    scene = missions.load_scene("apophis_flyby")
    ds = missions.open_run("apophis_flyby.nc")

The run machinery itself is the sub-package :mod:`missions.simulate`.
"""

from __future__ import annotations

import importlib
import importlib.metadata
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from collections.abc import Iterable
    from os import PathLike

    import xarray

#: The distribution's name (``pyproject.toml``): also the ``source`` of every dataset.
DISTRIBUTION = "cellular-inflatables"
#: The installed distribution's version: declared once, in ``pyproject.toml``.
__version__ = importlib.metadata.version(DISTRIBUTION)

#: public name -> module that defines it (imported on first access)
_LAZY = {"load_scene": "missions.api", "open_run": "missions.api",
         "build_simulation": "missions.api", "run_scene": "missions.api"}

__all__ = ["__version__", "run", *_LAZY]


def run(scene: Any, *, overrides: Iterable[str] = (), output: str | PathLike[str] | None = None,
        progress: bool = False, force: bool = False) -> xarray.Dataset:
    """Run a scene and return its dataset: :func:`missions.api.run`.

    ``scene`` is a built-in scene's name, a ``.toml`` path or a scene from
    :func:`missions.load_scene`; nothing is written unless ``output`` names a file (or a
    folder, for ``NAME.nc`` in it); ``force`` overwrites a file that is not a dataset of ours.
    """
    api = importlib.import_module("missions.api")   # by name: the facade sits above all layers
    result: xarray.Dataset = api.run(scene, overrides=overrides, output=output,
                                     progress=progress, force=force)
    return result


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(f"module 'missions' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted([*globals(), *_LAZY])
