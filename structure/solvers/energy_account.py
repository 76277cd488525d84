"""The energy account of a time integration (docs/modelling.md#energy-balance): kinetic and
strain energy at the last step, and since the start the energy dissipated by damping, the
work of the external loads and the work of the gas (J), which balance::

    (T + U) − (T0 + U0) = W_ext + W_gas − D

- ``D``: the damping forces' work on the elastic rates, ``f_dᵀ ė`` per edge
  (``f_d = β K_l ė``), and ``α vᵀ M v``;
- ``W_ext``: the work ``f_extᵀ v`` of every load in the model's external force vector;
- ``W_gas``: the explicit change of ``T + U`` with the sections at fixed states (rest
  lengths, stiffness and mass that follow the gas, :mod:`structure.solvers.gas_work`), less
  the work ``f_d,0 ṡ`` that the axial damping force takes from the rest-length change.

Over a step ``h`` (s) each force–rate product is taken at the step's mean force and mean
rate, ``h (f_n + f_{n+1})ᵀ (r_n + r_{n+1}) / 4``: the trapezoidal rule's own energy identity
(generalised-α at ``ρ∞ = 1``, exact for linear forces), which stays consistent where a rate
changes within a step faster than the step resolves; the explicit gas power by the trapezoid
of its one-sided values inside the step (``P⁺`` at its start, ``P⁻`` at its end).  Without
the per-step vectors (:class:`StepEnd`) the powers' trapezoids ``h (P_n + P_{n+1}) / 2``.
A restart (a velocity jump, :meth:`EnergyAccount.restart`) books the jump of the kinetic
energy as external work (an impulse ``J`` does ``Jᵀ (v⁻ + v⁺)/2 = ΔT``) and the jump of the
strain energy as gas work (only the gas changes the sections between steps).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from .integrator_output import Energies

FloatArray = NDArray[np.float64]


@dataclass
class StepEnd:
    """The forces and rates at one end of a step: velocities ``v`` (n*6; m/s, rad/s), the
    external force ``external`` (n*6; N, N m) and, with stiffness damping, per edge the
    elastic rates ``elastic_rate`` (E, 7), the local ``damping_force`` (E, 7) and the
    rest-length rates ``rest_rate`` (E,; m/s; ``None`` where none changes)."""

    v: FloatArray
    external: FloatArray
    elastic_rate: FloatArray | None = None
    damping_force: FloatArray | None = None
    rest_rate: FloatArray | None = None


def mean_product(h: float, f0: FloatArray | None, f1: FloatArray | None, r0: FloatArray | None,
                 r1: FloatArray | None) -> float:
    """``h (f0 + f1)ᵀ (r0 + r1) / 4`` (J); 0 where a force is missing, a missing rate is 0."""
    if f0 is None or f1 is None:
        return 0.0
    rates = [r for r in (r0, r1) if r is not None]
    return 0.25 * h * float(np.sum((f0 + f1) * sum(rates))) if rates else 0.0


def _axial(damping_force: FloatArray | None) -> FloatArray | None:
    """The axial column of per-edge local damping forces (E, 7), or ``None``."""
    return None if damping_force is None else damping_force[:, 0]


@dataclass
class EnergyAccount:
    """``kinetic`` and ``strain`` energy at the last step, ``dissipated``, ``external_work`` and
    ``gas_work`` since the start (J); the damping ``power``, the ``external_power``, the
    ``growth_power`` and the explicit ``gas_power`` ``P⁺`` at the last step (W);
    ``initial``, ``T0 + U0`` at the first (re)start (J; NaN before it); ``end``, the forces and
    rates of the last step (:class:`StepEnd`)."""

    kinetic: float = 0.0
    strain: float = 0.0
    dissipated: float = 0.0
    power: float = 0.0
    external_work: float = 0.0
    gas_work: float = 0.0
    external_power: float = 0.0
    growth_power: float = 0.0
    gas_power: float = 0.0
    initial: float = math.nan
    end: StepEnd | None = None

    def restart(self, kinetic: float, strain: float, damping_power: float, alpha: float,
                external_power: float = 0.0, growth_power: float = 0.0, gas_power: float = 0.0,
                end: StepEnd | None = None) -> None:
        """Energies, powers and step ``end`` of a (re)started state; the integrals are kept,
        and the jumps of ``kinetic`` and ``strain`` since the last step booked (module
        docstring).  ``damping_power`` the stiffness damping's (W), ``alpha`` the
        mass-proportional Rayleigh coefficient (1/s)."""
        if math.isnan(self.initial):
            self.initial = kinetic + strain
        else:
            self.external_work += kinetic - self.kinetic
            self.gas_work += strain - self.strain
        self.strain = strain
        self.kinetic = kinetic
        self.power = damping_power + 2.0 * alpha * kinetic
        self.external_power = external_power
        self.growth_power = growth_power
        self.gas_power = gas_power
        self.end = end

    def book_gas(self, kinetic: float, strain: float) -> None:
        """The sections changed between steps (gas moved by a controller): the energies of
        the unchanged state with the new sections, the change booked as gas work (J)."""
        self.gas_work += kinetic + strain - self.kinetic - self.strain
        self.kinetic, self.strain = kinetic, strain

    def step(self, h: float, kinetic: float, strain: float, damping_power: float, alpha: float,
             external_power: float = 0.0, growth_power: float = 0.0,
             gas_power: tuple[float, float] = (0.0, 0.0), end: StepEnd | None = None,
             mean_kinetic: float = 0.0) -> None:
        """Book a step of ``h`` (s) that ends with the energies ``kinetic``, ``strain`` (J) and
        the powers ``damping_power``, ``external_power``, ``growth_power`` (W);
        ``gas_power``: the explicit power ``(P⁻, P⁺)`` (W) at the step's end
        (:meth:`structure.solvers.gas_work.GasWork.powers`).  With the step's ``end`` and the
        last one's the works are the mean products of the module docstring (``mean_kinetic``:
        the kinetic energy of the mean velocity, J) instead of the powers' trapezoids."""
        power = damping_power + 2.0 * alpha * kinetic
        start = self.end
        if start is not None and end is not None:
            self.dissipated += (mean_product(h, start.damping_force, end.damping_force,
                                             start.elastic_rate, end.elastic_rate)
                                + 2.0 * alpha * h * mean_kinetic)
            self.external_work += mean_product(h, start.external, end.external, start.v, end.v)
            growth = mean_product(h, _axial(start.damping_force), _axial(end.damping_force),
                                  start.rest_rate, end.rest_rate)
        else:
            self.dissipated += 0.5 * h * (self.power + power)
            self.external_work += 0.5 * h * (self.external_power + external_power)
            growth = 0.5 * h * (self.growth_power + growth_power)
        self.gas_work += 0.5 * h * (self.gas_power + gas_power[0]) - growth
        self.end = end
        self.power = power
        self.external_power = external_power
        self.growth_power = growth_power
        self.gas_power = gas_power[1]
        self.strain = strain
        self.kinetic = kinetic

    def totals(self) -> tuple[float, float, float]:
        """(kinetic, strain, dissipated) (J)."""
        return self.kinetic, self.strain, self.dissipated

    def ledger(self) -> Energies:
        """(kinetic, strain, dissipated, external work, gas work) (J): what samples interpolate."""
        return self.kinetic, self.strain, self.dissipated, self.external_work, self.gas_work

    @property
    def balance_error(self) -> float:
        """``(T + U) − (T0 + U0) − W_ext − W_gas + D`` (J) at the last step."""
        return balance_error(self.ledger(), self.initial)


def balance_error(energies: Energies, initial: float) -> float:
    """``(T + U) − (T0 + U0) − W_ext − W_gas + D`` (J) of ``energies`` (:meth:`EnergyAccount.ledger`)
    and ``initial = T0 + U0`` (J); NaN without the work terms."""
    if len(energies) < 5:
        return math.nan
    kinetic, strain, dissipated, external, gas = energies[:5]
    return kinetic + strain - initial - external - gas + dissipated
