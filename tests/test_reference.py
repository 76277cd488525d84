"""solve_ivp reference integrators (structure/solvers/ode_reference.py,
docs/modelling.md#equations-of-motion-and-solvers) against analytic solutions, against
generalised-α, and implicit against explicit."""

import numpy as np
import pytest
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from scenes import silicone_scene

from missions.scenario.loading import load_scene
from missions.simulate.simulation import StructureSimulation
from structure.errors import InvalidInput
from structure.geometry.frame import chain
from structure.mechanics.beams import SectionProperties
from structure.mechanics.model import StructuralModel
from structure.solvers.ode_newton_matrix import jacobian_pattern
from structure.solvers.ode_reference import ReferenceIntegrator

# A soft rod: E A = 100 N, element mass 0.1 kg (lumped: 0.05 kg per node), L = 1 m.
E, A, RHO, L = 1e6, 1e-4, 1000.0, 1.0
K_AXIAL = E * A / L
M_TIP = RHO * A * L / 2.0


def rod(held=(0,), beta=0.0):
    one = np.ones(1)
    p = SectionProperties(E * one, 0.4e6 * one, A * one, 1e-9 * one, 1e-9 * one, 2e-9 * one,
                          L * one, RHO * A * L * one)
    return StructuralModel(chain(1, L), lambda t: p, mass="lumped", damping_beta=beta,
                           held_nodes=held)


@pytest.mark.parametrize("method, rtol", [("RK45", 1e-7), ("DOP853", 1e-9), ("BDF", 1e-7),
                                          ("Radau", 1e-6)])
def test_damped_axial_oscillator_matches_analytic_solution(method, rtol):
    # Tip of a held rod stretched by u0 and released: m ü + β k u̇ + k u = 0 (one DOF; the
    # corotational axial force EA/L0 (l - L0) is exactly linear in l along the axis), so
    # u = u0 e^{-ζωt} (cos ω_d t + ζ/√(1-ζ²) sin ω_d t) with ω = √(k/m), ζ = β ω / 2.
    beta = 2e-3
    model = rod(beta=beta)
    state = model.initial_state()
    u0 = 1e-3
    state.x[1, 0] += u0
    w = np.sqrt(K_AXIAL / M_TIP)
    zeta = 0.5 * beta * w
    wd = w * np.sqrt(1 - zeta**2)
    times = np.linspace(0.02, 0.3, 15)
    ig = ReferenceIntegrator(model, method, rtol, 1e-12, 0.0, state)
    samples = ig.advance(0.3, times)
    u = np.array([s.x[1, 0] for s in samples]) - L
    exact = u0 * np.exp(-zeta * w * times) * (np.cos(wd * times)
                                             + zeta / np.sqrt(1 - zeta**2) * np.sin(wd * times))
    # bound: the local error allowed per step, rtol |x_tip| with |x_tip| ≈ L = 1 m (measured
    # 0.01-0.06 of it: the error control is conservative on this smooth, damped motion)
    assert np.max(np.abs(u - exact)) < rtol * L
    assert np.allclose([s.t for s in samples], times)
    # energy balance: strain + kinetic + dissipated stays at the initial ½ k u0²
    e0 = 0.5 * K_AXIAL * u0**2
    total = np.array([s.kinetic_energy + s.strain_energy + s.dissipated_energy for s in samples])
    assert np.max(np.abs(total - e0)) < 1e-4 * e0
    assert samples[-1].dissipated_energy > 0.1 * e0


def test_rigid_spin_is_exact_across_rotation_rebases():
    # A free rod spinning about its own axis at 2 rad/s with isotropic nodal inertia is a
    # rigid motion: R(t) = exp(2t e_x) exactly, no strain.  3 s = 6 rad, so the rotation
    # base moves forward five times (REBASE_ANGLE = 1 rad).
    model = rod(held=())
    state = model.initial_state()
    state.v[:, 3] = 2.0
    ig = ReferenceIntegrator(model, "DOP853", 1e-10, 1e-12, 0.0, state)
    samples = ig.advance(3.0, [1.0, 2.0, 3.0])
    angle = 6.0
    expected = np.array([[1, 0, 0], [0, np.cos(angle), -np.sin(angle)],
                         [0, np.sin(angle), np.cos(angle)]])
    assert np.max(np.abs(ig.state.rot - expected)) < 1e-8
    assert np.max(np.abs(ig.state.x - model.frame.node_xyz)) < 1e-12
    assert ig.strain_energy < 1e-20
    assert [s.t for s in samples] == [1.0, 2.0, 3.0]


def test_bad_settings_are_named():
    with pytest.raises(InvalidInput, match="'LSODA'"):
        ReferenceIntegrator(rod(), "LSODA")
    with pytest.raises(InvalidInput, match="rtol = -1"):
        ReferenceIntegrator(rod(), "RK45", rtol=-1.0)


