"""The Python entry point of a run (and of ``missions run``): build a scene's
simulation, run it with a progress bar, and return or write its dataset —
complete, or marked incomplete with the reason when the run ends early (a
rupture, a failed step, a collision, Ctrl-C): what ran is never lost.

``missions.run(scene)`` returns the dataset in memory, ``missions.open_run``
reads one back with its labels, :func:`run_scene` is ``missions run``.
"""

from __future__ import annotations

import importlib
import os
import sys
import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from missions.output.dataset import Recorder, as_read_back, write_dataset
from missions.output.destination import RefusedPath, WriteFailed, destination, stop_signals_deferred
from missions.scenario.errors import ScenarioError
from missions.simulate.progress import Interrupted, interruptible, progress
from missions.simulate.simulation import rupture_variables
from orbit.errors import OrbitError
from structure.errors import StructureError

if TYPE_CHECKING:
    import xarray as xr

    from missions.scenario.loading import Scene
    from missions.simulate.simulation import Simulation


@dataclass
class RunResult:
    """Where the dataset went, whether the run reached its end, and if not why."""

    path: str
    complete: bool
    reason: str | None = None
    statistics: dict[str, Any] | None = None
    interrupted: bool = False
    #: Rupture events of a run that went on past them: (t in s, [cell ids]) each.
    ruptures: tuple[tuple[float, list[int]], ...] = ()
    #: Lines about results the dataset holds but the user should know (NaN RSW axes, ...);
    #: also printed on stderr as ``missions: warning: ...`` and in the ``warnings`` attribute.
    warnings: tuple[str, ...] = ()
    #: Stop signals (SIGINT, SIGTERM) that came while the dataset was being written: they
    #: were held until it was (docs/faults.md#output-files).
    signals: tuple[str, ...] = ()


#: Studies a scene can run instead of a single time history: ``[analysis] kind`` →
#: "module:class" (imported only when the scene asks for it).
ANALYSES = {
    "cell_inflation": "missions.studies.cell_inflation:CellInflationAnalysis",
    "fold_sweep": "missions.studies.fold:FoldSweep",
    "isede_combinations": "missions.studies.isede:IsedeCombinations",
    "valve_network": "missions.studies.valve_network:ValveNetworkAnalysis",
}


def build_simulation(scene: Scene) -> Simulation:
    """The simulation object a scene calls for.

    ``[analysis]`` scenes run their study, ``[control]`` scenes the shape-control
    loop, ``[orbit]`` scenes the structure coupled to the orbit layer (with ``[control]``
    too, the shape control acts inside that flight:
    :mod:`missions.simulate.shape_control_in_flight`), others the structure alone.
    Each exposes ``static_variables()``, ``solver_settings()``, ``statistics()`` and
    ``run(recorder, on_progress)``.  Only the modules the scene needs are imported.  Every kind follows the
    :class:`missions.simulate.simulation.Simulation` protocol.
    """
    if scene.analysis is not None:
        module, _, name = ANALYSES[scene.analysis.kind].partition(":")
        study: Simulation = getattr(importlib.import_module(module), name)(scene)
        return study
    if scene.control is not None and scene.orbit is None:
        from missions.simulate.control_loop import ControlSimulation
        return ControlSimulation(scene)
    if scene.orbit is not None:
        from missions.simulate.coupling import orbit_simulation
        return orbit_simulation(scene)
    from missions.simulate.simulation import StructureSimulation
    return StructureSimulation(scene)


def check_output_path(output_path: str | os.PathLike[str], scene: Scene,
                      force: bool = False) -> Path:
    """The file the dataset of ``scene`` goes to for ``output_path``, refused before any
    computing if it cannot be written (:func:`missions.output.destination.destination`).

    A folder (existing, or a name ending in ``/``) means ``NAME.nc`` inside it.  A
    :class:`ScenarioError` naming the path: a device, FIFO, link or other non-regular file;
    an existing file that is not a dataset of ours (unless ``force``); one of the scene's
    own files (even with ``force``); a folder that does not exist or cannot be written.
    """
    try:
        path = destination(output_path, force=force, folder_name=f"{scene.name}.nc")
    except RefusedPath as error:
        raise ScenarioError(error.path, (), error.message) from None
    files: tuple[str | Path, ...] = (scene.path, *scene.sources)
    own = {Path(s).resolve() for s in files if not str(s).startswith("--")}
    if path.resolve() in own:
        raise ScenarioError(path, (), "is the scenario file itself; the dataset would overwrite "
                            "it (give a .nc path)")
    return path


