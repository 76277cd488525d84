"""The effect budget of a scene (docs/accuracy.md, "Effect budget"): ``missions effects SCENE``.

For each effect a scene could include, the scene runs *with* and *without* it
(or at the next and the present fidelity level) and the budget reports how much
the headline results change at the end of the run and what the effect costs in
wall time:

``com_position_change`` = ``|R_with − R_without|`` (m)
    the final centre-of-mass position (orbit frame);
``com_deviation_change`` = ``d_with − d_without`` (m, RSW)
    the final COM deviation from the reference orbit (docs/orbit_coupling.md);
``attitude_change`` (rad)
    the angle of the rotation ``q_with q_without*`` between the two final
    best-fit attitudes (:func:`attitude_angle`);
``final_shape_change`` = ``max_i |x_i − (Q x'_i + c)|`` (m)
    the final shapes after the best rigid fit (Kabsch 1976,
    :func:`missions.studies.accuracy.rigid_fit`).

An effect is *below tolerance* when the COM position and deviation and the
shape change less than the scene's ``solver.tolerance`` τ and the attitude less
than ``τ / L`` (``L`` the largest node distance from the COM: the far end then
moves less than τ). An effect the scene does not include has ``with`` equal to
``without`` — the same run — and contributes exactly zero; the next fidelity
levels (J2 for point gravity, conical for cylindrical shadow, NRLMSIS for the
exponential atmosphere, the accurate mass model for the lumped one, corotational for linear)
are measured whether the scene uses them or not. Add an effect the scene lacks
with ``--set`` (e.g. ``--set effects.srp=true``) to see what it would change.
Point gravity is not optional in an ``[orbit]`` scene; its row says so.

Each distinct run is repeated :data:`REPEATS` times (``--repeats``): the wall time of a
line is the median of its repeats (the first also compiles and warms caches), and the
dataset keeps every repeat (``effect_wall_time_with_repeats``, dimension ``repeat``), so
the spread (min–max) is shown beside the median.  The repeats recompute the same
deterministic run; only the first one's final state is kept.
"""

from __future__ import annotations

import itertools
import math
import time as _time
from collections.abc import Callable, Iterable, Mapping
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from missions.output.dataset import Recorder
from missions.output.tables import markdown_table
from missions.scenario.errors import ScenarioError
from missions.scenario.loading import Scene, load_scene
from missions.simulate.coupling import orbit_simulation
from missions.simulate.simulation import StructureSimulation
from missions.studies import work_precision
from missions.studies.accuracy import rigid_fit
from orbit.errors import OrbitError
from structure.errors import StructureError
from structure.mechanics.mass import ACCURATE_MASS_MODEL

#: Shadow models in increasing fidelity (orbit.shadow), and the drag density models
#: compared (the exponential table, then NRLMSIS 2.1; orbit.atmosphere).
SHADOW_LADDER = ("none", "cylindrical", "conical")
DRAG_LADDER = ("exponential", "msis2.1")
#: Metric names (dataset variables ``effect_<name>``, m or rad).
#: The validated sections of a scene that decide its run (equal sections: one run).
_VALIDATED = ("meta", "structure", "schedule", "orbit", "effects", "solver", "output")
METRICS = ("com_position_change", "com_deviation_change", "attitude_change", "final_shape_change")
#: Runs of each distinct scene whose wall times give the median and the spread.
REPEATS = 3


def median_wall(times: tuple[float, ...]) -> float:
    """The median (s) of the repeated wall times ``times``; NaN if there are none."""
    return float(np.median(times)) if times else math.nan


def wall_text(times: tuple[float, ...]) -> str:
    """The median of the repeated wall times (s) and their spread: ``"1.23 (1.20–1.31)"``."""
    if len(times) < 2:
        return f"{median_wall(times):.2f}"
    return f"{median_wall(times):.2f} ({min(times):.2f}–{max(times):.2f})"


@dataclass(frozen=True)
class Effect:
    """One line of the budget: the ``--set`` overrides of the run with the effect and of
    the run without it; ``note`` explains a line that is not measured or is zero."""

    name: str
    with_: tuple[str, ...] = ()
    without: tuple[str, ...] = ()
    note: str = ""


@dataclass
class Run:
    """The final state of one run and the wall times (s) of its repeats; ``error`` if it
    did not finish."""

    wall_times: tuple[float, ...] = ()
    com_position: np.ndarray | None = None
    com_deviation: np.ndarray | None = None
    attitude: np.ndarray | None = None
    x: np.ndarray | None = None
    error: str | None = None


