"""Centre-of-mass propagation around the primary with REBOUND, in SI units.

The REBOUND simulation holds the primary (mass of the :class:`~orbit.bodies.Body`,
at rest at the origin), the structure's centre of mass as a test particle
(``N_active = 1``, so the primary never feels it) and, on request, a second test
particle on the reference orbit: the same initial state and gravity without the
extra accelerations.  Integrated with the same steps as the COM, the reference
shares its truncation and round-off errors, so their difference (the deviation a
perturbation causes) is free of them (Encke's idea of carrying the deviation apart
from the osculating orbit, Battin 1999, *An Introduction to the Mathematics and
Methods of Astrodynamics*, §9.2). The
gravitational constant is set to astropy's G (m³ kg⁻¹ s⁻²), so positions are in
m, velocities in m/s and times in s, the orbit frame being the primary-centred
inertial frame (docs/modelling.md#units-and-frames). Non-gravitational accelerations (SRP, drag, applied
loads, the extended-body correction ḡ − g(R)) and J2 act on the test particle
through REBOUND's ``additional_forces``.
"""

from __future__ import annotations

import bisect
import math
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .bodies import Body, G
from .errors import InvalidInput, OrbitError, UnknownChoice

#: Integrators accepted by name (REBOUND names; Rein & Spiegel 2015 for IAS15, Rein & Tamayo
#: 2015 for WHFast, Rein, Tamayo & Brown 2019 for SABA): IAS15 (default) and BS
#: (Bulirsch–Stoer) are adaptive; WHFast, SABA and leapfrog are fixed-step symplectic
#: splittings (Kepler drift exact, the extra forces as kicks) and use ``dt``.
INTEGRATORS = ("ias15", "whfast", "saba", "leapfrog", "bs")
DEFAULT_INTEGRATOR = "ias15"
#: The default step ``dt`` of the fixed-step integrators as a fraction of the circular
#: period at the initial radius, T = 2π·√(|r0|³/μ) (5.5 s in a 6771 km LEO).
DEFAULT_STEP_PERIOD_FRACTION = 1e-3

#: An extra acceleration a(t s, r m, v m/s) -> (3,) m/s² of the COM, evaluated by REBOUND.
AccelerationFunction = Callable[[float, NDArray[np.float64], NDArray[np.float64]],
                                NDArray[np.float64] | Sequence[float]]


def circular_velocity(gm: float, r: float) -> float:
    """Speed of a circular orbit of radius ``r`` (m): v = √(μ/r) (m/s)."""
    return math.sqrt(gm / r)


def orbital_period(gm: float, a: float) -> float:
    """Period of an orbit of semi-major axis ``a`` (m): T = 2π·√(a³/μ) (s)."""
    return 2.0 * math.pi * math.sqrt(a**3 / gm)


def specific_energy(gm: float, r: ArrayLike, v: ArrayLike) -> float:
    """Specific orbital energy ε = |v|²/2 − μ/|r| (J/kg)."""
    r = np.asarray(r, dtype=float)
    v = np.asarray(v, dtype=float)
    return 0.5 * float(v @ v) - gm / float(np.linalg.norm(r))


class PiecewiseLinearAcceleration:
    """An acceleration a(t) (m/s², orbit frame) linear in time between knots.

    ``times`` (k,) non-decreasing (s) and ``values`` (k, 3) (m/s²); a(t) is the
    linear interpolation between consecutive knots and constant beyond the
    ends.  Two knots a small time apart carry a jump (a shadow boundary of the
    cylindrical model).  Evaluated in pure Python inside REBOUND's force
    callback (no array is built per evaluation).
    """

    def __init__(self, times: ArrayLike, values: ArrayLike) -> None:
        t = np.asarray(times, dtype=float)
        a = np.asarray(values, dtype=float)
        if t.ndim != 1 or a.shape != (len(t), 3) or len(t) == 0:
            raise InvalidInput(f"piecewise-linear acceleration: times (k,) and values (k, 3) "
                               f"expected, got shapes {t.shape} and {a.shape}")
        if np.any(np.diff(t) < 0.0) or not np.all(np.isfinite(a)):
            raise InvalidInput("piecewise-linear acceleration: times must not decrease and "
                               "values must be finite")
        self.times = t.tolist()
        self.values = [tuple(row) for row in a.tolist()]

    def at(self, t: float) -> tuple[float, float, float]:
        """a(t) as a tuple of three floats."""
        ts, vs = self.times, self.values
        if t <= ts[0]:
            return vs[0]
        if t >= ts[-1]:
            return vs[-1]
        j = bisect.bisect_right(ts, t)
        t0, t1 = ts[j - 1], ts[j]
        w = (t - t0) / (t1 - t0)
        a0, a1 = vs[j - 1], vs[j]
        return (a0[0] + w * (a1[0] - a0[0]), a0[1] + w * (a1[1] - a0[1]),
                a0[2] + w * (a1[2] - a0[2]))


