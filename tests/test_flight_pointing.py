"""Reaction-wheel pointing in an orbit-coupled flight (issue 19): missions/simulate/pointing_bus.py."""

from __future__ import annotations

import numpy as np
import pytest

from missions.api import build_simulation, load_scene
from missions.output.dataset import Recorder
from missions.scenario.errors import ScenarioError
from missions.simulate.pointing_bus import rigid_inertia

POINTING = """
extends = "apophis_concentrator"

[scene]
name = "pointing_test"
duration = "60 s"
output_interval = "1 s"

[structure.material]
density = "1030 kg/m3"

[control]
cycles = 1

[control.pointing]
bus_nodes = [14, 15, 20, 21]
period = "2 s"
natural_frequency = "0.05 / s"
"""


class MomentumRecorder(Recorder):
    """Also keeps, at each sample, the external torque of the coupling's relative loads about
    the COM, Σ x_i × F_i [N m] (SRP + gravity gradient), and the structure's angular momentum
    about its mass centre, Σ m_i (x_i − c) × (v_i − c_v) [N m s] (node masses)."""

    def __init__(self, sim):
        super().__init__()
        self.sim, self.torque, self.momentum = sim, [], []

    def record(self, t, /, **values):
        super().record(t, **values)
        x, v = values["node_position"], values["node_velocity"]
        loads = self.sim.coupling.forces.load(t, x, np.hstack([v, np.zeros_like(v)]))
        self.torque.append(np.cross(x, loads[:, :3]).sum(axis=0))
        m = self.sim.structure.model.nodal_masses(t)
        c, cv = m @ x / m.sum(), m @ v / m.sum()
        self.momentum.append((m[:, None] * np.cross(x - c, v - cv)).sum(axis=0))


def test_rigid_inertia_of_a_square_plate_of_point_masses():
    """Four unit masses at (±1, ±1, 0): I = diag(4, 4, 8) kg m² exactly."""
    p = np.array([[1.0, 1, 0], [-1, 1, 0], [-1, -1, 0], [1, -1, 0]])
    np.testing.assert_allclose(rigid_inertia(p, np.ones(4)), np.diag([4.0, 4.0, 8.0]), atol=1e-14)


def test_wheel_momentum_against_the_integrated_external_torque(tmp_path):
    """60 s of apophis_concentrator's start (the dish at rubber density, 17.6 kg, so that the
    gravity-gradient torque dominates) with the wheels pointing the dish at the Sun.  The
    structure's momentum plus the wheels' changes only by the external torque, so
    h(T) = ∫ (SRP + gravity-gradient torque) dt − ΔL_structure.  Independent estimate: the
    trapezoid integral of the coupling's relative loads' torque at the 1 s samples.
    Tolerance 2 % of |∫τ dt|: the trapezoid rule on 1 s samples of a torque that follows the
    structure's vibrations, and ΔL from the node masses (the consistent mass's rotary
    inertia of the nodes is left out: about 3e-8 N m s here); measured 0.54 % (h alone:
    2.5 %).  The wheels hold the axis on the Sun to better than 1e-4 rad."""
    path = tmp_path / "pointing_test.toml"
    path.write_text(POINTING)
    sim = build_simulation(load_scene(path))
    rec = MomentumRecorder(sim)
    sim.run(rec)
    t = np.array(rec._times)
    tau, L = np.array(rec.torque), np.array(rec.momentum)
    integral = np.sum(0.5 * (tau[1:] + tau[:-1]) * np.diff(t)[:, None], axis=0)
    h = np.array([v for _, v in rec._samples["wheel_momentum"]])
    assert np.linalg.norm(integral) > 1e-7
    residual = h[-1] + (L[-1] - L[0]) - integral
    assert np.linalg.norm(residual) <= 0.02 * np.linalg.norm(integral)
    error = np.array([v for _, v in rec._samples["pointing_error"]])
    assert error.max() < 1e-4
    assert sim.statistics()["pointing_cycles"] == 29


def test_pointing_needs_an_orbit_and_a_bus_in_the_lattice(tmp_path):
    """[control.pointing] without [orbit], or with a node beyond the lattice, is refused with
    the field named."""
    with pytest.raises(ScenarioError, match=r"control\.pointing"):
        load_scene("paraboloid_fd066", ["control.pointing.bus_nodes=[1, 2, 3]"])
    path = tmp_path / "pointing_test.toml"
    path.write_text(POINTING.replace("[14, 15, 20, 21]", "[14, 15, 20, 999]"))
    with pytest.raises(ScenarioError, match=r"control\.pointing\.bus_nodes\[3\]|bus_nodes"):
        load_scene(path)


def test_pointing_at_the_primary(tmp_path):
    """``target = "primary"``: the wheels turn the dish axis onto the sub-spacecraft point,
    direction −r̂ (structure.control.pointing.target_direction).  Checked against what the
    dataset says independently: the recorded pointing_error is the angle between Q â (from
    attitude_quaternion, body → orbit, w-first) and −com_position to 1e-9 rad (the quaternion
    is the best-fit rotation of the same sample); and the first command turns the axis
    towards the target: the orbit-frame torque has a positive component along û × d̂, the
    axis about which the shortest turn runs (the law is −K σ_BR − P ω with σ_BR along −k̂)."""
    from scipy.spatial.transform import Rotation

    path = tmp_path / "pointing_test.toml"
    path.write_text(POINTING.replace('period = "2 s"', 'period = "2 s"\ntarget = "primary"')
                    .replace('duration = "60 s"', 'duration = "20 s"'))
    sim = build_simulation(load_scene(path))
    rec = Recorder()
    sim.run(rec)
    error = np.array([v for _, v in rec._samples["pointing_error"]])
    q = np.array([v for _, v in rec._samples["attitude_quaternion"]])
    r = np.array([v for _, v in rec._samples["com_position"]])
    axis = Rotation.from_quat(q, scalar_first=True).apply([0.0, 0.0, 1.0])
    d = -r / np.linalg.norm(r, axis=1)[:, None]
    expected = np.arctan2(np.linalg.norm(np.cross(axis, d), axis=1), np.sum(axis * d, axis=1))
    assert error[0] > 0.1                      # the dish starts on the Sun, far from nadir
    np.testing.assert_allclose(error, expected, rtol=0, atol=1e-9)
    torque = np.array([v for _, v in rec._samples["wheel_torque"]])
    first = next(i for i, u in enumerate(torque) if np.any(u))
    turn = np.cross(axis[first], d[first])
    body_torque = torque[first]
    orbit_torque = Rotation.from_quat(q[first], scalar_first=True).apply(body_torque)
    assert orbit_torque @ turn > 0.0
