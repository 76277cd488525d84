"""Accuracy against cost (docs/accuracy.md): ``missions accuracy SCENE``.

A scene runs under a *ladder* of solver settings (:class:`Rung`: a label and
``--set`` overrides) and once under a much tighter *reference* setting. Each
run's node positions ``x_ik`` (node ``i``, output time ``t_k``, m) are compared
with the reference's ``x*_ik``:

``position_max`` = ``max_ik |x_ik - x*_ik|`` (m)
    worst node, worst output time.
``position_rms`` = ``sqrt(mean_ik |x_ik - x*_ik|²)`` (m)
    over all nodes and output times.
``final_shape`` = ``max_i |x_iK - (Q x*_iK + c)|`` (m)
    the final shape after the best rigid fit ``(Q, c)`` of the reference onto the
    run (Kabsch), i.e. the shape error without rigid drift of a free structure.

and its cost: wall time (s, building the structure included), steps and force
evaluations and peak memory. The work–precision table goes to a dataset (dimension
``setting``, :func:`write_study`) or a CSV, to the terminal, and to a PNG plot
(:mod:`missions.studies.work_precision`).

The default ladder (:func:`default_ladder`) spans generalised-α with adaptive
steps at 10, 1, 1/10 and 1/100 of the scene's tolerance and with two fixed
steps, the linear formulation, BDF at two rtol and the explicit RK45/DOP853;
the reference is generalised-α at 1/100 of the tightest tolerance of the ladder
(:func:`default_reference`). A run that exceeds the per-rung wall-time budget is
stopped and reported with the simulated time it reached (explicit methods on a
stiff scene).

The output times are the scene's, refined to at least :data:`MIN_OUTPUTS` over
the duration.
"""

from __future__ import annotations

import contextlib
import csv
import math
import signal
import tempfile
import time as _time
from collections.abc import Callable, Iterable, Iterator
from dataclasses import asdict, dataclass, field
from pathlib import Path
from types import FrameType, SimpleNamespace
from typing import Any

import numpy as np

from missions.scenario.errors import ScenarioError
from missions.scenario.loading import Scene, load_scene
from missions.scenario.toml_writer import dumps_toml
from missions.simulate.simulation import StructureSimulation
from missions.studies import work_precision

MIN_OUTPUTS = 10
#: Scene duration of ``--quick`` (s).
QUICK_DURATION = 1.0
#: Wall-time budget per rung (s): default, and with ``--quick``.
BUDGET, QUICK_BUDGET = 300.0, 5.0

COLUMNS = ("label", "integrator", "formulation", "setting", "wall_time_s", "simulated_s", "steps",
           "force_evaluations", "peak_memory_bytes", "position_max_m", "position_rms_m",
           "final_shape_m", "note")
#: Dataset variables of the table's metrics and counts (row key -> variable name).
DATASET_METRICS = {"position_max_m": "node_position_error_max",
                   "position_rms_m": "node_position_error_rms", "final_shape_m": "final_shape_error",
                   "steps": "accuracy_steps", "force_evaluations": "accuracy_force_evaluations"}


@dataclass(frozen=True)
class Rung:
    """One solver setting of the ladder: a label, ``--set`` overrides and, optionally,
    a wall-time budget of its own (s; default the study's)."""

    label: str
    overrides: tuple[str, ...]
    budget: float | None = None


@dataclass
class Trajectory:
    """Node positions ``x`` (k, n, 3) (m) at times ``t`` (k,) (s) of one run and its cost."""

    t: np.ndarray
    x: np.ndarray
    wall_time: float
    statistics: dict[str, Any]
    solver: dict[str, Any]
    completed: bool = True
    peak_memory: float = float("nan")
    #: Simulated time the run reached (s): its last output time, or for a run its budget
    #: stopped between outputs, how far its integrator got.
    reached: float = 0.0


@dataclass
class Row:
    """A rung's result: its trajectory and errors against the reference (m)."""

    rung: Rung
    trajectory: Trajectory
    errors: dict[str, float] = field(default_factory=dict)
    note: str = ""


@dataclass
class Study:
    """The work–precision study of one scene."""

    scene_name: str
    duration: float
    reference: Row
    rows: list[Row]


class _Positions(work_precision.SamplesOnly):
    """Recorder keeping the node positions at the output times."""

    def __init__(self) -> None:
        self.t: list[float] = []
        self.x: list[np.ndarray] = []

    def record(self, t: float, /, **values: Any) -> None:
        self.t.append(float(t))
        self.x.append(np.array(values["node_position"], dtype=float))


