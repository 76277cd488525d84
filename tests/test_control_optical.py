"""The optical least-squares law: tilt residual, finite-difference sensitivity, the
regularised step and the controllability analysis (structure.control.shape_control), and the loop on a
small dish (missions.simulate.control_loop).

References: the forward difference of a quadratic map is exact up to h/2 times its second
derivative (Taylor); the Tikhonov step equals the solution of the regularised normal
equations (J^T J + lambda^2 I) du = -J^T r (Hansen 1998) and, at lambda = 0, numpy's
least-squares solution; the range of J and its orthogonal complement split R^m (linear
algebra); a dish symmetric under x -> -x bends its faces antisymmetrically (mirror symmetry).
"""

import numpy as np
import pytest

from missions.output.dataset import Recorder
from missions.scenario.loading import load_scene
from missions.simulate.control_loop import ControlSimulation
from structure.control.shape_control import Controllability, finite_difference_sensitivity, tilt_residual
from structure.errors import InvalidInput
from structure.mechanics.rotations import exp_so3


def test_tilt_residual_of_a_tilted_face():
    # a face turned by theta about +y has n = (sin theta, 0, cos theta): residual sin theta
    theta = 0.01
    n = exp_so3(np.array([0.0, theta, 0.0])) @ np.array([0.0, 0.0, 1.0])
    r = tilt_residual([n, [0, 0, 1.0]], [[0, 0, 1.0], [0, 0, 1.0]])
    np.testing.assert_allclose(r, [np.sin(theta), 0.0, 0.0, 0.0], atol=1e-18)
    with pytest.raises(InvalidInput):
        tilt_residual([[0, 0, 1.0]], [[0, 0, 1.0], [0, 0, 1.0]])


def test_forward_difference_error_is_half_step_times_second_derivative():
    A = np.array([[1.0, 2.0], [-3.0, 0.5], [0.0, 4.0]])
    quad = np.array([0.7, -1.1, 2.0])
    u0, h = np.array([0.3, -0.2]), 1e-3

    def response(u):
        return A @ u + quad * u[0] ** 2          # d2/du0^2 = 2 quad, linear in u1

    J = finite_difference_sensitivity(response, u0, h)
    exact = A.copy()
    exact[:, 0] += 2 * quad * u0[0]
    np.testing.assert_allclose(J[:, 0] - exact[:, 0], h / 2 * 2 * quad, rtol=1e-6)
    np.testing.assert_allclose(J[:, 1], exact[:, 1], rtol=1e-10)
    with pytest.raises(InvalidInput):
        finite_difference_sensitivity(response, u0, 0.0)
    # Taylor: the backward difference's error is −h/2 · ∂²r/∂u0², the mirror of the forward one.
    back = finite_difference_sensitivity(response, u0, h, backward=[True, False])
    np.testing.assert_allclose(back[:, 0] - exact[:, 0], -h / 2 * 2 * quad, rtol=1e-6)
    np.testing.assert_allclose(back[:, 1], J[:, 1], rtol=0, atol=0)


def test_regularised_step_and_unreachable_patterns():
    rng = np.random.default_rng(3)
    J = rng.normal(size=(6, 2)) @ rng.normal(size=(2, 4))      # 6 x 4 of rank 2
    r = rng.normal(size=6)
    c = Controllability.of(J)
    assert c.rank == 2 and c.unreachable.shape == (6, 4)
    np.testing.assert_allclose(c.unreachable.T @ J, 0.0, atol=1e-12)   # outside the range
    np.testing.assert_allclose(c.unreachable_part(J @ rng.normal(size=4)), 0.0, atol=1e-12)
    # rho = 0: the minimum-norm least-squares solution of J du = -r
    du0 = c.step(r, 0.0)
    np.testing.assert_allclose(du0, np.linalg.lstsq(J, -r, rcond=None)[0], atol=1e-10)
    # its residual is exactly the unreachable part of -r ... plus r: J du + r = P_perp r
    np.testing.assert_allclose(J @ du0 + r, c.unreachable_part(r), atol=1e-10)
    # rho > 0: the regularised normal equations
    rho = 0.2
    lam = rho * c.singular_values[0]
    du = c.step(r, rho)
    np.testing.assert_allclose((J.T @ J + lam**2 * np.eye(4)) @ du, -J.T @ r, atol=1e-10)
    with pytest.raises(InvalidInput):
        c.step(r, -1.0)


def _small_dish(*extra):
    return load_scene("paraboloid_fd066", ["structure.cells=[5,5,2]", "control.focal_length=1.2 m",
                                           "control.law=optical_least_squares", *extra])


def test_tilt_sensitivity_is_mirror_symmetric_and_linear():
    """5 x 5 x 2 dish, flat: the central cell's transfer tilts the faces at +x and -x by
    opposite amounts (the dish is symmetric under x -> -x), and halving the difference step
    changes the sensitivity by <1 % (forward differences: error ~ h/2 * second derivative)."""
    sim = ControlSimulation(_small_dish("control.cycles=1", "scene.duration=1 s"))
    state = sim.equilibrium(0.0, sim.structure.model.initial_state())
    u = np.zeros(sim.top.size)
    J = sim.tilt_sensitivity(1.0, state, u)
    centre = 12                                     # cell (2, 2) of the 5 x 5 layer
    tx = J[:25, centre].reshape(5, 5)               # n_x tilt per face, index i + 5 j
    assert np.abs(tx).max() > 0
    np.testing.assert_allclose(tx[:, ::-1], -tx, atol=1e-6 * np.abs(tx).max())
    from missions.simulate import control_loop
    step = control_loop.FD_STEP
    try:
        control_loop.FD_STEP = step / 2
        J_half = sim.tilt_sensitivity(1.0, state, u)
    finally:
        control_loop.FD_STEP = step
    assert np.linalg.norm(J_half - J) < 1e-2 * np.linalg.norm(J)


def test_optical_law_focuses_a_small_dish_and_conserves_gas():
    """5 x 5 x 2 dish, f = 1.2 m, 4 cycles of the optical law: the face-centre ray spot on
    the plane at f shrinks more than tenfold; the gas of the dish is conserved to round-off
    and no cell holds less than none."""
    scene = _small_dish("control.cycles=4", "scene.duration=4 s")
    sim = ControlSimulation(scene)
    rec = Recorder()
    sim.run(rec)
    k = int(np.argmin(np.abs(sim.distances - 1.2)))
    assert sim.distances[k] == pytest.approx(1.2, rel=1e-9)
    spot = np.array([s[k] for _, s in rec._samples["ray_spot_rms"]])
    print("face-centre spot at f (m) per cycle", spot)
    assert spot[-1] < 0.1 * spot[0]
    # rays sampled over each flat facet cannot beat the facets' own size (structure.control.optics):
    # at least the flat-sheet value w sqrt((s^2 - 1)/(6 s^2)) of the smallest top face
    from missions.output.optics import FACET_SAMPLES as s
    from structure.geometry.faces import face_vector_areas
    x = rec._samples["node_position"][-1][1]
    w = np.sqrt(np.linalg.norm(face_vector_areas(x, sim.top_faces), axis=1).min())
    sampled = rec._samples["sampled_ray_spot_rms"][-1][1][k]
    assert sampled >= w * np.sqrt((s * s - 1) / (6 * s * s)) > 10 * spot[-1]
    gas = np.array([s for _, s in rec._samples["cell_gas_mass"]])
    assert np.all(gas > 0.0)
    np.testing.assert_allclose(gas.sum(axis=1), gas[0].sum(), rtol=1e-13)
    assert sim.statistics()["tilt_singular_value_max_rad_per_kg"] > 0
