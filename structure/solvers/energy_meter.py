"""What the integrator books into its energy account at a (re)start and after each step
(docs/modelling.md#energy-balance): the energies of the state, the forces and rates at the
step's end (:class:`structure.solvers.energy_account.StepEnd`) and the gas's explicit power
(:mod:`structure.solvers.gas_work`)."""

from __future__ import annotations

from ..mechanics.model import Evaluation, State, StructuralModel
from .energy_account import EnergyAccount, StepEnd
from .equation_of_motion import EquationOfMotion
from .gas_work import GasWork


class EnergyMeter:
    """Books the energies of ``model``'s integration into ``account``; the external force of
    a state is the one of ``equation``'s last residual (no load is evaluated again)."""

    def __init__(self, model: StructuralModel, equation: EquationOfMotion, account: EnergyAccount) -> None:
        self.model = model
        self.equation = equation
        self.account = account
        self.gas = GasWork(model)

    def _end(self, state: State, ev: Evaluation) -> StepEnd:
        """The forces and rates of ``state`` (its evaluation ``ev``) at a step's end."""
        return StepEnd(state.v.ravel().copy(), self.equation.external.copy(), ev.elastic_rate,
                       ev.damping_force, ev.rest_rate)

    def restart(self, t: float, state: State, ev: Evaluation, h: float) -> None:
        """Book a (re)start at ``t`` from ``state`` and its evaluation ``ev`` (with the
        right-hand rest-length rates), ``h`` (s) the next step's size."""
        model = self.model
        kinetic = model.kinetic_energy(t, state)
        _, gas_power, _ = self.gas.powers(t, state, h, kinetic)
        self.account.restart(kinetic, ev.strain_energy, ev.damping_power,
                             model.alpha, self.equation.external_power(state), 0.0, gas_power,
                             self._end(state, ev))

    def sections_moved(self, t: float, state: State) -> None:
        """Before a step from ``(t, state)``: gas moved since the last booking (a controller)
        is booked as gas work."""
        if self.gas.changed(t):
            self.account.book_gas(*self.gas.energies(t, state))
            self.gas.mark(t)

    def step(self, h: float, start: State, t1: float, state: State, ev: Evaluation) -> None:
        """Book the step of ``h`` (s) from ``start`` to ``state`` at ``t1``, ``ev`` the
        evaluation of its last Newton iteration (replaced by that of ``state`` where the
        gas powers evaluate it); the kinetic energy of ``state`` is taken once, for the
        account and the gas powers."""
        model = self.model
        kinetic = model.kinetic_energy(t1, state)
        left, right, exact = self.gas.powers(t1, state, h, kinetic)
        ev = ev if exact is None else exact
        mean_kinetic = 0.0
        if model.alpha:
            mean = State(state.x, state.rot, 0.5 * (start.v + state.v))
            mean_kinetic = model.kinetic_energy(t1, mean)
        self.account.step(h, kinetic, ev.strain_energy, ev.damping_power,
                          model.alpha, self.equation.external_power(state), 0.0, (left, right),
                          self._end(state, ev), mean_kinetic)
