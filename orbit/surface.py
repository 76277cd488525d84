"""Surface forces on a structure's faces at a given centre-of-mass state:
illumination (with the primary's shadow), solar radiation pressure and drag.

The structure is given by its faces as arrays — centres ``c`` (f, 3), m,
relative to the centre of mass; outward unit normals ``n`` (f, 3); areas
``A`` (f,), m² — and the centre of mass by its position ``R`` (3,), m, and
velocity ``V`` (3,), m/s, in the primary-centred inertial frame.  A face at
``R + c`` is lit by the fraction ν of the solar disc that the primary does not
hide (:func:`orbit.shadow.illuminated_fraction`; ν = 1 without a shadow
model, 0 for a face centre inside the primary), pushed by the flat-plate SRP
of :func:`orbit.srp.face_srp_forces` (Montenbruck & Gill 2000, §3.4), and
dragged by the free-molecular flat-plate force of
:func:`orbit.drag.face_drag_forces` in air co-rotating with the primary.
Every function returns forces in N, inertial axes, one row per face.
"""

from __future__ import annotations

import numpy as np

from .drag import corotating_air_velocity, face_drag_forces
from .shadow import illuminated_fraction
from .srp import face_srp_forces


def face_illumination(points, r_sun, body_radius, shadow) -> np.ndarray:
    """Illuminated fraction ν (f,) of the solar disc seen from ``points`` (f, 3), m.

    ``shadow`` is ``"none"`` (ν = 1) or a model of :data:`orbit.shadow.MODELS`;
    points inside the primary (``|p| < body_radius``) are unlit.
    """
    points = np.asarray(points, dtype=float)
    nu = np.ones(len(points))
    if shadow == "none":
        return nu
    outside = np.linalg.norm(points, axis=1) >= body_radius
    nu[~outside] = 0.0
    nu[outside] = illuminated_fraction(points[outside], r_sun, body_radius, model=shadow)
    return nu


def srp_surface_forces(R, centres, normals, areas, r_sun, pressure, specular, diffuse, *,
                       body_radius, shadow="none"):
    """SRP forces (f, 3), N, and illumination ν (f,) of faces at ``R + centres``.

    ``pressure`` is the radiation pressure P, N/m², at the structure;
    ``specular``/``diffuse`` the reflectivities ρs, ρd; ``r_sun`` (3,) the Sun's
    position, m.  The Sun direction ŝ is taken per face.
    """
    points = np.asarray(R, dtype=float) + centres
    to_sun = np.asarray(r_sun, dtype=float) - points
    s_hat = to_sun / np.linalg.norm(to_sun, axis=1)[:, None]
    nu = face_illumination(points, r_sun, body_radius, shadow)
    return face_srp_forces(normals, areas, s_hat, nu, pressure, specular, diffuse), nu


def drag_surface_forces(R, V, centres, normals, areas, face_velocities, density, cd, *,
                        rotation_rate):
    """Drag forces (f, 3), N, on faces moving at ``V + face_velocities`` (m/s) through air
    of ``density`` (kg/m³) co-rotating at ``rotation_rate`` (rad/s, about z)."""
    v_rel = np.asarray(V, dtype=float) + face_velocities - corotating_air_velocity(
        np.asarray(R, dtype=float) + centres, rotation_rate)
    return face_drag_forces(normals, areas, v_rel, density, cd)
