"""What a run of the scene will need and meet, foreseen before it starts
(docs/scenario_format.md, "Limits" and "Foreseen by check").

:mod:`missions.scenario.relations` checks fields against each other; this module checks
the run they describe: the number of dataset samples (``duration / interval``, held in
memory by the recorder), the count of fixed steps of the coupling and orbit integrators,
the time span against the dataset's ``datetime64[ns]`` clock, and the gas schedule against
the rupture radius, with the cells' own gas law (:func:`structure.cells.properties.cell_properties`,
thesis Eq. 3-25: ``r = (3 m R_s T / 4π p)^(1/3)``), so that ``check`` refuses what the
first steps of the run would.  Each refusal is one line with the estimate and the bound.
"""

from __future__ import annotations

import datetime
import itertools
from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from missions.scenario import sections as sc
from missions.scenario.errors import FieldPath, ScenarioError, format_field
from missions.scenario.limits import MAX_FIXED_STEPS, MAX_SAMPLES
from missions.scenario.schedule import gas_components, gas_schedule
from missions.scenario.text_fields import EPOCH_RANGE
from structure.cells.design import CellDesign, CellMaterial
from structure.cells.properties import cell_properties
from structure.kinds import KINDS

#: Points sampled inside each interval between gas-schedule breakpoints (the ramps are
#: monotone there; overlapping ramps of opposite sign may peak inside), and the bisection
#: steps that locate the first rupture between two of them.
RUPTURE_SAMPLES, RUPTURE_BISECTIONS = 16, 60


def check_samples(meta: sc.SceneSection, output: sc.OutputSection, own_interval: bool,
                  file: str) -> None:
    """Refuse more than :data:`MAX_SAMPLES` dataset samples: ``duration / interval + 1``
    (``own_interval``: ``[output] interval`` was given, else ``scene.output_interval``)."""
    if output.interval is None:
        return
    samples = meta.duration / output.interval + 1
    if samples > MAX_SAMPLES:
        field = ("output", "interval") if own_interval else ("scene", "output_interval")
        raise ScenarioError(file, field, f"this run needs ~{samples:.3g} samples ({meta.duration:g}"
                            f" s every {output.interval:g} s); at most {MAX_SAMPLES:.0e} (the "
                            "recorder holds them in memory): a larger interval")


def check_fixed_steps(solver: sc.SolverSection, orbit: sc.OrbitSection | None, duration: float,
                      file: str) -> None:
    """Refuse a structural fixed step longer than the scene, and more than
    :data:`MAX_FIXED_STEPS` coupling intervals or fixed orbit steps."""
    if not solver.adaptive and solver.step is not None and solver.step > duration:
        raise ScenarioError(file, ("solver", "step"), f"expected a fixed step <= the duration "
                            f"{duration:g} s; found {solver.step:g} s (the run would be one "
                            "step, cut to the output times)")
    steps: list[tuple[FieldPath, float | None]] = [
        (("solver", "coupling_step"), solver.coupling_step),
        (("orbit", "integrator_step"), None if orbit is None else orbit.integrator_step)]
    for field, step in steps:
        if step is not None and duration / step > MAX_FIXED_STEPS:
            raise ScenarioError(file, field, f"this run needs ~{duration / step:.3g} steps of "
                                f"{step:g} s to cover {duration:g} s; at most "
                                f"{MAX_FIXED_STEPS:.0e}")


def check_time_span(meta: sc.SceneSection, file: str) -> None:
    """Refuse a scene that ends after the last time of the dataset's clock (:data:`EPOCH_RANGE`)."""
    start = datetime.datetime.fromisoformat(meta.epoch.removesuffix("Z"))
    last = EPOCH_RANGE[1]
    if meta.duration > (last - start).total_seconds():
        raise ScenarioError(file, ("scene", "duration"), f"the scene ends after {last.date()}, "
                            f"the last time of the dataset's datetime64[ns] clock (epoch "
                            f"{meta.epoch}, duration {meta.duration:g} s); expected the epoch "
                            f"and its end within {EPOCH_RANGE[0].date()} .. {last.date()}")