@dataclass
class Line:
    """An effect's measured changes (:data:`METRICS`) and the repeated wall times (s) of
    its runs with and without it; ``wall_with``/``wall_without`` are their medians."""

    effect: Effect
    changes: dict[str, Any] = field(default_factory=dict)
    walls_with: tuple[float, ...] = ()
    walls_without: tuple[float, ...] = ()
    below_tolerance: bool = False
    note: str = ""

    @property
    def wall_with(self) -> float:
        """Median wall time (s) of the run with the effect."""
        return median_wall(self.walls_with)

    @property
    def wall_without(self) -> float:
        """Median wall time (s) of the run without it."""
        return median_wall(self.walls_without)


@dataclass
class Budget:
    """The measured lines of one scene (as run: shortened and overridden), its
    tolerance (m), extent ``L`` (m, the largest node distance from the COM) and the
    number of repeats of each run."""

    scene: Scene
    scene_name: str
    duration: float
    tolerance: float
    extent: float
    lines: list[Line]
    repeats: int = REPEATS


def _inline(section: Mapping[str, str | float]) -> str:
    """A scene table (e.g. ``effects.drag``) as a TOML inline table for ``--set``."""
    def value(v: str | float) -> str:
        return f'"{v}"' if isinstance(v, str) else repr(float(v))
    return "{" + ", ".join(f"{k} = {value(v)}" for k, v in section.items()) + "}"


def effects_of(scene: Scene) -> list[Effect]:
    """The budget's lines for ``scene`` (module docstring)."""
    e = scene.effects
    lines = []
    gravity = e.gravity in ("point", "j2")
    if scene.orbit is not None:
        lines.append(Effect("point gravity", note="required: an [orbit] scene needs gravity"))
    for key, on in (("gravity_gradient", e.gravity_gradient), ("extended_body", e.extended_body)):
        name = key.replace("_", " ")
        lines.append(Effect(name, without=(f"effects.{key}=false",)) if on and gravity
                     else Effect(name, note="not in the scene"))
    if gravity:
        lines.append(Effect("J2", with_=("effects.gravity=\"j2\"",),
                            without=("effects.gravity=\"point\"",)))
    if e.srp is not None:
        lines.append(Effect("SRP", without=("effects.srp=false", "effects.shadow=\"none\"")))
        for low, high in itertools.pairwise(SHADOW_LADDER):
            lines.append(Effect(f"shadow {high} (against {low})", with_=(f"effects.shadow=\"{high}\"",),
                                without=(f"effects.shadow=\"{low}\"",)))
    else:
        lines.append(Effect("SRP", note="not in the scene"))
    if e.drag is not None:
        drag = asdict(e.drag)
        tables = {m: f"effects.drag={_inline({**drag, 'model': m})}" for m in DRAG_LADDER}
        lines.append(Effect("drag (exponential)", with_=(tables["exponential"],),
                            without=("effects.drag=false",)))
        lines.append(Effect("drag NRLMSIS (against exponential)", with_=(tables["msis2.1"],),
                            without=(tables["exponential"],)))
    else:
        lines.append(Effect("drag", note="not in the scene"))
    thermal = [i for i, entry in enumerate(scene.schedule) if entry.kind == "thermal"]
    lines.append(Effect("thermal loads", without=tuple(f"schedule.{i}.delta_temperature=\"0 K\""
                                                       for i in thermal))
                 if thermal else Effect("thermal loads", note="not in the scene"))
    lines.append(Effect(f"{ACCURATE_MASS_MODEL} mass (against lumped)",
                        with_=(f'structure.mass="{ACCURATE_MASS_MODEL}"',),
                        without=('structure.mass="lumped"',)))
    lines.append(Effect("corotational (against linear)",
                        with_=("structure.formulation=\"corotational\"",),
                        without=("structure.formulation=\"linear\"",)))
    return lines


class _Last(work_precision.SamplesOnly):
    """Recorder keeping the last sample of each variable."""

    def __init__(self) -> None:
        self.values: dict[str, Any] = {}

    def record(self, t: float, /, **values: Any) -> None:
        self.values.update(values)


def run_final(scene: Scene, repeats: int = 1) -> Run:
    """Run a loaded ``scene`` ``repeats`` times and keep the first run's final state (and
    the error that stopped it), with the wall time of every repeat."""
    if repeats < 1:
        raise ValueError(f"repeats: expected at least 1 run, got {repeats}")
    run, walls, values = Run(), [], dict[str, Any]()
    for repeat in range(repeats):
        start = _time.perf_counter()
        try:
            sim = orbit_simulation(scene) if scene.orbit is not None else StructureSimulation(scene)
            last = _Last()
            sim.run(last)
        except (ScenarioError, StructureError, OrbitError) as error:
            run.error = str(error)
            return run
        walls.append(_time.perf_counter() - start)
        values = last.values if repeat == 0 else values
    run.wall_times = tuple(walls)
    v = values
    run.x = np.asarray(v["node_position"], dtype=float)
    if "com_position" in v:
        run.com_position = np.asarray(v["com_position"], dtype=float)
        run.com_deviation = np.asarray(v["com_deviation"], dtype=float)
        run.attitude = np.asarray(v["attitude_quaternion"], dtype=float)
    return run


