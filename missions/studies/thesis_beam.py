"""The thesis's configuration of the LEO beam (docs/orbit_coupling.md, "What the beams' COM
really does"): a reduced point-mass beam in *absolute* inertial coordinates integrated by
RK45 at MATLAB ode45's default tolerances, as a rung of ``missions accuracy``
(docs/accuracy.md, "Orbit-coupled scenes").

The reduced model of a scene whose lattice is one row of cells: one point mass per
cross-section station of the lattice (its nodes' mass shares summed, at their
mass-weighted centre), consecutive stations joined by axial springs of stiffness
:data:`SPRING_STIFFNESS` and rest length their initial distance, every mass under the
primary's point gravity.  The state is the absolute positions ``x_i`` (|x_i| ≈ 6.8e6 m in
LEO) and velocities, orbit frame:

    ẍ_i = −μ x_i/|x_i|³ + (f_i−1,i − f_i,i+1)/m_i,
    f_i,i+1 = k (|d| − L_i) d/|d|,  d = x_i+1 − x_i

(the absolute coordinates make ``d`` a difference of numbers of 6.8e6 m).  The
initial state is the scene's: the COM state of :func:`missions.simulate.orbit_scene.initial_com_state`,
the stations turned by the initial attitude, moving with ``V0 + ω × p``.  RK45
(Dormand & Prince 1980, scipy's ``RK45``) steps over the whole span with the
error control ``rtol``, ``atol`` (ode45: 1e-3 and 1e-6); the output times are
interpolated from its dense output, as ode45 does for a vector of output times.

The COM is the mass-weighted mean of the stations; the attitude is the rotation of the
line of stations: a line fixes a best-fit rotation only up to a twist about itself, and
the twist-free (smallest) rotation of the initial axis onto the current one is taken.
"""

from __future__ import annotations

import math
import time as _time

import numpy as np
from numba import njit
from numpy.typing import NDArray
from scipy.integrate import RK45

from missions.scenario.errors import ScenarioError
from missions.scenario.loading import Scene
from missions.simulate import orbit_scene
from missions.simulate.build import build_structure

Array = NDArray[np.float64]

#: Axial spring stiffness per station gap (N/m) of the reduced beam: the value of
#: benchmarks/thesis_leo_rk45.py.  It is the lattice's own axial stiffness per station gap,
#: 4 E A/L0 = 45.2 N/m on leo_beam_x with the inflated cell's effective modulus
#: E = V_s/(V + V_s) E_mat (thesis Eq. 3-36; docs/thesis.md, figure Q-axial): the rung's error
#: measures the integration, not a different structure.  (With the film's own E_mat = 4 GPa,
#: which the lattice does not use, 4 E A/L0 would be 1.5e5 N/m, figure Q-axial-film.)
SPRING_STIFFNESS = 45.0
#: MATLAB ode45's default tolerances, the thesis's solver settings.
THESIS_RTOL, THESIS_ATOL = 1e-3, 1e-6


def is_row_of_cells(scene: Scene) -> bool:
    """Whether the scene's lattice is a single row of at least two cells (a beam)."""
    cells = sorted(scene.structure.cells)
    return cells[:2] == [1, 1] and cells[2] >= 2


def reduced_beam(scene: Scene) -> tuple[Array, Array]:
    """The reduced beam of ``scene``: ``(p, m)``, the stations' positions (n, 3) relative
    to the COM in the lattice axes (m) and their masses (n,) (kg), ordered along the beam."""
    structure = build_structure(scene)
    xyz = structure.lattice.frame.node_xyz
    masses = structure.model.nodal_masses(0.0)
    axis = int(np.argmax(np.ptp(xyz, axis=0)))
    _, station = np.unique(np.round(xyz[:, axis], 9), return_inverse=True)
    # the weighted bincounts are float64 (the stubs say integer): asarray makes no copy
    m = np.asarray(np.bincount(station, weights=masses), dtype=np.float64)
    p = np.asarray(np.stack([np.bincount(station, weights=masses * xyz[:, j]) for j in range(3)],
                            axis=1), dtype=np.float64)
    p /= m[:, None]
    return p - (m @ p) / m.sum(), m


