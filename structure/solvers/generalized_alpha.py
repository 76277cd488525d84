"""Implicit generalised-α time integration with Newton iterations
(docs/modelling.md#time-integration).

The generalised-α method of Chung & Hulbert (1993) in the form of Arnold & Brüls (2007):
the equation of motion is enforced at ``t_{n+1}`` with the true acceleration ``ä``, and the
algorithmic acceleration ``a`` drives the Newmark updates
(:mod:`structure.solvers.alpha_coefficients`).  Rotational DOF are spatial rotation
increments: ``R_{n+1} = exp(Δθ) R_n``.  Second-order accurate for any ``rho_inf`` in
[0, 1]; ``rho_inf = 1`` is the undamped trapezoidal rule (energy-conserving for linear
systems).

:class:`GeneralizedAlpha` composes the jobs of a step, each in its own module:

- Newton's start: :mod:`structure.solvers.predictor` (constant-acceleration or inflation
  predictor);
- the Newton iteration: :mod:`structure.solvers.newton_iteration`, its corrections with the
  rigid motions split off in :mod:`structure.solvers.rigid_split`, its residual in
  :mod:`structure.solvers.equation_of_motion`;
- the Newton matrix ``S = beta' M + gamma' C + K`` and when its factorisation is reused:
  :mod:`structure.solvers.newton_matrix` (factorised by :mod:`structure.solvers.factorization`);
- the step size: :mod:`structure.solvers.step_size` (local error estimate
  ``|beta - 1/6| h² |a_{n+1} - a_n|`` (m), limits, breakpoints);
- the energies and works: :mod:`structure.solvers.energy_account`, booked by
  :mod:`structure.solvers.energy_meter`; the samples between steps:
  :mod:`structure.solvers.integrator_output`.
"""

from __future__ import annotations

import time as _time
from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ..errors import IntegrationFailed, InvalidInput
from ..mechanics.model import State, StructuralModel
from ..mechanics.rest_length_rate import rate_jumps
from .alpha_coefficients import AlphaCoefficients
from .energy_account import EnergyAccount
from .energy_meter import EnergyMeter
from .equation_of_motion import EquationOfMotion
from .factorization import DEFAULT_PRECISION, DEFAULT_SOLVER, PRECISIONS, SOLVERS
from .integrator_output import Sample, SolverStats, hermite_sample
from .linear_solver import LinearSolverFactory
from .newton_iteration import ConvergedStep, NewtonIteration
from .newton_matrix import NewtonMatrix
from .predictor import Predictor
from .step_size import StepSizeController

__all__ = ["AlphaSettings", "GeneralizedAlpha", "Sample", "SolverStats"]


@dataclass
class AlphaSettings:
    """Settings of :class:`GeneralizedAlpha` (SI).

    ``step`` initial/fixed step (s); ``adaptive`` on/off; ``tolerance`` local
    displacement error per step (m); Newton stops when the correction is below
    ``newton_tol`` times ``tolerance`` (translations, m; rotations over the
    largest element length, rad); the tangent is refactorised when a Newton
    correction shrinks by less than ``contraction`` or after ``refresh_after``
    iterations; ``geometric_stiffness`` is the tangent's geometric part (``"axial"``:
    the axial-force term, enough where mass dominates the Newton matrix;
    ``"consistent"``: the exact derivative); ``linear_solver`` one of
    :data:`structure.solvers.factorization.SOLVERS` or another backend's
    :class:`~structure.solvers.linear_solver.LinearSolverFactory`; ``factor_precision`` the precision of the
    Newton matrix's Cholesky factor, one of :data:`structure.solvers.factorization.PRECISIONS`;
    ``max_steps`` bounds the step attempts (accepted + rejected) of the integrator's
    life: one more raises :class:`IntegrationFailed`.
    """

    rho_inf: float = 0.9
    step: float = 1e-2
    adaptive: bool = True
    tolerance: float = 1e-3
    min_step: float = 1e-8
    max_step: float = np.inf
    newton_tol: float = 1e-2
    newton_max_iter: int = 30
    refresh_after: int = 3
    contraction: float = 0.5
    geometric_stiffness: str = "axial"
    linear_solver: str | LinearSolverFactory = DEFAULT_SOLVER
    factor_precision: str = DEFAULT_PRECISION
    max_steps: float = np.inf

    def __post_init__(self) -> None:
        if isinstance(self.linear_solver, str) and self.linear_solver not in SOLVERS:
            raise InvalidInput(f"linear_solver = {self.linear_solver!r}: expected one of "
                               f"{', '.join(SOLVERS)}")
        if self.factor_precision not in PRECISIONS:
            raise InvalidInput(f"factor_precision = {self.factor_precision!r}: expected one of "
                               f"{', '.join(PRECISIONS)}")
        if not 0.0 <= self.rho_inf <= 1.0:
            raise InvalidInput(f"rho_inf = {self.rho_inf}: must lie in [0, 1]")
        if not self.step > 0:
            raise InvalidInput(f"step = {self.step} s: must be positive")
        if not self.tolerance > 0:
            raise InvalidInput(f"tolerance = {self.tolerance} m: must be positive")


