"""Primary bodies: gravitational parameter, size, oblateness and rotation (SI units).

Earth (``EARTH``):

- ``gm`` = 3.986004418e14 m³/s² and equatorial radius 6 378 137 m: WGS-84
  (NIMA TR8350.2, 3rd ed., Table 3.1 / 3.5; the same GM as EGM2008),
- ``j2`` = 1.08262668e-3: the zonal coefficient of EGM2008
  (J2 = −√5·C̄20, tide-free),
- ``rotation_rate`` = 7.292115e-5 rad/s: the nominal mean angular velocity of
  the Earth (IERS Conventions 2010, Table 1.1; WGS-84),
- ``mass`` = GM/G with G from astropy (CODATA).

Apophis (``APOPHIS``): 99942 Apophis as the thesis uses it (chapter 4, "Effect of
External Forces (Asteroid Case)"): mass 4e10 kg and mean diameter 325 m; the
gravitational parameter is G·m with astropy's G; no oblateness, no rotation
(the scene defines a body-centred inertial frame).
"""

from __future__ import annotations

from dataclasses import dataclass

from .constants import G as G  # re-exported: G is part of this module's vocabulary
from .errors import InvalidInput, UnknownChoice


@dataclass(frozen=True)
class Body:
    """A primary body treated as a sphere (with optional J2) for gravity and shadow.

    Attributes
    ----------
    name : str
    gm : float
        Gravitational parameter μ = G·M (m³/s²).
    radius : float
        Equatorial (or mean) radius (m); also the occulting radius for shadows.
    j2 : float
        Second zonal harmonic (dimensionless), 0 for a sphere.
    rotation_rate : float
        Rotation rate about the frame's z axis (rad/s), used for the
        co-rotating atmosphere.
    mass : float
        Mass (kg); ``gm / G`` when not given.
    """

    name: str
    gm: float
    radius: float
    j2: float = 0.0
    rotation_rate: float = 0.0
    mass: float = 0.0

    def __post_init__(self) -> None:
        if not self.gm > 0.0:
            raise InvalidInput(f"body {self.name!r}: gm must be positive, got {self.gm!r} m3/s2")
        if not self.radius > 0.0:
            raise InvalidInput(f"body {self.name!r}: radius must be positive, got {self.radius!r} m")
        if self.mass == 0.0:
            object.__setattr__(self, "mass", self.gm / G)
        elif not self.mass > 0.0:
            raise InvalidInput(f"body {self.name!r}: mass must be positive, got {self.mass!r} kg")


def spherical_body(name: str, mass: float, radius: float) -> Body:
    """A non-rotating sphere of ``mass`` (kg) and ``radius`` (m), μ = G·mass."""
    mass = float(mass)
    if not mass > 0.0:
        raise InvalidInput(f"body {name!r}: mass must be positive, got {mass!r} kg")
    return Body(name=name, gm=G * mass, radius=float(radius), mass=mass)


EARTH = Body(
    name="earth",
    gm=3.986004418e14,
    radius=6378137.0,
    j2=1.08262668e-3,
    rotation_rate=7.292115e-5,
)

APOPHIS = spherical_body("apophis", mass=4.0e10, radius=325.0 / 2.0)

_BODIES = {b.name: b for b in (EARTH, APOPHIS)}
#: Names of the built-in bodies (:func:`body_named`).
BODY_NAMES = tuple(_BODIES)


def body_named(name: str) -> Body:
    """The built-in body called ``name`` (case-insensitive): ``"earth"`` or ``"apophis"``.

    Raises :class:`~orbit.errors.UnknownChoice` naming the bad value and the valid names.
    """
    key = str(name).strip().lower()
    try:
        return _BODIES[key]
    except KeyError:
        raise UnknownChoice("body", name, sorted(_BODIES)) from None