def one_cell_scene(duration, inflation):
    """One silicone cell inflated from stowed in ``inflation`` s, run for ``duration`` s."""
    return silicone_scene("one_cell", f"{duration} s", (1, 1, 1), output_interval="0.0625 s",
                          # the lumped mass: these tests are about the integrators, and an
                          # explicit method's step is set by the mass model's highest frequency
                          structure='damping_beta = "0.05 s"\nmass = "lumped"', rest=f"""
[[schedule]]
kind = "inflate"
duration = "{inflation} s"
profile = "linear"

[solver]
adaptive = true
tolerance = "1 mm"
step = "1 ms"
""")


class Positions:
    """A recorder keeping the node positions (m) at the output times."""

    def __init__(self):
        self.t, self.x = [], []

    def record(self, t, node_position, **values):
        self.t.append(t)
        self.x.append(node_position.copy())


def run_cell(path, *overrides):
    sim = StructureSimulation(load_scene(path, overrides))
    out = Positions()
    sim.run(out)
    return np.array(out.t), np.array(out.x), sim


@pytest.fixture(scope="module")
def one_cell(tmp_path_factory):
    """A single cell inflated from stowed in 0.5 s, 0.625 s simulated (kink at 0.5 s)."""
    path = tmp_path_factory.mktemp("scene") / "one_cell.toml"
    path.write_text(one_cell_scene(duration=0.625, inflation=0.5))
    return path


def test_lattice_inflation_agrees_with_generalized_alpha(one_cell):
    # Reference: BDF at rtol 1e-9; at rtol 1e-8 it is within 5e-10 m of DOP853 at 1e-10.
    t, ref, _sim = run_cell(one_cell, "solver.integrator=BDF", "solver.adaptive=false",
                           "solver.rtol=1e-9", "solver.atol=1e-11")
    assert np.array_equal(t, np.arange(11) * 0.0625)
    errors = {}
    for tol in (1e-6, 1e-8):
        _, x, ga = run_cell(one_cell, f"solver.tolerance={tol}")
        errors[tol] = np.max(np.linalg.norm(x - ref, axis=-1))
        # Global error of a dissipative system is at most the sum of the local errors,
        # each below the step tolerance: bound = steps × tolerance.
        assert errors[tol] < ga.integrator.stats.steps * tol
    # second order: 100x tighter local tolerance, global error at least 10x smaller
    assert errors[1e-8] < errors[1e-6] / 10
    assert errors[1e-8] < 1e-6          # m, on a 0.3 m cell that moved by 0.19 m


def test_bdf_with_sparse_jacobian_agrees_with_rk45_on_a_stiff_case(one_cell):
    # The stowed cell is stiff (β ω_max² ~ 5e4 1/s): RK45 is stability-bound, BDF is not.
    common = ("solver.adaptive=false", "solver.atol=1e-11", "scene.duration=0.1875 s")
    _, x_rk, rk = run_cell(one_cell, "solver.integrator=RK45", "solver.rtol=1e-8", *common)
    _, x_bdf, bdf = run_cell(one_cell, "solver.integrator=BDF", "solver.rtol=1e-8", *common)
    # both at rtol 1e-8 on positions of 0.3 m: 3e-9 m local error, a few 1e-8 m global
    assert np.max(np.linalg.norm(x_bdf - x_rk, axis=-1)) < 5e-8
    _, _x_loose, loose = run_cell(one_cell, "solver.integrator=BDF", "solver.rtol=1e-4", *common)
    # (measured 137 against 384 steps since the damping acts on the elastic strain rate,
    # docs/modelling.md#energy-balance; 112 against 422 when it resisted the inflation)
    assert loose.integrator.stats.steps < rk.integrator.stats.steps / 2.5
    assert bdf.integrator.stats.factorizations > 0


def finite_difference_jacobian(ig, t, y, h=1e-7):
    """Forward differences of the right-hand side (steps h max(1, |y_j|)); last column D is 0."""
    f0 = ig._rhs(t, y)
    fd = np.zeros((len(y), len(y)))
    for j in range(len(y) - 1):
        yp = y.copy()
        yp[j] += h * max(1.0, abs(y[j]))
        fd[:, j] = (ig._rhs(t, yp) - f0) / (yp[j] - y[j])
    return fd


