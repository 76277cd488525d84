"""Illuminated fraction ν of points near a spherical occulting body at the origin.

Conical model (Montenbruck & Gill, *Satellite Orbits*, §3.4.2): for a point at
r and the Sun at r_sun, with d = r_sun − r,

- a = asin(R_sun/|d|): apparent radius of the Sun,
- b = asin(R_B/|r|): apparent radius of the occulting body,
- c = acos(−r·d/(|r||d|)): apparent separation of the two centres (evaluated
  as atan2(|r × d|, −r·d)),

ν = 1 if c ≥ a + b (no occultation); ν = 0 if c ≤ b − a (umbra, total);
ν = 1 − b²/a² if c ≤ a − b (annular: the body inside the Sun's disc); otherwise
(penumbra) ν = 1 − A/(π a²) with the overlap area of the two discs
A = a²·acos(x/a) + b²·acos((c − x)/b) − c·y, x = (c² + a² − b²)/(2c),
y = √(a² − x²).

Cylindrical model: ν = 0 behind the body (r·ŝ < 0) within the cylinder of
radius R_B along the Sun direction ŝ, else 1.
"""

import numpy as np

from .errors import InvalidInput, UnknownChoice

#: Nominal solar radius (m), IAU 2015 Resolution B3.
SUN_RADIUS = 6.957e8

MODELS = ("conical", "cylindrical")


def illuminated_fraction(points, r_sun, body_radius, sun_radius=SUN_RADIUS, model="conical"):
    """Fraction ν ∈ [0, 1] of the solar disc seen from each point (vectorised).

    Parameters
    ----------
    points : (n, 3) or (3,) array
        Positions (m) relative to the occulting body's centre (orbit frame).
    r_sun : (3,) array
        Sun position (m) relative to the occulting body's centre.
    body_radius : float
        Radius of the occulting sphere (m).
    sun_radius : float
        Solar radius (m).
    model : {"conical", "cylindrical"}

    Returns
    -------
    nu : (n,) array, or a float for a single point.
    """
    if model not in MODELS:
        raise UnknownChoice("shadow model", model, MODELS)
    if not body_radius > 0.0 or not sun_radius > 0.0:
        raise InvalidInput("illuminated_fraction: body_radius and sun_radius must be positive")
    p = np.asarray(points, dtype=float)
    single = p.ndim == 1
    p = np.atleast_2d(p)
    s = np.asarray(r_sun, dtype=float)
    rn = np.linalg.norm(p, axis=-1)
    if np.any(rn < body_radius):
        raise InvalidInput("illuminated_fraction: a point lies inside the occulting body")
    if model == "cylindrical":
        sh = s / np.linalg.norm(s)
        along = p @ sh
        perp = np.linalg.norm(p - along[:, None] * sh, axis=-1)
        nu = np.where((along < 0.0) & (perp < body_radius), 0.0, 1.0)
        return float(nu[0]) if single else nu

    d = s - p
    dn = np.linalg.norm(d, axis=-1)
    a = np.arcsin(np.minimum(sun_radius / dn, 1.0))
    b = np.arcsin(np.minimum(body_radius / rn, 1.0))
    # c from atan2 of |r × d| and −r·d: accurate also for small separations
    c = np.arctan2(np.linalg.norm(np.cross(p, d), axis=-1), -np.einsum("ij,ij->i", p, d))

    nu = np.ones_like(c)
    umbra = c <= b - a
    annular = (~umbra) & (c <= a - b)
    partial = (c < a + b) & ~umbra & ~annular
    nu[umbra] = 0.0
    nu[annular] = 1.0 - (b[annular] / a[annular]) ** 2
    if np.any(partial):
        ap, bp, cp = a[partial], b[partial], c[partial]
        x = (cp * cp + ap * ap - bp * bp) / (2.0 * cp)
        y = np.sqrt(np.maximum(ap * ap - x * x, 0.0))
        area = (ap * ap * np.arccos(np.clip(x / ap, -1.0, 1.0))
                + bp * bp * np.arccos(np.clip((cp - x) / bp, -1.0, 1.0))
                - cp * y)
        nu[partial] = np.clip(1.0 - area / (np.pi * ap * ap), 0.0, 1.0)
    return float(nu[0]) if single else nu


# --------------------------------------------------------------------------- shadow events