class GeneralizedAlpha:
    """Generalised-α integrator of a :class:`StructuralModel` from ``(t0, state)``.

    ``t`` (s), ``state``, the true and algorithmic accelerations ``acc`` and ``a`` (n*6) of
    the last step; ``stats``; the energies ``kinetic_energy``, ``strain_energy`` and
    ``dissipated`` (J); ``last_iterations``, the Newton iterations of the last step.
    ``breakpoints`` (s): times of kinks in the loading, which steps land on.
    """

    def __init__(self, model: StructuralModel, settings: AlphaSettings | None = None,
                 t0: float = 0.0, state: State | None = None, breakpoints: Iterable[float] = ()) -> None:
        self.model = model
        self.settings = settings if settings is not None else AlphaSettings()
        self.coefficients = AlphaCoefficients.of(self.settings.rho_inf)
        self.t = float(t0)
        self.state = state.copy() if state is not None else model.initial_state()
        self.stats = SolverStats()
        self.steps = StepSizeController(self.settings, self.coefficients.error_constant(),
                                        np.unique(np.asarray(breakpoints, dtype=float)))
        self.equation = EquationOfMotion(model, self.stats)
        self.matrix = NewtonMatrix(model, self.settings, self.coefficients, self.stats)
        fixed = np.ones(model.frame.n_dof, dtype=bool)
        fixed[model.free] = False
        self.predictor = Predictor(model, self.coefficients, self.equation, fixed)
        self.newton = NewtonIteration(model, self.settings, self.coefficients, self.equation,
                                      self.matrix, self.stats)
        self.energy = EnergyAccount()
        self.meter = EnergyMeter(model, self.equation, self.energy)
        self.last_iterations = 0
        self.acc: NDArray[np.float64] = np.zeros(0)     # true acceleration ä_n (restart)
        self.a: NDArray[np.float64] = np.zeros(0)       # algorithmic acceleration a_n
        self.restart()

    @property
    def h(self) -> float:
        """The step size (s) the next step will try, before the limits of :meth:`step`."""
        return self.steps.h

    @property
    def kinetic_energy(self) -> float:
        """Kinetic energy at ``t`` (J)."""
        return self.energy.kinetic

    @property
    def strain_energy(self) -> float:
        """Strain energy at ``t`` (J)."""
        return self.energy.strain

    @property
    def dissipated(self) -> float:
        """Energy dissipated by damping since the start (J)."""
        return self.energy.dissipated

    def restart(self) -> None:
        """Start afresh from the current state (after a velocity jump or a change of loads):
        accelerations from the equation of motion, ``M ä = f_ext - f_int - alpha M v``, solved
        in the Newton matrix's factorisation (the next step factorises anew)."""
        acc, ev = self.equation.accelerations(self.t, self.state,
                                              self.matrix.factorization.solve_positive_definite)
        self.acc = acc
        self.a = acc.copy()
        self.meter.restart(self.t, self.state, ev, self.steps.h)
        self.predictor.start_at(self.t)
        self.matrix.outdated = True

    def _try_step(self, h: float) -> ConvergedStep | None:
        """One step of size ``h`` (s); None when Newton fails."""
        t1 = self.t + h
        # the mass of the last factorisation's configuration (cached while the sections
        # stay): it serves Newton's matrix and the rigid split; the residual takes the
        # inertia at the trial state
        factored = self.matrix.state
        M = self.model.mass_matrix(t1, factored if factored is not None else self.state)
        settled = self.last_iterations <= 2 and not self.matrix.outdated
        start = self.predictor.predict(h, t1, self.state, self.acc, self.a, settled)
        return self.newton.solve(t1, h, self.state, self.acc, self.a, M, start)

    def step(self, t_end: float) -> tuple[float, State]:
        """Advance by one accepted step, not past ``t_end``. Returns the previous (t, state)."""
        start = _time.perf_counter()
        self.meter.sections_moved(self.t, self.state)
        while True:
            h = self.steps.limit(self.t, t_end)
            if self.stats.steps + self.stats.rejected >= self.settings.max_steps:
                raise IntegrationFailed(self.t, f"step limit reached: {self.settings.max_steps:.3g} "
                                        f"step attempts, the last step {h:.3g} s")
            result = self._try_step(h)
            if result is None:
                self.stats.rejected += 1
                self.matrix.outdated = True
                self.steps.failed(self.t, h)
                continue
            if not self.steps.accepts(result.a, self.a, h, not self.stats.rejected):
                self.stats.rejected += 1
                continue
            break
        prev_t, prev_state = self.t, self.state
        self.meter.step(h, prev_state, prev_t + h, result.state, result.ev)
        self.t, self.state, self.acc, self.a = prev_t + h, result.state, result.acc, result.a
        self.last_iterations = result.iterations
        self.stats.steps += 1
        self.predictor.start_at(self.t)
        if self.model.beta and self.steps.at_breakpoint(self.t) and rate_jumps(self.model.sections, self.t):
            # the damping force jumps with the rest-length rate (docs/modelling.md#energy-balance)
            self.restart()
        self.stats.wall_time += _time.perf_counter() - start
        return prev_t, prev_state

    def advance(self, t_end: float, sample_times: Iterable[float] = ()) -> list[Sample]:
        """Integrate to ``t_end``; returns :class:`Sample` s at the requested times in (t, t_end]."""
        times = np.asarray(sample_times, dtype=float)
        samples: list[Sample] = []
        while self.t < t_end - 1e-12 * max(1.0, abs(t_end)):
            t0 = self.t
            e0 = self.energy.ledger()
            _, s0 = self.step(t_end)
            due = times[(times > t0 + 1e-12) & (times <= self.t + 1e-12)]
            samples.extend(hermite_sample(t0, s0, e0, self.t, self.state, self.energy.ledger(), ts,
                                          self.last_iterations) for ts in due)
        return samples
