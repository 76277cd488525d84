"""The pieces of the generalised-α step (structure/solvers/) one by one, against hand
computations from their defining formulas.

Sources: the coefficients of Chung & Hulbert (1993), Eqs. (17), (25) and (26) (with
``rho_inf = 1`` the trapezoidal rule, Newmark ``gamma = 1/2``, ``beta = 1/4``); the local
error estimate ``|beta - 1/6| h² |a_{n+1} - a_n|`` of Zienkiewicz & Xie (1991) and the step
rules of structure/solvers/step_size.py (docs/modelling.md, "Adaptive steps"); the
predictors of structure/solvers/predictor.py; the trapezoid of the dissipated energy; the
cubic Hermite basis (any cubic is reproduced exactly).  Models are stubs holding only what
each piece reads, so the numbers below are the formulas' own.
"""

from types import SimpleNamespace

import numpy as np
import pytest

from structure.errors import IntegrationFailed
from structure.mechanics.model import State
from structure.solvers.alpha_coefficients import AlphaCoefficients
from structure.solvers.energy_account import EnergyAccount
from structure.solvers.factorization import FACTORIZATIONS, PRECISIONS, SOLVERS
from structure.solvers.integrator_output import hermite_sample
from structure.solvers.predictor import PREDICTOR_RECHECK, Predictor
from structure.solvers.step_size import STEP_GROWTH, StepSizeController


def settings(**given):
    base = dict(step=0.1, adaptive=True, tolerance=1e-3, min_step=1e-6, max_step=np.inf)
    return SimpleNamespace(**{**base, **given})


@pytest.mark.parametrize(("rho", "expected"), [(1.0, (0.5, 0.5, 0.5, 0.25)), (0.0, (-1.0, 0.0, 1.5, 1.0)),
                                               (0.5, (0.0, 1 / 3, 5 / 6, 4 / 9))])
def test_coefficients_are_chung_and_hulbert_s(rho, expected):
    # alpha_m = (2ρ-1)/(ρ+1), alpha_f = ρ/(ρ+1), gamma = 1/2 - alpha_m + alpha_f,
    # beta = (1 - alpha_m + alpha_f)²/4, by hand; to round-off (1e-15)
    c = AlphaCoefficients.of(rho)
    assert (c.am, c.af, c.gamma, c.beta) == pytest.approx(expected, abs=1e-15)


def test_newmark_relations_invert_each_other():
    # acceleration_of_increment and true_acceleration undo increment and algorithmic
    # (the inflation predictor relies on them).  Recovering a_{n+1} from Δq cancels h v_n
    # against h² β a_{n+1}: round-off times 1/(h β) ≈ 300, so 1e-12 absolute; the other 1e-12
    c, h = AlphaCoefficients.of(0.9), 0.01
    rng = np.random.default_rng(5)
    v, a, acc, acc1, a1 = (rng.standard_normal(12) for _ in range(5))
    dq = c.increment(h, v, a, a1)
    assert c.acceleration_of_increment(h, dq, v, a) == pytest.approx(a1, rel=0, abs=1e-12)
    assert c.true_acceleration(acc, a, c.algorithmic(acc, a, acc1)) == pytest.approx(acc1, rel=1e-12)
    # beta' and gamma' are the derivatives of ä_{n+1} and v_{n+1} in Δq (by hand, rho = 0.9)
    d_a1 = 1.0 / (h * h * c.beta)
    assert c.mass_factor(h) == pytest.approx(d_a1 * (1 - c.am) / (1 - c.af), rel=1e-15)
    assert c.damping_factor(h) == pytest.approx(h * c.gamma * d_a1, rel=1e-15)


def test_error_estimate_takes_the_largest_translational_change():
    # e = |β - 1/6| h² max|Δa| over the translational entries: node 1's 2.0, not the
    # rotational 10.0; rho_inf = 1: β = 1/4, so e = (1/12) 0.2² 2.0 = 6.667e-3 m
    c = AlphaCoefficients.of(1.0)
    control = StepSizeController(settings(), c.error_constant(), np.array([]))
    a0 = np.zeros(12)
    a1 = a0.copy()
    a1[[0, 7, 4]] = [-1.5, 2.0, 10.0]
    assert control.error(a1, a0, 0.2) == pytest.approx(0.2**2 * 2.0 / 12, rel=1e-15)


