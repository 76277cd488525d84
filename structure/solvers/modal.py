"""Modal analysis: ``K φ = ω² M φ`` about a configuration (docs/modelling.md#equations-of-motion-and-solvers).

Sparse shift-invert Lanczos (``scipy.sparse.linalg.eigsh``) with a small
negative shift, so the singular stiffness of a free structure is fine.  Modes
whose ``ω²`` is below ``rigid_tol`` times the largest computed one are the
rigid-body modes and are reported apart.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse.linalg as spla

from ..errors import InvalidInput
from ..mechanics.model import State, StructuralModel
from .factorization import shift_invert

#: Seed of the Lanczos start vector (any fixed value: the results are the same modes to
#: round-off, and the same bits from run to run).
LANCZOS_SEED = 20160101


@dataclass
class Modes:
    """Elastic natural frequencies (Hz, ascending) and mode shapes (n_dof, k); rigid modes apart."""

    frequencies_hz: np.ndarray
    shapes: np.ndarray
    n_rigid: int
    rigid_omega2: np.ndarray


def natural_modes(model: StructuralModel, t: float = 0.0, state: State | None = None,
                  count: int = 6, rigid_tol: float = 1e-6) -> Modes:
    """The ``count`` lowest elastic modes of ``model`` at ``t`` about ``state`` (default: undeformed)."""
    state = model.initial_state() if state is None else state
    free = model.free
    tangent = model.evaluate(t, state, tangent=True).K
    assert tangent is not None, "evaluate(tangent=True) gives the tangent"
    K = tangent[free][:, free].tocsc()
    M = model.mass_matrix(t, state)[free][:, free].tocsc()
    n_rigid_max = 6 if model.held_nodes.size == 0 else 0
    k = count + n_rigid_max
    if k >= len(free):
        raise InvalidInput(f"asked for {count} modes of a model with {len(free)} free DOF")
    # Shift below zero, scaled to the problem: a fraction of the mean diagonal ratio.
    scale = float(np.mean(K.diagonal()) / np.mean(M.diagonal()))
    # A fixed pseudo-random start vector: ARPACK's own is random, which makes the computed
    # frequencies differ between runs at the 1e-10 level; a constant vector would be
    # orthogonal to every antisymmetric mode of a symmetric lattice.
    start = np.random.default_rng(LANCZOS_SEED).standard_normal(K.shape[0])
    sigma = -1e-6 * scale
    w2, phi = spla.eigsh(K, k=k, M=M, sigma=sigma, which="LM", v0=start, OPinv=shift_invert(K, M, sigma))
    order = np.argsort(w2)
    w2, phi = w2[order], phi[:, order]
    rigid = w2 < rigid_tol * max(abs(w2[-1]), 1e-300)
    n_rigid = int(rigid.sum())
    shapes = np.zeros((model.frame.n_dof, k - n_rigid))
    shapes[free] = phi[:, ~rigid]
    freq = np.sqrt(np.maximum(w2[~rigid], 0.0)) / (2 * np.pi)
    return Modes(freq[:count], shapes[:, :count], n_rigid, w2[rigid])
