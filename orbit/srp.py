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

from __future__ import annotations

from typing import Any, overload

import numpy as np
from numba import njit
from numpy.typing import ArrayLike, NDArray

from .constants import SPEED_OF_LIGHT
from .errors import InvalidInput
from .sun import AU

#: Total solar irradiance at 1 au (W/m²), Kopp & Lean 2011, GRL 38, L01706.
SOLAR_CONSTANT = 1361.0

#: Solar radiation pressure at 1 au (N/m²): P⊙ = S⊙/c, c exact (SI).
SOLAR_PRESSURE_1AU: float = SOLAR_CONSTANT / SPEED_OF_LIGHT


@overload
def solar_pressure(distance_m: float | np.floating[Any]) -> float: ...
@overload
def solar_pressure(distance_m: NDArray[np.floating[Any]]) -> NDArray[np.float64]: ...
def solar_pressure(distance_m: ArrayLike) -> float | NDArray[np.float64]:
    """Radiation pressure P = P⊙·(1 au / d)² (N/m²) at a distance ``distance_m`` (m) from the Sun."""
    d = np.asarray(distance_m, dtype=float)
    if np.any(d <= 0.0):
        raise InvalidInput(f"solar_pressure: distance must be positive, got {distance_m!r} m")
    p = SOLAR_PRESSURE_1AU * (AU / d) ** 2
    return float(p) if p.ndim == 0 else p


@njit(cache=True, error_model="numpy")
def plate_force(nx: float, ny: float, nz: float, area: float, sx: float, sy: float, sz: float, nu: float,
                pressure: float, specular: float, diffuse: float) -> tuple[float, float, float]:
    """The flat-plate force (N) of the module docstring on one face (compiled scalar
    function): outward normal n̂, area A (m²), unit Sun direction ŝ, illumination ν."""
    lit = max((nx * sx + ny * sy) + nz * sz, 0.0)
    scale = -pressure * nu * area * lit
    k_s, k_n = 1.0 - specular, 2.0 * (specular * lit + diffuse / 3.0)
    return (scale * (k_s * sx + k_n * nx), scale * (k_s * sy + k_n * ny),
            scale * (k_s * sz + k_n * nz))


@njit(cache=True, error_model="numpy")
def _plate_forces(n: NDArray[np.float64], area: NDArray[np.float64], s: NDArray[np.float64],
                  nu: NDArray[np.float64], pressure: float, specular: NDArray[np.float64],
                  diffuse: NDArray[np.float64], out: NDArray[np.float64]) -> None:
    for f in range(n.shape[0]):
        out[f, 0], out[f, 1], out[f, 2] = plate_force(
            n[f, 0], n[f, 1], n[f, 2], area[f], s[f, 0], s[f, 1], s[f, 2], nu[f], pressure,
            specular[f], diffuse[f])


def check_reflectivities(specular: float | ArrayLike, diffuse: float | ArrayLike) -> None:
    """Raise InvalidInput unless 0 ≤ ρs, ρd and ρs + ρd ≤ 1 (floats or arrays)."""
    ok: bool | np.bool_
    if isinstance(specular, float) and isinstance(diffuse, float):
        ok = specular >= 0.0 and diffuse >= 0.0 and specular + diffuse <= 1.0 + 1e-12
    else:
        rs, rd = np.asarray(specular, dtype=float), np.asarray(diffuse, dtype=float)
        ok = np.all(rs >= 0.0) and np.all(rd >= 0.0) and np.all(rs + rd <= 1.0 + 1e-12)
    if not ok:
        raise InvalidInput(f"reflectivities must satisfy 0 <= specular, diffuse and "
                           f"specular + diffuse <= 1; got specular={specular!r}, diffuse={diffuse!r}")


def face_srp_forces(normals: ArrayLike, areas: ArrayLike, s_hat: ArrayLike, nu: ArrayLike, pressure: float,
                    specular: ArrayLike, diffuse: ArrayLike) -> NDArray[np.float64]:
    """SRP force (N) on each face, orbit frame (:func:`plate_force` per face).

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
    check_reflectivities(specular, diffuse)
    n = np.ascontiguousarray(normals, dtype=float)
    f = len(n)

    def per_face(a: ArrayLike, shape: tuple[int, ...]) -> NDArray[np.float64]:
        return np.ascontiguousarray(np.broadcast_to(np.asarray(a, dtype=float), shape))

    out = np.empty((f, 3))
    _plate_forces(n, per_face(areas, (f,)), per_face(s_hat, (f, 3)), per_face(nu, (f,)),
                  float(pressure), per_face(specular, (f,)), per_face(diffuse, (f,)), out)
    return out
