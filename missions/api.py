"""The Python entry point of a run (and of ``missions run``): build a scene's
simulation, run it with a progress bar, and write its dataset — complete, or marked incomplete with the reason when the run
ends early (a rupture, a failed step, a collision): what ran is never lost.
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass

from orbit.errors import OrbitError
from structure.errors import StructureError

from missions.output.dataset import Recorder
from missions.run.progress import progress


@dataclass
class RunResult:
    """Where the dataset went, whether the run reached its end, and if not why."""

    path: str
    complete: bool
    reason: str | None = None
    statistics: dict | None = None


#: Studies a scene can run instead of a single time history: ``[analysis] kind`` →
#: "module:class" (imported only when the scene asks for it).
ANALYSES = {
    "cell_inflation": "missions.studies.cell_inflation:CellInflationAnalysis",
    "fold_sweep": "missions.studies.fold:FoldSweep",
    "isede_combinations": "missions.studies.isede:IsedeCombinations",
    "valve_network": "missions.studies.valve_network:ValveNetworkAnalysis",
}


def build_simulation(scene):
    """The simulation object a scene calls for.

    ``[analysis]`` scenes run their study, ``[control]`` scenes the shape-control
    loop, ``[orbit]`` scenes the structure coupled to the orbit layer, others
    the structure alone.  Each exposes ``static_variables()``,
    ``solver_settings()``, ``statistics()`` and ``run(recorder, on_progress)``.
    Only the modules the scene needs are imported.  Every kind follows the
    :class:`missions.run.simulation.Simulation` protocol.
    """
    if scene.analysis is not None:
        module, _, name = ANALYSES[scene.analysis["kind"]].partition(":")
        return getattr(importlib.import_module(module), name)(scene)
    if scene.control is not None:
        from missions.run.control_loop import ControlSimulation
        return ControlSimulation(scene)
    if scene.orbit is not None:
        from missions.run.coupling import orbit_simulation
        return orbit_simulation(scene)
    from missions.run.simulation import StructureSimulation
    return StructureSimulation(scene)


def run_scene(scene, output_path, quiet=False) -> RunResult:
    """Run ``scene`` and write its dataset to ``output_path``.

    Physically impossible requests and failed steps (:class:`StructureError`,
    :class:`OrbitError`) end the run early: the dataset holds every sample
    computed so far and ``complete = "false: <reason>"``.
    """
    recorder = Recorder()
    settings, sim = {}, None
    complete, reason = True, None
    try:
        sim = build_simulation(scene)
        for name, array in sim.static_variables().items():
            recorder.add_static(name, array)
        settings = sim.solver_settings()
        with progress(scene.duration, quiet) as bar:
            sim.run(recorder, bar.update_to)
    except (StructureError, OrbitError) as error:
        complete, reason = False, str(error)
    stats = sim.statistics() if sim is not None else None
    if stats:
        settings = {**settings, "statistics": stats}
    recorder.write(output_path, scene, settings, complete=complete, reason=reason)
    return RunResult(str(output_path), complete, reason, stats)


def record_scene(scene, quiet=True):
    """Run ``scene`` into a :class:`Recorder` without writing anything.

    Returns ``(recorder, settings, complete, reason)``: the samples, the solver
    settings actually used (with the run's ``statistics``), and whether the run
    reached its end — when a :class:`StructureError` or :class:`OrbitError`
    ended it early, ``complete`` is ``False`` and ``reason`` says why.
    """
    recorder = Recorder()
    settings, sim = {}, None
    complete, reason = True, None
    try:
        sim = build_simulation(scene)
        for name, array in sim.static_variables().items():
            recorder.add_static(name, array)
        settings = sim.solver_settings()
        with progress(scene.duration, quiet) as bar:
            sim.run(recorder, bar.update_to)
    except (StructureError, OrbitError) as error:
        complete, reason = False, str(error)
    stats = sim.statistics() if sim is not None else None
    if stats:
        settings = {**settings, "statistics": stats}
    return recorder, settings, complete, reason


def load_scene(scene, overrides=()):
    """A validated :class:`~missions.scenario.loading.Scene` from a built-in name
    (``"leo_beam_x"``) or a ``.toml`` path, with ``"KEY=VALUE"`` overrides applied;
    a Scene passed in is returned as it is (``overrides`` must then be empty)."""
    from missions.scenario.loading import Scene, load_scene as load

    if isinstance(scene, Scene):
        if tuple(overrides):
            from missions.scenario.errors import ScenarioError
            raise ScenarioError(scene.name, (), "overrides apply to a scene name or path; "
                                "pass them to load_scene(name, overrides) instead")
        return scene
    return load(scene, overrides)


def run(scene, *, overrides=(), output=None, progress=False):
    """Run a scene and return its dataset in memory (an :class:`xarray.Dataset`).

    Parameters
    ----------
    scene : str, os.PathLike or Scene
        A built-in scene name, a ``.toml`` path or a loaded scene.
    overrides : iterable of str
        ``"KEY=VALUE"`` field overrides, as ``missions run --set``.
    output : str or os.PathLike, optional
        Also write the dataset there (netCDF4); nothing is written without it.
    progress : bool
        Show a progress bar.

    A run ended early by a failed step returns what ran, with the attribute
    ``complete = "false: <reason>"`` (as ``missions run``).
    """
    scene = load_scene(scene, overrides)
    recorder, settings, complete, reason = record_scene(scene, quiet=not progress)
    if output is not None:
        recorder.write(output, scene, settings, complete=complete, reason=reason)
    return recorder.to_dataset(scene, settings, complete=complete, reason=reason)


def open_run(path):
    """Open a run dataset written by ``missions run`` with its component labels
    restored as coordinates, so ``ds.node_position.sel(xyz="z")`` works
    (see :func:`missions.output.dataset.restore_labels`)."""
    import xarray as xr

    from missions.output.dataset import restore_labels

    return restore_labels(xr.open_dataset(path, engine="netcdf4"))
