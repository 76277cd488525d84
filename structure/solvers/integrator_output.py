"""What the time integrators report: their counts (:class:`SolverStats`) and the samples
between their steps (:class:`Sample`, by cubic Hermite interpolation).

Both integrators (:mod:`structure.solvers.generalized_alpha`,
:mod:`structure.solvers.ode_reference`) fill them; the run layer records them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ..mechanics.model import State

#: Kinetic, strain and dissipated energy at one step, and where the integrator accounts them
#: the external and the gas work since the start (J; :mod:`structure.solvers.energy_account`).
Energies = tuple[float, ...]


@dataclass
class SolverStats:
    """Counts of an integrator's life: accepted and ``rejected`` steps, Newton iterations,
    factorisations of the Newton matrix, force evaluations, and the ``wall_time`` (s)."""

    steps: int = 0
    rejected: int = 0
    newton_iterations: int = 0
    factorizations: int = 0
    force_evaluations: int = 0
    wall_time: float = 0.0


@dataclass
class Sample:
    """Node positions (n, 3) and velocities (n, 3) interpolated at time ``t``, with the energies
    (J); ``external_work`` and ``gas_work`` are NaN where the integrator does not account them."""

    t: float
    x: NDArray[np.float64]
    v: NDArray[np.float64]
    kinetic_energy: float
    strain_energy: float
    dissipated_energy: float
    newton_iterations: int
    external_work: float = math.nan
    gas_work: float = math.nan


def hermite_sample(t0: float, s0: State, e0: Energies, t1: float, s1: State, e1: Energies,
                   ts: float, newton_iterations: int) -> Sample:
    """The :class:`Sample` at ``ts`` in [t0, t1] between the states ``s0`` and ``s1`` of two steps.

    Positions by cubic Hermite interpolation of the end positions and translational
    velocities (``tau = (ts - t0)/h``, ``h = t1 - t0``)::

        x(tau) = h00 x0 + h10 h v0 + h01 x1 + h11 h v1,
        h00 = 2τ³ - 3τ² + 1,  h10 = τ³ - 2τ² + τ,  h01 = -2τ³ + 3τ²,  h11 = τ³ - τ²

    velocities by its derivative, energies ``e0``, ``e1`` linearly.
    """
    h = t1 - t0
    tau = min(max((ts - t0) / h, 0.0), 1.0)
    x0, x1 = s0.x, s1.x
    v0, v1 = s0.v[:, :3], s1.v[:, :3]
    h00 = 2 * tau**3 - 3 * tau**2 + 1
    h10 = tau**3 - 2 * tau**2 + tau
    h01 = -2 * tau**3 + 3 * tau**2
    h11 = tau**3 - tau**2
    x = h00 * x0 + h10 * h * v0 + h01 * x1 + h11 * h * v1
    d00 = (6 * tau**2 - 6 * tau) / h
    d10 = 3 * tau**2 - 4 * tau + 1
    d01 = (-6 * tau**2 + 6 * tau) / h
    d11 = 3 * tau**2 - 2 * tau
    v = d00 * x0 + d10 * v0 + d01 * x1 + d11 * v1
    ke, se, de, *work = ((1 - tau) * a + tau * b for a, b in zip(e0, e1, strict=True))
    return Sample(ts, x, v, ke, se, de, newton_iterations, *work)