def initial_absolute_state(scene: Scene, p: Array) -> tuple[Array, Array, float]:
    """Absolute positions (n, 3) (m) and velocities (n, 3) (m/s) of the stations ``p`` at
    t = 0, and the primary's GM (m³/s²)."""
    if scene.orbit is None:
        raise ScenarioError(scene.path, ("orbit",), "the thesis's beam needs an [orbit] section")
    body = orbit_scene.primary_body(scene.orbit)
    r0, v0 = orbit_scene.initial_com_state(scene.orbit, body)
    Q0, omega = orbit_scene.initial_attitude(scene.orbit, r0, v0)
    offsets = p @ Q0.T
    return r0 + offsets, v0 + np.cross(omega, offsets), body.gm


@njit(cache=True)
def chain_derivative(y: Array, gm: float, stiffness: float, rest: Array,
                     inverse_mass: Array) -> Array:
    """d/dt of ``y = (x, v)`` (6n,) of the point-mass chain (module docstring)."""
    n = rest.size + 1
    out = np.empty_like(y)
    out[:3 * n] = y[3 * n:]
    for i in range(n):
        x, yy, z = y[3 * i], y[3 * i + 1], y[3 * i + 2]
        r2 = x * x + yy * yy + z * z
        g = -gm / (r2 * math.sqrt(r2))
        out[3 * n + 3 * i] = g * x
        out[3 * n + 3 * i + 1] = g * yy
        out[3 * n + 3 * i + 2] = g * z
    for j in range(n - 1):
        d0 = y[3 * j + 3] - y[3 * j]
        d1 = y[3 * j + 4] - y[3 * j + 1]
        d2 = y[3 * j + 5] - y[3 * j + 2]
        length = math.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
        s = stiffness * (length - rest[j]) / length
        a, b = 3 * n + 3 * j, 3 * n + 3 * j + 3
        out[a] += s * d0 * inverse_mass[j]
        out[a + 1] += s * d1 * inverse_mass[j]
        out[a + 2] += s * d2 * inverse_mass[j]
        out[b] -= s * d0 * inverse_mass[j + 1]
        out[b + 1] -= s * d1 * inverse_mass[j + 1]
        out[b + 2] -= s * d2 * inverse_mass[j + 1]
    return out


def line_quaternion(a0: Array, a: Array) -> Array:
    """Unit quaternion (w, x, y, z), w ≥ 0, of the smallest rotation taking the unit
    vector ``a0`` to the unit vector ``a``: ∝ (1 + a0·a, a0 × a)."""
    q = np.concatenate([[1.0 + a0 @ a], np.cross(a0, a)])
    unit: Array = q / np.linalg.norm(q)
    return unit


def absolute_rk45_run(x0: Array, v0: Array, m: Array, gm: float, times: Array,
                      rtol: float = THESIS_RTOL, atol: float = THESIS_ATOL,
                      stiffness: float = SPRING_STIFFNESS, budget: float | None = None
                      ) -> tuple[Array, Array, Array, bool, int]:
    """Integrate the chain from ``(x0, v0)`` with RK45 over ``[0, times[-1]]``; returns
    ``(t, com (k, 3), quaternion (k, 4), completed, evaluations)`` at the output ``times``
    reached within ``budget`` s of wall time (none: no limit)."""
    n = len(m)
    rest = np.linalg.norm(np.diff(x0, axis=0), axis=1)
    inverse_mass = 1.0 / m
    weights = m / m.sum()
    a0 = (x0[-1] - x0[0]) / np.linalg.norm(x0[-1] - x0[0])
    solver = RK45(lambda t, y: chain_derivative(y, gm, stiffness, rest, inverse_mass), 0.0,
                  np.concatenate([x0.ravel(), v0.ravel()]), float(times[-1]), rtol=rtol,
                  atol=atol)
    deadline = _time.perf_counter() + budget if budget else math.inf
    out_t: list[float] = []
    com: list[Array] = []
    quaternion: list[Array] = []

    def sample(t: float, y: Array) -> None:
        x = y[:3 * n].reshape(n, 3)
        d = x[-1] - x[0]
        out_t.append(float(t))
        com.append(weights @ x)
        quaternion.append(line_quaternion(a0, d / np.linalg.norm(d)))

    sample(0.0, solver.y)
    k, completed = 1, True
    while k < len(times):
        if _time.perf_counter() > deadline:
            completed = False
            break
        solver.step()
        if solver.status == "failed":
            raise RuntimeError(f"RK45 failed at t = {solver.t:g} s: {solver.message}")
        if times[k] <= solver.t:
            dense = solver.dense_output()
            while k < len(times) and times[k] <= solver.t:
                sample(times[k], dense(times[k]))
                k += 1
    return (np.array(out_t), np.array(com), np.array(quaternion), completed, int(solver.nfev))
