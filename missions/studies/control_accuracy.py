"""Accuracy against cost of shape-control scenes: ``missions accuracy`` on a scene with
``[control]`` (docs/accuracy.md, "Control scenes").

Each rung (:class:`ControlRung`: ``--set`` overrides and, for static settling, the Newton
tolerance of the settles) runs the scene's control loop
(:class:`missions.simulate.control_loop.ControlSimulation`); at the last cycle ``K``, against
the reference run (starred):

``final_shape_error`` = ``max_i |x_iK − (Q x*_iK + c)|`` (m)
    node positions after the best rigid fit ``(Q, c)`` of the reference onto the run
    (:func:`missions.studies.accuracy.rigid_fit`, Kabsch 1976).
``target_shape_error`` = ``max_j |e_jK|`` (m)
    the control error left at the end: the largest distance along z of a top face centre
    from the target surface (``control_error``, docs/control.md) — the residual of the
    control, compared across rungs, not against the reference.
``focal_spot_rms`` (m), ``focal_spot_error`` = ``|ρ_K − ρ*_K|`` (m)
    ``ρ`` the RMS radius of the reflected face-centre rays at their best focus
    (``ray_best_focus_rms`` of :mod:`missions.output.optics`) and its error.
``cycles_to_settle``
    the first cycle ``n`` after which ``E_m = max_j |e_jm|`` stays within the band
    ``|E_m − E_K| ≤ β |E_0 − E_K|`` for every ``m ≥ n``, with β = :data:`SETTLING_BAND`
    (the 2 % settling-time criterion of a step response, Ogata 2010, "Modern Control
    Engineering", 5th ed., transient-response specifications).  A band around the final
    value alone (e.g. 1.05 E_K) would not do: the PID's error falls geometrically to the
    end, so such a band is entered only in the last cycles of any run.

Static settling solves each cycle's equilibrium by Newton (tolerance relative to the
largest edge, ``static_tolerance``): ``solver.tolerance`` does not reach it, so the static
rungs vary that tolerance; dynamic settling integrates each period with adaptive
generalised-α at ``solver.tolerance``.  The default reference is dynamic settling (the
faithful one: the gas step excites vibrations the next measurement sees) at 1/1000 of the
scene's tolerance τ, and a rung at τ/500 measures its own error (doubling the tolerance).
Not τ/100: on a 3 × 3 × 2 dish (6 cycles, against τ/10⁵) the dynamic final-shape error
falls only 3–4× per decade of tolerance below τ/10 (2.7e-6 m at τ/100, 7.7e-7 m at τ/1000),
so a reference at τ/100 is no better than the rungs it judges (docs/accuracy.md).

A rung stopped by its wall-time budget (checked after each cycle) reports the simulated
time it reached and the wall time projected to the last cycle, ``wall · K / cycles``.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from missions.scenario.errors import ScenarioError
from missions.scenario.loading import Scene, load_scene
from missions.scenario.sections import ControlSection
from missions.simulate.control_loop import DEFAULT_PERIOD, STATIC_TOL
from missions.studies import work_precision
from missions.studies.accuracy import BUDGET, Rung, quick_limits, rigid_fit

#: Metrics of the control study (row key -> dataset variable name, unit).
METRICS = {"final_shape_error": ("final_shape_error", "m"),
           "target_shape_error": ("control_target_error", "m"),
           "focal_spot_rms": ("control_focal_spot_rms", "m"),
           "focal_spot_error": ("control_focal_spot_error", "m"),
           "cycles_to_settle": ("control_cycles_to_settle", "1")}

#: ``--quick``: the study covers at most this many control cycles.
QUICK_CYCLES = 3

#: Settling band β of :func:`cycles_to_settle`: the 2 % criterion (Ogata 2010).
SETTLING_BAND = 0.02

#: Newton tolerances (relative to the largest edge) of the static rungs.
STATIC_TOLERANCES = (1e4 * STATIC_TOL, 1e2 * STATIC_TOL, STATIC_TOL, 1e-2 * STATIC_TOL)

#: Tolerance of the reference, and of its check, as fractions of the scene's.
REFERENCE_TOLERANCE, REFERENCE_CHECK = 1e-3, 2e-3


@dataclass(frozen=True)
class ControlRung:
    """A rung of the control ladder: ``--set`` overrides and the Newton tolerance of the
    static settles."""

    rung: Rung
    static_tolerance: float = STATIC_TOL

    @property
    def label(self) -> str:
        """The rung's label."""
        return self.rung.label


@dataclass
class ControlTrajectory:
    """Per cycle the largest control error (m); at the last cycle reached the node
    positions (n, 3) (m) and the ray spot's RMS radius (m); the cycle times (s)."""

    t: np.ndarray
    target_error: np.ndarray
    final_x: np.ndarray | None
    focal_spot_rms: float
    completed: bool

    @property
    def reached(self) -> float:
        """The last cycle time reached (s), 0 before the first."""
        return float(self.t[-1]) if len(self.t) else 0.0


