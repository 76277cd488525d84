"""Accuracy against cost of orbit-coupled scenes: ``missions accuracy`` on a scene with
``[orbit]`` (docs/accuracy.md, "Orbit-coupled scenes").

Each rung (:class:`missions.studies.accuracy.Rung`: ``--set`` overrides, among them
``solver.coupling_scheme``, ``orbit.integrator`` or ``structure.mechanics.mass``) runs the scene's
:class:`missions.simulate.coupling.OrbitSimulation`; a :class:`ThesisRung` runs the thesis's
configuration instead (:mod:`missions.studies.thesis_beam`).  Against the reference run,
over the common output times t_k:

``com_position_error`` = ``max_k |R_k − R*_k|`` (m)
    the centre of mass, orbit frame.
``attitude_error`` = ``max_k 2 acos|q_k · q*_k|`` (deg)
    the angle of the rotation between the best-fit attitudes (Horn 1987 quaternions
    of ``attitude_quaternion``).
``shadow_event_time_error`` = ``max_e |t_e − t*_e|`` (s)
    over the shadow events (face, kind) both runs located; NaN if none.
``srp_impulse_error`` = ``|∫F dt − ∫F* dt|`` (N s)
    of the recorded total SRP force, trapezoidal over the output times (zero for a run
    without SRP); NaN when neither has SRP.

A rung stopped by its wall-time budget reports the simulated time it reached and
the wall time projected from its measured rate, ``wall · duration / reached``.
"""

from __future__ import annotations

import math
import time as _time
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from missions.scenario.loading import Scene, load_scene
from missions.simulate.orbit_scene import default_coupling_step
from missions.studies import thesis_beam, work_precision
from missions.studies.accuracy import BUDGET, Rung, quick_limits
from structure.mechanics.mass import ACCURATE_MASS_MODEL, LumpedMass

#: Metrics of the orbit study (dataset variable name -> unit).
METRICS = {"com_position_error": "m", "attitude_error": "deg",
           "shadow_event_time_error": "s", "srp_impulse_error": "N s"}

#: ``--quick``: the study covers at most this many of the scene's coupling steps.
QUICK_COUPLING_STEPS = 5


@dataclass(frozen=True)
class ThesisRung:
    """The thesis's configuration as a rung: the scene's reduced point-mass beam in
    absolute coordinates under RK45 at ``rtol`` (:mod:`missions.studies.thesis_beam`)."""

    label: str
    rtol: float = thesis_beam.THESIS_RTOL
    budget: float | None = None
    overrides: tuple[str, ...] = ()

    def trajectory(self, scene: Scene, budget: float | None, times: np.ndarray) -> OrbitTrajectory:
        """Its COM and attitude at the output ``times`` (s) within ``budget`` s of wall time."""
        start = _time.perf_counter()
        p, m = thesis_beam.reduced_beam(scene)
        x0, v0, gm = thesis_beam.initial_absolute_state(scene, p)
        t, com, q, completed, _ = thesis_beam.absolute_rk45_run(x0, v0, m, gm, times, self.rtol,
                                                                budget=budget)
        return OrbitTrajectory(t, com, q, None, {}, _time.perf_counter() - start, completed,
                               f"RK45 rtol {self.rtol:g}, absolute", "RK45")


@dataclass
class OrbitTrajectory:
    """The sampled COM, attitude and SRP force of one run, its events and its cost."""

    t: np.ndarray
    com: np.ndarray
    quaternion: np.ndarray
    srp: np.ndarray | None
    #: Shadow events: (face, kind) -> time (s).
    events: dict[tuple[int, str], float]
    wall_time: float
    completed: bool
    scheme: str = ""
    integrator: str = ""

    @property
    def reached(self) -> float:
        """The last output time reached (s), 0 before the first."""
        return float(self.t[-1]) if len(self.t) else 0.0


#: A rung of the orbit ladder: ``--set`` overrides, or the thesis's configuration.
OrbitRung = Rung | ThesisRung


class _Samples(work_precision.SamplesOnly):
    """Recorder keeping what the orbit metrics need."""

    def __init__(self) -> None:
        self.t: list[float] = []
        self.com: list[np.ndarray] = []
        self.q: list[np.ndarray] = []
        self.srp: list[np.ndarray] = []

    def record(self, t: float, /, **values: Any) -> None:
        self.t.append(float(t))
        self.com.append(np.array(values["com_position"], float))
        self.q.append(np.array(values["attitude_quaternion"], float))
        if values.get("srp_force") is not None:
            self.srp.append(np.array(values["srp_force"], float))


