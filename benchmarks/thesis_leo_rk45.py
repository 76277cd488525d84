"""Reproduce the thesis's LEO beam COM "deviation" (§4.3.2: ~400 m for the x beam, >2000 m
for y and z) as an artefact of the integration, not physics.

The 50-cell beam is modelled as 51 point masses on a line (0.24 m apart, 0.151 kg in
all) joined by axial springs (k = 45 N/m, missions.studies.thesis_beam.SPRING_STIFFNESS: the
lattice's own axial stiffness per station gap, 4 E A/L0 with the inflated cells' modulus of Eq.
3-36; docs/thesis.md, figure Q-axial),
each mass under point gravity, integrated in *absolute* inertial coordinates
(positions ~6.8e6 m) with scipy's RK45 at MATLAB ode45's defaults (rtol 1e-3,
atol 1e-6), as the thesis did (missions.studies.thesis_beam, also a rung of
``missions accuracy leo_beam_x``), and the COM compared with the exact circular orbit.
The same run at rtol 1e-10, and the two-body orbit started with the thesis's rounded
7.6723 km/s, show where kilometres come from.

    python -m benchmarks.thesis_leo_rk45     (from the repository root)
"""

import numpy as np
from scipy.integrate import solve_ivp

from missions.studies.thesis_beam import absolute_rk45_run

MU, R0, T_END = 3.986004418e14, 6771e3, 6000.0
V_CIRC = np.sqrt(MU / R0)
N = V_CIRC / R0
NODES, SPACING, MASS = 51, 0.24, 0.151


def deviation_rsw(t: np.ndarray, com: np.ndarray) -> np.ndarray:
    """The COM deviation (k, 3) (m) from the exact circular orbit, in its R, S, W axes."""
    exact = R0 * np.stack([np.cos(N * t), np.sin(N * t), 0 * t], axis=1)
    r_hat = exact / R0
    s_hat = np.stack([-r_hat[:, 1], r_hat[:, 0], 0 * t], axis=1)
    d = com - exact
    return np.stack([(d * r_hat).sum(1), (d * s_hat).sum(1), d[:, 2]], axis=1)


def beam_run(axis: int, rtol: float) -> tuple[np.ndarray, int]:
    """The beam along ``axis`` at rest in inertial axes, started with the circular speed."""
    offsets = (np.arange(NODES) - (NODES - 1) / 2) * SPACING
    x0 = np.array([R0, 0.0, 0.0]) + offsets[:, None] * np.eye(3)[axis]
    v0 = np.tile([0.0, V_CIRC, 0.0], (NODES, 1))
    t, com, _, _, nfev = absolute_rk45_run(x0, v0, np.full(NODES, MASS / NODES), MU,
                                           np.linspace(0, T_END, 601), rtol)
    return deviation_rsw(t, com), nfev


def point_run(v0: float, rtol: float) -> tuple[np.ndarray, int]:
    """A point mass started at ``v0`` (m/s) under RK45 at ``rtol``: its deviation and the
    right-hand-side evaluations."""
    def rhs(t: float, y: np.ndarray) -> np.ndarray:
        return np.concatenate([y[3:], -MU * y[:3] / np.linalg.norm(y[:3]) ** 3])
    sol = solve_ivp(rhs, (0, T_END), [R0, 0, 0, 0, v0, 0], method="RK45", rtol=rtol, atol=1e-6,
                    dense_output=True)
    t = np.linspace(0, T_END, 601)
    return deviation_rsw(t, sol.sol(t)[:3].T), sol.nfev


def report(label: str, dev: np.ndarray, nfev: int) -> None:
    """One line: the largest deviation along R, S, W and the evaluations."""
    peak = np.abs(dev).max(axis=0)
    print(f"{label:44s} max |radial| {peak[0]:10.3g} m  |along| {peak[1]:10.3g} m  "
          f"|cross| {peak[2]:9.3g} m  ({nfev} evaluations)", flush=True)


if __name__ == "__main__":
    report("point mass, exact v, RK45 rtol 1e-3", *point_run(V_CIRC, 1e-3))
    report("point mass, v = 7.6723 km/s, RK45 rtol 1e-10", *point_run(7672.3, 1e-10))
    for axis, name in enumerate("xyz"):
        report(f"{name} beam, absolute coordinates, RK45 rtol 1e-3", *beam_run(axis, 1e-3))
    report("x beam, absolute coordinates, RK45 rtol 1e-8", *beam_run(0, 1e-8))
