"""Mission layer: scenario files, the structure/orbit coupling loop, datasets,
reports, sweeps and the ``missions`` command line.

The Python entry points (imported on first use, so ``import missions`` stays light)::

    import missions
    ds = missions.run("leo_beam_x", overrides=['scene.duration="60 s"'])
    scene = missions.load_scene("apophis_flyby")
    ds = missions.open_run("apophis_flyby.nc")

``missions.run`` is also the name of the sub-package that holds the run
machinery (``missions.run.coupling``, ...): that package is made callable, and
calling it is :func:`missions.api.run`.
"""

import importlib
import types

__version__ = "0.1.0"

#: public name -> module that defines it (imported on first access)
_LAZY = {"load_scene": "missions.api", "open_run": "missions.api",
         "build_simulation": "missions.api", "run_scene": "missions.api"}

__all__ = ["__version__", "run", *_LAZY]


class _CallableRunPackage(types.ModuleType):
    """The ``missions.run`` sub-package, which when called runs a scene."""

    def __call__(self, scene, *, overrides=(), output=None, progress=False):
        """Run a scene and return its dataset: :func:`missions.api.run`."""
        api = importlib.import_module("missions.api")   # by name: the facade sits above all layers
        return api.run(scene, overrides=overrides, output=output, progress=progress)


# The sub-package's __init__.py is empty: importing it imports nothing else.
run = importlib.import_module("missions.run")
run.__class__ = _CallableRunPackage


def __getattr__(name):
    if name in _LAZY:
        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(f"module 'missions' has no attribute {name!r}")


def __dir__():
    return sorted([*globals(), *_LAZY])
