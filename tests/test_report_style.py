"""The report's shared pieces on small hand-made datasets: the shadow-interval sweep of
the flight panels, the compute-cost rows, "constant to" instead of a round-off plot, the
unwrapped RSW angles and what their motion is called (issue 19, issue 23 §2)."""

import json

import numpy as np
import pytest
import xarray as xr

from missions.output import figures, flight_panels, plot_style, run_cost
from missions.output.report import attitude_motion, unwrapped_rsw_angles


def _events(*rows):
    """A dataset of 3 faces, 11 samples 0…100 s, and shadow events (time, face, kind)."""
    t, face, kind = zip(*rows, strict=True) if rows else ((), (), ())
    return xr.Dataset({"shadow_event_time": ("shadow_event", np.array(t, float)),
                       "shadow_event_face": ("shadow_event", np.array(face, int)),
                       "shadow_event_kind": ("shadow_event", np.array(kind, str)),
                       "face_nodes": (("face", "face_corner"), np.zeros((3, 4), int))},
                      coords={"time": np.linspace(0.0, 100.0, 11)})


def test_shadow_sweep_gives_partial_shadow_and_full_umbra():
    """Definition (flight_panels docstring): partial while any face is shadowed, umbra while
    all 3 faces are in umbra; faces enter at 10/12/14 s (penumbra) and 20/22/24 s (umbra),
    leave the umbra at 60/62/64 s and the penumbra at 70/72/74 s: exactly [10, 74] and
    [24, 60]. The events are given out of order (the sweep sorts them)."""
    rows = []
    for f in range(3):
        rows += [(10.0 + 2 * f, f, "penumbra_entry"), (20.0 + 2 * f, f, "umbra_entry"),
                 (60.0 + 2 * f, f, "umbra_exit"), (70.0 + 2 * f, f, "penumbra_exit")]
    got = flight_panels.shadow_intervals(_events(*reversed(rows)))
    assert got == {"partial": [(10.0, 74.0)], "umbra": [(24.0, 60.0)]}


def test_a_shadow_still_open_at_the_end_closes_at_the_last_sample():
    got = flight_panels.shadow_intervals(_events((90.0, 0, "penumbra_entry")))
    assert got == {"partial": [(90.0, 100.0)], "umbra": []}
    assert flight_panels.shadow_intervals(_events()) == {"partial": [], "umbra": []}


def test_without_events_the_illumination_samples_give_the_intervals():
    """face_illumination 1, 1, 0.5, 0, 0, 1 at 0…50 s: partial (some face < 1) from 20 to
    40 s, umbra (every face 0) from 30 to 40 s, to the output interval."""
    nu = np.array([[1, 1], [1, 1], [0.5, 1], [0, 0], [0, 0], [1, 1]], float)
    ds = xr.Dataset({"face_illumination": (("time", "face"), nu)},
                    coords={"time": np.arange(6) * 10.0})
    assert flight_panels.shadow_intervals(ds) == {"partial": [(20.0, 40.0)],
                                                  "umbra": [(30.0, 40.0)]}


SCENARIO = """[scene]
name = "x"
[control]
cycles = 4
period = "20 s"
[control.pointing]
period = "10 s"
"""


def _run(wall, statistics=None, duration=100.0):
    attrs = {"scenario": SCENARIO,
             "solver_settings": json.dumps({"statistics": statistics} if statistics else {})}
    return xr.Dataset({"wall_time": ("time", np.linspace(0.0, wall, 3))},
                      coords={"time": np.linspace(0.0, duration, 3)}, attrs=attrs)


def test_compute_cost_reads_the_recorded_cycles_or_derives_them_from_the_scenario():
    """Recorded statistics win; without them [control] cycles (4) is given, marked, and
    the pointing cycles, not recorded, are not guessed. Wall per simulated s = wall /
    duration, and the ratio to the run with the fewest cycles (the second: 4 < 30 + 60)."""
    controlled = _run(50.0, {"control_cycles": 30, "pointing_cycles": 60, "steps": 7})
    derived = _run(20.0)
    columns = run_cost.cost_columns([controlled, derived], ["a.nc", "b.nc"])
    assert columns[0]["shape-control cycles"] == "30" and columns[0]["steps"] == "7"
    assert columns[1]["shape-control cycles"] == "4 (from the scenario)"
    assert "pointing cycles" not in columns[1]
    assert float(columns[0][run_cost.PER_SECOND]) == pytest.approx(0.5, rel=1e-12)
    ratio = next(k for k in columns[0] if k.startswith("wall per simulated second ÷ b.nc"))
    assert float(columns[0][ratio]) == pytest.approx(2.5, rel=1e-3)   # 0.5 / 0.2, 3 digits
    assert float(columns[1][ratio]) == 1.0


