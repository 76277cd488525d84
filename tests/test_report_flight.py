"""``missions report`` of the two Apophis concentrator scenes side by side (issue 19): the
flight panels with the shadow shaded, the compute cost of each run, and the page as
headless Chromium draws it.

Both scenes fly 50 s of the real flyby through the shadow entry: the scene's epoch and
its orbit state moved to t = 330 s of the pass (the COM position and velocity of the full
``apophis_concentrator_passive`` run there), so that the faces enter the penumbra at
about 342 s and all are in the umbra from about 370.5 s (docs/control.md, "Controlled
flight"), within a run of a few minutes.
"""

import subprocess
import sys

import numpy as np
import pytest
from test_report_html import _browser, _decoded_images, _Images

import missions
from missions.output import flight_panels
from missions.output.report import open_dataset

#: The flyby from t = 330 s for 50 s (module docstring).
LATE = ['scene.epoch="2029-04-13T00:05:30Z"', 'scene.duration="50 s"',
        'orbit.position=["-227.46486 m", "89.295952 m", "-28.38263 m"]',
        'orbit.velocity=["-0.011216 m/s", "-0.12217979 m/s", "-0.00860771 m/s"]']
SCENES = {"apophis_concentrator": ["control.cycles=2"],
          "apophis_concentrator_passive": ["control.cycles=1"]}


@pytest.fixture(scope="module")
def flights(tmp_path_factory):
    out = tmp_path_factory.mktemp("flight")
    paths = {}
    for name, extra in SCENES.items():
        paths[name] = out / f"{name}.nc"
        missions.run(name, overrides=LATE + extra, output=paths[name])
    return paths