#: Boundaries of the shadow, and the events of crossing them (entry: from lit to shadowed).
BOUNDARIES = ("penumbra", "umbra")
EVENT_KINDS = ("penumbra_entry", "umbra_entry", "umbra_exit", "penumbra_exit")


def shadow_margins(points, r_sun, body_radius, sun_radius=SUN_RADIUS, model="conical"):
    """Signed angular distances (rad) of points from the shadow boundaries; > 0 outside.

    Conical model, with a, b, c of :func:`illuminated_fraction`: the penumbra
    (outer) boundary is the external tangency of the two discs, margin
    c − (a + b); the umbra boundary is the internal tangency, margin
    c − (b − a) (never reached where a > b: there the shadow is annular).
    Cylindrical model: for |r| > R_B, the point is in the cylinder behind the
    body iff its angle θ from the anti-Sun direction −ŝ is below b = asin(R_B/|r|)
    (r·ŝ < 0 and |r| sin θ < R_B); margin θ − b, its only boundary, "umbra".
    Both margins are smooth in the point's position, so their roots are the
    crossing times (:func:`shadow_crossings`).

    Returns a dict boundary -> (n,) array (rad), for the boundaries of the model.
    """
    if model not in MODELS:
        raise UnknownChoice("shadow model", model, MODELS)
    p = np.atleast_2d(np.asarray(points, dtype=float))
    s = np.asarray(r_sun, dtype=float)
    rn = np.linalg.norm(p, axis=-1)
    b = np.arcsin(np.minimum(body_radius / rn, 1.0))
    if model == "cylindrical":
        anti = -s / np.linalg.norm(s)
        theta = np.arctan2(np.linalg.norm(np.cross(p, anti), axis=-1), p @ anti)
        return {"umbra": theta - b}
    d = s - p
    a = np.arcsin(np.minimum(sun_radius / np.linalg.norm(d, axis=-1), 1.0))
    c = np.arctan2(np.linalg.norm(np.cross(p, d), axis=-1), -np.einsum("ij,ij->i", p, d))
    return {"penumbra": c - (a + b), "umbra": c - (b - a)}


def shadow_crossings(position_of_t, t0, t1, r_sun_of_t, body_radius, model="conical",
                     sun_radius=SUN_RADIUS, samples=4, time_tolerance=1e-4):
    """Times in (t0, t1] at which moving points cross the shadow's boundaries.

    The margins of :func:`shadow_margins` are sampled at ``samples + 1`` equally
    spaced times; each sub-interval over which a point's margin changes sign is
    refined by Brent's method (Brent 1973, ch. 4; :func:`scipy.optimize.brentq`)
    to ``time_tolerance`` (s).  A point that enters and leaves a boundary within
    one sub-interval is not seen: choose ``samples`` so that a sub-interval is
    shorter than the shortest crossing of interest (the 8 s penumbra in LEO).

    Parameters
    ----------
    position_of_t : callable
        t (s) -> (n, 3) positions (m) relative to the occulting body's centre.
    t0, t1 : float
        The interval (s), t0 < t1.
    r_sun_of_t : callable
        t (s) -> (3,) Sun position (m) relative to the body's centre.
    body_radius, sun_radius : float
        Radii (m) of the occulting body and the Sun.
    model : {"conical", "cylindrical"}

    Returns
    -------
    list of (t, point index, kind) sorted by time, kind one of :data:`EVENT_KINDS`.
    """
    from scipy.optimize import brentq

    if not t1 > t0:
        raise InvalidInput(f"shadow_crossings: t1 = {t1!r} s must be after t0 = {t0!r} s")
    if int(samples) < 1:
        raise InvalidInput(f"shadow_crossings: samples must be >= 1, got {samples!r}")

    def margins(t, i=slice(None)):
        return shadow_margins(position_of_t(t)[i], r_sun_of_t(t), body_radius, sun_radius,
                              model)

    times = np.linspace(t0, t1, int(samples) + 1)
    values = [margins(t) for t in times]
    events = []
    for boundary in values[0]:
        for k in range(len(times) - 1):
            before, after = values[k][boundary], values[k + 1][boundary]
            for i in np.flatnonzero((before > 0.0) != (after > 0.0)):
                t = brentq(lambda s: margins(s, [i])[boundary][0], times[k], times[k + 1],
                           xtol=time_tolerance)
                events.append((float(t), int(i),
                               f"{boundary}_{'entry' if before[i] > 0.0 else 'exit'}"))
    return sorted(events)
