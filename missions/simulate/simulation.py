"""The time-domain run of a scene's structure: integrator, output sampling,
impacts, and the hook through which an environment (the orbit coupling of
:mod:`missions.simulate.coupling`) takes part in every segment.

A *segment* is the interval between two consecutive stops: output times,
impacts and, when an environment is attached, its exchange times.  Loads that
an environment sets at the start of a segment stay as it set them until the
segment ends (the staggered coupling of docs/orbit_coupling.md).
"""

from __future__ import annotations

import dataclasses
import math
import time as _time
from collections.abc import Callable
from typing import TYPE_CHECKING, Any, Protocol

import numpy as np
from numpy.typing import NDArray

from missions.scenario.limits import MAX_FIXED_STEPS, STEP_RESOLUTION
from missions.simulate.build import Impact, Structure, alpha_settings, build_structure
from structure.cells.array import CellArray
from structure.errors import IntegrationFailed
from structure.geometry.lattice import SURFACES
from structure.kinds import KINDS
from structure.mechanics.model import State
from structure.solvers.energy_account import balance_error
from structure.solvers.factorization import solve_positive_definite
from structure.solvers.generalized_alpha import AlphaSettings, GeneralizedAlpha
from structure.solvers.integrator_output import Energies, Sample
from structure.solvers.ode_reference import METHODS as REFERENCE_METHODS
from structure.solvers.ode_reference import ReferenceIntegrator

if TYPE_CHECKING:
    from missions.scenario.loading import Scene

#: Relative distance (of max(1 s, t)) within which the integrator's time counts as
#: an output time it stopped at.
STOP_TOLERANCE = 1e-9
#: Default smallest generalised-α step as a fraction of the shortest axial wave-transit
#: time of an element at t = 0 (:func:`wave_transit_time`; docs/faults.md#endless-runs).
MIN_STEP_FRACTION = 1e-3
#: Most step attempts (accepted + rejected) of a generalised-α run: the bound ``check``
#: puts on a fixed-step run (:data:`missions.scenario.limits.MAX_FIXED_STEPS`).
MAX_STEP_ATTEMPTS = MAX_FIXED_STEPS
#: Wall time (s) between two progress reports inside a segment (:class:`SteppedAlpha`).
PROGRESS_EVERY = 0.25

#: Dataset variables by name (docs/datasets.md): arrays of any dtype and shape, or scalars.
Variables = dict[str, Any]
#: Dataset attributes by name (solver settings, statistics): strings, numbers, booleans,
#: ``None`` or nested tables.
Attributes = dict[str, Any]
#: What a run calls with the simulated time (s) after each stop: progress bar, signal check,
#: wall-time budget (its return value is ignored).
OnProgress = Callable[[float], object]


def ignore_progress(t: float) -> None:
    """The :data:`OnProgress` of a run nobody watches."""


def wave_transit_time(structure: Structure, t: float = 0.0) -> float:
    """Shortest time (s) an axial wave takes to cross an element at ``t``:
    ``min_e L0_e / c_e``, ``c_e = √(E_e A_e L0_e / m_e)`` the bar wave speed with the
    element's own mass per length (so ``L0/c = √(m L0 / (E A))``, the inverse of the
    element's axial natural rate ``√(k/m)``, ``k = EA/L0``)."""
    p = structure.model.sections(t)
    return float(np.min(np.sqrt(p.mass * p.L0 / (p.E * p.A))))


def scene_alpha_settings(scene: Scene, structure: Structure) -> AlphaSettings:
    """:func:`missions.simulate.build.alpha_settings` with the run's bounds: ``min_step``
    (unless the scene sets it) :data:`MIN_STEP_FRACTION` of :func:`wave_transit_time`,
    but at least :data:`missions.scenario.limits.STEP_RESOLUTION` of the duration; and
    ``max_steps`` = :data:`MAX_STEP_ATTEMPTS`."""
    settings = alpha_settings(scene)
    if scene.solver.min_step is None:
        floor = STEP_RESOLUTION * scene.duration
        min_step = max(MIN_STEP_FRACTION * wave_transit_time(structure), floor)
        settings = dataclasses.replace(settings, min_step=min(min_step, settings.step))
    return dataclasses.replace(settings, max_steps=MAX_STEP_ATTEMPTS)


