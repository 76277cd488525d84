"""Pointing a dish with a rigid bus and reaction wheels: modified Rodrigues parameters (MRPs),
the reference attitude that turns a body axis onto a target direction, and the MRP feedback
law of Schaub & Junkins in the style of Basilisk's ``mrpFeedback`` (docs/control.md,
"Pointing").  Pure SI: angles in rad, rates in rad/s, torques in N m, momenta in N m s.

Conventions
-----------
An attitude is the active rotation ``Q`` (3, 3) from body to inertial components,
``v_N = Q v_B`` (the ``Q_body_to_orbit`` of the mission layer; ``Q = [NB] = [BN]ᵀ`` in
Schaub & Junkins' notation, and the matrix of ``scipy.spatial.transform.Rotation``).  Its
MRP is

    σ = e tan(Φ/4),    Q = exp(Φ [e]×),

the principal axis ``e`` and angle ``Φ`` (Schaub & Junkins, *Analytical Mechanics of Space
Systems*, 4th ed., AIAA 2018, ch. 3, modified Rodrigues parameters).  ``σ`` and its shadow
``σˢ = −σ/|σ|²`` (angle ``Φ − 2π``) describe the same attitude; ``|σ| ≤ 1`` is the set with
``|Φ| ≤ π``, the short way round, and the one every function here returns.

The plant is a rigid bus whose wheels hold the momentum ``h`` (body frame, relative to the
bus) with total angular momentum ``H = I ω + h`` (``I`` [kg m²] with the wheels locked,
``ω = ω_B/N`` in body components).  The wheels push the bus with the torque ``u`` and
react with ``ḣ = −u`` (body-frame derivative), so with an external torque ``L``

    I ω̇ = −ω × (I ω + h) + u + L,      ḣ = −u,      d(Q H)/dt = Q L

(Schaub & Junkins ch. 4, rigid body with momentum exchange devices): without ``L`` the
inertial momentum ``Q H`` is conserved whatever ``u`` is.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from structure.errors import InvalidInput
from structure.mechanics.rotations import cross, exp_so3, matrix_to_quaternion, skew

FloatArray = NDArray[np.float64]

#: What the dish axis can be pointed at (:func:`target_direction`): the Sun, or the
#: sub-spacecraft point of the primary's surface (nadir).
POINTING_TARGETS = ("sun", "primary")


def target_direction(target: str, sun_position: ArrayLike | None, position: ArrayLike) -> FloatArray | None:
    """Unit direction (3,) from the spacecraft to ``target`` (one of :data:`POINTING_TARGETS`).

    ``sun_position`` [m] is the Sun relative to the spacecraft (None: no Sun, and the Sun
    target gives None); ``position`` [m] the spacecraft relative to the primary's centre.  The
    sub-spacecraft point of a spherical primary of radius ``R`` is ``p = R r̂``, so
    ``(p − r)/|p − r| = −r̂`` for any ``R < |r|``: the direction of the primary's centre.
    """
    if target == "sun":
        return None if sun_position is None else _unit(sun_position, "sun_position")
    if target == "primary":
        return -_unit(position, "position")
    raise InvalidInput(f"pointing target must be one of {POINTING_TARGETS}, got {target!r}")


def mrp_from_matrix(Q: ArrayLike) -> FloatArray:
    """MRP ``σ`` (..., 3) of the rotations ``Q`` (..., 3, 3), with ``|σ| ≤ 1``.

    From the unit quaternion ``(w, v)`` with ``w ≥ 0`` (Shepperd's method,
    :func:`structure.mechanics.rotations.matrix_to_quaternion`): ``σ = v / (1 + w)``.
    ``w = cos(Φ/2) ≥ 0`` selects ``|Φ| ≤ π``, so ``|σ| = tan(|Φ|/4) ≤ 1``: the shadow set
    is switched in by the sign choice of the quaternion.
    """
    q = matrix_to_quaternion(Q)
    sigma: FloatArray = q[..., 1:] / (1.0 + q[..., :1])
    return sigma


def mrp_to_matrix(sigma: ArrayLike) -> FloatArray:
    """Rotation ``Q`` (..., 3, 3) of the MRPs ``σ`` (..., 3), either set:

        Q = I + (8 [σ]×² + 4 (1 − σ·σ) [σ]×) / (1 + σ·σ)²

    (the transpose of Schaub & Junkins' ``[BN](σ)``, ch. 3).
    """
    s = np.asarray(sigma, dtype=float)
    s2 = np.einsum("...i,...i->...", s, s)[..., None, None]
    S = skew(s)
    Q: FloatArray = np.eye(3) + (8.0 * (S @ S) + 4.0 * (1.0 - s2) * S) / (1.0 + s2) ** 2
    return Q


def mrp_shadow(sigma: ArrayLike) -> FloatArray:
    """The shadow set ``σˢ = −σ / |σ|²`` (..., 3): the same attitude, angle ``Φ − 2π``.

    Raises :class:`InvalidInput` for ``σ = 0``, whose shadow is at infinity.
    """
    s = np.asarray(sigma, dtype=float)
    s2 = np.einsum("...i,...i->...", s, s)[..., None]
    if np.any(s2 == 0.0):
        raise InvalidInput("the zero MRP (no rotation) has its shadow set at infinity")
    shadow: FloatArray = -s / s2
    return shadow


def mrp_short(sigma: ArrayLike) -> FloatArray:
    """``σ`` where ``|σ| ≤ 1``, its shadow ``−σ/|σ|²`` where ``|σ| > 1`` (..., 3): the
    switching that keeps an integrated MRP on the short way round (Schaub & Junkins ch. 3)."""
    s = np.asarray(sigma, dtype=float)
    s2 = np.einsum("...i,...i->...", s, s)[..., None]
    short: FloatArray = np.where(s2 > 1.0, -s / np.where(s2 > 1.0, s2, 1.0), s)
    return short


def attitude_error(Q_body: ArrayLike, Q_reference: ArrayLike) -> FloatArray:
    """MRP ``σ_BR`` (..., 3) of the body attitude relative to the reference, ``|σ_BR| ≤ 1``.

    ``[RB] = Q_Rᵀ Q_B`` is the rotation taking the reference frame onto the body frame; its
    principal axis has the same components in both frames, so ``σ_BR`` serves as the body
    frame error of the feedback law.  Zero when the body sits on the reference.
    """
    QB = np.asarray(Q_body, dtype=float)
    QR = np.asarray(Q_reference, dtype=float)
    return mrp_from_matrix(np.swapaxes(QR, -1, -2) @ QB)


def _unit(v: ArrayLike, name: str) -> FloatArray:
    """``v / |v|`` for a (3,) vector; :class:`InvalidInput` if it is not a nonzero 3-vector."""
    a = np.asarray(v, dtype=float)
    n = float(np.linalg.norm(a)) if a.shape == (3,) else 0.0
    if not (n > 0.0 and math.isfinite(n)):
        raise InvalidInput(f"{name} must be a finite nonzero 3-vector, got {v!r}")
    unit: FloatArray = a / n
    return unit


def pointing_error(attitude: ArrayLike, axis_body: ArrayLike, target_direction: ArrayLike) -> float:
    """Angle (rad, in [0, π]) between the dish axis ``Q â`` and the target direction ``d̂``:
    ``atan2(|Q â × d̂|, Q â · d̂)``, accurate at small and large angles alike."""
    u = np.asarray(attitude, dtype=float) @ _unit(axis_body, "axis_body")
    d = _unit(target_direction, "target_direction")
    return float(np.arctan2(np.linalg.norm(cross(u, d)), u @ d))


def reference_attitude(axis_body: ArrayLike, target_direction: ArrayLike,
                       attitude: ArrayLike) -> FloatArray:
    """Reference attitude ``Q_R`` (3, 3) with the dish axis on the target: ``Q_R â = d̂``.

    Parameters
    ----------
    axis_body : (3,)
        Dish axis in the body frame (any length; normalised).
    target_direction : (3,)
        Direction to the target in the inertial frame: the Sun, or ``(p − r)/|p − r|`` for a
        point ``p`` on the primary's surface seen from the spacecraft at ``r``.
    attitude : (3, 3)
        The current attitude ``Q`` (body to inertial).

    Notes
    -----
    Rule for the free rotation about the axis: ``Q_R = exp(θ k̂) Q``, the smallest rotation
    of the body that brings the current dish direction ``û = Q â`` onto ``d̂`` (angle
    ``θ = atan2(|û × d̂|, û · d̂)``, axis ``k̂ ∥ û × d̂``).  No rotation taking ``û`` to ``d̂``
    has a smaller angle (a rotation by ``θ`` moves no unit vector by more than ``θ``), so the
    reference is the attitude nearest the current one, and ``σ_BR`` of it is the pure tilt
    of the axis with no twist about it.  ``k`` is made orthogonal to ``û`` before
    normalising, which keeps ``Q_R â = d̂`` to round-off as ``d̂ → −û``.  Exactly opposite
    (``û × d̂ = 0``, ``û · d̂ < 0``) the axis is the body axis least aligned with ``â``, made
    orthogonal to it, in the inertial frame; exactly aligned returns ``Q`` itself.

    Recomputed from the current attitude at every control step, the reference leaves the
    twist about the dish axis free: the law then steers the two tilt angles and only damps
    the twist rate (through ``P ω_BR`` with the reference taken at rest, ``ω_BR = ω_B/N``).
    """
    Q = np.asarray(attitude, dtype=float)
    a = _unit(axis_body, "axis_body")
    d = _unit(target_direction, "target_direction")
    u = Q @ a
    k = cross(u, d)
    k = k - (k @ u) * u
    kn = float(np.linalg.norm(k))
    c = float(u @ d)
    if kn <= np.finfo(float).tiny:
        if c > 0.0:
            return Q.copy()
        n = np.eye(3)[int(np.argmin(np.abs(a)))]
        k = Q @ (n - (n @ a) * a)
        kn = float(np.linalg.norm(k))
    theta = math.atan2(float(np.linalg.norm(cross(u, d))), c)
    Q_R: FloatArray = exp_so3(theta * k / kn) @ Q
    return Q_R


def _symmetric(A: FloatArray) -> bool:
    """Whether the (3, 3) matrix ``A`` is symmetric to round-off (1e-12 of its largest entry)."""
    return bool(np.abs(A - A.T).max() <= 1e-12 * np.abs(A).max())


@dataclass(frozen=True, eq=False)
class MrpFeedback:
    """MRP feedback torque on the bus (Schaub & Junkins ch. 8, Lyapunov MRP feedback; the law
    of Basilisk's ``mrpFeedback`` without the wheel-speed terms).

    The required torque, body frame [N m], is

        L_r = −K σ_BR − P ω_BR − P K_I z + f,      z = K ∫σ_BR dt + I ω_BR,
        f = ω × (I ω + h)   (optional gyroscopic feedforward, else 0),

    with ``σ_BR`` the attitude error (:func:`attitude_error`), ``ω_BR = ω_B/N − ω_R/N`` [rad/s]
    and ``ω = ω_B/N``, both body frame.  For a reference at rest, ``K_I = 0`` and no limit
    active, the Lyapunov function ``V = ½ ωᵀ I ω + 2 K ln(1 + σᵀσ)`` has
    ``V̇ = ωᵀ (u + K σ) = −ωᵀ P ω ≤ 0`` (``σ̇ = ¼ B(σ) ω``, ``σᵀ B(σ) = (1 + σᵀσ) σᵀ``, and
    ``ω · (ω × H) = 0``), with or without ``f``: the law is globally stabilising for a scalar
    ``K`` and a symmetric positive definite ``P``.  The feedforward makes the loop
    ``I ω̇ = −K σ − P ω + L`` exactly; the further terms of a moving reference,
    ``I (ω̇_R − ω × ω_R)``, are left out (the Sun moves by arcseconds per minute).  Under an
    active limit the proof does not hold; tests/test_pointing.py shows convergence from
    150° with the torque limited.  The integral term (``K_I > 0``, off by default)
    removes the steady error ``σ = L/K`` a constant disturbance ``L`` leaves; with it
    the linearised loop ``I θ⃛ + P (1 + K_I I) θ̈ + (K/4) θ̇ + P K_I (K/4) θ = L̇`` is
    stable for every ``K_I ≥ 0`` (Routh), as in Basilisk (there ``δω₀`` is taken as 0 too).
    The caller integrates ``∫σ_BR dt`` [s]; each element is clipped to ``integral_limit``.

    The commanded torque ``u`` is then limited in two steps:

    1. by norm, ``u = L_r min(1, u_max / |L_r|)`` (the direction is kept);
    2. wheel saturation: when ``|h| ≥ h_max`` and ``h · u < 0`` (since ``ḣ = −u``, then
       ``d|h|²/dt = −2 h · u > 0``), the component along ``h`` is cut,
       ``u ← u − (h · u / |h|²) h``, so ``|h|`` stops growing while the torque normal to
       ``h`` still acts.  Step 2 only shortens ``u``, so step 1's bound still holds.

    Attributes
    ----------
    K : float
        Attitude gain [N m] (on the dimensionless MRP).
    P : (3, 3) array
        Rate gain [N m s], symmetric positive definite; a scalar ``p`` means ``p·1``.
    torque_limit : float
        ``u_max``, the largest norm of the commanded torque [N m]; ``inf`` for none.
    momentum_limit : float
        ``h_max``, the largest norm of the wheel momentum [N m s]; ``inf`` for none.
    integral_gain : float
        ``K_I`` [1/(kg m²)]; 0 (the default) turns the integral term off.
    integral_limit : float
        Bound on each element of ``∫σ_BR dt`` [s].
    gyroscopic : bool
        Add the feedforward ``f = ω × (I ω + h)``.
    """

    K: float
    P: FloatArray
    torque_limit: float = math.inf
    momentum_limit: float = math.inf
    integral_gain: float = 0.0
    integral_limit: float = math.inf
    gyroscopic: bool = False

    def __post_init__(self) -> None:
        P = np.asarray(self.P, dtype=float)
        P = P * np.eye(3) if P.ndim == 0 else P.copy()
        if not (P.shape == (3, 3) and np.all(np.isfinite(P)) and _symmetric(P)
                and np.linalg.eigvalsh(P)[0] > 0.0):
            raise InvalidInput(f"P must be a symmetric positive definite 3x3 matrix [N m s], got {self.P!r}")
        P.setflags(write=False)
        object.__setattr__(self, "P", P)
        if not (self.K > 0.0 and math.isfinite(self.K)):
            raise InvalidInput(f"K must be positive and finite [N m], got {self.K!r}")
        for name in ("torque_limit", "momentum_limit", "integral_limit"):
            if not getattr(self, name) > 0.0:
                raise InvalidInput(f"{name} must be positive (inf for none), got {getattr(self, name)!r}")
        if not (self.integral_gain >= 0.0 and math.isfinite(self.integral_gain)):
            raise InvalidInput(f"integral_gain must be >= 0 [1/(kg m^2)], got {self.integral_gain!r}")

    def required_torque(self, sigma_BR: ArrayLike, omega_BR: ArrayLike, h: ArrayLike, *,
                        omega_BN: ArrayLike | None = None, inertia: ArrayLike | None = None,
                        sigma_integral: ArrayLike | None = None) -> FloatArray:
        """``L_r`` (3,) [N m] before the limits; ``omega_BN`` defaults to ``omega_BR`` (a
        reference at rest).  ``inertia`` [kg m²] is needed by the feedforward and the
        integral term, ``sigma_integral`` (``∫σ_BR dt`` [s]) by the integral term."""
        sigma = np.asarray(sigma_BR, dtype=float)
        w_BR = np.asarray(omega_BR, dtype=float)
        L_r: FloatArray = -self.K * sigma - self.P @ w_BR
        if self.integral_gain == 0.0 and not self.gyroscopic:
            return L_r
        if inertia is None:
            raise InvalidInput("the integral term and the gyroscopic feedforward need the inertia")
        J = np.asarray(inertia, dtype=float)
        if self.integral_gain > 0.0:
            if sigma_integral is None:
                raise InvalidInput("the integral term needs sigma_integral, the integral of sigma_BR dt [s]")
            integral = np.clip(np.asarray(sigma_integral, dtype=float), -self.integral_limit,
                               self.integral_limit)
            z = self.K * integral + J @ w_BR
            L_r = L_r - self.integral_gain * (self.P @ z)
        if self.gyroscopic:
            w = w_BR if omega_BN is None else np.asarray(omega_BN, dtype=float)
            L_r = L_r + cross(w, J @ w + np.asarray(h, dtype=float))
        return L_r

    def limited(self, torque: ArrayLike, h: ArrayLike) -> FloatArray:
        """The torque limit by norm, then the cut of the component that would drive ``|h|``
        past ``momentum_limit`` (the two steps of the class docstring), (3,) [N m]."""
        u = np.asarray(torque, dtype=float)
        norm = float(np.linalg.norm(u))
        if norm > self.torque_limit:
            u = u * (self.torque_limit / norm)
        hv = np.asarray(h, dtype=float)
        h2 = float(hv @ hv)
        along = float(hv @ u)
        if h2 > 0.0 and h2 >= self.momentum_limit ** 2 and along < 0.0:
            u = u - (along / h2) * hv
        out: FloatArray = np.array(u, dtype=float)
        return out

    def torque(self, sigma_BR: ArrayLike, omega_BR: ArrayLike, h: ArrayLike, *,
               omega_BN: ArrayLike | None = None, inertia: ArrayLike | None = None,
               sigma_integral: ArrayLike | None = None) -> FloatArray:
        """Commanded torque ``u`` (3,) [N m] of the wheels on the bus, body frame:
        :meth:`required_torque` through :meth:`limited`.  The wheels then obey ``ḣ = −u``."""
        L_r = self.required_torque(sigma_BR, omega_BR, h, omega_BN=omega_BN, inertia=inertia,
                                   sigma_integral=sigma_integral)
        return self.limited(L_r, h)


def design_gains(inertia: ArrayLike, natural_frequency: float, damping: float, *,
                 torque_limit: float = math.inf, momentum_limit: float = math.inf) -> MrpFeedback:
    """Gains for a closed-loop natural frequency ``ω_n`` [rad/s] and damping ratio ``ζ``.

    Derivation: a small rotation ``θ`` about a principal axis ``i`` of ``I`` from rest has
    ``σ = tan(θ/4) ≈ θ/4``, ``ω = θ̇`` and no gyroscopic coupling, so Euler's equation with
    ``u = −K σ − P ω`` becomes

        I_i θ̈ + P_i θ̇ + (K/4) θ = 0  ⇔  θ̈ + 2 ζ ω_i θ̇ + ω_i² θ = 0,
        ω_i² = K / (4 I_i),   P_i = 2 ζ ω_i I_i.

    For an isotropic inertia this is ``K = 4 ω_n² I``, ``P = 2 ζ ω_n I``.  ``K`` is a scalar
    (the global stability proof needs one), so an anisotropic bus cannot have one frequency
    on every axis: ``K = 4 ω_n² I_max`` gives the axis of largest inertia ``ω_n`` and the
    others ``ω_i = ω_n √(I_max/I_i) ≥ ω_n``, and ``P = 2 ζ ω_n √I_max · I^{1/2}`` (matrix
    square root, so ``P_i = 2 ζ ω_i I_i`` on each principal axis) gives every axis the
    damping ``ζ``: a step overshoots by ``exp(−ζπ/√(1 − ζ²))`` about any principal axis.

    Parameters
    ----------
    inertia : (3, 3)
        Inertia of the bus with the wheels locked [kg m²], symmetric positive definite.
    natural_frequency : float
        ``ω_n`` [rad/s] > 0.
    damping : float
        ``ζ`` > 0.
    """
    J = np.asarray(inertia, dtype=float)
    if not (natural_frequency > 0.0 and damping > 0.0):
        raise InvalidInput(f"natural_frequency and damping must be positive, got "
                           f"{natural_frequency!r}, {damping!r}")
    if J.shape != (3, 3) or not _symmetric(J):
        raise InvalidInput(f"inertia must be a symmetric 3x3 matrix [kg m^2], got {inertia!r}")
    moments, axes = np.linalg.eigh(J)
    if moments[0] <= 0.0:
        raise InvalidInput(f"inertia must be positive definite, principal moments {moments!r}")
    root = (axes * np.sqrt(moments)) @ axes.T
    root = 0.5 * (root + root.T)
    return MrpFeedback(K=4.0 * natural_frequency ** 2 * float(moments[-1]),
                       P=2.0 * damping * natural_frequency * math.sqrt(moments[-1]) * root,
                       torque_limit=torque_limit, momentum_limit=momentum_limit)