def cell_design(structure: sc.StructureSection) -> CellDesign:
    """The :class:`structure.cells.design.CellDesign` of ``[structure]`` (as the run builds it)."""
    m = structure.material
    material = CellMaterial(m.youngs_modulus, m.shear_modulus, m.density, m.thermal_expansion)
    return CellDesign(material, structure.wall_thickness, structure.reference_radius,
                      structure.pressure, structure.temperature, structure.gas_constant,
                      structure.beam_area, structure.rupture_radius)


def _sample_times(knots: Sequence[float], duration: float) -> NDArray[np.float64]:
    """Times (s) in [0, duration]: the breakpoints and RUPTURE_SAMPLES points between each two."""
    edges = np.unique(np.clip(np.concatenate(([0.0], knots, [duration])), 0.0, duration))
    inner = [np.linspace(a, b, RUPTURE_SAMPLES + 2)[1:-1] for a, b in itertools.pairwise(edges)]
    return np.unique(np.concatenate([edges, *inner]))


def check_rupture(structure: sc.StructureSection, schedule: Sequence[sc.ScheduleEntry], duration: float,
                  file: str) -> list[str]:
    """Refuse (``stop_on_rupture``) or warn of a gas schedule that drives a cell's inner
    radius past ``rupture_radius`` within the scene: the gas mass of every cell at the
    schedule's breakpoints and :data:`RUPTURE_SAMPLES` points between them, its radius by
    the cells' gas law, the first crossing located by bisection.  Returns the warnings."""
    components = [c for _, c in gas_components(schedule, structure.tank_mass)]
    gas = gas_schedule(structure, components)
    design = cell_design(structure)
    kinds = np.array([KINDS.index(k) for k in structure.cell_kinds], dtype=np.int8)

    def radii(t: float) -> NDArray[np.float64]:
        return np.asarray(cell_properties(gas.mass(float(t)), design, kind=kinds).radius)

    limit = structure.rupture_radius
    times = _sample_times(gas.breakpoints().tolist(), duration)
    peaks = [float(radii(t).max()) for t in times]
    over = [t for t, peak in zip(times, peaks, strict=True) if peak > limit]
    if not over:
        return []
    t_hit = over[0]
    below = times[times < t_hit]
    if below.size:
        low, high = float(below[-1]), float(t_hit)
        for _ in range(RUPTURE_BISECTIONS):
            middle = 0.5 * (low + high)
            low, high = (low, middle) if radii(middle).max() > limit else (middle, high)
        t_hit = high
    r = radii(t_hit)
    cell = int(np.argmax(r))
    field: FieldPath = ("structure", "rupture_radius")
    for index, entry in enumerate(schedule):
        if isinstance(entry, sc.GasEntry) and entry.weights[cell] and entry.start <= t_hit and (
                entry.duration is None or t_hit <= entry.start + entry.duration + 1e-12):
            field = ("schedule", index, "amount" if hasattr(entry, "amount") else "rate")
            break
    text = (f"cell {cell} passes rupture_radius = {limit:.4g} m at t = {t_hit:.4g} s (gas mass "
            f"{gas.mass(float(t_hit))[cell]:.4g} kg by the ideal gas at {structure.pressure:g} "
            f"Pa, {structure.temperature:g} K; the schedule's largest radius is {max(peaks):.4g}"
            f" m; the inflated "
            f"target is {structure.inflated_gas_mass:.4g} kg at cell_radius = "
            f"{structure.cell_radius:g} m)")
    if structure.stop_on_rupture:
        raise ScenarioError(file, field, f"the run would stop there: {text}; a smaller amount or "
                            "a larger rupture_radius")
    return [f"{text}; stop_on_rupture = false: the run records it and goes on"]



def after_the_end(schedule: Sequence[sc.ScheduleEntry], duration: float) -> list[str]:
    """A warning for each schedule entry that starts after the scene's end (s): it is kept
    but does not act, as when a scene is shortened with ``--set scene.duration`` to run its
    first seconds (docs/scenario_format.md, "Schedule semantics")."""
    return [f"{format_field(('schedule', index, 'start'))} = {entry.start:g} s is after the "
            f"scene's end (duration {duration:g} s): it does not act in this run"
            for index, entry in enumerate(schedule) if entry.start > duration]
