"""The power of the gas on the structure (docs/modelling.md#energy-balance).

The gas drives the sections ``p(t)`` (rest lengths, stiffness, mass: :mod:`structure.cells.array`);
the energies ``E(t, s) = T(t, s) + U(t, s)`` (J) of a state ``s`` then change with ``t`` at
fixed ``s``: the explicit power ``∂E/∂t|_s`` (W), for the rest lengths ``∂U/∂L0 · L̇0``, for
the stiffness ``∂U/∂k · k̇``, for the mass ``½ vᵀ Ṁ v`` (the gas mass joins with the node's
velocity).  It is taken at a step's end state by one-sided differences over
``δ = min(REST_RATE_STEP · max(1, |t|), h / 100)``::

    P⁻ = (E(t, s) − E(t − δ, s)) / δ,    P⁺ = (E(t + δ, s) − E(t, s)) / δ

``P⁻`` closes the step that ends at ``t``, ``P⁺`` opens the next (steps land on the kinks of
the loading, so neither difference crosses one).  The differences approximate, per element
of axial rigidity ``k = EA/L0`` and axial force ``N = k (l − L0)`` and per edge of bending and
torsion rotations ``θ`` (summed rigidities ``K_θ``)::

    ∂U/∂t|_s = Σ_elements (½ k̇ (l − L0)² − N L̇0) + ½ Σ_edges θᵀ K̇_θ θ,   ∂T/∂t|_s = ½ vᵀ Ṁ v

At fixed ``s`` the edge deformations (chord ``l``, ``θ``) do not depend on the sections, so
``U(t ± δ, s)`` is summed from the deformations of the state's one evaluation with the
sections at ``t ± δ`` (:meth:`GasWork.strain_energy`, the evaluation's own sums: equal to the
full evaluation at ``t ± δ`` to the last bit with the compiled kernel), and ``T(t ± δ, s)`` is
one matrix-free mass product each.  Only states whose sections change cost these: a provider
that returns the same sections object for unchanged cells (as
:class:`structure.cells.array.CellArray` does) is recognised by identity.
"""

from __future__ import annotations

import numpy as np
from numba import njit
from numpy.typing import NDArray

from ..mechanics.beams import SectionProperties, deformational_product
from ..mechanics.model import Evaluation, State, StructuralModel
from ..mechanics.rest_length_rate import REST_RATE_STEP

FloatArray = NDArray[np.float64]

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

    def strain_energy(self, t: float, deformation: FloatArray) -> float:
        """``U`` (J) of the edge deformations ``deformation`` (E, 7; :attr:`Evaluation.deformation`)
        with the sections at ``t``: the model's ``½ Σ θ·K_θ θ + ½ Σ k (l − L0)²``, its summed
        rigidities and local moments (:func:`structure.mechanics.beams.deformational_product`)."""
        model = self.model
        p = model.sections(t)
        k00, k, _ = model.kernel.summed_stiffness(p, model._edge_of, model._edge_sum)
        moments = np.empty_like(deformation)
        _local_moments(k, deformation, moments)
        return model.kernel.strain_energy(deformation, moments, model._edge_of, p.L0, k00)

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

    def powers(self, t: float, state: State, h: float, kinetic: float | None = None) -> GasPowers:
        """``(P⁻, P⁺, ev)`` of ``state`` at ``t`` after a step ``h`` (s; module docstring),
        ``ev`` the evaluation of ``state`` itself (the step's last Newton iteration evaluated
        the state one correction earlier), the only one; ``(0, 0, None)`` without evaluations
        where the sections at ``t ± δ`` are those at ``t``.  ``kinetic``: ``T`` (J) of
        ``state`` at ``t`` where the caller has it.  The sections at ``t`` are booked
        last, so a provider that caches one time holds ``t``."""
        model = self.model
        sections = model.sections
        delta = min(REST_RATE_STEP * max(1.0, abs(t)), 0.01 * h)
        now = sections(t)
        if sections(t - delta) is now and sections(t + delta) is now:
            self.mark(t)
            return 0.0, 0.0, None
        if kinetic is None:
            kinetic = model.kinetic_energy(t, state)
        ev = model.evaluate(t, state)
        d = ev.deformation
        assert d is not None, "the model's evaluations carry their edge deformations"
        before = model.kinetic_energy(t - delta, state) + self.strain_energy(t - delta, d)
        after = model.kinetic_energy(t + delta, state) + self.strain_energy(t + delta, d)
        self.mark(t)
        energy = kinetic + ev.strain_energy
        return (energy - before) / delta, (after - energy) / delta, ev


@njit(cache=True, error_model="numpy")
def _local_moments(k: FloatArray, d: FloatArray, out: FloatArray) -> None:
    """Per edge ``K_l d`` (7,) of the summed rigidities ``k`` (E, 4) and deformations ``d``
    (E, 7) into ``out`` (E, 7): the local moments ``out[:, 1:]`` of the elastic forces
    (:func:`structure.mechanics.corotational_kernel.local_elastic_forces` without its axial
    rigidity, which the strain energy does not use)."""
    for e in range(d.shape[0]):
        deformational_product(k[e], d[e], out[e])