def run_orbit_trajectory(scene: Scene, budget: float | None = None) -> OrbitTrajectory:
    """Run ``scene`` coupled to its orbit, within ``budget`` s of wall time.

    The budget is checked after each coupling interval (not by a signal, which could
    fall inside REBOUND's force callback).
    """
    from missions.simulate.coupling import OrbitSimulation

    start = _time.perf_counter()
    check = work_precision.budget_check(budget)
    out, completed = _Samples(), True
    sim = OrbitSimulation(scene)
    try:
        sim.run(out, check)
    except work_precision.OverBudget:
        completed = False
    events = {(f, k): t for t, f, k in sim.coupling.shadow_events}
    return OrbitTrajectory(np.array(out.t), np.array(out.com), np.array(out.q),
                           np.array(out.srp) if out.srp else None, events,
                           _time.perf_counter() - start, completed, sim.coupling.scheme,
                           sim.coupling.orbit.integrator)


def orbit_errors(run: OrbitTrajectory, reference: OrbitTrajectory) -> dict[str, float]:
    """The metrics of :data:`METRICS` of ``run`` against ``reference`` (module docstring)."""
    k = len(run.t)
    if k == 0 or not np.allclose(run.t, reference.t[:k], rtol=0.0, atol=1e-9):
        raise ValueError("output times differ between the run and the reference")
    dot = np.abs(np.einsum("ki,ki->k", run.quaternion, reference.quaternion[:k]))
    common = run.events.keys() & reference.events.keys()
    out = {"com_position_error": float(np.linalg.norm(run.com - reference.com[:k], axis=1).max()),
           "attitude_error": float(np.degrees(2.0 * np.arccos(np.minimum(dot, 1.0))).max()),
           "shadow_event_time_error": max((abs(run.events[e] - reference.events[e])
                                           for e in common), default=math.nan),
           "srp_impulse_error": math.nan}
    if (run.srp is not None or reference.srp is not None) and k > 1:
        impulse = [np.zeros(3) if f is None else np.trapezoid(f[:k], run.t, axis=0)
                   for f in (run.srp, reference.srp)]       # no SRP: no impulse
        out["srp_impulse_error"] = float(np.linalg.norm(impulse[0] - impulse[1]))
    return out


def default_orbit_ladder(scene: Scene) -> list[OrbitRung]:
    """Rungs relative to the scene's coupling step h and tolerance τ (docs/accuracy.md):

    coupling steps 2h, h, h/2, h/4 under the scene's scheme; at h: the ``constant``
    scheme, tolerances 10τ and τ/10, the WHFast orbit integrator at steps h and h/10, the
    other mass model (the accurate one if the scene uses another, else the lumped one);
    and, for a beam (a single row of cells) under point gravity, the thesis's
    configuration (:class:`ThesisRung`, RK45 at rtol 1e-3 on absolute coordinates).
    """
    h, tol = default_coupling_step(scene), scene.solver.tolerance

    def step(c: float) -> str:
        return f'solver.coupling_step="{c!r} s"'

    mass = (ACCURATE_MASS_MODEL if scene.structure.mass != ACCURATE_MASS_MODEL
            else LumpedMass.name)
    rungs: list[OrbitRung] = [Rung(f"coupling {c:g} s", (step(c),)) for c in (2 * h, h, h / 2, h / 4)]
    rungs.append(Rung(f"coupling {h:g} s, constant force",
                      (step(h), 'solver.coupling_scheme="constant"')))
    rungs += [Rung(f"coupling {h:g} s, tolerance {t:.0e} m", (step(h), f"solver.tolerance={t!r}"))
              for t in (10 * tol, tol / 10)]
    rungs += [Rung(f"coupling {h:g} s, WHFast step {d:g} s",
                   (step(h), 'orbit.integrator="whfast"', f'orbit.integrator_step="{d!r} s"'))
              for d in (h, h / 10)]
    rungs.append(Rung(f"coupling {h:g} s, {mass} mass", (step(h), f'structure.mass="{mass}"')))
    if thesis_beam.is_row_of_cells(scene) and scene.effects.gravity == "point":
        rungs.append(ThesisRung("thesis: point-mass beam, absolute coordinates, RK45 rtol 1e-3"))
    return rungs


def default_orbit_reference(scene: Scene) -> Rung:
    """The scene's scheme at 1/10 of the scene's coupling step and 1/10 of its tolerance."""
    h, tol = default_coupling_step(scene) / 10.0, scene.solver.tolerance / 10.0
    return Rung(f"reference coupling {h:g} s, tolerance {tol:.0e} m",
                (f'solver.coupling_step="{h!r} s"', f"solver.tolerance={tol!r}"))


def _trajectory(rung: OrbitRung, name_or_path: str | Path, overrides: Sequence[str],
                budget: float | None, times: np.ndarray | None) -> OrbitTrajectory:
    """The run of one rung: the coupled simulation under its overrides, or the thesis's."""
    scene = load_scene(name_or_path, [*overrides, *rung.overrides])
    if isinstance(rung, ThesisRung):
        if times is None:
            raise ValueError("the thesis's rung needs the reference's output times")
        return rung.trajectory(scene, budget, times)
    return run_orbit_trajectory(scene, budget)