@dataclass
class RunOutcome:
    """A run recorded in memory: its samples, the solver settings used (with the
    run's ``statistics``), and whether it reached its end."""

    recorder: Recorder
    settings: dict[str, Any]
    complete: bool
    reason: str | None
    statistics: dict[str, Any] | None
    interrupted: bool = False
    ruptures: tuple[tuple[float, list[int]], ...] = ()
    warnings: tuple[str, ...] = ()

    def dataset(self, scene: Scene) -> xr.Dataset:
        """The run as an :class:`xarray.Dataset`, marked complete or not, its warnings in
        the ``warnings`` attribute."""
        dataset = self.recorder.to_dataset(scene, self.settings, complete=self.complete,
                                           reason=self.reason)
        if self.warnings:
            dataset.attrs["warnings"] = "\n".join(self.warnings)
        return dataset


class WallTimeExceeded(Exception):
    """The run reached its wall-time limit (``max_wall_time``)."""


def _step_text(sim: Simulation | None) -> str:
    """``", step h s"`` of a generalised-α run (the step it would try next), else ``""``."""
    h = getattr(getattr(sim, "integrator", None), "h", None)
    return "" if h is None else f", step {h:.3g} s"


def record_scene(scene: Scene, quiet: bool = True, max_wall_time: float | None = None) -> RunOutcome:
    """Run ``scene`` into a :class:`Recorder` without writing anything.

    Physically impossible requests and failed steps (:class:`StructureError`,
    :class:`OrbitError`) end the run early: the recorder holds every sample
    computed so far and ``complete`` is ``False`` with the ``reason``.  So does
    SIGINT (Ctrl-C) or SIGTERM, with ``reason = "interrupted at t = … s"`` (the
    last sample) and ``interrupted`` set.  ``max_wall_time`` (s, default none) stops a
    run that computes longer, with ``reason = "wall-time limit ..."`` naming the
    simulated time and step reached; the limit is checked between steps
    (docs/faults.md#endless-runs).  Warnings (:attr:`RunOutcome.warnings`, e.g. NaN
    RSW variables, and the scene's own ``warnings``) are printed on stderr as
    ``missions: warning: ...``.
    """
    scene_notes = tuple(getattr(scene, "warnings", ()))
    for line in scene_notes:
        print(f"missions: warning: {line}", file=sys.stderr)
    recorder = Recorder()
    settings: dict[str, Any] = {}
    sim: Simulation | None = None
    complete, reason, interrupted = True, None, False
    try:
        with interruptible() as guard:
            sim = build_simulation(scene)
            for name, array in sim.static_variables().items():
                recorder.add_static(name, array)
            settings = sim.solver_settings()
            started = time.perf_counter()
            with progress(scene.duration, quiet) as bar:
                def on_progress(t: float) -> None:
                    guard.check()
                    bar.update_to(t)
                    if max_wall_time is not None and \
                            time.perf_counter() - started > max_wall_time:
                        raise WallTimeExceeded(f"wall-time limit of {max_wall_time:g} s "
                                               f"reached at t = {t:.6g} s{_step_text(sim)}")
                sim.run(recorder, on_progress)
    except (StructureError, OrbitError, WallTimeExceeded) as error:
        complete, reason = False, str(error)
    except (Interrupted, KeyboardInterrupt):
        times = recorder.times
        complete, interrupted = False, True
        reason = f"interrupted at t = {times[-1]:g} s" if times.size else "interrupted at the start"
    stats = sim.statistics() if sim is not None else None
    ruptures: tuple[tuple[float, list[int]], ...] = ()
    structure = getattr(sim, "structure", None)
    if structure is not None:
        for name, array in rupture_variables(structure.cells).items():
            recorder.add_static(name, array)
        ruptures = tuple(structure.cells.ruptures)
    if stats:
        settings = {**settings, "statistics": stats}
    warnings_of = getattr(sim, "warnings", None)          # the runs with a time history
    notes = tuple(warnings_of()) if warnings_of is not None else ()
    for line in notes:
        print(f"missions: warning: {line}", file=sys.stderr)
    return RunOutcome(recorder, settings, complete, reason, stats, interrupted, ruptures,
                      scene_notes + notes)