def _alarm(signum: int, frame: FrameType | None) -> None:
    raise work_precision.OverBudget


@contextlib.contextmanager
def wall_time_budget(seconds: float | None) -> Iterator[SimpleNamespace]:
    """Stop the enclosed run after ``seconds`` of wall time (none: no limit).

    Yields a clock whose ``expired`` is true when the budget stopped the run.
    """
    clock = SimpleNamespace(expired=False)
    previous = signal.signal(signal.SIGALRM, _alarm) if seconds else None
    try:
        if seconds:
            signal.setitimer(signal.ITIMER_REAL, seconds)
        yield clock
    except work_precision.OverBudget:
        clock.expired = True
    finally:
        if seconds:
            signal.setitimer(signal.ITIMER_REAL, 0.0)
            signal.signal(signal.SIGALRM, previous)


def run_trajectory(scene: Scene, budget: float | None = None,
                   prepare: Callable[[StructureSimulation], None] | None = None) -> Trajectory:
    """Run ``scene``'s structure (:class:`StructureSimulation`), keeping node positions.

    With a ``budget`` (s of wall time) the run stops when it is spent; the
    trajectory then ends where the run got to and ``completed`` is false.
    ``prepare(sim)``, if given, adjusts the simulation before it runs (e.g. puts
    in another integrator).
    """
    start = _time.perf_counter()
    out = _Positions()
    sim: StructureSimulation | None = None
    with work_precision.peak_memory() as memory, wall_time_budget(budget) as clock:
        sim = StructureSimulation(scene)
        if prepare is not None:
            prepare(sim)
        sim.run(out)
    wall = _time.perf_counter() - start
    stats = sim.statistics() if sim is not None else {}
    solver = {**asdict(scene.solver), "formulation": scene.structure.formulation}
    reached = out.t[-1] if out.t else 0.0
    integrator = getattr(sim, "integrator", None)
    if integrator is not None:
        reached = max(reached, integrator.t, getattr(integrator, "t_reached", 0.0))
    return Trajectory(np.array(out.t), np.array(out.x), wall, stats, solver, not clock.expired,
                      memory.peak, reached)


def rigid_fit(source: np.ndarray, target: np.ndarray) -> np.ndarray:
    """``Q source + c`` (n, 3) for the rotation ``Q`` and shift ``c`` minimising
    ``Σ |Q s_i + c - t_i|²`` (Kabsch 1976, with the reflection excluded)."""
    cs, ct = source.mean(axis=0), target.mean(axis=0)
    H = (source - cs).T @ (target - ct)
    U, _, Vt = np.linalg.svd(H)
    d = np.sign(np.linalg.det(Vt.T @ U.T))
    Q = Vt.T @ np.diag([1.0, 1.0, d]) @ U.T
    fitted: np.ndarray = (source - cs) @ Q.T + ct
    return fitted


def errors(run: Trajectory, reference: Trajectory) -> dict[str, float]:
    """``position_max``, ``position_rms`` and ``final_shape`` (m) of ``run`` against
    ``reference`` over their common output times (module docstring)."""
    k = len(run.t)
    if k == 0 or not np.allclose(run.t, reference.t[:k], rtol=0.0, atol=1e-9):
        raise ValueError(f"output times differ: run {run.t[:3]}... ({k}), reference "
                         f"{reference.t[:3]}... ({len(reference.t)})")
    d = np.linalg.norm(run.x - reference.x[:k], axis=-1)
    shape = np.linalg.norm(run.x[-1] - rigid_fit(reference.x[k - 1], run.x[-1]), axis=-1)
    return {"position_max_m": float(d.max()), "position_rms_m": float(np.sqrt(np.mean(d**2))),
            "final_shape_m": float(shape.max())}