def run_orbit_study(name_or_path: str | Path, overrides: Iterable[str] = (),
                    duration: float | None = None, ladder: Iterable[OrbitRung] | None = None,
                    reference: OrbitRung | None = None, budget: float | None = None,
                    on_rung: Callable[[dict[str, Any]], None] = lambda row: None,
                    quick: bool = False) -> list[dict[str, Any]]:
    """Run the reference and the ladder; one row dict per run (reference first) with the
    label, scheme, orbit integrator, wall and simulated time, projected wall time, note
    and metrics.  ``quick`` cuts the study to :data:`QUICK_COUPLING_STEPS` coupling steps
    with the quick budget (:func:`missions.studies.accuracy.quick_limits`)."""
    overrides = tuple(overrides)
    if quick:
        full = load_scene(name_or_path, overrides)
        duration, budget = quick_limits(True, duration, budget, full.duration,
                                        QUICK_COUPLING_STEPS * default_coupling_step(full))
    if duration is not None:
        overrides += (f'scene.duration="{duration!r} s"',)
    base = load_scene(name_or_path, overrides)
    ladder = list(ladder) if ladder is not None else default_orbit_ladder(base)
    reference = reference or default_orbit_reference(base)
    with work_precision.peak_memory() as ref_memory:
        ref = _trajectory(reference, name_or_path, overrides, None, None)
    rows = []
    for rung, limit in [(reference, None), *((r, r.budget or budget or BUDGET) for r in ladder)]:
        if rung is reference:
            traj, memory = ref, ref_memory
        else:
            with work_precision.peak_memory() as memory:
                traj = _trajectory(rung, name_or_path, overrides, limit, ref.t)
        row = {"label": rung.label, "scheme": traj.scheme, "orbit_integrator": traj.integrator,
               "wall_time_s": traj.wall_time, "peak_memory_bytes": memory.peak,
               "simulated_s": traj.reached, "projected_wall_time_s": traj.wall_time,
               "note": "reference" if rung is reference else "",
               **dict.fromkeys(METRICS, math.nan)}
        if traj.completed:
            row.update(orbit_errors(traj, ref))
        else:
            row["projected_wall_time_s"] = (traj.wall_time * base.duration / traj.reached
                                            if traj.reached > 0 else math.inf)
            row["note"] = (f"stopped by the {limit:g} s budget at t = {traj.reached:g} s; "
                           f"projected {row['projected_wall_time_s']:.3g} s")
        rows.append(row)
        on_rung(row)
    return rows


def cheapest(rows: Sequence[dict[str, Any]], metric: str, limit: float, scene_name: str) -> str:
    """One line: the cheapest completed rung (and its scheme) whose ``metric`` is at most
    ``limit`` (:func:`missions.studies.work_precision.cheapest`)."""
    return work_precision.cheapest(rows, metric, METRICS[metric], limit, scene_name,
                                   lambda r: f"{r['label']} ({r['scheme']})")


def write_study(rows: Sequence[dict[str, Any]], scene: Scene, path: str | Path) -> str:
    """Write the rows as a netCDF dataset (dimension ``setting``); returns the path."""
    return work_precision.write_setting_dataset(rows, list(METRICS), scene, path,
                                                {"scheme": "accuracy_coupling_scheme",
                                                 "orbit_integrator": "accuracy_integrator"})


#: The markdown table's columns (header, row key, format of missions.studies.work_precision).
TABLE_COLUMNS = [("run", "label", "text"), ("scheme", "scheme", "text"),
                 ("orbit", "orbit_integrator", "text"),
                 ("wall (s)", "wall_time_s", "time"), ("peak MB", "peak_memory_bytes", "memory"),
                 ("COM (m)", "com_position_error", "error"),
                 ("attitude (deg)", "attitude_error", "error"),
                 ("shadow events (s)", "shadow_event_time_error", "error"),
                 ("SRP impulse (N s)", "srp_impulse_error", "error"), ("note", "note", "text")]


def format_rows(rows: Sequence[dict[str, Any]], scene_name: str) -> str:
    """The rows as a markdown table."""
    return work_precision.markdown_table(f"{scene_name}: errors against {rows[0]['label']}",
                                         rows, TABLE_COLUMNS)


def plot_rows(rows: Sequence[dict[str, Any]], scene_name: str, path: str) -> str:
    """Work–precision plot: COM error against wall time, log–log, one curve per coupling
    scheme and orbit integrator."""
    return work_precision.plot_work_precision(
        rows, "com_position_error", "max COM position error (m)",
        lambda r: r["scheme"] if r["orbit_integrator"] == "RK45"
        else f"{r['scheme']}, {r['orbit_integrator']}", scene_name, path,
        "coupling scheme, orbit integrator")


def _cheapest_com(rows: Sequence[dict[str, Any]], limit: float, scene_name: str) -> str:
    return cheapest(rows, "com_position_error", limit, scene_name)


#: ``missions accuracy`` on an orbit scene (:func:`missions.studies.work_precision.run_and_present`),
#: ``--com-error`` the COM error of the cheapest setting it prints.
STUDY = work_precision.RowStudy(run_orbit_study, format_rows, write_study, plot_rows, _cheapest_com,
                                "--com-error")