def write_outcome(outcome: RunOutcome, path: str | os.PathLike[str], scene: Scene) -> xr.Dataset:
    """Write ``outcome``'s dataset (:meth:`RunOutcome.dataset`) to ``path``
    (:func:`missions.output.dataset.write_dataset`) and return it.  A failed write raises
    :class:`~missions.output.destination.WriteFailed` with ``kept = outcome``: the samples
    stay in memory for another try (``write_outcome(error.kept, other_path, scene)``)."""
    dataset = outcome.dataset(scene)
    try:
        write_dataset(dataset, path)
    except WriteFailed as error:
        error.kept = outcome
        raise
    return dataset


def _record_and_write(scene: Scene, path: Path, quiet: bool, max_wall_time: float | None,
                      ) -> tuple[RunOutcome, xr.Dataset, tuple[str, ...]]:
    """Run ``scene`` and write its dataset to ``path`` with the stop signals held outside
    the run itself: the first SIGINT/SIGTERM stops the run between steps, any later one
    (a second Ctrl-C) waits until the partial dataset is written.  Returns the outcome and
    the dataset written and the signals held."""
    with stop_signals_deferred() as held:
        outcome = record_scene(scene, quiet, max_wall_time)
        dataset = write_outcome(outcome, path, scene)
    return outcome, dataset, tuple(held.received)


#: Asked after a failed write, with its one-line message and the path tried: the path to
#: try next (the same one after freeing space), or None to give up.
Retry = Callable[[str, Path], str | os.PathLike[str] | None]


def run_scene(scene: Scene, output_path: str | os.PathLike[str], quiet: bool = False,
              max_wall_time: float | None = None, force: bool = False,
              retry: Retry | None = None) -> RunResult:
    """Run ``scene`` (:func:`record_scene`) and write its dataset to ``output_path``,
    complete or marked ``complete = "false: <reason>"``.  The path is checked
    before anything is computed (:func:`check_output_path`, ``force`` to overwrite a file
    that is not a dataset of ours).  If the write fails (a full disk), the samples stay in
    memory and ``retry`` is asked where to write them (``missions run`` asks on a
    terminal); without it, or when it gives up, :class:`WriteFailed` is raised."""
    path = check_output_path(output_path, scene, force)
    try:
        outcome, _, signals = _record_and_write(scene, path, quiet, max_wall_time)
    except WriteFailed as failed:
        if retry is None or not isinstance(failed.kept, RunOutcome):
            raise
        outcome, signals, message = failed.kept, (), str(failed)
        while True:
            again = retry(message, path)
            if again is None:
                raise failed from None
            try:
                path = check_output_path(again, scene, force)
                with stop_signals_deferred() as held:
                    write_outcome(outcome, path, scene)
                signals = tuple(held.received)
                break
            except (ScenarioError, WriteFailed) as error:
                message = str(error)
    return RunResult(str(path), outcome.complete, outcome.reason, outcome.statistics,
                     outcome.interrupted, outcome.ruptures, outcome.warnings, signals)


def load_scene(scene: str | os.PathLike[str] | Scene, overrides: Iterable[str] = ()) -> Scene:
    """A validated :class:`~missions.scenario.loading.Scene` from a built-in name
    (``"leo_beam_x"``) or a ``.toml`` path, with ``"KEY=VALUE"`` overrides applied;
    a Scene passed in is returned as it is (``overrides`` must then be empty)."""
    from missions.scenario.loading import Scene
    from missions.scenario.loading import load_scene as load

    _check_type("scene", scene, (str, os.PathLike, Scene), "a built-in scene name (str), a "
                ".toml path or a Scene from missions.load_scene")
    overrides = _check_overrides(overrides)
    if isinstance(scene, Scene):
        if overrides:
            raise ScenarioError(scene.name, (), "overrides apply to a scene name or path; "
                                "pass them to load_scene(name, overrides) instead")
        return scene
    return load(scene, overrides)