def default_ladder(scene: Scene) -> list[Rung]:
    """Rungs relative to the scene's own ``solver.tolerance`` ``τ`` (m).

    generalised-α adaptive at ``10 τ, τ, τ/10, τ/100``; fixed steps 10 ms and 2 ms, each
    with Newton's stopping test at τ and at τ/100 (a fixed step's error at τ is Newton's);
    the linear formulation at ``τ/100`` (so its error is the model's, not the
    solver's); BDF at rtol 1e-3 and 1e-5; RK45 at rtol 1e-3 (the thesis's
    ode45 default); DOP853 at rtol 1e-6. ``atol = 1e-3 rtol`` (SI units of the
    state: m for positions of structures of metre scale).
    """
    tol = scene.solver.tolerance
    ga = [Rung(f"alpha tol={t:.0e} m", (f"solver.tolerance={t:.3g}",))
          for t in (10 * tol, tol, tol / 10, tol / 100)]
    # A fixed step's Newton still stops at newton_tol × solver.tolerance: at the scene's τ
    # that error, summed over 10³ steps, hides the step's own (docs/accuracy.md); τ/100 not.
    fixed = [Rung(f"alpha h={h * 1e3:g} ms{newton}", ("solver.adaptive=false", f"solver.step={h!r}",
                                                     f"solver.tolerance={t:.3g}"))
             for h in (1e-2, 2e-3) for t, newton in ((tol, ""), (tol / 100, ", Newton at τ/100"))]
    linear = [Rung(f"linear tol={tol / 100:.0e} m", (f"solver.tolerance={tol / 100:.3g}",
                                                    "structure.formulation=linear"))]
    ivp = [Rung(f"{method} rtol={rtol:.0e}", (f"solver.integrator={method}", "solver.adaptive=false",
                                              f"solver.rtol={rtol!r}", f"solver.atol={rtol * 1e-3!r}"))
           for method, rtol in (("BDF", 1e-3), ("BDF", 1e-5), ("RK45", 1e-3), ("DOP853", 1e-6))]
    return ga + fixed + linear + ivp


def default_reference(scene: Scene, ladder: Iterable[Rung]) -> Rung:
    """Generalised-α at 1/100 of the tightest adaptive tolerance of ``ladder`` (or of the
    scene's, when no rung sets one)."""
    tolerances = [float(o.partition("=")[2]) for r in ladder for o in r.overrides
                  if o.startswith("solver.tolerance=")]
    tol = min(tolerances, default=scene.solver.tolerance) / 100
    return Rung(f"reference alpha tol={tol:.0e} m", (f"solver.tolerance={tol:.3g}",))


def shortened(scene: Scene, duration: float, directory: str | Path) -> Path:
    """A scenario file of ``scene`` cut to ``duration`` (s): schedule entries that
    start later are dropped; the output interval is refined to give at least
    :data:`MIN_OUTPUTS` output times."""
    if not 0 < duration <= scene.duration:
        raise ScenarioError("--duration", (), f"expected a time in (0, {scene.duration:g}] s "
                            f"(the scene's duration); found {duration:g} s")
    raw = dict(scene.raw)
    raw["scene"] = dict(raw["scene"], duration=f"{duration!r} s")
    raw["schedule"] = [entry for entry, checked in zip(raw.get("schedule", []), scene.schedule, strict=False)
                       if checked.start < duration]
    interval = scene.output.interval
    if interval is None or duration / interval < MIN_OUTPUTS:
        raw["output"] = dict(raw.get("output", {}), interval=f"{duration / MIN_OUTPUTS!r} s")
    path = Path(directory) / f"{scene.name}.toml"
    path.write_text(dumps_toml(raw, comment=f"{scene.name}, first {duration:g} s (accuracy study)"))
    return path


def quick_limits(quick: bool, duration: float | None, budget: float | None, full: float,
                 short: float) -> tuple[float | None, float | None]:
    """The study's duration (s) and per-rung wall-time budget (s) under ``--quick``: the
    duration (``duration``, else the scene's ``full``) cut to at most ``short`` and the budget,
    unless given, :data:`QUICK_BUDGET`; without ``quick`` both unchanged.  Every
    ``missions accuracy`` study (structure, orbit, control) shortens itself so."""
    if not quick:
        return duration, budget
    return min(duration or full, short), budget or QUICK_BUDGET


def _setting(solver: dict[str, Any]) -> str:
    if solver["integrator"] == "generalized-alpha":
        return (f"tolerance {solver['tolerance']:g} m" if solver["adaptive"]
                else f"step {solver['step']:g} s")
    return f"rtol {solver['rtol']:g}, atol {solver['atol']:g}"


