"""The attitude of a deforming structure: the best-fit rotation of its nodes (docs/datasets.md).

A flexible lattice has no rigid body axes, and a square dish has two equal
moments of inertia, so principal axes are ill-defined.  The attitude is instead
the rotation ``Q`` that best maps the initial node positions ``p_i`` (lattice
body frame, centred on the centre of mass) onto the current ones ``x_i``
(structure frame, axes of the orbit frame), in the mass-weighted least-squares
sense:

    Q = argmin Σ m_i |x_i − Q p_i|²    (Kabsch 1976; Horn 1987)

solved with :meth:`scipy.spatial.transform.Rotation.align_vectors` (weights ``m_i``, both
sets centred on their mass-weighted means): the Kabsch solution by the SVD of the
cross-covariance ``H = Σ m_i p_i x_iᵀ`` with the reflection case excluded, i.e. a proper
rotation, defined whenever the nodes are not all on one line.  It replaces a hand-written
Horn (JOSA A 4, 1987) eigenvector solution (``structure.mechanics.rotations.best_fit_quaternion``,
which the structure core keeps for itself); the two agree to round-off (tests/test_attitude.py).
Quaternions are (w, x, y, z), scalar first, sign chosen with w ≥ 0 (the convention of
:func:`structure.mechanics.rotations.quaternion_to_matrix` and of the dataset's
``attitude_quaternion``); scipy's are scalar last, hence ``scalar_first=True``.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.spatial.transform import Rotation

from orbit.errors import InvalidInput
from orbit.frames import rsw_basis

__all__ = ["best_fit_quaternion", "rsw_angles", "rsw_rows"]


def best_fit_quaternion(p: ArrayLike, x: ArrayLike, m: ArrayLike) -> NDArray[np.float64]:
    """Unit quaternion (w, x, y, z), ``w ≥ 0``, of the mass-weighted best-fit rotation taking
    the node positions ``p`` (n, 3; m) to ``x`` (n, 3; m), weights the node masses ``m``
    (n,; kg): ``Q = argmin Σ m_i |x_i − c_x − Q (p_i − c_p)|²`` (Kabsch 1976), by
    :meth:`scipy.spatial.transform.Rotation.align_vectors`."""
    p, x, m = (np.asarray(a, dtype=float) for a in (p, x, m))
    w = m / m.sum()
    rotation, _ = Rotation.align_vectors(x - w @ x, p - w @ p, weights=m)
    q: NDArray[np.float64] = rotation.as_quat(canonical=True, scalar_first=True)
    return q


def rsw_angles(Q_body_to_orbit: ArrayLike, rsw_from_orbit: ArrayLike) -> NDArray[np.float64]:
    """Angles (rad) of the body axes against RSW: ``(φ about R, θ about S, ψ about W)``.

    With ``C = rsw_from_orbit · Q_body_to_orbit`` (body → RSW) written as the
    intrinsic sequence ``C = R_W(ψ) · R_S(θ) · R_R(φ)`` (first ψ about W, then θ
    about the new S, then φ about the new R; ψ, φ ∈ (−π, π], θ ∈ [−π/2, π/2]).
    For a lattice whose x axis starts along R, ψ is the in-plane (pitch)
    libration angle about the orbit normal.

    The angles are scipy's intrinsic ``"ZYX"`` Euler angles of ``C``
    (:meth:`scipy.spatial.transform.Rotation.as_euler`), reversed; NaN where ``C`` is not
    finite (undefined RSW axes, :func:`rsw_rows`).  At θ = ±π/2 (gimbal lock) scipy warns and
    puts the whole turn about W into ψ.
    """
    C = np.asarray(rsw_from_orbit, dtype=float) @ np.asarray(Q_body_to_orbit, dtype=float)
    if not np.isfinite(C).all():
        return np.full(3, np.nan)
    psi_theta_phi = Rotation.from_matrix(C).as_euler("ZYX")
    angles: NDArray[np.float64] = psi_theta_phi[::-1]
    return angles


def rsw_rows(r: ArrayLike, v: ArrayLike) -> NDArray[np.float64]:
    """RSW rows (3, 3) of the state (r, v) (:func:`orbit.frames.rsw_basis`); NaN where the
    frame is undefined (r ∥ v: a radial fall), so the RSW variables of such samples are NaN."""
    try:
        return rsw_basis(r, v)
    except InvalidInput:
        return np.full((3, 3), np.nan)
