"""The Python entry point of a run (and of ``missions run``): build a scene's
simulation, run it with a progress bar, and write its dataset — complete, or marked incomplete with the reason when the run
ends early (a rupture, a failed step, a collision): what ran is never lost.
"""

from __future__ import annotations

import errno
import importlib
import os
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

from orbit.errors import OrbitError
from structure.errors import StructureError

from missions.output.dataset import Recorder
from missions.scenario.errors import ScenarioError
from missions.run.progress import Interrupted, interruptible, progress
from missions.run.simulation import rupture_variables


@dataclass
class RunResult:
    """Where the dataset went, whether the run reached its end, and if not why."""

    path: str
    complete: bool
    reason: str | None = None
    statistics: dict | None = None
    interrupted: bool = False
    #: Rupture events of a run that went on past them: (t in s, [cell ids]) each.
    ruptures: tuple = ()
    #: Lines about results the dataset holds but the user should know (NaN RSW axes, ...);
    #: also printed on stderr as ``missions: warning: ...`` and in the ``warnings`` attribute.
    warnings: tuple = ()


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


def check_output_path(output_path, scene):
    """Refuse, before any computing, a dataset path that cannot be written.

    A :class:`ScenarioError` naming ``output_path``: a directory, one of the
    scene's own files (it would be overwritten with netCDF), a folder that does
    not exist, or one this user cannot write to.
    """
    path = Path(output_path)
    if path.is_dir():
        raise ScenarioError(path, (), "is a directory; give the dataset a file name such as "
                            f"{path / (scene.name + '.nc')}")
    own = {Path(s).resolve() for s in (scene.path, *scene.sources) if not str(s).startswith("--")}
    if path.resolve() in own:
        raise ScenarioError(path, (), "is the scenario file itself; the dataset would overwrite "
                            "it (give a .nc path)")
    folder = path.resolve().parent
    if not folder.is_dir():
        raise ScenarioError(path, (), f"the folder {folder} does not exist")
    try:                                  # a real write: also a read-only file system
        with tempfile.TemporaryFile(dir=folder):
            pass
        if path.exists() and not os.access(path, os.W_OK):
            raise PermissionError(errno.EACCES, "permission denied")
    except OSError as error:
        raise ScenarioError(path, (), f"cannot write in {folder}: "
                            f"{error.strerror or error}") from None


class WallTimeExceeded(Exception):
    """The run reached its wall-time limit (``run_scene(max_wall_time=...)``)."""


def _step_text(sim):
    """``", step h s"`` of a generalised-α run (the step it would try next), else ``""``."""
    h = getattr(getattr(sim, "integrator", None), "h", None)
    return "" if h is None else f", step {h:.3g} s"


def run_scene(scene, output_path, quiet=False, max_wall_time=None) -> RunResult:
    """Run ``scene`` and write its dataset to ``output_path``.

    The path is checked first (:func:`check_output_path`).  Physically
    impossible requests and failed steps (:class:`StructureError`,
    :class:`OrbitError`) end the run early: the dataset holds every sample
    computed so far and ``complete = "false: <reason>"``.  So does SIGINT
    (Ctrl-C) or SIGTERM, with ``complete = "false: interrupted at t = … s"``
    (the last sample) and ``RunResult.interrupted`` set.  ``max_wall_time`` (s, default
    none) stops a run that computes longer, with ``complete = "false: wall-time limit
    ..."`` naming the simulated time and step reached; the limit is checked between
    steps (docs/faults.md#endless-runs).
    """
    check_output_path(output_path, scene)
    recorder = Recorder()
    settings, sim = {}, None
    complete, reason, interrupted = True, None, False
    try:
        with interruptible() as guard:
            sim = build_simulation(scene)
            for name, array in sim.static_variables().items():
                recorder.add_static(name, array)
            settings = sim.solver_settings()
            started = time.perf_counter()
            with progress(scene.duration, quiet) as bar:
                def on_progress(t):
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
    ruptures = ()
    structure = getattr(sim, "structure", None)
    if structure is not None:
        for name, array in rupture_variables(structure.cells).items():
            recorder.add_static(name, array)
        ruptures = tuple(structure.cells.ruptures)
    if stats:
        settings = {**settings, "statistics": stats}
    recorder.write(output_path, scene, settings, complete=complete, reason=reason)
    notes = tuple(sim.warnings()) if hasattr(sim, "warnings") else ()
    if notes:
        add_attribute(output_path, "warnings", "; ".join(notes))
        for line in notes:
            print(f"missions: warning: {line}", file=sys.stderr)
    return RunResult(str(output_path), complete, reason, stats, interrupted, ruptures, notes)


def add_attribute(path, name, text):
    """Set the global attribute ``name`` of the netCDF file ``path`` to ``text``."""
    import netCDF4

    with netCDF4.Dataset(path, "a") as dataset:
        dataset.setncattr(name, text)
