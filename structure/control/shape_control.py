"""Shape control of the top cell layer: discrete PID, target surfaces, error maps.

Pure numpy kernel (docs/control.md, thesis §3.4 and §4.2.2).  It knows nothing about the
lattice: callers pass the top-face centres of the controlled cells as an array.

PID in velocity form
--------------------
The thesis (Eq. 3-46, after its source [83]) writes the discrete velocity
algorithm

    u_{i+1} = u_i + Kp (1 + τ/Ki + Kd/τ) e_i − Kp (1 + 2 Kd/τ) e_{i−1} + (Kd/τ) e_{i−2}

with the proportional gain missing from the last term.  That is a misprint of the
standard (ISA "ideal" form) controller

    u(t) = Kp [ e(t) + (1/Ti) ∫ e dt + Td de/dt ]

discretised with the rectangle rule for the integral and a backward difference
for the derivative, whose increment is

    u_{i+1} − u_i = Kp (1 + τ/Ti + Td/τ) e_i − Kp (1 + 2 Td/τ) e_{i−1} + Kp (Td/τ) e_{i−2}.

:class:`VelocityPID` uses this standard form (``Kp`` on all three terms).

Dimensions.  Because ``τ/Ki`` and ``Kd/τ`` must be pure numbers, the thesis's
"integral gain" ``Ki`` is the *integral time* ``Ti`` and its "derivative gain"
``Kd`` the *derivative time* ``Td``, both in the unit of τ (s).  The thesis's
``Ki = 0.5`` therefore means ``Ti = 0.5 s`` (per control period τ the integral
term adds ``Kp·τ/Ti`` times the error; with τ = 1 s that is twice the
proportional gain), and ``Kd = 0.1`` means ``Td = 0.1 s``.  The thesis never
states τ; the scene supplies it (its control period).  ``Kp`` carries the units
of actuation per metre of error: kg m⁻¹ when the control action is the gas mass
moved between a top cell and the cell below it (docs/control.md), N m⁻¹ in the thesis's
force formulation.

Start-up.  The thesis makes "the first three error values identical": at the
first update ``e_{−1} = e_{−2} = e_0``.  The first increment is then the pure
integral term ``Kp·(τ/Ti)·e_0``.

Optical least squares
---------------------
The second law (``"optical_least_squares"``) senses each top face's normal (sun
sensors on the faces) and drives the *tilt residual* ``r = (n_x − n*_x, n_y − n*_y)``
(2f,) [rad, to first order] to zero, with ``n*`` the normals that send the
face-centre rays through the focus (:func:`structure.control.optics.ideal_facet_normals`).
With the sensitivity ``J = ∂r/∂u`` (2f, c) [rad kg⁻¹] of the residual to the
cells' gas transfers, each cycle takes the regularised Gauss–Newton step

    δu = argmin ‖J δu + r‖² + λ² ‖δu‖²,    λ = ρ σ₁,

ρ the relative regularisation and σ₁ the largest singular value of J (Tikhonov
regularisation; Hansen 1998, *Rank-Deficient and Discrete Ill-Posed Problems*, SIAM,
the filter factors σᵢ²/(σᵢ² + λ²)): with the SVD ``J = U Σ Vᵀ``,
``δu = −V diag(σᵢ/(σᵢ² + λ²)) Uᵀ r``.  The singular values and the left singular
vectors outside the range of ``J`` are the controllability analysis
(:class:`Controllability`): residual patterns in that complement are tilt patterns the
lattice cannot make.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import InvalidInput

FloatArray = NDArray[np.float64]

#: Target surface: vectorised function of x, y (m, dish frame) returning z (m).
Target = Callable[[FloatArray, FloatArray], FloatArray]

#: Control laws: one velocity PID per top cell on the height signal, or the
#: regularised least-squares step on the sensed facet tilts (module docstring).
CONTROL_LAWS = ("pid", "optical_least_squares")

#: Default relative regularisation ρ = λ/σ₁ of the least-squares step.
DEFAULT_REGULARISATION = 1e-3


def _pid_coefficients(kp: float, ki: float, kd: float, tau: float) -> tuple[float, float, float]:
    """Coefficients (c0, c1, c2) of e_i, e_{i−1}, e_{i−2} in the velocity-form increment."""
    if not (np.isfinite(kp) and np.isfinite(ki) and np.isfinite(kd) and np.isfinite(tau)):
        raise InvalidInput("PID parameters must be finite")
    if tau <= 0.0:
        raise InvalidInput(f"control period tau must be > 0 s, got {tau}")
    if ki <= 0.0:
        raise InvalidInput(f"integral time Ki must be > 0 s, got {ki}")
    if kd < 0.0:
        raise InvalidInput(f"derivative time Kd must be >= 0 s, got {kd}")
    return (kp * (1.0 + tau / ki + kd / tau),
            -kp * (1.0 + 2.0 * kd / tau),
            kp * kd / tau)


class VelocityPID:
    """n independent velocity-form discrete PID controllers (one per top cell).

    ``u_{i+1} = u_i + Kp(1 + τ/Ki + Kd/τ) e_i − Kp(1 + 2Kd/τ) e_{i−1} + Kp(Kd/τ) e_{i−2}``

    (docs/control.md; thesis Eq. 3-46 with the ``Kp`` it omits on the last term restored —
    see the module docstring).  Parameters:

    - ``kp``: proportional gain [actuation per metre of error, e.g. kg m⁻¹];
    - ``ki``: integral *time* Ti [s] (thesis "Ki = 0.5" → 0.5 s);
    - ``kd``: derivative *time* Td [s] (thesis "Kd = 0.1" → 0.1 s);
    - ``tau``: control period τ [s];
    - ``n``: number of controllers;
    - ``u0``: initial actuation (scalar or (n,)), default 0.

    :meth:`update` takes the error vector e_i (n,) [m] and returns u_{i+1} (n,).
    On the first call e_{−1} = e_{−2} = e_0 (the thesis's start-up convention).
    """

    def __init__(self, kp: float, ki: float, kd: float, tau: float, n: int, u0: ArrayLike = 0.0) -> None:
        self.kp, self.ki, self.kd, self.tau = float(kp), float(ki), float(kd), float(tau)
        self.coefficients = _pid_coefficients(self.kp, self.ki, self.kd, self.tau)
        if int(n) < 1:
            raise InvalidInput(f"need at least one controller, got n = {n}")
        self.n = int(n)
        self.u: FloatArray = np.broadcast_to(np.asarray(u0, dtype=float), (self.n,)).copy()
        self._history: tuple[FloatArray, FloatArray] | None = None  # (e_{i-1}, e_{i-2})
        self.steps = 0

    def update(self, error: ArrayLike) -> FloatArray:
        """Advance one control period with error e_i (n,) [m]; return u_{i+1} (n,)."""
        e = np.asarray(error, dtype=float)
        if e.shape != (self.n,):
            raise InvalidInput(f"error vector has shape {e.shape}, expected ({self.n},)")
        if not np.all(np.isfinite(e)):
            raise InvalidInput("control error contains non-finite values")
        e1, e2 = (e.copy(), e.copy()) if self._history is None else self._history
        c0, c1, c2 = self.coefficients
        u: FloatArray = self.u + c0 * e + c1 * e1 + c2 * e2
        self.u = u
        self._history = (e.copy(), e1)
        self.steps += 1
        return u.copy()


def positional_pid(errors: ArrayLike, kp: float, ki: float, kd: float, tau: float,
                   u0: ArrayLike = 0.0) -> FloatArray:
    """Positional (textbook) form of the same discrete PID, for the identity check.

    For an error sequence e_0 … e_{N−1} (shape (N,) or (N, n)) returns
    u_1 … u_N with

        u_{i+1} = b + Kp [ e_i + (τ/Ti) Σ_{j=0..i} e_j + (Td/τ)(e_i − e_{i−1}) ],

    e_{−1} = e_0 (the thesis's start-up convention) and the bias
    b = u0 − Kp·e_0 chosen so that the output continues from u0 without a bump
    (the value the positional law would give "at i = −1").  Differencing two
    consecutive outputs gives exactly the velocity-form increment of
    :class:`VelocityPID`.
    """
    _pid_coefficients(kp, ki, kd, tau)
    e = np.asarray(errors, dtype=float)
    if e.ndim == 0 or e.shape[0] == 0:
        raise InvalidInput("need at least one error sample")
    e_prev = np.concatenate([e[:1], e[:-1]], axis=0)
    integral = np.cumsum(e, axis=0)
    bias = np.asarray(u0, dtype=float) - kp * e[0]
    u: FloatArray = bias + kp * (e + (tau / ki) * integral + (kd / tau) * (e - e_prev))
    return u


def sphere_target(radius: float) -> Target:
    """Spherical dish of radius R [m] (thesis Eq. 3-47, shifted to the dish centre).

    ``z(x, y) = R − sqrt(R² − x² − y²)``: the lower cap of the sphere centred at
    (0, 0, R), i.e. a dish through the origin that curves up towards +z, so the
    target z is positive at the rim and a concave-up mirror facing +z has its
    centre of curvature (where its normals meet) at z = R.  The thesis's
    ``z = sqrt(R² − x² − y²)`` is the same sphere written about its centre; we
    move the origin to the dish centre (thesis Fig. 3-33, point 0) and choose
    the sign that makes the mirror open towards +z.  Points with x² + y² > R²
    raise :class:`InvalidInput`.
    """
    R = float(radius)
    if not R > 0.0:
        raise InvalidInput(f"sphere radius must be > 0 m, got {radius}")

    def z(x: FloatArray, y: FloatArray) -> FloatArray:
        r2 = np.asarray(x, dtype=float) ** 2 + np.asarray(y, dtype=float) ** 2
        if np.any(r2 > R * R):
            raise InvalidInput(f"points lie outside the footprint of a sphere of radius {R} m")
        height: FloatArray = R - np.sqrt(R * R - r2)
        return height

    return z


def paraboloid_target(focal_length: float) -> Target:
    """Paraboloid of focal length f [m] (thesis Eq. 4-1): ``z(x, y) = (x² + y²)/(4f)``.

    Vertex at the dish centre, opening towards +z; rays arriving along −z
    reflect through the focus (0, 0, f).
    """
    f = float(focal_length)
    if not f > 0.0:
        raise InvalidInput(f"focal length must be > 0 m, got {focal_length}")

    def z(x: FloatArray, y: FloatArray) -> FloatArray:
        height: FloatArray = (np.asarray(x, dtype=float) ** 2 + np.asarray(y, dtype=float) ** 2) / (4.0 * f)
        return height

    return z


def dish_centre(top_face_centres: ArrayLike) -> FloatArray:
    """A dish-centre point (3,) [m] from the controlled top-face centres (c, 3).

    x, y: the centroid of the face centres; z: the mean z of the face centres
    nearest that centroid in x-y (the one central cell of an odd array, the four
    central cells of an even one).  This is the thesis's origin "0" at the centre
    of the reflector (Fig. 3-33) for a dish that is symmetric about its axis.
    """
    p = np.asarray(top_face_centres, dtype=float)
    if p.ndim != 2 or p.shape[1] != 3 or p.shape[0] == 0:
        raise InvalidInput(f"top-face centres must have shape (c, 3), got {p.shape}")
    xy = p[:, :2].mean(axis=0)
    d = np.hypot(*(p[:, :2] - xy).T)
    nearest = d <= d.min() + 1e-9 * max(1.0, float(np.ptp(p[:, :2])))
    return np.array([xy[0], xy[1], p[nearest, 2].mean()])


def control_error(top_face_centres: ArrayLike, dish_centre: ArrayLike, target: Target) -> FloatArray:
    """Control error e (c,) [m] of each top cell: target z − actual z.

    Positions are taken in a frame parallel to the structure frame with its
    origin at ``dish_centre`` (3,) (thesis Fig. 3-33): for a face centre (x, y, z)
    in that frame ``e = target(x, y) − z``.  ``e > 0``: the face is below the
    target surface and must rise.  ``target`` is any vectorised (x, y) -> z, e.g.
    :func:`sphere_target` or :func:`paraboloid_target`.
    """
    p = np.asarray(top_face_centres, dtype=float)
    if p.ndim != 2 or p.shape[1] != 3:
        raise InvalidInput(f"top-face centres must have shape (c, 3), got {p.shape}")
    local = p - np.asarray(dish_centre, dtype=float).reshape(3)
    zt = np.asarray(target(local[:, 0], local[:, 1]), dtype=float)
    e: FloatArray = np.broadcast_to(zt, (p.shape[0],)) - local[:, 2]
    return e


def error_percent_of_initial_range(e: ArrayLike, e0: ArrayLike) -> FloatArray:
    """Error as a percentage of the initial error range (thesis Fig. 3-34/3-36, 4-16/4-18).

    ``100 · e / (max(e0) − min(e0))`` [%]: the initial map spans exactly 100 %
    (the thesis's "+40 % at the centre … −60 % in the corner"), and the final
    map is expressed in the same scale.
    """
    initial = np.asarray(e0, dtype=float)
    span = float(np.max(initial) - np.min(initial))
    if not span > 0.0:
        raise InvalidInput("the initial error map has zero range; percentages are undefined")
    percent: FloatArray = 100.0 * np.asarray(e, dtype=float) / span
    return percent


def tilt_residual(normals: ArrayLike, ideal_normals: ArrayLike) -> FloatArray:
    """Tilt residual (2f,) [rad to first order]: ``n_x − n*_x`` of every face, then
    ``n_y − n*_y``, for unit normals (f, 3) near +z and their targets ``n*`` (f, 3)."""
    n = np.asarray(normals, dtype=float)
    s = np.asarray(ideal_normals, dtype=float)
    if n.shape != s.shape or n.ndim != 2 or n.shape[1] != 3:
        raise InvalidInput(f"normals and targets must both be (f, 3), got {n.shape}, {s.shape}")
    return np.concatenate([n[:, 0] - s[:, 0], n[:, 1] - s[:, 1]])


def finite_difference_sensitivity(response: Callable[[FloatArray], ArrayLike], u: ArrayLike,
                                  step: float, backward: ArrayLike | None = None) -> FloatArray:
    """One-sided difference Jacobian (m, c) of ``response(u)`` (m,) at ``u`` (c,).

    Column j is ``(response(u + h_j e_j) − response(u)) / h_j`` with ``h_j = step``
    (forward), or ``h_j = −step`` where ``backward[j]`` is true: the difference is then
    taken away from a bound that a forward step would cross (a transfer at the gas of
    the cell it drains); the truncation error is ``|h_j|/2 · ∂²r/∂u_j²`` either way.
    """
    u0 = np.asarray(u, dtype=float)
    h = float(step)
    if not h > 0.0:
        raise InvalidInput(f"finite-difference step must be > 0, got {step}")
    steps = np.where(np.zeros(u0.size, dtype=bool) if backward is None
                     else np.asarray(backward, dtype=bool), -h, h)
    r0 = np.asarray(response(u0), dtype=float)
    J = np.empty((r0.size, u0.size))
    for j in range(u0.size):
        du = np.zeros_like(u0)
        du[j] = steps[j]
        J[:, j] = (np.asarray(response(u0 + du), dtype=float) - r0) / steps[j]
    return J


@dataclass(frozen=True)
class Controllability:
    """SVD ``J = U Σ Vᵀ`` of a sensitivity (m, c) and what it can and cannot reach.

    ``singular_values`` (min(m, c),) in the unit of J; ``rank``: singular values above
    ``tolerance · σ₁``; ``unreachable`` (m, m − rank): an orthonormal basis of the
    residual patterns outside the range of J (the left singular vectors beyond the
    rank, completed to R^m), which no action changes to first order.
    """

    singular_values: FloatArray
    rank: int
    left: FloatArray
    right: FloatArray
    unreachable: FloatArray

    @classmethod
    def of(cls, J: ArrayLike, tolerance: float = 1e-9) -> Controllability:
        """The SVD of the sensitivity ``J`` (m, c), its rank at ``tolerance · σ₁``."""
        sensitivity = np.asarray(J, dtype=float)
        if sensitivity.ndim != 2 or sensitivity.size == 0:
            raise InvalidInput(f"sensitivity must be a non-empty (m, c) matrix, got {sensitivity.shape}")
        U, S, Vt = np.linalg.svd(sensitivity, full_matrices=True)
        rank = int(np.sum(tolerance * S[0] < S)) if S[0] > 0 else 0
        return cls(singular_values=S, rank=rank, left=U[:, :S.size], right=Vt[:S.size].T,
                   unreachable=U[:, rank:])

    def unreachable_part(self, r: ArrayLike) -> FloatArray:
        """The part (m,) of a residual ``r`` (m,) that no action removes to first order:
        its projection on :attr:`unreachable` (the least-squares residual of J δu = −r)."""
        part: FloatArray = self.unreachable @ (self.unreachable.T @ np.asarray(r, dtype=float))
        return part

    def step(self, r: ArrayLike, regularisation: float = DEFAULT_REGULARISATION) -> FloatArray:
        """The Tikhonov step δu (c,) = argmin ‖J δu + r‖² + (ρ σ₁)² ‖δu‖² (module
        docstring), within the numerical range of J (singular values beyond :attr:`rank` take no step)."""
        rho = float(regularisation)
        if not rho >= 0.0:
            raise InvalidInput(f"regularisation must be >= 0, got {regularisation}")
        S = self.singular_values
        lam2 = (rho * S[0]) ** 2
        keep = np.arange(S.size) < self.rank        # directions J does not reach: no step
        filt = np.zeros_like(S)
        filt[keep] = S[keep] / (S[keep] ** 2 + lam2)
        du: FloatArray = -self.right @ (filt * (self.left.T @ np.asarray(r, dtype=float)))
        return du
