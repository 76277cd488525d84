"""Step-size control of the generalised-α integrator (docs/modelling.md#time-integration).

The local displacement error of a step ``h`` (s) is estimated on the translational DOF as
(Zienkiewicz & Xie 1991)::

    e = |beta - 1/6| h² max_i |a_{n+1,i} - a_{n,i}|   (m)

and compared with the tolerance ``tol``: the step is rejected when ``e > tol`` (unless it is
at ``min_step`` already) and retried with ``h max(0.9 (tol/e)^(1/3), 0.2)``, not below
``min_step``.  An accepted step proposes the next one from the
same factor ``0.9 (tol/e)^(1/3)``, but the step only grows by doubling (by
:data:`STEP_GROWTH` while no step has been rejected) and shrinks only when the factor asks
for 30 % or more: every new step size costs a factorisation of the Newton matrix, which
stays valid while ``h`` is unchanged.  A step whose Newton iteration fails is retried a
quarter as long; with fixed steps each converged step after such a cut doubles the next
one, back to the fixed ``step``.  Steps land on the breakpoints of the loading and on every
stop of the run: the time to the next stop is split into equal steps
(:meth:`StepSizeController.limit`).
"""

from __future__ import annotations

from typing import Protocol

import numpy as np
from numpy.typing import NDArray

from ..errors import IntegrationFailed

#: Growth of the step in one go while no step of the run has been rejected and the error
#: estimate allows it (else doubling).  Every new step size costs a factorisation of the
#: Newton matrix: a run starting far below its natural step gets there in fewer of them.
#: After a rejection the step only doubles: where Newton, not the error estimate, limits
#: the step, growing by four rejects more steps (docs/performance.md).
STEP_GROWTH = 4.0
#: A step whose Newton iteration failed is retried this fraction as long.
FAILED_STEP_FRACTION = 0.25


class StepLimits(Protocol):
    """The settings the controller reads (:class:`structure.solvers.generalized_alpha.AlphaSettings`)."""

    step: float
    adaptive: bool
    tolerance: float
    min_step: float
    max_step: float


class StepSizeController:
    """The step size ``h`` (s) of the next attempt: error-controlled, limited by ``max_step``,
    ``min_step``, the stops of the run and the ``breakpoints`` (s) of the loading.

    ``error_constant`` is ``|beta - 1/6|`` of the integrator
    (:meth:`structure.solvers.alpha_coefficients.AlphaCoefficients.error_constant`).
    """

    def __init__(self, settings: StepLimits, error_constant: float,
                 breakpoints: NDArray[np.float64]) -> None:
        self.settings = settings
        self.error_constant = error_constant
        self.breakpoints = breakpoints
        self.h = settings.step

    def limit(self, t: float, t_end: float) -> float:
        """The next step from ``t`` (s): ``h`` bounded by ``max_step``, ``t_end`` and the next
        breakpoint.

        With adaptive steps the time to the next stop (``t_end`` or a breakpoint) is split
        into equal steps no longer than the error-controlled one: as many steps as clipping
        the last one would take, but one step size instead of two, so one factorisation of
        the Newton matrix instead of two per interval between stops (docs/performance.md).
        """
        h = min(self.h, self.settings.max_step)
        stop = t_end
        nxt = self.breakpoints[self.breakpoints > t + 1e-12]
        if nxt.size:
            stop = min(stop, nxt[0])
        remaining = stop - t
        if remaining <= h:
            return remaining
        if self.settings.adaptive:
            return float(remaining / np.ceil(remaining / h * (1.0 - 1e-9)))
        return h

    def at_breakpoint(self, t: float) -> bool:
        """Whether ``t`` (s) is one of the breakpoints (to 1e-12 of ``max(1, |t|)``)."""
        return bool(np.any(np.abs(self.breakpoints - t) <= 1e-12 * max(1.0, abs(t))))

    def error(self, a1: NDArray[np.float64], a0: NDArray[np.float64], h: float) -> float:
        """Local displacement error estimate (m) of a step ``h`` from the algorithmic
        accelerations ``a0`` to ``a1`` (n*6), on the translational DOF."""
        da = (a1 - a0).reshape(-1, 6)[:, :3]
        return self.error_constant * h * h * float(np.max(np.abs(da)))

    def failed(self, t: float, h: float) -> None:
        """Newton failed on the step ``h`` from ``t``: the next attempt is shorter; raises
        :class:`IntegrationFailed` below ``min_step``."""
        self.h = h * FAILED_STEP_FRACTION
        if self.h < self.settings.min_step:
            raise IntegrationFailed(t, f"Newton did not converge with step {h:.3g} s "
                                    f"(minimum step {self.settings.min_step:.3g} s reached)")

    def accepts(self, a1: NDArray[np.float64], a0: NDArray[np.float64], h: float,
                no_rejection_yet: bool) -> bool:
        """Whether the converged step ``h`` (accelerations ``a0`` to ``a1``) is accurate enough;
        either way ``h`` becomes the next attempt's step (module docstring).
        ``no_rejection_yet``: no step of the run has been rejected (growth by :data:`STEP_GROWTH`)."""
        s = self.settings
        if not s.adaptive:
            self.h = min(max(self.h, 2.0 * h), s.step)     # back to the fixed step after a cut
            return True
        err = self.error(a1, a0, h)
        factor = 0.9 * (s.tolerance / max(err, 1e-300)) ** (1.0 / 3.0)
        if err > s.tolerance and h > s.min_step:
            self.h = max(h * max(factor, 0.2), s.min_step)
            return False
        if factor >= 2.0:
            growth = STEP_GROWTH if factor >= STEP_GROWTH and no_rejection_yet else 2.0
            self.h = max(self.h, growth * h)
        elif factor < 0.7:
            self.h = h * max(factor, 0.5)
        return True