def run_study(name_or_path: str | Path, overrides: Iterable[str] = (),
              duration: float | None = None, quick: bool = False,
              ladder: Iterable[Rung] | None = None, reference: Rung | None = None,
              budget: float | None = None,
              on_rung: Callable[[Row], None] = lambda row: None) -> Study:
    """Run the ladder and the reference on a scene and measure the errors.

    ``overrides`` apply to every run (``--set``); ``duration`` (s) cuts the scene
    (:func:`shortened`); ``quick`` cuts it to at most :data:`QUICK_DURATION` and
    uses :data:`QUICK_BUDGET`; ``on_rung(row)`` is called after each run.
    """
    overrides = tuple(overrides)
    base = load_scene(name_or_path, overrides)
    for section in ("analysis", "control", "orbit"):
        if getattr(base, section) is not None:
            raise ScenarioError(base.path, (section,), "the accuracy study runs the structure "
                                "alone; remove this section or use a structure-only scene")
    duration, budget = quick_limits(quick, duration, budget, base.duration, QUICK_DURATION)
    budget = budget or BUDGET
    ladder = list(ladder) if ladder is not None else default_ladder(base)
    reference = reference or default_reference(base, ladder)
    study_duration = duration or base.duration
    with tempfile.TemporaryDirectory() as directory:
        path = shortened(base, study_duration, directory)
        ref_traj = run_trajectory(load_scene(path, reference.overrides))
        ref_row = Row(reference, ref_traj, errors(ref_traj, ref_traj), "reference")
        on_rung(ref_row)
        rows = []
        for rung in ladder:
            allowed = rung.budget or budget
            traj = run_trajectory(load_scene(path, rung.overrides), allowed)
            row = Row(rung, traj)
            if traj.completed:
                row.errors = errors(traj, ref_traj)
            else:
                projected = (f"projected {traj.wall_time * study_duration / traj.reached:.3g} s"
                             if traj.reached > 0 else "no step completed")
                row.note = (f"stopped by the {allowed:g} s budget at t = {traj.reached:.3g} s; "
                            f"{projected}")
            rows.append(row)
            on_rung(row)
    return Study(base.name, study_duration, ref_row, rows)


def table(study: Study) -> list[dict[str, Any]]:
    """The work–precision table: one dict per run (reference first), keys :data:`COLUMNS`."""
    out = []
    for row in [study.reference, *study.rows]:
        tr = row.trajectory
        entry = {"label": row.rung.label, "integrator": tr.solver["integrator"],
                 "formulation": tr.solver["formulation"], "setting": _setting(tr.solver),
                 "wall_time_s": tr.wall_time, "simulated_s": tr.reached,
                 "steps": tr.statistics.get("steps", 0),
                 "force_evaluations": tr.statistics.get("force_evaluations", 0),
                 "peak_memory_bytes": tr.peak_memory, "note": row.note}
        for key in ("position_max_m", "position_rms_m", "final_shape_m"):
            entry[key] = row.errors.get(key, math.nan)
        out.append(entry)
    return out


def write_csv(study: Study, path: str | Path) -> None:
    """Write :func:`table` as CSV, columns :data:`COLUMNS` (read by ``missions report``)."""
    with open(path, "w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=COLUMNS)
        writer.writeheader()
        writer.writerows(table(study))


def write_study(study: Study, scene: Scene, path: str | Path) -> str:
    """Write the table as a netCDF dataset (dimension ``setting``); returns the path."""
    rows = [dict(e, projected_wall_time_s=e["wall_time_s"] * study.duration / e["simulated_s"]
                 if e["simulated_s"] > 0 else math.inf) for e in table(study)]
    return work_precision.write_setting_dataset(
        rows, DATASET_METRICS, scene, path,
        {"integrator": "accuracy_integrator", "formulation": "accuracy_formulation"})


#: The markdown table's columns (header, row key, format of missions.studies.work_precision).
TABLE_COLUMNS = [("run", "label", "text"), ("wall (s)", "wall_time_s", "time"),
                 ("steps", "steps", "text"), ("f evals", "force_evaluations", "text"),
                 ("peak MB", "peak_memory_bytes", "memory"), ("pos max (m)", "position_max_m", "error"),
                 ("pos RMS (m)", "position_rms_m", "error"),
                 ("final shape (m)", "final_shape_m", "error"), ("note", "note", "text")]


def format_table(study: Study) -> str:
    """The table as markdown (what the terminal shows and docs/accuracy.md holds)."""
    return work_precision.markdown_table(
        f"{study.scene_name}, first {study.duration:g} s; errors against "
        f"{study.reference.rung.label}", table(study), TABLE_COLUMNS)


def plot(study: Study, path: str) -> str:
    """Work–precision plot (wall time against ``position_max``, one curve per integrator
    and formulation) as PNG; returns the line ``wrote PATH``."""
    return work_precision.plot_work_precision(
        table(study), "position_max_m", "max node position error (m)",
        lambda e: " ".join(dict.fromkeys((e["integrator"], e["formulation"]))),
        f"{study.scene_name}, first {study.duration:g} s", path)