class SteppedAlpha(GeneralizedAlpha):
    """:class:`structure.solvers.generalized_alpha.GeneralizedAlpha` that calls ``on_step(t)`` after
    accepted steps, at most every :data:`PROGRESS_EVERY` s of wall time: the progress
    bar, the signal check and a wall-time limit see a segment with many steps
    (a tiny step between two output times) while it runs."""

    def __init__(self, *args: Any, on_step: OnProgress = ignore_progress, **kwargs: Any) -> None:
        # args and kwargs are GeneralizedAlpha's, passed through unchanged
        super().__init__(*args, **kwargs)
        self.on_step = on_step
        self._reported = _time.perf_counter()

    def step(self, t_end: float) -> tuple[float, State]:
        out = super().step(t_end)
        now = _time.perf_counter()
        if now - self._reported >= PROGRESS_EVERY:
            self._reported = now
            self.on_step(self.t)
        return out


class Environment(Protocol):
    """What an environment coupled to the structure provides (see :mod:`missions.simulate.coupling`)."""

    def stops(self, t0: float, t1: float) -> NDArray[np.float64]:
        """Exchange times in (t0, t1] (s)."""

    def begin_segment(self, t: float, state: State) -> None:
        """Update the structure's environment loads for the segment starting at ``t``."""

    def end_segment(self, t: float, state: State) -> None:
        """Advance the environment's own state (e.g. the COM orbit) to ``t``."""

    def sample(self, t: float, x: NDArray[np.float64]) -> Variables:
        """Extra dataset variables at an output time (name -> array)."""

    def static_variables(self) -> Variables:
        """Extra time-independent dataset variables."""


class Recorder(Protocol):
    """Where a run's samples go: :class:`missions.output.dataset.Recorder`, or a study's
    own recorder that keeps what its metrics need."""

    def record(self, t: float, /, **values: Any) -> None:
        """The sample at time ``t`` (s) of the named variables."""

    def add_static(self, name: str, array: Any, /) -> None:
        """A time-independent variable (the orbit run's shadow crossings)."""


class Simulation(Protocol):
    """What every kind of run provides to :func:`missions.api.run_scene`: the time
    history of a structure (:class:`StructureSimulation`), the orbit-coupled run
    (:class:`missions.simulate.coupling.OrbitSimulation`), the shape-control loop
    (:class:`missions.simulate.control_loop.ControlSimulation`) and the studies of
    :mod:`missions.studies`."""

    def static_variables(self) -> Variables:
        """Time-independent dataset variables (name -> array)."""

    def solver_settings(self) -> Attributes:
        """The solver settings, written to the dataset's attributes."""

    def statistics(self) -> Attributes:
        """Counts and timings of the run (steps, iterations, ...)."""

    def run(self, recorder: Recorder, on_progress: OnProgress) -> None:
        """Run to the end, recording samples; ``on_progress(t)`` after each stop (and,
        for generalised-α, between steps: :class:`SteppedAlpha`)."""


def static_structure_variables(structure: Structure) -> Variables:
    """The lattice description every dataset carries (docs/datasets.md)."""
    lat = structure.lattice
    return {
        "node_reference_position": lat.frame.node_xyz,
        "element_nodes": lat.frame.element_nodes,
        "cell_nodes": lat.cell_nodes,
        "face_nodes": lat.face_nodes,
        "cell_index": lat.cell_index,
        "face_surface": np.array(SURFACES)[lat.face_surface],
        "cell_kind": np.array(KINDS)[lat.cell_kind],
        "node_mass": structure.model.nodal_masses(0.0),
    }


def sample_energies(sample: Sample) -> Energies:
    """(T, U, D, W_ext, W_gas) (J) of an integrator's :class:`Sample`."""
    return (sample.kinetic_energy, sample.strain_energy, sample.dissipated_energy,
            sample.external_work, sample.gas_work)


def rupture_variables(cells: CellArray) -> Variables:
    """The rupture events a :class:`structure.cells.array.CellArray` recorded, as dataset
    variables: ``rupture_count``, ``rupture_time`` (s) and ``rupture_cells`` (event × cell)."""
    events = cells.ruptures
    flags = np.zeros((len(events), cells.lattice.n_cells), dtype=np.int8)
    for row, (_, ids) in enumerate(events):
        flags[row, ids] = 1
    return {"rupture_count": np.array(len(events)),
            "rupture_time": np.array([t for t, _ in events], dtype=float),
            "rupture_cells": flags}


