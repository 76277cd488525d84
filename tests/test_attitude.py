"""missions/simulate/attitude.py on scipy's Rotation (issue 23 §4) against the hand-written
code it replaced: Horn's quaternion eigenvector (JOSA A 4, 1987), kept in
structure.mechanics.rotations.best_fit_quaternion, and the closed-form intrinsic
W-S-R angles ψ = atan2(C10, C00), θ = asin(−C20), φ = atan2(C21, C22).  Both must agree to
round-off (1e-12) on random rotations and deformed shapes."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from missions.simulate.attitude import best_fit_quaternion, rsw_angles, rsw_rows
from structure.mechanics.rotations import best_fit_quaternion as horn_quaternion
from structure.mechanics.rotations import quaternion_to_matrix


def _old_rsw_angles(Q, rows):
    """The closed form the module used before scipy (the reference)."""
    C = rows @ Q
    return np.array([np.arctan2(C[2, 1], C[2, 2]), np.arcsin(np.clip(-C[2, 0], -1, 1)),
                     np.arctan2(C[1, 0], C[0, 0])])


@pytest.mark.parametrize("seed", range(5))
def test_best_fit_quaternion_equals_horns_on_a_deformed_lattice(seed):
    rng = np.random.default_rng(seed)
    p = rng.normal(size=(40, 3)) * [6.0, 0.3, 0.2]            # a beam-like node cloud, m
    m = rng.uniform(0.01, 0.05, size=40)                       # node masses, kg
    Q = Rotation.random(random_state=seed).as_matrix()
    x = p @ Q.T + [7e6, 1.0, -2.0] + rng.normal(scale=1e-3, size=p.shape)   # turned, moved, bent
    q = best_fit_quaternion(p, x, m)
    assert q[0] >= 0.0 and abs(np.linalg.norm(q) - 1.0) < 1e-14
    np.testing.assert_allclose(q, horn_quaternion(p, x, m), atol=1e-12)


def test_best_fit_quaternion_of_a_rigid_turn_is_that_turn():
    # exact recovery of a rigid rotation + translation (the Kabsch/Horn minimum is zero)
    rng = np.random.default_rng(7)
    p, m = rng.normal(size=(12, 3)), rng.uniform(1.0, 2.0, size=12)
    Q = Rotation.from_rotvec([0.3, -1.2, 2.0]).as_matrix()
    q = best_fit_quaternion(p, p @ Q.T + [5.0, 1.0, -2.0], m)
    np.testing.assert_allclose(quaternion_to_matrix(q), Q, atol=1e-12)


@pytest.mark.parametrize("seed", range(5))
def test_rsw_angles_equal_the_closed_form(seed):
    rng = np.random.default_rng(seed)
    r, v = rng.normal(size=3) * 7e6, rng.normal(size=3) * 7.5e3
    Q = Rotation.random(random_state=seed + 10).as_matrix()
    rows = rsw_rows(r, v)
    np.testing.assert_allclose(rsw_angles(Q, rows), _old_rsw_angles(Q, rows), atol=1e-12)


def test_rsw_angles_of_a_pure_pitch_and_undefined_axes():
    # a turn of 40 deg about W alone is psi = 40 deg, phi = theta = 0
    rows = np.eye(3)
    Q = Rotation.from_euler("z", 40, degrees=True).as_matrix()
    np.testing.assert_allclose(rsw_angles(Q, rows), [0.0, 0.0, np.radians(40)], atol=1e-15)
    # a radial fall (r parallel to v): RSW undefined, the angles NaN (as before)
    assert np.isnan(rsw_angles(Q, rsw_rows([7e6, 0, 0], [-10.0, 0, 0]))).all()
