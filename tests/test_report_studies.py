"""The studies' own figures and tables (issue 23 §2): the work–precision plot, the effect
budget, and ``missions report`` given an accuracy or effects dataset (drawn as the study,
not treated as a run)."""

import math
import subprocess
import sys

import numpy as np
import pytest
from test_report_html import _decoded_images, _Images

from missions.output import study_figures
from missions.scenario.loading import load_scene
from missions.studies import effects, work_precision


def _rows():
    """A structure-ladder study as missions.studies.accuracy tabulates it (reference first)."""
    return [{"label": "reference alpha tol=1e-07 m", "wall_time_s": 9.0, "position_max_m": 0.0,
             "family": "alpha"},
            {"label": "alpha tol=1e-03 m", "wall_time_s": 0.7, "position_max_m": 2e-4,
             "family": "alpha"},
            {"label": "alpha tol=1e-05 m", "wall_time_s": 2.0, "position_max_m": 3e-6,
             "family": "alpha"},
            {"label": "RK45 rtol=1e-03", "wall_time_s": 40.0, "position_max_m": 5e-3,
             "family": "RK45"},
            {"label": "BDF rtol=1e-03", "wall_time_s": 8.0, "position_max_m": math.nan,
             "family": "BDF", "note": "stopped by the budget"}]


def test_work_precision_plot_is_log_log_labelled_with_reference_tolerance_and_thesis():
    rungs = [study_figures.Rung(r["label"], r["position_max_m"], r["wall_time_s"], r["family"])
             for r in _rows()[1:]]
    fig = study_figures.work_precision_figure(rungs, xlabel="max node position error (m)",
                                              title="sheet", reference=_rows()[0]["label"],
                                              tolerance=1e-4)
    [ax] = fig.axes
    assert (ax.get_xscale(), ax.get_yscale()) == ("log", "log")
    texts = [t.get_text() for t in ax.texts]
    # every rung with an error is labelled; the budget-stopped one (NaN) is not drawn
    assert {"alpha tol=1e-03 m", "alpha tol=1e-05 m", "RK45 rtol=1e-03"} <= set(texts)
    assert "BDF rtol=1e-03" not in texts
    assert any(t.startswith("thesis method: RK45 (MATLAB ode45)") for t in texts)
    assert ax.get_title().endswith("errors against reference alpha tol=1e-07 m")
    assert any(list(line.get_xdata()) == [1e-4, 1e-4] for line in ax.lines)   # the tolerance
    assert ax.get_xlabel() == "max node position error (m)"
    assert ax.get_ylabel() == "wall time (s)"


def test_plot_work_precision_writes_the_png(tmp_path):
    from PIL import Image

    path = tmp_path / "wp.png"
    line = work_precision.plot_work_precision(_rows(), "position_max_m", "error (m)",
                                              lambda r: r["family"], "sheet", str(path),
                                              tolerance=1e-4)
    assert line == f"wrote {path}"
    assert Image.open(path).size == (960, 660)                 # 8 × 5.5 in at 120 dpi


def _budget():
    """A hand-made budget of leo_single_cell: SRP absent (zero by construction), J2 measured
    (cheaper than point gravity in this timing: the difference would be negative)."""
    scene = load_scene("leo_single_cell")
    zero = {"com_position_change": 0.0, "com_deviation_change": np.zeros(3),
            "attitude_change": 0.0, "final_shape_change": 0.0}
    j2 = {"com_position_change": 0.3, "com_deviation_change": np.array([0.1, 0.2, 0.0]),
          "attitude_change": 1e-3, "final_shape_change": 1e-9}
    lines = [effects.Line(effects.Effect("point gravity", note="required: an [orbit] scene "
                                         "needs gravity")),
             effects.Line(effects.Effect("SRP", note="not in the scene"), zero, (1.0,), (1.0,), True,
                          "not in the scene"),
             effects.Line(effects.Effect("J2", ('effects.gravity="j2"',),
                                         ('effects.gravity="point"',)), j2, (0.9,), (1.2,), False)]
    return effects.Budget(scene, "leo_single_cell", 60.0, 1e-4, 0.2, lines)


def test_effect_budget_has_no_row_for_absent_effects_and_no_negative_wall_time(tmp_path):
    budget = _budget()
    table = effects.format_table(budget)
    rows = [line.split("|")[1].strip() for line in table.splitlines()
            if line.startswith("| ") and not line.startswith("| ---")]
    assert rows == ["effect", "point gravity", "J2"]
    assert table.splitlines()[-1] == ("Not in the scene (no change by construction; add with "
                                      "--set): SRP.")
    assert "(attitude 5.0e-04 rad)" in table and "deg" not in table      # one angle unit
    path = tmp_path / "budget.png"
    assert effects.plot(budget, str(path)) == f"wrote {path}"
    points = [study_figures.Effect("J2", 0.3, 0.9, 1.2, False)]
    fig = study_figures.effect_budget_figure(points, tolerance=1e-4, title="t")
    [ax] = fig.axes
    [dots] = ax.collections
    assert dots.get_offsets()[0][0] == pytest.approx(0.75)              # 0.9 s / 1.2 s > 0
    assert ax.get_xlabel() == "wall time with the effect ÷ without (1)"


def _report(path, out):
    done = subprocess.run([sys.executable, "-m", "missions", "report", str(path), "-o", str(out)],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    return out.read_text()


def test_report_of_an_effects_dataset_draws_the_budget(tmp_path):
    path = effects.write_dataset(_budget(), tmp_path / "leo_effects.nc")
    text = _report(path, tmp_path / "r.md")
    rows = [line.split("|")[1].strip() for line in text.splitlines() if line.startswith("| ")]
    assert rows == ["effect", "J2"]                 # measured effects only: no SRP, no gravity
    assert "Headline" not in text and "simulated time" not in text    # not treated as a run
    parser = _Images()
    parser.feed(_report(path, tmp_path / "r.html"))
    assert parser.headings == ["Studies"]
    [image] = _decoded_images(parser.sources)
    assert image.width > 500


def test_report_of_an_accuracy_dataset_draws_the_work_precision_plot(tmp_path):
    rows = [dict(r, note=r.get("note", ""), simulated_s=1.0, projected_wall_time_s=1.0,
                 peak_memory_bytes=0.0) for r in _rows()]
    path = work_precision.write_setting_dataset(rows, {"position_max_m": "node_position_error_max"},
                                                load_scene("single_cell"), tmp_path / "acc.nc")
    text = _report(path, tmp_path / "a.md")
    table = [line for line in text.splitlines() if line.startswith("| ")]
    assert table[0].startswith("| setting | wall time (s) | max node position error (m) |")
    assert table[2].startswith("| alpha tol=1e-03 m | 0.7 | 0.0002 |")
    parser = _Images()
    parser.feed(_report(path, tmp_path / "a.html"))
    assert parser.headings == ["Studies"] and len(parser.sources) == 1
