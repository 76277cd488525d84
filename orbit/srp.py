"""Solar radiation pressure on flat faces.

Solar radiation pressure at 1 au: P⊙ = S⊙/c = 4.540e-6 N/m², the total solar
irradiance S⊙ = 1360.8 ± 0.5 W/m² measured by SORCE/TIM at solar minimum (Kopp & Lean
2011, *Geophys. Res. Lett.* 38, L01706; rounded to 1361 W/m² as in IAU 2015
Resolution B3) divided by the speed of light c (astropy), scaled with the inverse square
of the Sun distance (Montenbruck & Gill, *Satellite Orbits*, §3.4).

Flat-plate force on a face of area A, outward normal n̂, with ŝ the unit vector
from the face towards the Sun and cos θ = n̂·ŝ (Montenbruck & Gill §3.4,
with specular and diffuse reflection):

    F = −P·ν·A·cos θ·[(1 − ρs)·ŝ + 2(ρs·cos θ + ρd/3)·n̂]   for cos θ > 0,
    F = 0                                                  otherwise.

The (1 − ρs)·ŝ term is the incident momentum not returned by specular
reflection, the n̂ term the recoil of the reflected light; both push the lit face away from
the Sun (F·ŝ < 0 and F·n̂ < 0). With ρs = 1 at normal incidence |F|/A = 2P.
"""

import numpy as np
from astropy import constants as _const

from .errors import InvalidInput
from .sun import AU

#: Total solar irradiance at 1 au (W/m²), Kopp & Lean 2011, GRL 38, L01706.
SOLAR_CONSTANT = 1361.0

#: Solar radiation pressure at 1 au (N/m²): P⊙ = S⊙/c, c from astropy (exact SI value).
SOLAR_PRESSURE_1AU = SOLAR_CONSTANT / _const.c.value


def solar_pressure(distance_m):
    """Radiation pressure P = P⊙·(1 au / d)² (N/m²) at a distance ``distance_m`` (m) from the Sun."""
    d = np.asarray(distance_m, dtype=float)
    if np.any(d <= 0.0):
        raise InvalidInput(f"solar_pressure: distance must be positive, got {distance_m!r} m")
    p = SOLAR_PRESSURE_1AU * (AU / d) ** 2
    return float(p) if p.ndim == 0 else p


def face_srp_forces(normals, areas, s_hat, nu, pressure, specular, diffuse):
    """SRP force (N) on each face, orbit frame.

    Parameters
    ----------
    normals : (f, 3) array
        Outward unit normals of the faces.
    areas : (f,) array
        Face areas (m²).
    s_hat : (3,) or (f, 3) array
        Unit vector(s) from the face towards the Sun.
    nu : (f,) array or float
        Illuminated fraction of each face (shadow function), 0 … 1.
    pressure : float
        Radiation pressure P (N/m²).
    specular, diffuse : float or (f,) arrays
        Specular and diffuse reflectivities ρs, ρd (ρs + ρd ≤ 1).

    Returns
    -------
    (f, 3) array of forces; zero for faces turned away from the Sun.
    """
    n = np.asarray(normals, dtype=float)
    area = np.asarray(areas, dtype=float)
    s = np.broadcast_to(np.asarray(s_hat, dtype=float), n.shape)
    rs = np.asarray(specular, dtype=float)
    rd = np.asarray(diffuse, dtype=float)
    if np.any(rs < 0.0) or np.any(rd < 0.0) or np.any(rs + rd > 1.0 + 1e-12):
        raise InvalidInput(f"reflectivities must satisfy 0 <= specular, diffuse and "
                           f"specular + diffuse <= 1; got specular={specular!r}, diffuse={diffuse!r}")
    cos_t = np.einsum("ij,ij->i", n, s)
    lit = np.maximum(cos_t, 0.0)
    scale = -pressure * np.asarray(nu, dtype=float) * area * lit
    return scale[:, None] * ((1.0 - rs)[..., None] * s
                             + (2.0 * (rs * lit + rd / 3.0))[..., None] * n)
