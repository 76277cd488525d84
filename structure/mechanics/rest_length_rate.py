"""The rest-length rate of every edge, on which the stiffness damping does not act
(docs/modelling.md#energy-balance).

The gas changes the rest lengths ``L0_e(t)`` (:mod:`structure.cells.array`); the elastic
axial strain rate of an element is ``l̇ − L̇0``, not the chord rate ``l̇``.  An edge carries
the parallel elements of neighbouring cells, with one chord and summed stiffness, so its
damping force ``β Σ k_i (l̇ − L̇0_i) = β K_00 (l̇ − ṡ)`` takes the stiffness-weighted mean
rate ``ṡ = Σ k_i L̇0_i / Σ k_i`` (``k_i = E_i A_i / L0_i``, N/m).

``L̇0`` is a one-sided difference over :data:`REST_RATE_STEP` ``· max(1, |t|)``: by default
the left derivative at ``t``, that of the step ending there, and the right one where a step
starts (the integrator's restart): steps land on the loading's kinks, so neither crosses one.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

from .beams import SectionProperties

FloatArray = NDArray[np.float64]
Sections = Callable[[float], SectionProperties]

#: The backward difference (s, times ``max(1, |t|)``) of :func:`rest_length_rates`.
REST_RATE_STEP = 1e-6


def rest_length_rates(sections: Sections, t: float, side: int = -1) -> FloatArray | None:
    """``dL0/dt`` of every element (m/s) at ``t``, the left (``side`` −1) or right (+1)
    derivative (module docstring); ``None`` where the sections do not change (the provider
    returns the same object, or equal rest lengths).  The provider is asked at ``t`` last,
    so a provider that caches one time holds ``t``."""
    delta = side * REST_RATE_STEP * max(1.0, abs(t))
    other = sections(t + delta)
    now = sections(t)
    if other is now or np.array_equal(other.L0, now.L0):
        return None
    rate: FloatArray = (other.L0 - np.asarray(now.L0, dtype=float)) / delta
    return rate


class EdgeRestRates:
    """Each edge's ``ṡ`` (m/s; module docstring) at a time, cached for the provider, the time
    and the rest lengths at it (a Newton iteration asks many times at one ``t``)."""

    def __init__(self) -> None:
        self._cache: tuple[Sections, float, int, FloatArray, FloatArray | None] | None = None

    def at(self, sections: Sections, t: float, element_stiffness: Callable[[SectionProperties], FloatArray],
           sum_over_edges: Callable[[FloatArray], FloatArray], side: int = -1) -> FloatArray | None:
        """``ṡ`` per edge at ``t`` (the ``side`` derivative, :func:`rest_length_rates`), or
        ``None`` where no rest length changes; ``element_stiffness(p)`` gives ``k_i`` (N/m) per
        element, ``sum_over_edges`` sums a per-element array over each edge's elements."""
        cached = self._cache
        if (cached is not None and cached[0] is sections and cached[1] == t and cached[2] == side
                and np.array_equal(cached[3], sections(t).L0)):
            return cached[4]
        rates = rest_length_rates(sections, t, side)
        p = sections(t)
        edge_rate = None
        if rates is not None:
            k = element_stiffness(p)
            edge_rate = sum_over_edges(k * rates) / sum_over_edges(k)
        self._cache = (sections, t, side, np.array(p.L0, dtype=float), edge_rate)
        return edge_rate


def rate_jumps(sections: Sections, t: float) -> bool:
    """Whether the rest-length rates at ``t`` differ left and right (a kink of the gas
    schedule or of a ramp): the damping force on the elastic rate jumps there."""
    left, right = rest_length_rates(sections, t, -1), rest_length_rates(sections, t, 1)
    if left is None or right is None:
        return left is not right
    return not np.allclose(left, right, rtol=1e-9, atol=0.0)