@pytest.mark.parametrize(("error", "rejected_before", "accepted", "next_step"), [
    (1e-3 / 1000, False, True, STEP_GROWTH * 0.1),   # factor 0.9·10 = 9 ≥ 4: four times
    (1e-3 / 1000, True, True, 2 * 0.1),              # after a rejection only doubled
    (1e-3 / 8, False, True, 0.1),                    # factor 1.8: kept (no new factorisation)
    (8e-3, False, False, 0.45 * 0.1),                # factor 0.45: rejected, retried 0.45 h
    (1e-3 * 1e6, False, False, 0.2 * 0.1),           # factor 0.009: at most 5 times shorter
])
def test_step_acceptance_and_the_next_step(error, rejected_before, accepted, next_step):
    # factor = 0.9 (tol/e)^(1/3), by hand; the error constant 1 makes the estimate
    # h² max|Δa| = 0.01 max|Δa|; steps to 1e-15 relative
    control = StepSizeController(settings(), 1.0, np.array([]))
    a1 = np.zeros(6)
    a1[0] = error / 0.1**2
    assert control.accepts(a1, np.zeros(6), 0.1, not rejected_before) is accepted
    assert control.h == pytest.approx(next_step, rel=1e-12)


def test_the_time_to_a_breakpoint_is_split_into_equal_steps():
    # 0.35 s to the breakpoint at h = 0.1 s: ceil(3.5) = 4 steps of 0.0875 s (by hand)
    control = StepSizeController(settings(), 1.0, np.array([0.35, 2.0]))
    assert control.limit(0.0, 1.0) == pytest.approx(0.0875, rel=1e-15)
    assert control.limit(0.3, 1.0) == pytest.approx(0.05, rel=1e-12)       # the rest, one step
    assert control.limit(0.35, 0.6) == pytest.approx(0.25 / 3, rel=1e-12)  # to t_end in three
    fixed = StepSizeController(settings(adaptive=False, max_step=0.08), 1.0, np.array([0.35]))
    assert fixed.limit(0.0, 1.0) == 0.08                                   # fixed: clipped only


def test_a_failed_newton_step_is_retried_a_quarter_long_down_to_min_step():
    control = StepSizeController(settings(min_step=0.01), 1.0, np.array([]))
    control.failed(0.0, 0.1)
    assert control.h == pytest.approx(0.025, rel=1e-15)
    with pytest.raises(IntegrationFailed, match="minimum step"):
        control.failed(0.0, 0.03)


def test_a_fixed_step_comes_back_after_a_cut():
    # A fixed 0.1 s step cut twice by failed Newton iterations (0.1 → 0.025 → 0.00625 s)
    # doubles after each converged step, by hand: 0.0125, 0.025, 0.05, then the fixed 0.1 s,
    # never above it, and a step shortened by a stop leaves the fixed step as it is.
    control = StepSizeController(settings(adaptive=False), 1.0, np.array([]))
    control.failed(0.0, 0.1)
    control.failed(0.0, 0.025)
    seen = []
    for _ in range(5):
        assert control.accepts(np.zeros(6), np.zeros(6), control.h, False)
        seen.append(control.h)
    assert seen == pytest.approx([0.0125, 0.025, 0.05, 0.1, 0.1], rel=1e-15)
    assert control.accepts(np.zeros(6), np.zeros(6), 0.03, False) and control.h == 0.1


class Residuals:
    """The equation-of-motion stub: the residual of a trial is its increment minus
    ``target`` (so the start nearer ``target`` has the smaller residual)."""

    def __init__(self, target):
        self.target = target
        self.calls = 0

    def at(self, t1, state, dq, acc1, v1):
        self.calls += 1
        return "trial", "evaluation", dq - self.target


def stub_model(n, held, rest_lengths, masses):
    return SimpleNamespace(held_nodes=np.array(held, dtype=int),
                           sections=lambda t: SimpleNamespace(L0=np.array(rest_lengths(t))),
                           nodal_masses=lambda t: np.asarray(masses, dtype=float))


def start_state(n, rng):
    return State(rng.standard_normal((n, 3)), np.zeros((n, 3)), rng.standard_normal((n, 6)))


def test_constant_acceleration_predictor_is_its_formula():
    # ä_{n+1} = ä_n, a_{n+1} = (ä_n - α_m a_n)/(1 - α_m); Δq and v_{n+1} from Newmark; held
    # DOF zero.  Relative 1e-14 (a few operations' round-off).
    n, h = 3, 0.02
    rng = np.random.default_rng(7)
    c = AlphaCoefficients.of(0.8)
    state, acc, a = start_state(n, rng), rng.standard_normal(6 * n), rng.standard_normal(6 * n)
    fixed = np.zeros(6 * n, dtype=bool)
    fixed[:6] = True
    model = stub_model(n, [0], lambda t: [1.0 + t], np.ones(n))
    predictor = Predictor(model, c, Residuals(0.0), fixed)
    predictor.start_at(0.0)
    start = predictor.predict(h, h, state, acc, a, settled=True)
    a1 = (acc - c.am * a) / (1 - c.am)
    v = state.v.ravel()
    dq = h * v + h * h * ((0.5 - c.beta) * a + c.beta * a1)
    vel = v + h * ((1 - c.gamma) * a + c.gamma * a1)
    dq[:6] = vel[:6] = 0.0
    assert start.acc1 == pytest.approx(acc, rel=1e-15)
    assert start.dq == pytest.approx(dq, rel=1e-14, abs=1e-16)
    assert start.v1 == pytest.approx(vel, rel=1e-14, abs=1e-16)
    assert start.first is None