def _vector3(name: str, value: ArrayLike) -> NDArray[np.float64]:
    a = np.asarray(value, dtype=float)
    if a.shape != (3,) or not np.all(np.isfinite(a)):
        raise InvalidInput(f"{name} must be a finite 3-vector, got {value!r}")
    return a


class ComPropagator:
    """REBOUND propagation of the structure's centre of mass about a primary body.

    The propagator advances on request only (:meth:`advance`).

    Parameters
    ----------
    body : orbit.bodies.Body
        The primary (its ``mass`` is the REBOUND particle mass, G from astropy).
    r0, v0 : (3,) arrays
        Initial COM position (m) and velocity (m/s) in the orbit frame.
    t0 : float
        Initial time (s since the scene's epoch).
    integrator : str
        One of :data:`INTEGRATORS` (case-insensitive); default :data:`DEFAULT_INTEGRATOR`.
    j2 : bool
        Add the body's J2 acceleration (needs ``body.j2``; zero for a sphere).
    dt : float, optional
        Step (s) of fixed-step integrators, or the first trial step of the adaptive
        ones.  Default: :data:`DEFAULT_STEP_PERIOD_FRACTION` of the circular period at |r0|.
    reference : bool
        Also carry the reference orbit (:meth:`reference_state`): a test particle
        from (r0, v0) under the primary's gravity (and J2) only, stepped with the COM.
    """

    def __init__(self, body: Body, r0: ArrayLike, v0: ArrayLike, t0: float = 0.0,
                 integrator: str = DEFAULT_INTEGRATOR, j2: bool = False, dt: float | None = None,
                 reference: bool = False) -> None:
        r0 = _vector3("r0", r0)
        v0 = _vector3("v0", v0)
        rn = float(np.linalg.norm(r0))
        if rn == 0.0:
            raise InvalidInput("r0 must not be at the primary's centre")
        name = str(integrator).strip().lower()
        if name not in INTEGRATORS:
            raise UnknownChoice("integrator", integrator, INTEGRATORS)
        if dt is None:
            dt = orbital_period(body.gm, rn) * DEFAULT_STEP_PERIOD_FRACTION
        elif not float(dt) > 0.0:
            raise InvalidInput(f"dt must be positive, got {dt!r} s")
        self.body = body
        self.integrator = name
        self.j2 = bool(j2)
        self._extra: PiecewiseLinearAcceleration | AccelerationFunction | tuple[float, ...] | None = None
        self._velocity_dependent = False
        self._error: Exception | None = None
        import rebound  # here, not at module level: only flying scenes import REBOUND

        sim = rebound.Simulation()
        sim.G = G
        sim.integrator = name
        sim.dt = float(dt)
        sim.t = float(t0)
        sim.add(m=body.mass, x=0.0, y=0.0, z=0.0, vx=0.0, vy=0.0, vz=0.0)
        for _ in range(2 if reference else 1):
            sim.add(m=0.0, x=r0[0], y=r0[1], z=r0[2], vx=v0[0], vy=v0[1], vz=v0[2])
        sim.N_active = 1
        self._sim = sim
        self._install_forces()

    # -- additional forces -------------------------------------------------
    def set_extra_acceleration(self, a: PiecewiseLinearAcceleration | AccelerationFunction | ArrayLike | None,
                               velocity_dependent: bool = True) -> None:
        """Set the non-gravitational acceleration (m/s²) felt by the COM.

        ``a`` is ``None`` (none), a constant 3-vector in the orbit frame, a
        :class:`PiecewiseLinearAcceleration` of time, or a callable
        ``a(t, r, v) -> (3,)`` with t in s and (r, v) the COM state
        relative to the primary. For a callable, REBOUND is told the force
        depends on velocity (drag) unless ``velocity_dependent=False``. The
        value holds until changed: the coupling loop sets it per interval.
        """
        if isinstance(a, PiecewiseLinearAcceleration):
            self._extra = a
            self._velocity_dependent = False
        elif a is None or callable(a):
            self._extra = a
            self._velocity_dependent = bool(velocity_dependent) and a is not None
        else:
            self._extra = tuple(float(c) for c in _vector3("extra acceleration", a))
            self._velocity_dependent = False
        self._install_forces()

    def _install_forces(self) -> None:
        sim = self._sim
        if self._extra is None and not self.j2:
            from rebound.simulation import AFF as _ForceCallback

            sim._additional_forces = _ForceCallback()  # null pointer: no callback at all
            sim.force_is_velocity_dependent = 0
            return
        sim.additional_forces = self._forces
        sim.force_is_velocity_dependent = 1 if self._velocity_dependent else 0

    def _j2_acceleration(self, x: float, y: float, z: float) -> tuple[float, float, float]:
        """:func:`orbit.gravity.j2_acceleration` at (x, y, z) m in plain floats (m/s²),
        for the force callback (no array per evaluation)."""
        b = self.body
        r2 = x * x + y * y + z * z
        k = -1.5 * b.j2 * b.gm * b.radius**2 / (r2 * r2 * math.sqrt(r2))
        s = 5.0 * z * z / r2
        return k * x * (1.0 - s), k * y * (1.0 - s), k * z * (3.0 - s)

    def _forces(self, simp: Any) -> None:
        sim = simp.contents
        ps = sim.particles
        p0, p1 = ps[0], ps[1]
        x, y, z = p1.x - p0.x, p1.y - p0.y, p1.z - p0.z
        ax = ay = az = 0.0
        if self.j2:
            ax, ay, az = self._j2_acceleration(x, y, z)
            if sim.N == 3:
                p2 = ps[2]
                r0, r1, r2 = self._j2_acceleration(p2.x - p0.x, p2.y - p0.y, p2.z - p0.z)
                p2.ax += r0
                p2.ay += r1
                p2.az += r2
        extra = self._extra
        if extra is not None:
            if isinstance(extra, PiecewiseLinearAcceleration):
                e0, e1, e2 = extra.at(sim.t)
            elif callable(extra):
                try:
                    e = extra(sim.t, np.array((x, y, z)),
                              np.array((p1.vx - p0.vx, p1.vy - p0.vy, p1.vz - p0.vz)))
                    e0, e1, e2 = (float(c) for c in e)
                except Exception as exc:  # an exception must not vanish inside the C callback
                    self._error = exc
                    sim.stop()
                    return
            else:
                e0, e1, e2 = extra
            ax += e0
            ay += e1
            az += e2
        p1.ax += ax
        p1.ay += ay
        p1.az += az

    # -- integration -------------------------------------------------------
    @property
    def t(self) -> float:
        """Current time (s since the scene's epoch)."""
        t: float = self._sim.t
        return t

    def advance(self, t: float) -> None:
        """Integrate to exactly ``t`` (s); ``t`` must not be before the current time."""
        t = float(t)
        if t < self._sim.t:
            raise InvalidInput(f"advance: t = {t!r} s is before the current time {self._sim.t!r} s")
        self._sim.integrate(t, exact_finish_time=1)
        if self._error is not None:
            exc, self._error = self._error, None
            raise OrbitError(f"extra acceleration failed at t = {self._sim.t:.6g} s: {exc}") from exc

    def state(self, particle: int = 1) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """COM position (m) and velocity (m/s) relative to the primary, orbit frame."""
        ps = self._sim.particles
        p0, p1 = ps[0], ps[particle]
        r = np.array((p1.x - p0.x, p1.y - p0.y, p1.z - p0.z))
        v = np.array((p1.vx - p0.vx, p1.vy - p0.vy, p1.vz - p0.vz))
        return r, v

    def reference_state(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Position (m) and velocity (m/s) on the reference orbit (``reference=True``)."""
        if self._sim.N < 3:
            raise InvalidInput("this propagator carries no reference orbit (reference=False)")
        return self.state(2)