class StructureSimulation:
    """Run a scene's structure in time with generalised-α, or a ``solve_ivp`` reference
    method (docs/modelling.md#equations-of-motion-and-solvers), recording samples."""

    def __init__(self, scene: Scene, structure: Structure | None = None,
                 environment: Environment | None = None, initial_state: State | None = None) -> None:
        self.scene = scene
        self.structure = structure or build_structure(scene)
        self.environment = environment
        self.settings = scene_alpha_settings(scene, self.structure)
        solver = scene.solver
        self.integrator: ReferenceIntegrator | SteppedAlpha
        if solver.integrator in REFERENCE_METHODS:
            self.integrator = ReferenceIntegrator(self.structure.model, solver.integrator,
                                                  solver.rtol, solver.atol, 0.0,
                                                  state=initial_state,
                                                  breakpoints=self.structure.breakpoints)
        else:
            self.integrator = SteppedAlpha(self.structure.model, self.settings, 0.0,
                                               state=initial_state,
                                               breakpoints=self.structure.breakpoints)
        #: perf_counter() at the start of :meth:`run` (s): the samples' ``wall_time`` origin.
        self._started = 0.0
        #: The time of the last sample recorded (s); none yet: −∞.
        self._last_recorded = -math.inf

    # -- what the dataset gets ------------------------------------------------------------
    def static_variables(self) -> Variables:
        out = static_structure_variables(self.structure)
        if self.environment is not None:
            out.update(self.environment.static_variables())
        return out

    def solver_settings(self) -> Attributes:
        model, solver = self.structure.model, self.scene.solver
        common = {"formulation": model.formulation.name, "mass": model.mass_model}
        if isinstance(self.integrator, ReferenceIntegrator):
            return {"integrator": f"solve_ivp {solver.integrator}", "rtol": solver.rtol,
                    "atol": solver.atol, **common}
        s = self.settings
        return {"integrator": "generalized-alpha", **common, "rho_inf": s.rho_inf,
                "adaptive": s.adaptive, "step_s": s.step, "tolerance_m": s.tolerance,
                "max_step_s": s.max_step if np.isfinite(s.max_step) else None,
                "newton_tol": s.newton_tol, "geometric_stiffness": s.geometric_stiffness,
                "min_step_s": s.min_step, "max_steps": s.max_steps}

    def statistics(self) -> Attributes:
        st = self.integrator.stats
        return {"steps": st.steps, "rejected_steps": st.rejected,
                "newton_iterations": st.newton_iterations, "factorizations": st.factorizations,
                "force_evaluations": st.force_evaluations}

    def warnings(self) -> list[str]:
        """Lines the user should read although the run went through: RSW variables
        that are NaN because the RSW axes are undefined (position ∥ velocity, a radial
        trajectory; the environment's ``rsw_undefined`` sample times)."""
        times = getattr(self.environment, "rsw_undefined", ())
        if not times:
            return []
        return [f"the RSW axes are undefined (position parallel to velocity: a radial "
                f"trajectory) at {len(times)} sample(s), the first at t = {times[0]:g} s; "
                f"com_deviation and attitude_rsw_angles are NaN there"]

    def _ledger(self) -> Energies:
        """The integrator's energies now: (T, U, D, W_ext, W_gas) (J), the works NaN where the
        integrator does not account them (the ``solve_ivp`` reference methods)."""
        ig = self.integrator
        if isinstance(ig, GeneralizedAlpha):
            return ig.energy.ledger()
        return ig.kinetic_energy, ig.strain_energy, ig.dissipated, math.nan, math.nan

    def _record(self, recorder: Recorder, t: float, x: NDArray[np.float64], v: NDArray[np.float64],
                energies: Energies, iterations: int) -> None:
        """Record the sample at ``t``; ``energies`` (T, U, D, W_ext, W_gas) (J) give the energy
        variables and the balance error (docs/modelling.md#energy-balance)."""
        cells = self.structure.cells.cell_state(t)
        ig = self.integrator
        initial = ig.energy.initial if isinstance(ig, GeneralizedAlpha) else math.nan
        values = dict(node_position=x, node_velocity=v,
                      cell_gas_mass=cells.gas_mass, cell_volume=cells.volume,
                      cell_radius=cells.radius, cell_pressure=cells.pressure,
                      kinetic_energy=energies[0], strain_energy=energies[1],
                      dissipated_energy=energies[2], external_work=energies[3],
                      gas_work=energies[4], energy_balance_error=balance_error(energies, initial),
                      newton_iterations=iterations,
                      wall_time=_time.perf_counter() - self._started)
        if self.environment is not None:
            values.update(self.environment.sample(t, x))
        recorder.record(t, **values)
        self._last_recorded = t

    # -- the run ----------------------------------------------------------------------------
    def output_times(self) -> NDArray[np.float64]:
        """The output times (s): every ``output.interval`` up to the duration, and the
        duration (only the duration without an interval)."""
        duration = self.scene.duration
        interval = self.scene.output.interval
        if interval is None:
            return np.array([duration])
        n = int(np.floor(duration / interval + 1e-9))
        times = interval * np.arange(1, n + 1, dtype=np.float64)
        if n and np.isclose(times[-1], duration, rtol=1e-9, atol=0.0):
            times[-1] = duration          # 0.05 s × 12 is 0.6000000000000001 s
            return times
        return np.append(times, duration)

    def run(self, recorder: Recorder, on_progress: OnProgress = ignore_progress) -> None:
        """Integrate from 0 to the scene's duration, recording at the output times."""
        self._started = _time.perf_counter()
        ig = self.integrator
        if isinstance(ig, SteppedAlpha):
            ig.on_step = on_progress
        s0 = ig.state
        self._record(recorder, 0.0, s0.x, s0.v[:, :3], self._ledger(), 0)
        outputs = self.output_times()
        stops = set(outputs.tolist()) | {i.t for i in self.structure.impacts if i.t > 0}
        if self.environment is not None:
            stops |= set(self.environment.stops(0.0, self.scene.duration).tolist())
        for t_stop in sorted(t for t in stops if 0 < t <= self.scene.duration):
            if self.environment is not None:
                self.environment.begin_segment(ig.t, ig.state)
            samples = ig.advance(t_stop, outputs)
            for sample in samples:
                self._record(recorder, sample.t, sample.x, sample.v, sample_energies(sample),
                             sample.newton_iterations)
            if t_stop == outputs[-1] and self._last_recorded < t_stop:
                self._record_stop(recorder, t_stop)
            if self.environment is not None:
                self.environment.end_segment(ig.t, ig.state)
            for impact in self.structure.impacts:
                if abs(impact.t - ig.t) < 1e-12:
                    self.apply_impulse(impact)
            on_progress(ig.t)

    def _record_stop(self, recorder: Recorder, t_stop: float) -> None:
        """Record the last output time ``t_stop`` if the integrator stopped at it unsampled.

        A fixed step accumulates round-off: 6000 steps of 5 ms end at 30 s - O(1e-11) s,
        inside the integrator's end tolerance but outside its sampling window (an earlier
        output time is then sampled by the next segment's first step; the last was
        dropped).  The state there is the state at ``t_stop`` to
        that round-off.  A stop the integrator did not reach is a failed run.
        """
        ig = self.integrator
        if abs(ig.t - t_stop) > STOP_TOLERANCE * max(1.0, abs(t_stop)):
            raise IntegrationFailed(ig.t, f"stopped before the output time {t_stop:g} s")
        self._record(recorder, t_stop, ig.state.x, ig.state.v[:, :3], self._ledger(),
                     getattr(ig, "last_iterations", 0))

    def apply_impulse(self, impact: Impact) -> None:
        """Velocity jump ``Δv = M⁻¹ J`` of an impulse ``J`` on a node (N s)."""
        model = self.structure.model
        J = np.zeros(model.frame.n_dof)
        J[6 * impact.node:6 * impact.node + 3] = impact.impulse
        free = model.free
        M = model.mass_matrix(self.integrator.t, self.integrator.state)   # M(q) now
        dv = np.zeros_like(J)
        dv[free] = solve_positive_definite(model.pattern, free, M, J[free])
        self.integrator.state.v += dv.reshape(-1, 6)
        self.integrator.restart()
