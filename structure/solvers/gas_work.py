"""The power of the gas on the structure (docs/modelling.md#energy-balance).

The gas drives the sections ``p(t)`` (rest lengths, stiffness, mass: :mod:`structure.cells.array`);
the energies ``E(t, s) = T(t, s) + U(t, s)`` (J) of a state ``s`` then change with ``t`` at
fixed ``s``: the explicit power ``∂E/∂t|_s`` (W), for the rest lengths ``∂U/∂L0 · L̇0``, for
the stiffness ``∂U/∂k · k̇``, for the mass ``½ vᵀ Ṁ v`` (the gas mass joins with the node's
velocity).  It is taken at a step's end state by one-sided differences over
``δ = min(REST_RATE_STEP · max(1, |t|), h / 100)``::

    P⁻ = (E(t, s) − E(t − δ, s)) / δ,    P⁺ = (E(t + δ, s) − E(t, s)) / δ

``P⁻`` closes the step that ends at ``t``, ``P⁺`` opens the next (steps land on the kinks of
the loading, so neither difference crosses one).  Only states whose sections change cost the
three evaluations: a provider that returns the same sections object for unchanged cells (as
:class:`structure.cells.array.CellArray` does) is recognised by identity.
"""

from __future__ import annotations

from ..mechanics.beams import SectionProperties
from ..mechanics.model import Evaluation, State, StructuralModel
from ..mechanics.rest_length_rate import REST_RATE_STEP

#: ``(P⁻, P⁺)`` (W) and the model's evaluation of the state, or ``None`` where no section
#: changes (module docstring).
GasPowers = tuple[float, float, Evaluation | None]


class GasWork:
    """Explicit energy powers of ``model`` with its sections: the sections last booked
    (:meth:`mark`), whether they changed (:meth:`changed`), and :meth:`powers`."""

    def __init__(self, model: StructuralModel) -> None:
        self.model = model
        self.booked: SectionProperties | None = None

    def energies(self, t: float, state: State) -> tuple[float, float]:
        """``(T, U)`` (J) of ``state`` with the sections at ``t``."""
        kinetic, ev = self._evaluated(t, state)
        return kinetic, ev.strain_energy

    def _evaluated(self, t: float, state: State) -> tuple[float, Evaluation]:
        """``T`` (J) and the model's evaluation of ``state`` with the sections at ``t``."""
        model = self.model
        return model.kinetic_energy(t, state), model.evaluate(t, state)

    def mark(self, t: float) -> None:
        """Book the sections at ``t`` as those the energies were last taken with."""
        self.booked = self.model.sections(t)

    def changed(self, t: float) -> bool:
        """Whether the sections at ``t`` are other than those last booked."""
        return self.model.sections(t) is not self.booked

    def powers(self, t: float, state: State, h: float) -> GasPowers:
        """``(P⁻, P⁺, ev)`` of ``state`` at ``t`` after a step ``h`` (s; module docstring),
        ``ev`` the evaluation of ``state`` itself (the step's last Newton iteration evaluated
        the state one correction earlier); ``(0, 0, None)`` without evaluations where the
        sections at ``t ± δ`` are those at ``t``.  The sections at ``t`` are booked last."""
        sections = self.model.sections
        delta = min(REST_RATE_STEP * max(1.0, abs(t)), 0.01 * h)
        now = sections(t)
        if sections(t - delta) is now and sections(t + delta) is now:
            self.mark(t)
            return 0.0, 0.0, None
        before = sum(self.energies(t - delta, state))
        after = sum(self.energies(t + delta, state))
        kinetic, ev = self._evaluated(t, state)       # last: the provider's cache holds t
        self.mark(t)
        energy = kinetic + ev.strain_energy
        return (energy - before) / delta, (after - energy) / delta, ev
