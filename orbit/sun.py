"""Sun position in the orbit frame: JPL DE421 through skyfield, or a fixed direction.

Earth scenes: :class:`SunEphemeris` gives the geometric position of the Sun
relative to the Earth's centre (m) in ICRS-aligned axes, i.e. the GCRS axes of
the orbit frame. The DE421 kernel is the copy shipped by the ``skyfield-data``
package (1899-07-29 … 2053-10-08); skyfield's ``Loader`` is pointed at that
folder and the built-in timescale is used (no download, ever). The position is
geometric (no light-time or aberration correction; the two shift the direction
by about 20″, i.e. an LEO shadow boundary by ≲ 0.1 s).

Asteroid scenes: :class:`FixedSun`, a direction and distance given by the scene,
or :class:`KeplerSun`, the Sun seen from a small body whose heliocentric
osculating elements are shipped as data (``orbit/apophis_elements.toml``, from
JPL Horizons), propagated as a two-body Kepler orbit with skyfield's
``keplerlib`` and rotated from the ecliptic of J2000 to ICRS axes.

Both expose ``position(t_s)`` with t in seconds since the scene's epoch; a
scalar time gives a (3,) array, an array of n times an (n, 3) array.
"""

from __future__ import annotations

import warnings
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .constants import AU as AU  # re-exported: the ephemeris' length unit
from .errors import EphemerisRangeError, InvalidInput

if TYPE_CHECKING:  # astropy is imported where used: only scenes that fly import it
    from astropy.time import Time

_SECONDS_PER_DAY = 86400.0


def parse_epoch(epoch_iso_utc: str) -> Time:
    """An astropy ``Time`` (UTC) from an ISO 8601 timestamp; :class:`InvalidInput` if malformed.

    Epochs beyond the leap-second table (a few years ahead) make ERFA warn of a
    "dubious year"; the possible error is a future leap second (1 s), so that
    warning is silenced here and in the conversions of the epoch below.
    """
    from astropy.time import Time
    from erfa import ErfaWarning

    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ErfaWarning)
            return Time(epoch_iso_utc, format="isot", scale="utc")
    except ValueError as exc:
        raise InvalidInput(f"epoch {epoch_iso_utc!r} is not an ISO UTC timestamp: {exc}") from None


def _skyfield_data_loader() -> Any:
    """A skyfield Loader reading the files that ``skyfield-data`` ships (never downloading)."""
    with warnings.catch_warnings():
        # skyfield-data warns that its Earth-orientation file is out of date;
        # we use the built-in timescale instead of that file.
        warnings.simplefilter("ignore", RuntimeWarning)
        import skyfield_data

        path = skyfield_data.get_skyfield_data_path()
    from skyfield.api import Loader

    return Loader(path, verbose=False, expire=False)


