"""The Newton matrix of a generalised-α step and when its factorisation is renewed
(docs/modelling.md#time-integration, "Newton" and "Newton matrix").

``S = beta' M + gamma' (C_β + α M) + K`` (``beta'``, ``gamma'`` of
:class:`structure.solvers.alpha_coefficients.AlphaCoefficients`) is summed on the model's
fixed sparsity pattern, ``K + gamma' C_β`` already per edge, so the factorisation's symbolic
analysis is reused (:mod:`structure.solvers.factorization`).  The factorisation is kept
across Newton iterations and steps, a modified Newton method, while

- the step size is the one it was built for (to a relative 1e-9),
- no step failed and the integrator did not restart since (:attr:`NewtonMatrix.outdated`),
- the corrections shrink by at least ``contraction`` per iteration, and fewer than
  ``refresh_after`` iterations of the step have passed since the last renewal.

The configuration it was built in is kept: the rigid split
(:mod:`structure.solvers.rigid_split`) applies it in those axes.
"""

from __future__ import annotations

from typing import Protocol

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray

from ..mechanics.model import State, StructuralModel
from .alpha_coefficients import AlphaCoefficients
from .factorization import NewtonFactorization
from .integrator_output import SolverStats
from .linear_solver import LinearSolverFactory


class ReuseSettings(Protocol):
    """The settings the Newton matrix reads (:class:`structure.solvers.generalized_alpha.AlphaSettings`)."""

    contraction: float
    refresh_after: int
    geometric_stiffness: str
    linear_solver: str | LinearSolverFactory
    factor_precision: str


class NewtonMatrix:
    """The factorised Newton matrix of ``model`` and its reuse policy (module docstring).

    ``h`` (s), ``x`` (n, 3) and ``state`` are the step size, node positions and trial state
    of the last factorisation (``None`` before the first); its factorisations and force
    evaluations are counted in ``stats``.
    """

    def __init__(self, model: StructuralModel, settings: ReuseSettings, coefficients: AlphaCoefficients,
                 stats: SolverStats) -> None:
        self.model = model
        self.settings = settings
        self.coefficients = coefficients
        self.stats = stats
        self.factorization = NewtonFactorization(model.pattern, model.free, settings.linear_solver,
                                                 settings.factor_precision)
        self.h: float | None = None
        self.x: NDArray[np.float64] | None = None
        self.state: State | None = None
        #: The next step factorises anew (after a restart or a failed step).
        self.outdated = True

    def stale_for(self, h: float) -> bool:
        """Whether a step of ``h`` (s) needs a new factorisation before its first iteration."""
        return self.h is None or self.outdated or abs(self.h - h) > 1e-9 * abs(h)

    def renew_after(self, size: float, previous: float, iteration: int) -> bool:
        """Whether to refactorise after the Newton correction number ``iteration`` (from 1)
        of size ``size``, the previous one ``previous`` (m): it shrank too little, or
        ``refresh_after`` iterations are up."""
        s = self.settings
        return size > s.contraction * previous or iteration % s.refresh_after == 0

    def factorize(self, t: float, state: State, M: sp.csr_matrix, h: float) -> None:
        """Factorise ``S`` of the step ``h`` (s) at the trial ``state`` at ``t`` (s) with the
        mass matrix ``M``."""
        self.stats.force_evaluations += 1
        c, model = self.coefficients, self.model
        bp = c.mass_factor(h)
        gp = c.damping_factor(h)
        # K + γ' C_β summed per edge, then S on the model's fixed sparsity pattern, so the
        # symbolic analysis is reused
        ev = model.evaluate(t, state, tangent=True, geometric=self.settings.geometric_stiffness,
                            damping_weight=gp)
        pattern = model.pattern
        S = (bp + gp * model.alpha) * pattern.values(M) + pattern.values(ev.K)
        self.factorization.factorize(S)
        self.h = h
        self.x = state.x.copy()
        self.state = state
        self.outdated = False
        self.stats.factorizations += 1

    def solve(self, b: NDArray[np.float64]) -> NDArray[np.float64]:
        """``S⁻¹ b`` (free DOF) with the last factorisation."""
        return self.factorization.solve(b)