def test_constant_to_the_stated_accuracy_or_round_off():
    """A series that varies by 2 ulp around 6.771e6 (an ulp there is 2⁻³⁰ = 9.3e-10) is
    round-off (relative 3e-16 < 1e-12); a 5e-5 m range under a 1e-4 m tolerance is
    constant to it; a 1e-3 m range is not."""
    ulp = 2.0 ** -30
    assert plot_style.constant_to(6.771e6 + np.array([0.0, ulp, -ulp])) == 2 * ulp
    assert plot_style.constant_to(np.array([0.0, 5e-5]), accuracy=1e-4) == pytest.approx(5e-5)
    assert plot_style.constant_to(np.array([0.0, 1e-3]), accuracy=1e-4) is None
    assert plot_style.constant_to(np.array([np.nan, np.nan])) is None


def test_a_round_off_component_is_a_note_not_a_plot():
    """COM deviation: radial grows 0…9 m, cross-track is 1e-17 m of round-off (under the
    1e-4 m tolerance the run states): that panel holds the note and no line. With a second
    run that does vary there, that run is drawn and the first is still a note."""
    dev = np.zeros((10, 3))
    dev[:, 0] = np.arange(10.0)
    dev[:, 2] = 1e-17 * np.sin(np.arange(10.0))
    ds = xr.Dataset({"com_deviation": (("time", "rsw"), dev)},
                    coords={"time": np.arange(10.0)},
                    attrs={"solver_settings": json.dumps({"tolerance_m": 1e-4})})
    with plot_style.applied():
        fig = figures.com_deviation([("run.nc", ds)])
    radial, _, cross = fig.axes
    assert len(radial.lines) == 1 and len(cross.lines) == 0
    text = cross.texts[0].get_text()          # range of 1e-17 sin(0…9): 1.98e-17
    assert text.startswith("run.nc: constant at ") and text.endswith(", to 2e-17 m")
    assert all(ax.get_ylabel().endswith("(m)") for ax in fig.axes)
    other = ds.copy(deep=True)
    other["com_deviation"][:, 2] = np.arange(10.0)
    with plot_style.applied():
        fig = figures.com_deviation([("run.nc", ds), ("other.nc", other)])
    cross = fig.axes[2]
    assert len(cross.lines) == 1 and cross.texts[0].get_text().startswith("run.nc: constant")
    flat = ds.copy(deep=True)
    flat["com_deviation"][:, 2] = 0.25                      # no spread at all: said so
    with plot_style.applied():
        fig = figures.com_deviation([("run.nc", flat)])
    assert fig.axes[2].texts[0].get_text() == "run.nc: constant at 0.25 m, exactly"


def test_rsw_angles_are_unwrapped_and_an_inertial_rotation_is_not_called_libration():
    """An angle turning at a constant −1°/sample, wrapped into (−180°, 180°], unwraps to the
    straight line (np.unwrap inverts the wrap exactly for steps below 180°); it passes
    180°, so it is a rotation, not a libration."""
    true = -np.radians(np.arange(400.0))
    wrapped = np.angle(np.exp(1j * true))
    angles = np.stack([np.zeros(400), np.zeros(400), wrapped], axis=1)
    ds = xr.Dataset({"attitude_rsw_angles": (("time", "rsw"), angles)},
                    coords={"time": np.arange(400.0)})
    unwrapped = unwrapped_rsw_angles(ds)
    np.testing.assert_allclose(unwrapped[:, 2], true, atol=1e-12)
    assert attitude_motion(ds, np.degrees(unwrapped)) == "rotation relative to RSW"


def test_3d_panels_keep_their_axis_labels_inside_the_figure():
    """A 10 m beam in three 3D snapshot panels: every axis label's drawn extent lies inside
    the figure (without the zoom of plot_style.fit_3d_labels the right panel's z label ends
    11 px past the edge at 100 dpi)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    x = np.zeros((50, 3))
    x[:, 0] = np.linspace(-5.0, 5.0, 50)
    elements = np.stack([np.arange(49), np.arange(1, 50)], axis=1)
    ds = xr.Dataset({"node_position": (("time", "node", "xyz"), np.stack([x, x, x])),
                     "element_nodes": (("element", "element_end"), elements)},
                    coords={"time": [0.0, 1.0, 2.0]})
    with plot_style.applied():
        fig = figures.deformed_shapes([("beam.nc", ds)])
        canvas = FigureCanvasAgg(fig)
        canvas.draw()
    renderer = canvas.get_renderer()
    for ax in fig.axes:
        for axis in (ax.xaxis, ax.yaxis, ax.zaxis):
            box = axis.label.get_window_extent(renderer)
            assert box.x0 >= 0 and box.x1 <= fig.bbox.width, axis.label.get_text()
            assert box.y0 >= 0 and box.y1 <= fig.bbox.height, axis.label.get_text()