class _Samples(work_precision.SamplesOnly):
    """Recorder keeping what the control metrics need."""

    def __init__(self) -> None:
        self.t: list[float] = []
        self.error: list[float] = []
        self.x: np.ndarray | None = None
        self.spot = math.nan

    def record(self, t: float, /, **values: Any) -> None:
        self.t.append(float(t))
        self.error.append(float(np.nanmax(np.abs(values["control_error"]))))
        self.x = np.array(values["node_position"], float)
        self.spot = float(values["ray_best_focus_rms"])


def _control(scene: Scene) -> ControlSection:
    """The scene's ``[control]`` section; a :class:`ScenarioError` if it has none."""
    if scene.control is None:
        raise ScenarioError(scene.path, ("control",), "the control accuracy study needs a "
                            "[control] section")
    return scene.control


def run_control_trajectory(scene: Scene, static_tolerance: float = STATIC_TOL,
                           budget: float | None = None) -> ControlTrajectory:
    """Run ``scene``'s control loop within ``budget`` s of wall time (checked after each
    cycle, so a cycle under way is finished)."""
    from missions.simulate.control_loop import ControlSimulation

    check = work_precision.budget_check(budget)
    out, completed = _Samples(), True
    try:
        ControlSimulation(scene, static_tolerance).run(out, check)
    except work_precision.OverBudget:
        completed = False
    return ControlTrajectory(np.array(out.t), np.array(out.error), out.x, out.spot, completed)


def cycles_to_settle(errors: ArrayLike, band: float = SETTLING_BAND) -> int:
    """The first cycle ``n`` with ``|E_m − E_K| ≤ band·|E_0 − E_K|`` for all ``m ≥ n``,
    ``E`` (K + 1,) the error per cycle (module docstring)."""
    e = np.asarray(errors, float)
    outside = np.flatnonzero(np.abs(e - e[-1]) > band * abs(e[0] - e[-1]))
    return int(outside[-1] + 1) if outside.size else 0


def control_errors(run: ControlTrajectory, reference: ControlTrajectory) -> dict[str, float]:
    """The metrics of :data:`METRICS` of a completed ``run`` against ``reference``."""
    if len(run.t) != len(reference.t) or not np.allclose(run.t, reference.t, rtol=0.0, atol=1e-9):
        raise ValueError("cycle times differ between the run and the reference")
    if run.final_x is None or reference.final_x is None:
        raise ValueError("a run without a cycle has no final shape")
    fitted = rigid_fit(reference.final_x, run.final_x)
    return {"final_shape_error": float(np.linalg.norm(run.final_x - fitted, axis=1).max()),
            "target_shape_error": float(run.target_error[-1]),
            "focal_spot_rms": run.focal_spot_rms,
            "focal_spot_error": abs(run.focal_spot_rms - reference.focal_spot_rms),
            "cycles_to_settle": float(cycles_to_settle(run.target_error))}


def _dynamic(tolerance: float, label: str | None = None) -> ControlRung:
    return ControlRung(Rung(label or f"dynamic tol={tolerance:.0e} m",
                            ("control.settle=dynamic", f"solver.tolerance={tolerance!r}")))


def default_control_ladder(scene: Scene) -> list[ControlRung]:
    """Static settling at the Newton tolerances :data:`STATIC_TOLERANCES`; dynamic settling
    at ``10τ, τ, τ/10, τ/100`` (τ the scene's ``solver.tolerance``) and at twice the
    reference's tolerance (:data:`REFERENCE_CHECK`: its error measures the reference's)."""
    tol = scene.solver.tolerance
    static = [ControlRung(Rung(f"static newton {s:.0e}", ("control.settle=static",)), s)
              for s in STATIC_TOLERANCES]
    check = REFERENCE_CHECK * tol
    return static + [_dynamic(t) for t in (10 * tol, tol, tol / 10, tol / 100)] + [
        _dynamic(check, f"dynamic tol={check:.0e} m (reference check)")]


def default_control_reference(scene: Scene) -> ControlRung:
    """Dynamic settling at :data:`REFERENCE_TOLERANCE` of the scene's tolerance."""
    tol = REFERENCE_TOLERANCE * scene.solver.tolerance
    return _dynamic(tol, f"reference dynamic tol={tol:.0e} m")


def cycle_overrides(scene: Scene, duration: float) -> tuple[str, ...]:
    """``--set`` overrides that cut the loop to the cycles within ``duration`` (s)."""
    period = _control(scene).period or DEFAULT_PERIOD
    cycles = max(1, round(duration / period))
    return (f"control.cycles={cycles}", f'scene.duration="{cycles * period!r} s"')