@pytest.fixture(scope="module")
def page(flights, tmp_path_factory):
    """The HTML report of both runs, written by the CLI (a subprocess)."""
    path = tmp_path_factory.mktemp("page") / "flight.html"
    done = subprocess.run([sys.executable, "-m", "missions", "report", *map(str, flights.values()),
                           "-o", str(path)], capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    parser = _Images()
    parser.feed(path.read_text())
    return path, parser


def test_the_runs_cross_into_the_umbra(flights):
    """The shifted start keeps the pass's shadow: partial shadow from the first
    penumbra entry, umbra once the last face is in it, within 2 s of the full run's
    342.0 s and 370.5 s, less 330 s (the full runs of both scenes, shadow events located
    to 0.1 ms). The dish starts flat here, shaped in the full run: its face centres sit up
    to 0.2 m apart from there, 1.7 s at the 0.12 m/s of the pass."""
    for path in flights.values():
        with open_dataset(path) as ds:
            got = flight_panels.shadow_intervals(ds)
            kinds = np.asarray(ds.shadow_event_kind.values).astype(str)
            times = np.asarray(ds.shadow_event_time.values)
        assert got["partial"][0][0] == times[kinds == "penumbra_entry"].min()
        assert got["umbra"][0][0] == times[kinds == "umbra_entry"].max()
        assert got["partial"][0][0] == pytest.approx(342.0 - 330.0, abs=2.0)
        assert got["umbra"][0][0] == pytest.approx(370.5 - 330.0, abs=2.0)


def test_flight_panels_overlay_both_scenes_with_the_shadow_shaded(flights):
    """Six panels: both runs drawn on spot, incidence, power and gas, the controlled run
    alone on pointing error and wheel momentum (the passive run has no wheels); every
    panel shaded for partial shadow and umbra; the legend names each scene."""
    datasets = {name: open_dataset(path) for name, path in flights.items()}
    try:
        runs = [(f"{name}.nc", ds) for name, ds in datasets.items()]
        fig = flight_panels.flight_panels(runs)
    finally:
        for ds in datasets.values():
            ds.close()
    labels = [ax.get_ylabel() for ax in fig.axes]
    assert labels == ["sunlight spot RMS (mm)", "Sun incidence angle (deg)", "focus power (W)",
                      "pointing error (deg)", "gas moved (g)", "|wheel momentum| (mN m s)"]
    assert [len(ax.lines) for ax in fig.axes] == [2, 2, 2, 1, 2, 1]
    assert all(len(ax.patches) == 2 for ax in fig.axes)        # partial + umbra spans
    legend = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    assert {"apophis_concentrator", "apophis_concentrator_passive"} <= set(legend)
    assert fig.axes[0].get_yscale() == "log"


def test_report_holds_the_compute_cost_and_the_flight_figure(flights, page):
    """The cost table of the Markdown report: wall per simulated second = the run's last
    wall_time / 50 s (to the 4 digits printed), the shape-control cycles as the overrides
    set them (2 and 1), and the ratio of the controlled run to the passive one (the printed
figures' quotient to the 3 digits printed: an exact comparison, whatever the machine's
wall times)."""
    _, parser = page
    assert parser.external == []
    assert parser.headings[:3] == ["Headline", "Compute cost", "Scenario fields that differ"]
    assert "Flight" in parser.headings
    done = subprocess.run([sys.executable, "-m", "missions", "report", *map(str, flights.values())],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    rows = {line.split("|")[1].strip(): [c.strip() for c in line.split("|")[2:-1]]
            for line in done.stdout.split("Compute cost:")[1].split("Scenario")[0].splitlines()
            if line.startswith("| ")}
    walls = []
    for path in flights.values():
        with open_dataset(path) as ds:
            walls.append(float(ds.wall_time.values[-1]) / 50.0)
    # the recorded wall time formatted as run_cost prints it: an exact comparison of text
    assert rows["wall time per simulated second (s/s)"] == [f"{w:.4g}" for w in walls]
    per_second = [float(v) for v in rows["wall time per simulated second (s/s)"]]
    assert rows["shape-control cycles"] == ["2", "1"]
    ratio = next(v for k, v in rows.items() if k.startswith("wall per simulated second ÷ "
                                                            "apophis_concentrator_passive"))
    # run_cost divides the printed per-second figures and prints 3 significant digits
    assert ratio[0] == f"{per_second[0] / per_second[1]:.3g}"
    assert ratio[1] == "1"


def _shade_fraction(band):
    """Fraction of pixels of the umbra shading: its grey over the partial-shadow grey over
    white (alpha compositing, flight_panels.SHADING: 185 of 255), ± 6."""
    level = 255.0
    for kind in ("partial", "umbra"):
        grey, alpha, _ = flight_panels.SHADING[kind]
        level = (1 - alpha) * level + alpha * 255 * float(grey)
    return float(np.mean(np.abs(band - level) < 6))


def test_flight_panels_render_in_headless_chromium(page, tmp_path):
    """The flight figure alone (the report with every other element hidden), as Chromium
    draws it: six horizontal bands of the figure each hold lines and text (dark pixels)
    and the umbra shading (its grey over ≥ 2 % of the band: the umbra is the last fifth
    of the time axis)."""
    browser = _browser()
    if browser is None:
        pytest.skip("no headless browser found")
    path, parser = page
    [flight] = [i for i in _decoded_images(parser.sources) if i.height > 1.2 * i.width]
    probe = tmp_path / "flight_only.html"
    probe.write_text(path.read_text().replace(
        "</style>", "body>*{display:none}body>#flight-0{display:block}figcaption{display:none}"
                    "body{margin:0}</style>"))
    shot = tmp_path / "shot.png"
    subprocess.run([browser, "--headless", "--no-sandbox", "--disable-gpu", "--no-first-run",
                    f"--user-data-dir={tmp_path / 'profile'}", f"--screenshot={shot}",
                    f"--window-size={flight.width + 200},{flight.height + 100}", probe.as_uri()],
                   capture_output=True, timeout=120, check=True)
    from PIL import Image

    pixels = np.asarray(Image.open(shot).convert("L"), float)
    drawn = pixels[:flight.height]
    for band in np.array_split(drawn, 6, axis=0):
        assert (band < 100).mean() > 0.002
        assert _shade_fraction(band) > 0.02
    assert (pixels[flight.height + 20:] > 250).all()          # nothing else on the page