def test_analytic_jacobian_matches_finite_differences_within_its_pattern(one_cell):
    sim = StructureSimulation(load_scene(one_cell, ["solver.integrator=BDF",
                                                    "solver.adaptive=false"]))
    ig = sim.integrator
    n = ig.model.frame.n_nodes
    pattern = jacobian_pattern(ig.model).toarray() != 0
    t = 0.3        # gas of 0.3 s in the stowed geometry: axial prestress, no moments
    y = ig._pack()
    J = ig._jacobian(t, y).toarray()
    fd = finite_difference_jacobian(ig, t, y)
    scale = np.max(np.abs(fd))
    # exact where the tangent is: no bending or torsion moments, at rest (FD error ~1e-7);
    # the D row is left out by design (jacobian_pattern): at rest D grows with β K ṡ², the
    # damping on the elastic rate of the inflation (docs/modelling.md#energy-balance)
    assert np.max(np.abs(J[:-1] - fd[:-1])) < 1e-5 * scale
    # a deformed, moving state: the pattern holds every dependence but the D row's
    # (left out by design, see jacobian_pattern)
    rng = np.random.default_rng(1)
    y[:3 * n] += 1e-4 * rng.standard_normal(3 * n)
    y[3 * n:6 * n] += 1e-3 * rng.standard_normal(3 * n)
    y[6 * n:12 * n] += 1e-3 * rng.standard_normal(6 * n)
    J = ig._jacobian(t, y).toarray()
    fd = finite_difference_jacobian(ig, t, y)
    assert np.max(np.abs(fd[:-1][~pattern[:-1]])) < 1e-9 * scale
    assert np.max(np.abs(J[~pattern])) == 0.0
    # the tangent leaves out the moment terms of δB and the configuration dependence of
    # the damping force: a quasi-Newton matrix within 1 % at 0.1 % strain
    assert np.max(np.abs(J - fd)) < 1e-2 * scale


@pytest.mark.parametrize("shift", [1e3, 2e3 + 1.5e3j])   # BDF's 1/(h c); Radau's complex pair
def test_reduced_lu_solves_the_newton_matrix_like_a_direct_sparse_solve(one_cell, shift):
    # Reference: SuperLU with partial pivoting on the full matrix A = a I - J
    # (scipy.sparse.linalg.spsolve); the block elimination is exact algebra, so the two
    # agree to round-off, ~cond(A) ε.
    from structure.solvers.ode_newton_matrix import ReducedLU

    sim = StructureSimulation(load_scene(one_cell, ["solver.integrator=BDF",
                                                    "solver.adaptive=false"]))
    ig = sim.integrator
    rng = np.random.default_rng(2)
    y = ig._pack()
    y[6 * ig._n:12 * ig._n] += 1e-3 * rng.standard_normal(6 * ig._n)   # moving: ψ̇ couples ψ
    J = ig._jacobian(0.3, y)
    A = (shift * sp.eye(J.shape[0], format="csc") - J).tocsc()
    b = rng.standard_normal(J.shape[0]) * (1 + 1j if np.iscomplexobj(shift) else 1)
    direct = spla.spsolve(A, b)
    reduced = ReducedLU(A, ig._n).solve(b)
    assert np.linalg.norm(reduced - direct) < 1e-10 * np.linalg.norm(direct)
    assert np.linalg.norm(A @ reduced - b) < 1e-10 * np.linalg.norm(b)


@pytest.mark.parametrize("shift", [1e3, 2e3 + 1.5e3j])
def test_reduced_lu_with_a_mass_solves_the_unscaled_newton_matrix(one_cell, shift):
    # With the corotational (non-diagonal) mass the Jacobian's velocity rows come scaled
    # by M; ReducedLU given M must solve the true A = a I - J, J's velocity rows M⁻¹ times
    # the scaled ones.  Reference: that A formed densely (97 unknowns) and solved directly.
    from structure.solvers.ode_newton_matrix import ReducedLU

    sim = StructureSimulation(load_scene(one_cell, ["solver.integrator=BDF", "solver.adaptive=false",
                                                    'structure.mass="corotational"']))
    ig = sim.integrator
    n = ig._n
    rng = np.random.default_rng(3)
    y = ig._pack()
    y[6 * n:12 * n] += 1e-3 * rng.standard_normal(6 * n)
    scaled = ig._jacobian(0.3, y).toarray()
    mass = ig._jacobian_mass.toarray()
    assert np.abs(mass - np.diag(np.diag(mass))).max() > 0      # not diagonal
    true = scaled.copy()
    v = slice(6 * n, 12 * n)
    true[v] = np.linalg.solve(mass, scaled[v])
    b = rng.standard_normal(len(y)) * (1 + 1j if np.iscomplexobj(shift) else 1)
    direct = np.linalg.solve(shift * np.eye(len(y)) - true, b)
    A = sp.csc_matrix(shift * np.eye(len(y)) - scaled)
    reduced = ReducedLU(A, n, ig._jacobian_mass).solve(b)
    assert np.linalg.norm(reduced - direct) < 1e-9 * np.linalg.norm(direct)