def test_inflation_predictor_scales_about_the_centre_of_mass():
    # mean rest length 1 -> 1.1: Δx_i = 0.1 (x_i - x_c) with x_c the mass-weighted centre,
    # no rotation; it wins (its residual is zero) and its evaluation is handed to Newton.
    n, h = 4, 0.05
    rng = np.random.default_rng(8)
    c = AlphaCoefficients.of(0.9)
    state, acc, a = start_state(n, rng), rng.standard_normal(6 * n), rng.standard_normal(6 * n)
    masses = np.array([1.0, 2.0, 3.0, 4.0])
    model = stub_model(n, [], lambda t: [1.0 + 2.0 * t, 1.0], masses)   # mean 1 + t
    centre = (masses[:, None] * state.x).sum(0) / masses.sum()
    expected = np.zeros((n, 6))
    expected[:, :3] = (1.1 - 1.0) * (state.x - centre)
    residuals = Residuals(expected.ravel())
    predictor = Predictor(model, c, residuals, np.zeros(6 * n, dtype=bool))
    predictor.start_at(0.0)
    start = predictor.predict(h, 0.1, state, acc, a, settled=True)
    assert start.dq == pytest.approx(expected.ravel(), rel=1e-12, abs=1e-15)
    # its velocity and acceleration obey the Newmark relations of its increment (1e-12)
    a1 = (start.dq - h * state.v.ravel() - h * h * (0.5 - c.beta) * a) / (h * h * c.beta)
    assert start.v1 == pytest.approx(state.v.ravel() + h * ((1 - c.gamma) * a + c.gamma * a1), rel=1e-12)
    assert start.first is not None
    trial, evaluation, residual = start.first
    assert (trial, evaluation) == ("trial", "evaluation")
    assert residual == pytest.approx(np.zeros(6 * n), abs=1e-15)
    assert residuals.calls == 2 and predictor.choice == 1 and predictor.interval == PREDICTOR_RECHECK
    # not due yet: the winner is taken without evaluating the two again
    again = predictor.predict(h, 0.1, state, acc, a, settled=True)
    assert residuals.calls == 2 and again.first is None
    assert again.dq == pytest.approx(expected.ravel(), rel=1e-12, abs=1e-15)


def test_dissipated_energy_is_the_trapezoid_of_the_damping_power():
    # P = P_β + 2 α T: 0.5 + 2·0.1·2 = 0.9 W, then 0.3 + 2·0.1·1 = 0.5 W; over 0.2 s the
    # trapezoid 0.2 (0.9 + 0.5)/2 = 0.14 J (by hand, to 1e-15)
    account = EnergyAccount()
    account.restart(kinetic=2.0, strain=1.0, damping_power=0.5, alpha=0.1)
    account.step(0.2, kinetic=1.0, strain=1.5, damping_power=0.3, alpha=0.1)
    assert account.totals() == pytest.approx((1.0, 1.5, 0.14), rel=1e-15)
    assert account.power == pytest.approx(0.5, rel=1e-15)


def test_hermite_sample_reproduces_a_cubic_motion():
    # x(t) = p0 + p1 t + p2 t² + p3 t³ is matched exactly by the cubic Hermite basis from
    # its end values and slopes (to round-off, 1e-13 m); energies linearly
    rng = np.random.default_rng(9)
    p = rng.standard_normal((4, 2, 3))

    def at(t):
        x = p[0] + p[1] * t + p[2] * t**2 + p[3] * t**3
        v = p[1] + 2 * p[2] * t + 3 * p[3] * t**2
        return State(x, np.zeros((2, 3)), np.hstack([v, np.zeros((2, 3))]))

    t0, t1, ts = 0.3, 0.8, 0.45
    sample = hermite_sample(t0, at(t0), (1.0, 2.0, 3.0), t1, at(t1), (2.0, 2.0, 5.0), ts, 4)
    assert sample.x == pytest.approx(at(ts).x, abs=1e-13)
    assert sample.v == pytest.approx(at(ts).v[:, :3], abs=1e-12)
    assert (sample.kinetic_energy, sample.strain_energy, sample.dissipated_energy) == \
        pytest.approx((1.3, 2.0, 3.6), rel=1e-15)
    assert sample.newton_iterations == 4


def test_the_solver_vocabularies_are_declared_once():
    # the scenario layer and AlphaSettings validate against these names
    assert SOLVERS == ("auto", *FACTORIZATIONS) == ("auto", "pardiso", "superlu")
    assert PRECISIONS == ("auto", "double", "single")
    assert all(name == f.name for name, f in FACTORIZATIONS.items())