class SunEphemeris:
    """Sun position relative to the Earth from DE421 (skyfield), GCRS axes, metres.

    Parameters
    ----------
    epoch_iso_utc : str
        The scene's epoch, an ISO 8601 UTC timestamp (``"2024-03-20T00:00:00"``).
        Times given to :meth:`position` are SI seconds after it (TT-uniform).
    node_spacing : float
        Spacing (s) of the ephemeris nodes between which :meth:`position`
        interpolates (default 1 h).

    Notes
    -----
    A skyfield evaluation is too slow to repeat at every structure step (its cost:
    docs/performance.md), so positions and velocities are taken from DE421 at nodes every
    ``node_spacing`` seconds (computed once, when first needed) and joined by
    cubic Hermite interpolation. The error is about h⁴/384·|d⁴r/dt⁴|: the
    Earth–Sun vector varies on time scales of a month (the Earth's motion about
    the Earth–Moon barycentre) and longer, so for h = 1 h it stays below a
    millimetre (the tests check < 1 cm against direct evaluation).
    """

    def __init__(self, epoch_iso_utc: str, node_spacing: float = 3600.0) -> None:
        epoch = parse_epoch(epoch_iso_utc)
        if not float(node_spacing) > 0.0:
            raise InvalidInput(f"node_spacing must be positive, got {node_spacing!r} s")
        self.epoch_iso_utc = epoch_iso_utc
        self.node_spacing = float(node_spacing)
        from erfa import ErfaWarning

        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ErfaWarning)
            tt = epoch.tt
        self._jd1 = float(tt.jd1)
        self._jd2 = float(tt.jd2)
        loader = _skyfield_data_loader()
        self._eph = loader("de421.bsp")
        self._ts = loader.timescale(builtin=True)
        self._sun_from_earth = self._eph["sun"] - self._eph["earth"]
        seg = self._eph.segments[0].spk_segment
        self._jd_range = (float(seg.start_jd), float(seg.end_jd))
        self._check_range(self._jd1 + self._jd2, epoch_iso_utc)
        self._nodes: dict[int, tuple[NDArray[np.float64], NDArray[np.float64]]] = {}

    def _check_range(self, jd: float | NDArray[np.float64], what: str) -> None:
        lo, hi = self._jd_range
        if np.any(jd < lo) or np.any(jd > hi):
            from astropy.time import Time
            from erfa import ErfaWarning

            with warnings.catch_warnings():
                warnings.simplefilter("ignore", ErfaWarning)
                lo_s = Time(lo, format="jd", scale="tdb").utc.isot[:10]
                hi_s = Time(hi, format="jd", scale="tdb").utc.isot[:10]
            raise EphemerisRangeError(
                f"{what} is outside the DE421 ephemeris shipped by skyfield-data "
                f"({lo_s} to {hi_s})")

    def _evaluate(self, t: NDArray[np.floating[Any]]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """DE421 position (m) and velocity (m/s) at times t (s after the epoch), shape (n, 3)."""
        frac = self._jd2 + t / _SECONDS_PER_DAY
        self._check_range(self._jd1 + frac, f"time t = {t.max():.6g} s after {self.epoch_iso_utc}")
        state = self._sun_from_earth.at(self._ts.tt_jd(self._jd1, frac))
        return state.position.m.T, state.velocity.m_per_s.T

    def _node_states(self, k: NDArray[np.int64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Positions and velocities at node indices ``k`` (integers), evaluating missing ones."""
        missing = np.array(sorted(set(k.tolist()) - self._nodes.keys()), dtype=np.int64)
        if missing.size:
            pos, vel = self._evaluate(missing * self.node_spacing)
            for i, kk in enumerate(missing.tolist()):
                self._nodes[kk] = (pos[i], vel[i])
        pos = np.array([self._nodes[kk][0] for kk in k.tolist()])
        vel = np.array([self._nodes[kk][1] for kk in k.tolist()])
        return pos, vel

    def position(self, t_s: ArrayLike) -> NDArray[np.float64]:
        """Geometric Sun position relative to the Earth (m), GCRS axes, at t_s seconds after the epoch."""
        t = np.asarray(t_s, dtype=float)
        flat = np.atleast_1d(t).ravel()
        h = self.node_spacing
        k = np.floor(flat / h).astype(np.int64)
        p0, v0 = self._node_states(k)
        p1, v1 = self._node_states(k + 1)
        u = (flat / h - k)[:, None]
        u2, u3 = u * u, u * u * u
        pos: NDArray[np.float64] = ((2 * u3 - 3 * u2 + 1) * p0 + (u3 - 2 * u2 + u) * h * v0
                                    + (-2 * u3 + 3 * u2) * p1 + (u3 - u2) * h * v1)
        return pos.reshape((*t.shape, 3))


class FixedSun:
    """A Sun at a fixed ``direction`` (3-vector, normalised here) and ``distance`` (m).

    The default distance is 1 au.
    """

    def __init__(self, direction: ArrayLike, distance: float = AU) -> None:
        d = np.asarray(direction, dtype=float)
        n = np.linalg.norm(d) if d.shape == (3,) else 0.0
        if not n > 0.0 or not np.isfinite(n):
            raise InvalidInput(f"Sun direction must be a nonzero 3-vector, got {direction!r}")
        if not float(distance) > 0.0:
            raise InvalidInput(f"Sun distance must be positive, got {distance!r} m")
        self.direction = d / n
        self.distance = float(distance)

    def position(self, t_s: ArrayLike) -> NDArray[np.float64]:
        """Sun position (m) in the orbit frame; the same at every time."""
        t = np.asarray(t_s, dtype=float)
        return np.broadcast_to(self.direction * self.distance, (*t.shape, 3)).copy()


#: Shipped heliocentric elements of 99942 Apophis (JPL Horizons; the file names its source).
APOPHIS_ELEMENTS = Path(__file__).with_name("apophis_elements.toml")

#: Primaries whose Sun an ephemeris gives: the Earth (DE421, :class:`SunEphemeris`) and
#: the bodies with shipped elements (:class:`KeplerSun`), by body name.
EPHEMERIS_PRIMARIES = {"earth": None, "apophis": APOPHIS_ELEMENTS}


class KeplerSun:
    """The Sun seen from a small body on a two-body heliocentric orbit, ICRS axes, metres.

    ``position(t)`` = −r(t), with r the body's heliocentric position propagated by
    Kepler's equation from the osculating elements in ``elements_file`` (a TOML
    file: ``epoch_tdb_jd``, ``eccentricity``, ``semimajor_axis_au``,
    ``inclination_deg``, ``ascending_node_deg``, ``argument_of_perihelion_deg``,
    ``mean_anomaly_deg``, ``gm_au3_d2``; ecliptic and equinox J2000), evaluated
    with skyfield's Kepler orbits (``skyfield.keplerlib``, which also rotates the
    ecliptic to ICRS).  Times are SI seconds after the scene's epoch (UTC ISO).
    The Sun's light time (~8 min) is ignored, like :class:`SunEphemeris`.
    """

    def __init__(self, epoch_iso_utc: str, elements_file: str | Path = APOPHIS_ELEMENTS) -> None:
        import tomllib

        from skyfield.data.spice import inertial_frames
        from skyfield.keplerlib import _KeplerOrbit

        epoch = parse_epoch(epoch_iso_utc)
        try:
            el = tomllib.loads(Path(elements_file).read_text())
            a, e = float(el["semimajor_axis_au"]), float(el["eccentricity"])
            angles = [float(el[k]) for k in ("inclination_deg", "ascending_node_deg",
                                              "argument_of_perihelion_deg", "mean_anomaly_deg")]
            jd_el, gm = float(el["epoch_tdb_jd"]), float(el["gm_au3_d2"])
        except (OSError, KeyError, ValueError, tomllib.TOMLDecodeError) as exc:
            raise InvalidInput(f"orbital elements {elements_file}: {exc}") from None
        if not (0.0 <= e < 1.0 and a > 0.0 and gm > 0.0):
            raise InvalidInput(f"orbital elements {elements_file}: need 0 <= e < 1, a > 0, "
                               f"gm > 0; got e={e}, a={a}, gm={gm}")
        self.name = el.get("name", Path(elements_file).stem)
        self._ts = _skyfield_data_loader().timescale(builtin=True)
        km_per_au = AU / 1e3
        self._orbit = _KeplerOrbit._from_mean_anomaly(
            a * (1.0 - e * e), e, *angles, self._ts.tdb_jd(jd_el),
            gm * km_per_au**3 / _SECONDS_PER_DAY**2, center=10)
        # ecliptic J2000 -> ICRS, as skyfield's own MPC orbits do (skyfield.data.mpc)
        self._orbit._rotation = inertial_frames["ECLIPJ2000"].T
        from erfa import ErfaWarning

        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ErfaWarning)
            tt = epoch.tt
        self._jd1, self._jd2 = float(tt.jd1), float(tt.jd2)

    def heliocentric_position(self, t_s: ArrayLike) -> NDArray[np.float64]:
        """The body's heliocentric position (m), ICRS axes, at t_s seconds after the epoch."""
        t = np.asarray(t_s, dtype=float)
        times = self._ts.tt_jd(self._jd1, self._jd2 + np.atleast_1d(t).ravel() / _SECONDS_PER_DAY)
        pos = np.asarray(self._orbit.at(times).position.m).T
        return pos.reshape((*t.shape, 3))

    def position(self, t_s: ArrayLike) -> NDArray[np.float64]:
        """Sun position (m) relative to the body, ICRS axes, at t_s seconds after the epoch."""
        return -self.heliocentric_position(t_s)
