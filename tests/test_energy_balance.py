"""The closed energy balance of a time integration (docs/modelling.md#energy-balance)::

    energy_balance_error = (T + U) − (T0 + U0) − W_ext − W_gas + D

References: conservation of energy of an undamped free structure (the trapezoidal rule,
generalised-α at ρ∞ = 1, conserves the energy of a linear system exactly, Hughes 2000
§9.3); second-order accuracy of generalised-α (Chung & Hulbert 1993) and of the
trapezoidal quadrature of the powers; the kinetic energy ``½ m V²`` that a damper hands a
mass it sets moving at ``V`` from rest, and dissipates as much (the impulsive start of a
Kelvin–Voigt element).
"""

import numpy as np
import pytest
from helpers import cell_structure
from scenes import silicone_scene

from missions.api import build_simulation, load_scene
from structure.solvers.generalized_alpha import AlphaSettings, GeneralizedAlpha
from structure.solvers.modal import natural_modes

ENERGIES = ("kinetic_energy", "strain_energy", "dissipated_energy", "external_work", "gas_work")


def free_vibration(beta, steps_per_period, periods=2.0, amplitude=1e-6):
    """Two free inflated cells released from a random deformation of ``amplitude`` edges
    (seed 3), integrated at ρ∞ = 1 with fixed steps; returns (largest |term|, worst
    |error| over the steps, final error) (J)."""
    lattice, _, model = cell_structure((2, 1, 1), mass_model="corotational", damping_beta=beta)
    f1 = natural_modes(model, count=1).frequencies_hz[0]
    state = model.initial_state()
    state.x += amplitude * lattice.edge_length * np.random.default_rng(3).standard_normal(state.x.shape)
    settings = AlphaSettings(rho_inf=1.0, step=1.0 / (f1 * steps_per_period), adaptive=False,
                             tolerance=1e-9)
    ga = GeneralizedAlpha(model, settings, state=state)
    e = ga.energy
    largest, worst = e.initial, 0.0
    while ga.t < periods / f1 - 1e-12:
        ga.step(periods / f1)
        largest = max(largest, *map(abs, e.ledger()))
        worst = max(worst, abs(e.balance_error))
    return largest, worst, e.balance_error


def test_an_undamped_free_vibration_keeps_its_energy_to_1e_6():
    # β = 0, ρ∞ = 1: no physical and no numerical dissipation; at 1e-6 edges of amplitude the
    # corotational structure is linear to ~1e-6, and the trapezoidal rule conserves the
    # energy of a linear system exactly.  Measured 2.0e-7 of U0 at 40 steps per period.
    largest, worst, _ = free_vibration(beta=0.0, steps_per_period=40)
    assert worst < 1e-6 * largest


def test_the_damped_balance_error_falls_as_the_square_of_the_step():
    # β = 0.01 s, released from 1e-3 edges: the mean-force works are the trapezoidal rule's
    # exact identity for linear forces, so what is left is the corotational forces'
    # nonlinearity, second order in the step (measured 1.7e-8, 4.4e-9, 1.1e-9 J of 3.4e-4 J:
    # slope 2.0 over 20, 40, 80 steps per period)
    counts = np.array([20, 40, 80])
    errors = [abs(free_vibration(beta=0.01, steps_per_period=n, periods=1.0, amplitude=1e-3)[2])
              for n in counts]
    slope = np.polyfit(np.log(1.0 / counts), np.log(errors), 1)[0]
    assert slope == pytest.approx(2.0, abs=0.3)


class Energies:
    """A recorder keeping the energy variables at the output times."""

    def __init__(self):
        self.rows = []

    def record(self, t, **values):
        self.rows.append([values[name] for name in (*ENERGIES, "energy_balance_error")])

    def add_static(self, name, array):
        pass


def recorded_balance(scene):
    """(largest |energy term|, worst |energy_balance_error|) (J) of a scene's run, and the
    rows (T, U, D, W_ext, W_gas, error) at the output times."""
    out = Energies()
    build_simulation(scene).run(out)
    rows = np.array(out.rows)
    return np.abs(rows[:, :5]).max(), np.abs(rows[:, 5]).max(), rows


def test_the_balance_closes_on_a_single_cell_inflated_from_stowed(tmp_path):
    # The single_cell design (thesis §3.3.2: silicone, r = 15 cm, 1 mm wall) inflated in
    # 0.5 s from stowed (single_cell itself is a static sweep of gas masses: no time history).
    # Bound 1 % of the largest term at a 0.01 mm step tolerance: the error is the start
    # transient's at t = 0+, faster than the first steps, and shrinks with the tolerance
    # (measured 1.4 %, 2.4 %, 0.16 % at 1, 0.1, 0.01 mm).
    path = tmp_path / "one_cell.toml"
    path.write_text(silicone_scene("one_cell", "0.625 s", (1, 1, 1), output_interval="0.0625 s",
                                   structure='damping_beta = "0.05 s"', rest="""
[[schedule]]
kind = "inflate"
duration = "0.5 s"
profile = "linear"

[solver]
tolerance = "0.01 mm"
step = "1 ms"
"""))
    largest, worst, rows = recorded_balance(load_scene(path))
    assert worst < 1e-2 * largest
    # The impulsive start: the cell's walls are set moving at the growth rate at t = 0+
    # (dL0/dt = 2.7 m/s) by the damper, which dissipates what it hands them; nothing after
    # (measured 0.683 of 0.686 J in the first 62.5 ms).
    assert rows[1, 2] > 0.99 * rows[-1, 2]


def test_the_balance_closes_on_inflate_sheet():
    # inflate_sheet shortened: the 4 s inflation, the two pumps moved to 5 s and 7 s (1 s
    # each).  Bound 1 % of the largest term at the scene's own solver settings (measured
    # 0.24 %, all of it in the start transient of the first second).  The dissipated
    # energy is the impulsive start's (measured 82 J, 1894 J over the full run with the
    # damper on the total strain rate, which resisted the inflation).
    scene = load_scene("inflate_sheet", ['scene.duration="10 s"', 'schedule.1.start="5 s"',
                                         'schedule.1.duration="1 s"', 'schedule.2.start="7 s"',
                                         'schedule.2.duration="1 s"'])
    largest, worst, rows = recorded_balance(scene)
    assert worst < 1e-2 * largest
    assert np.all(rows[:, 3] == 0.0)          # no external load on the sheet


def test_the_balance_closes_on_leo_beam_x():
    # No gas moves; the external work is the work of the orbit's relative loads (gravity
    # gradient, extended body) in the structure frame.  Bound 1e-3 of the largest term
    # (measured 9.5e-5 over 400 s).
    largest, worst, rows = recorded_balance(load_scene("leo_beam_x", ['scene.duration="400 s"']))
    assert worst < 1e-3 * largest
    assert np.all(rows[:, 4] == 0.0)          # no gas work: the sections never change
    assert rows[-1, 3] > 0.0


def test_a_reference_integrator_records_no_works(tmp_path):
    # The solve_ivp reference methods do not account the works: NaN, not a false balance
    path = tmp_path / "cell.toml"
    path.write_text(silicone_scene("cell", "0.01 s", (1, 1, 1), initial="inflated", output_interval="0.01 s",
                                   rest='[solver]\nintegrator = "RK45"\nadaptive = false\n'))
    _, _, rows = recorded_balance(load_scene(path))
    assert np.isnan(rows[:, 3:]).all() and np.isfinite(rows[:, :3]).all()