def _check_type(argument: str, value: object, expected: tuple[type, ...], text: str) -> None:
    """Refuse ``value`` unless an instance of ``expected``: a TypeError in one sentence."""
    if not isinstance(value, expected):
        raise TypeError(f"{argument}: expected {text}; got {type(value).__name__} {value!r:.60}")


def _check_overrides(overrides: object) -> list[str]:
    """``overrides`` as a list of str; a single str (which would be taken character by
    character) or anything else is a TypeError naming the argument."""
    if isinstance(overrides, str | bytes):
        raise TypeError(f"overrides: expected a list of 'KEY=VALUE' strings, not one string; "
                        f"write overrides=[{overrides!r:.60}]")
    if not isinstance(overrides, Iterable):
        raise TypeError(f"overrides: expected a list of 'KEY=VALUE' strings; got "
                        f"{type(overrides).__name__} {overrides!r:.60}")
    listed = list(overrides)
    for item in listed:
        _check_type("overrides", item, (str,), "'KEY=VALUE' strings in the list")
    return listed


def run(scene: str | os.PathLike[str] | Scene, *, overrides: Iterable[str] = (),
        output: str | os.PathLike[str] | None = None, progress: bool = False,
        force: bool = False) -> xr.Dataset:
    """Run a scene and return its dataset in memory (an :class:`xarray.Dataset`), as
    :func:`open_run` reads it back from the file: ``time`` decoded to ``datetime64``, the
    seconds since the epoch in ``elapsed_time``, the component labels as coordinates.

    A run ended early by a failed step returns what ran, with the attribute
    ``complete = "false: <reason>"`` (as ``missions run``).

    Parameters
    ----------
    scene : str, os.PathLike or Scene
        A built-in scene name, a ``.toml`` path or a loaded scene.
    overrides : list of str
        ``"KEY=VALUE"`` field overrides, as ``missions run --set``.
    output : str or os.PathLike, optional
        Also write the dataset there (netCDF4; a folder means ``NAME.nc`` inside it);
        nothing is written without it.  A failed write raises
        :class:`~missions.output.destination.WriteFailed` whose ``kept`` is the run.
    progress : bool
        Show a progress bar.
    force : bool
        Overwrite ``output`` even if it is a file that is not a dataset of ours.

    Raises
    ------
    TypeError
        An argument of the wrong type (one sentence naming it).
    ScenarioError
        A bad scene, override or output path, before anything is computed.
    """
    if output is not None:
        _check_type("output", output, (str, os.PathLike), "a file path (str or os.PathLike) or None")
    _check_type("progress", progress, (bool,), "True or False")
    _check_type("force", force, (bool,), "True or False")
    scene = load_scene(scene, overrides)
    if output is None:
        return as_read_back(record_scene(scene, quiet=not progress).dataset(scene))
    path = check_output_path(output, scene, force)
    _, dataset, _ = _record_and_write(scene, path, not progress, None)
    return as_read_back(dataset)


def open_run(path: str | os.PathLike[str]) -> xr.Dataset:
    """Open a run dataset written by ``missions run`` with its component labels
    restored as coordinates, so ``ds.node_position.sel(xyz="z")`` works
    (see :func:`missions.output.dataset.restore_labels`).  A file that is missing, not
    netCDF, or from another program is refused with one sentence naming it
    (:class:`missions.output.destination.RefusedPath`, a ``ValueError``)."""
    import xarray as xr

    from missions.output.dataset import restore_labels
    from missions.output.destination import require_dataset

    _check_type("path", path, (str, os.PathLike), "the path (str or os.PathLike) of a dataset")
    require_dataset(path)
    return restore_labels(xr.open_dataset(path, engine="netcdf4"))