def run_control_study(name_or_path: str | Path, overrides: Iterable[str] = (),
                      duration: float | None = None, ladder: Iterable[ControlRung] | None = None,
                      reference: ControlRung | None = None, budget: float | None = None,
                      on_rung: Callable[[dict[str, Any]], None] = lambda row: None,
                      quick: bool = False) -> list[dict[str, Any]]:
    """Run the reference and the ladder; one row dict per run (reference first) with the
    label, settle mode, wall and simulated time, projected wall time, peak memory, note and
    metrics.  ``duration`` (s) keeps the cycles within it (:func:`cycle_overrides`);
    ``quick`` cuts the study to :data:`QUICK_CYCLES` cycles with the quick budget
    (:func:`missions.studies.accuracy.quick_limits`)."""
    overrides = tuple(overrides)
    base = load_scene(name_or_path, overrides)
    duration, budget = quick_limits(quick, duration, budget, base.duration,
                                    QUICK_CYCLES * (_control(base).period or DEFAULT_PERIOD))
    if duration is not None:
        overrides += cycle_overrides(base, duration)
        base = load_scene(name_or_path, overrides)
    ladder = list(ladder) if ladder is not None else default_control_ladder(base)
    reference = reference or default_control_reference(base)
    cycles = _control(base).cycles
    rows: list[dict[str, Any]] = []
    ref: ControlTrajectory | None = None
    for rung in [reference, *ladder]:
        limit = None if rung is reference else rung.rung.budget or budget or BUDGET
        scene = load_scene(name_or_path, [*overrides, *rung.rung.overrides])
        traj, row = work_precision.measured_row(
            rung.label, functools.partial(run_control_trajectory, scene, rung.static_tolerance,
                                          limit),
            "reference" if rung is reference else "")
        ref = ref or traj
        row.update(settle=_control(scene).settle, simulated_s=traj.reached,
                   projected_wall_time_s=row["wall_time_s"], **dict.fromkeys(METRICS, math.nan))
        if traj.completed:
            row.update(control_errors(traj, ref))
        else:
            done = len(traj.t) - 1
            row["projected_wall_time_s"] = (row["wall_time_s"] * cycles / done if done > 0
                                            else math.inf)
            row["note"] = (f"stopped by the {limit:g} s budget at t = {traj.reached:g} s; "
                           f"projected {row['projected_wall_time_s']:.3g} s")
        rows.append(row)
        on_rung(row)
    return rows


def cheapest(rows: Sequence[dict[str, Any]], limit: float, scene_name: str,
             metric: str = "final_shape_error") -> str:
    """One line: the cheapest completed rung whose ``metric`` is at most ``limit`` (m)
    (:func:`missions.studies.work_precision.cheapest`)."""
    return work_precision.cheapest(rows, metric, METRICS[metric][1], limit, scene_name,
                                   lambda r: f"{r['label']} ({r['settle']})")


def write_study(rows: Sequence[dict[str, Any]], scene: Scene, path: str | Path) -> str:
    """Write the rows as a netCDF dataset (dimension ``setting``); returns the path."""
    return work_precision.write_setting_dataset(
        rows, {key: name for key, (name, _) in METRICS.items()}, scene, path,
        {"settle": "accuracy_settle"})


#: The markdown table's columns (header, row key, format of missions.studies.work_precision).
TABLE_COLUMNS = [("run", "label", "text"), ("wall (s)", "wall_time_s", "time"),
                 ("peak MB", "peak_memory_bytes", "memory"),
                 ("final shape (m)", "final_shape_error", "error"),
                 ("to target (m)", "target_shape_error", "error"),
                 ("spot RMS (m)", "focal_spot_rms", "error"),
                 ("spot error (m)", "focal_spot_error", "error"),
                 ("cycles to settle", "cycles_to_settle", "cycles"), ("note", "note", "text")]


def format_rows(rows: Sequence[dict[str, Any]], scene_name: str) -> str:
    """The rows as a markdown table (cycles to settle as integers)."""
    shown = [dict(r, cycles=("—" if math.isnan(r["cycles_to_settle"])
                             else f"{r['cycles_to_settle']:.0f}")) for r in rows]
    columns = [(h, "cycles", "text") if kind == "cycles" else (h, key, kind)
               for h, key, kind in TABLE_COLUMNS]
    return work_precision.markdown_table(f"{scene_name}: errors against {rows[0]['label']}",
                                         shown, columns)


def plot_rows(rows: Sequence[dict[str, Any]], scene_name: str, path: str) -> str:
    """Work–precision plot: final shape error against wall time, log–log, one curve per
    settle mode."""
    return work_precision.plot_work_precision(rows, "final_shape_error",
                                              "final shape error (m)", lambda r: r["settle"],
                                              scene_name, path, "settle")


#: ``missions accuracy`` on a control scene (:func:`missions.studies.work_precision.run_and_present`),
#: ``--shape-error`` the final shape error of the cheapest setting it prints.
STUDY = work_precision.RowStudy(run_control_study, format_rows, write_study, plot_rows, cheapest,
                                "--shape-error")