def attitude_angle(q: np.ndarray, p: np.ndarray) -> float:
    """Rotation angle (rad) of ``q p*`` for unit quaternions (w, x, y, z):
    ``2 atan2(|vec(q p*)|, |w(q p*)|)`` (Shuster 1993, eq. 179; the atan2 form keeps
    small angles accurate, where ``2 arccos |q·p|`` loses half the digits)."""
    w = q[0] * p[0] + q[1:] @ p[1:]
    vec = -q[0] * p[1:] + p[0] * q[1:] - np.cross(q[1:], p[1:])
    return 2.0 * math.atan2(float(np.linalg.norm(vec)), abs(float(w)))


def changes(with_: Run, without: Run) -> dict[str, Any]:
    """The :data:`METRICS` between two finished runs (module docstring); NaN for the COM
    and attitude of a scene without ``[orbit]``. Identical final shapes give exactly
    zero (not the round-off of the rigid fit)."""
    if with_.x is None or without.x is None:
        raise ValueError("the changes of an effect need two finished runs")
    same = np.array_equal(with_.x, without.x)
    shape = 0.0 if same else np.linalg.norm(with_.x - rigid_fit(without.x, with_.x), axis=-1).max()
    out: dict[str, Any] = {"final_shape_change": float(shape)}
    if (with_.com_position is None or without.com_position is None or with_.com_deviation is None
            or without.com_deviation is None or with_.attitude is None or without.attitude is None):
        return {**out, "com_position_change": math.nan, "com_deviation_change": np.full(3, np.nan),
                "attitude_change": math.nan}
    return {**out, "com_position_change": float(np.linalg.norm(with_.com_position
                                                                 - without.com_position)),
            "com_deviation_change": with_.com_deviation - without.com_deviation,
            "attitude_change": attitude_angle(with_.attitude, without.attitude)}


def below_tolerance(change: Mapping[str, Any], tolerance: float, extent: float) -> bool:
    """Every change under ``tolerance`` (m), the attitude under ``tolerance / extent`` (rad)."""
    lengths = [change["com_position_change"], float(np.linalg.norm(change["com_deviation_change"])),
               change["final_shape_change"], change["attitude_change"] * extent]
    return all(not value >= tolerance for value in lengths)   # NaN (no orbit) counts as below


def run_budget(name_or_path: str | Path, overrides: Iterable[str] = (),
               duration: float | None = None,
               on_line: Callable[[Line], None] = lambda line: None,
               repeats: int = REPEATS) -> Budget:
    """Measure every line of :func:`effects_of` on a scene (each distinct run ``repeats``
    times, for the median wall time).

    ``overrides`` (``--set``) apply to every run; ``duration`` (s) shortens the scene
    (``scene.duration``); ``on_line(line)`` is called after each line.
    """
    common = tuple(overrides) + ((f"scene.duration=\"{duration!r} s\"",) if duration else ())
    scene = load_scene(name_or_path, common)
    for section in ("analysis", "control"):
        if getattr(scene, section) is not None:
            raise ScenarioError(scene.path, (section,), "the effect budget runs a time history; "
                                "remove this section or use another scene")
    runs: dict[str, Run] = {}   # validated sections -> Run

    def measured(extra: Iterable[str]) -> Run:
        """The run of the scene with ``extra`` overrides; runs of equal scenes are shared."""
        try:
            variant = load_scene(name_or_path, common + tuple(extra))
        except ScenarioError as error:
            return Run(error=str(error))
        key = repr(tuple(getattr(variant, name) for name in _VALIDATED))
        if key not in runs:
            runs[key] = run_final(variant, repeats)
        return runs[key]

    base = measured(())
    if base.error or base.x is None:
        raise ScenarioError(scene.path, (), f"the scene itself does not run: {base.error}")
    extent = float(np.linalg.norm(base.x - base.x.mean(axis=0), axis=-1).max())
    tolerance = scene.solver.tolerance
    lines = []
    for effect in effects_of(scene):
        line = Line(effect, note=effect.note)
        if not effect.note:
            with_, without = measured(effect.with_), measured(effect.without)
            line.walls_with, line.walls_without = with_.wall_times, without.wall_times
            failed = with_.error or without.error
            if failed:
                line.note = f"did not run: {failed}"
            else:
                line.changes = changes(with_, without)
                line.below_tolerance = below_tolerance(line.changes, tolerance, extent)
                line.note = "below tolerance" if line.below_tolerance else ""
        elif effect.note == "not in the scene":
            line.changes = changes(base, base)
            line.walls_with = line.walls_without = base.wall_times
            line.below_tolerance = True
        on_line(line)
        lines.append(line)
    return Budget(scene, scene.name, scene.duration, tolerance, extent, lines, repeats)


def _metric(line: Line, name: str) -> float | np.ndarray:
    value = line.changes.get(name)
    if name == "com_deviation_change":
        return np.full(3, np.nan) if value is None else np.asarray(value, dtype=float)
    return math.nan if value is None else float(value)


def write_dataset(budget: Budget, path: str | Path) -> str:
    """The budget as a dataset (dimension ``effect``; docs/datasets.md) at ``path``."""
    recorder = Recorder()
    lines = budget.lines
    recorder.add_static("effect", np.array([line.effect.name for line in lines]))
    recorder.add_static("effect_with", np.array([" ".join(line.effect.with_) or "(the scene)"
                                                 for line in lines]))
    recorder.add_static("effect_without", np.array([" ".join(line.effect.without) or "(the scene)"
                                                    for line in lines]))
    for name in METRICS:
        recorder.add_static(f"effect_{name}", np.array([_metric(line, name) for line in lines]))
    for side in ("with", "without"):
        walls = [getattr(line, f"walls_{side}") for line in lines]
        recorder.add_static(f"effect_wall_time_{side}", np.array([median_wall(w) for w in walls]))
        recorder.add_static(f"effect_wall_time_{side}_repeats", np.array(
            [w if len(w) == budget.repeats else (math.nan,) * budget.repeats for w in walls]))
    recorder.add_static("effect_below_tolerance",
                        np.array([int(line.below_tolerance) for line in lines]))
    settings = {"duration_s": budget.duration, "tolerance_m": budget.tolerance,
                "extent_m": budget.extent, "repeats": budget.repeats}
    recorder.write(path, budget.scene, settings)
    return str(path)


def _absent(line: Line) -> bool:
    """Whether the line is an effect the scene does not include (zero by construction)."""
    return line.effect.note == "not in the scene"


def format_table(budget: Budget) -> str:
    """The budget as a markdown table: a row per effect the scene includes or a fidelity
    level it could move to, then one line naming the effects it does not include."""
    head = (f"{budget.scene_name}, first {budget.duration:g} s; tolerance {budget.tolerance:g} m "
            f"(attitude {budget.tolerance / budget.extent:.1e} rad)\n")
    rows = [(line.effect.name, f"{_metric(line, 'com_position_change'):.2e}",
             ", ".join(f"{d:.1e}" for d in np.asarray(_metric(line, "com_deviation_change"))),
             f"{_metric(line, 'attitude_change'):.1e}", f"{_metric(line, 'final_shape_change'):.1e}",
             wall_text(line.walls_with), wall_text(line.walls_without), line.note)
            for line in budget.lines if not _absent(line)]
    table = markdown_table(["effect", "ΔCOM (m)", "Δdeviation R, S, W (m)", "Δattitude (rad)",
                            "Δshape (m)", "wall with (s, median (min–max))", "wall without (s)",
                            "note"], rows,
                           align=["left", *["right"] * 6, "left"])
    absent = [line.effect.name for line in budget.lines if _absent(line)]
    tail = [f"\nNot in the scene (no change by construction; add with --set): "
            f"{', '.join(absent)}."] if absent else []
    return "\n".join([head, table, *tail]).replace("nan", "—")


def plot(budget: Budget, path: str) -> str:
    """The effect budget figure (:func:`missions.output.study_figures.effect_budget_figure`):
    each measured effect's largest length change (m: COM, shape, attitude × L) against the
    ratio of its wall times with and without; returns ``wrote PATH``."""
    from missions.output import plot_style
    from missions.output.study_figures import Effect as Point
    from missions.output.study_figures import effect_budget_figure

    points = [Point(line.effect.name, float(np.nanmax([
        _metric(line, "com_position_change"), _metric(line, "final_shape_change"),
        _metric(line, "attitude_change") * budget.extent])), line.wall_with, line.wall_without,
        line.below_tolerance) for line in budget.lines if line.changes and not line.effect.note]
    with plot_style.applied():
        fig = effect_budget_figure(points, tolerance=budget.tolerance,
                                   title=f"effect budget: {budget.scene_name}, first "
                                         f"{budget.duration:g} s")
        fig.savefig(path, dpi=120)
    return f"wrote {path}"
