"""``missions report``: the RSW libration headline against the gravity-gradient
pendulum, Markdown escaping, the self-contained HTML report, and the report
rendered in a real (headless) browser."""

import base64
import io
import re
import shutil
import subprocess
import sys
from html.parser import HTMLParser

import numpy as np
import pytest
from scipy.special import ellipk

import missions
from missions.output.report import libration_period, summary

BROWSERS = ("chromium", "chromium-browser", "google-chrome")


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """leo_beam_x over its full 6000 s, leo_beam_z and apophis_flyby over 600 s."""
    out = tmp_path_factory.mktemp("runs")
    paths = {"leo_beam_x": out / "leo_beam_x.nc", "leo_beam_z": out / "leo_beam_z.nc",
             "apophis_flyby": out / "apophis_flyby.nc"}
    missions.run("leo_beam_x", output=paths["leo_beam_x"])
    missions.run("leo_beam_z", overrides=['scene.duration="600 s"'], output=paths["leo_beam_z"])
    missions.run("apophis_flyby", overrides=['scene.duration="600 s"'],
                 output=paths["apophis_flyby"])
    return paths


def test_radial_beam_libration_matches_the_gravity_gradient_pendulum(runs):
    """leo_beam_x starts radial and inertially fixed, i.e. turning at -n in RSW. Pitch
    about W obeys θ'' = -(3/2) n² sin 2θ (Hughes 1986, ch. 9), so energy conservation
    with θ(0) = 0, θ'(0) = -n gives sin² θ_max = 1/3 (35.26°), and φ = 2θ is a pendulum
    of frequency √3 n and amplitude 2 θ_max: period (T/√3)·(2/π)·K(k²), k = sin θ_max
    (complete elliptic integral of the first kind). The report fits it from the data."""
    s = summary(runs["leo_beam_x"])
    amplitude = float(s["max |RSW angle| about R / S / W (libration, deg)"].split(" / ")[2])
    assert amplitude == pytest.approx(np.degrees(np.arcsin(1 / np.sqrt(3))), rel=0.01)
    small = float(s["T/√3, radial-beam small libration (s)"])
    T = 2 * np.pi * np.sqrt(6771e3 ** 3 / 3.986004418e14)   # circular orbit, Earth GM (IERS)
    assert small == pytest.approx(T / np.sqrt(3), rel=2e-5)       # printed to 5 digits
    fitted = float(s["libration period about W, fitted (s)"])
    assert fitted == pytest.approx(small * 2 / np.pi * ellipk(1 / 3), rel=0.01)
    # the inertial rotation is reported too, but after the RSW headline
    keys = list(s)
    assert keys.index("max |RSW angle| about R / S / W (libration, deg)") < keys.index(
        "attitude change max / final (deg)")


def test_an_inertial_beam_is_a_rotation_relative_to_rsw_not_a_libration(runs):
    """leo_beam_z lies along the orbit normal W, where the gravity gradient exerts no torque:
    it stays inertially fixed while the RSW frame turns at n about W, so its angle about W
    is -n t, 360° × 600 s / T after 600 s (T = 2π √(a³/μ), a = 6771 km, Earth GM of IERS),
    and the headline calls it a rotation (the angles unwrapped, issue 23 §2)."""
    s = summary(runs["leo_beam_z"])
    key = "max |RSW angle| about R / S / W (rotation relative to RSW, deg)"
    assert "max |RSW angle| about R / S / W (libration, deg)" not in s
    T = 2 * np.pi * np.sqrt(6771e3 ** 3 / 3.986004418e14)
    assert float(s[key].split(" / ")[2]) == pytest.approx(360.0 * 600.0 / T, rel=0.01)


def test_no_beam_panel_plots_round_off(runs):
    """Issue 23 §2: in the COM-deviation and RSW-angle figures of leo_beam_x and leo_beam_z,
    every drawn line varies by more than the run's stated accuracy (τ in m; τ/L in deg, L
    the beam's half length) and 1e-12 of its size; the components that do not (leo_beam_x's
    cross-track deviation, 1e-14 m; its angles about R and S, 1e-10 deg) are notes."""
    from missions.output import figures, plot_style
    from missions.output.report import open_dataset

    datasets = [open_dataset(runs[name]) for name in ("leo_beam_x", "leo_beam_z")]
    try:
        pairs = [("leo_beam_x.nc", datasets[0]), ("leo_beam_z.nc", datasets[1])]
        notes = 0
        for make, unit in ((figures.com_deviation, "m"), (figures.rsw_angles, "deg")):
            with plot_style.applied():
                fig = make(pairs)
            for ax in fig.axes:
                for line in ax.lines:
                    ds = dict(pairs)[line.get_label()]
                    spread = np.ptp(line.get_ydata())
                    assert spread > plot_style.stated_accuracy(ds, unit), (make, line.get_label())
                notes += len(ax.texts)
        assert notes >= 2
    finally:
        for ds in datasets:
            ds.close()


def test_libration_period_of_a_sampled_sine():
    """Mid-range crossings of sin(2πt/P) + 0.3 give P (linear interpolation error
    O(Δt²) for 200 samples a period); fewer than three crossings give None."""
    t = np.linspace(0.0, 2600.0, 2601)
    assert libration_period(t, np.sin(2 * np.pi * t / 1000.0) + 0.3) == pytest.approx(1000.0,
                                                                                        rel=1e-4)
    assert libration_period(t[:900], np.sin(2 * np.pi * t[:900] / 1000.0)) is None


def _cells(line):
    """Cells of a Markdown table row, splitting on unescaped |."""
    return [c.strip() for c in re.split(r"(?<!\\)\|", line.strip())[1:-1]]


def test_markdown_report_escapes_pipes_and_lists_the_scenario_diff(runs, tmp_path):
    out = tmp_path / "report.md"
    done = subprocess.run([sys.executable, "-m", "missions.cli", "report",
                           str(runs["leo_beam_x"]), str(runs["leo_beam_z"]), "-o", str(out)],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    rows = [line for line in out.read_text().splitlines() if line.startswith("|")]
    assert all(len(_cells(r)) == 3 for r in rows), "a cell was split by an unescaped |"
    row = next(r for r in rows if "radial (m)" in r)
    assert _cells(row)[0] == r"max \|COM deviation\| radial (m)"
    assert float(_cells(row)[1]) > 0.0
    diff = {_cells(r)[0]: _cells(r)[1:] for r in rows}
    assert diff["structure.cells"] == ["[50, 1, 1]", "[1, 1, 50]"]
    assert diff["scene.duration"] == ['"6000 s"', '"600 s"']


class _Images(HTMLParser):
    def __init__(self):
        super().__init__()
        self.sources, self.headings, self._in_h2 = [], [], False
        self.external = []

    def handle_starttag(self, tag, attrs):
        attrs = dict(attrs)
        if tag == "img":
            self.sources.append(attrs["src"])
        self._in_h2 = tag == "h2"
        for key in ("src", "href"):
            if key in attrs and not attrs[key].startswith("data:"):
                self.external.append(attrs[key])

    def handle_data(self, data):
        if self._in_h2:
            self.headings.append(data)
            self._in_h2 = False


def _html_report(paths, out):
    done = subprocess.run([sys.executable, "-m", "missions.cli", "report", *map(str, paths),
                           "-o", str(out)], capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    parser = _Images()
    parser.feed(out.read_text())
    return parser


def _decoded_images(sources):
    from PIL import Image

    images = []
    for src in sources:
        assert src.startswith("data:image/png;base64,")
        image = Image.open(io.BytesIO(base64.b64decode(src.split(",", 1)[1])))
        image.load()                                   # raises if the PNG is corrupt
        images.append(image)
    return images


@pytest.fixture(scope="module")
def html_reports(runs, tmp_path_factory):
    out = tmp_path_factory.mktemp("reports")
    beams = _html_report([runs["leo_beam_x"], runs["leo_beam_z"]], out / "beams.html")
    apophis = _html_report([runs["apophis_flyby"]], out / "apophis.html")
    return {"beams": (out / "beams.html", beams), "apophis": (out / "apophis.html", apophis)}


def test_html_report_is_self_contained_with_sections_for_what_the_runs_hold(html_reports):
    _, beams = html_reports["beams"]
    _, apophis = html_reports["apophis"]
    assert beams.external == [] and apophis.external == []         # nothing to fetch
    assert beams.headings == ["Headline", "Compute cost", "Scenario fields that differ", "Orbit",
                              "Attitude", "Structure", "Structure animation"]  # no SRP, drag, control
    assert apophis.headings == ["Headline", "Compute cost", "Orbit", "Attitude", "Environment",
                                "Structure", "Structure animation"]
    for parser in (beams, apophis):
        for image in _decoded_images(parser.sources):
            assert image.width > 300 and image.height > 150


def _browser():
    for name in BROWSERS:
        if shutil.which(name):
            return shutil.which(name)
    return None


@pytest.mark.parametrize("report", ["beams", "apophis"])
def test_report_renders_in_headless_chromium(html_reports, report, tmp_path):
    """The page as a browser draws it is not blank, and every figure loaded: a copy
    of the report with a load-time check of each <img> (complete, naturalWidth > 0)
    is rendered with --dump-dom and the check's verdict read back."""
    browser = _browser()
    if browser is None:
        pytest.skip(f"no headless browser found (looked for {', '.join(BROWSERS)}; "
                    f".ci/run installs Debian's chromium)")
    path, parser = html_reports[report]
    flags = [browser, "--headless", "--no-sandbox", "--disable-gpu",
             "--disable-background-networking", "--disable-component-update", "--disable-sync",
             "--no-first-run", f"--user-data-dir={tmp_path / 'profile'}"]
    shot = tmp_path / "shot.png"
    subprocess.run([*flags, f"--screenshot={shot}", "--window-size=1200,3000",
                    path.as_uri()], capture_output=True, timeout=120, check=True)
    from PIL import Image

    pixels = np.asarray(Image.open(shot).convert("L"), float)
    assert pixels.shape == (3000, 1200)
    assert pixels.std() > 10.0 and (pixels < 128).mean() > 0.01     # text and plot lines drawn
    probe = tmp_path / "probe.html"
    check = ("<script>window.addEventListener('load', () => { const i = [...document.images];"
             "document.body.setAttribute('data-loaded', i.filter(x => x.complete && "
             "x.naturalWidth > 0).length + '/' + i.length); });</script>")
    probe.write_text(path.read_text().replace("</body>", check + "</body>"))
    dom = subprocess.run([*flags, "--virtual-time-budget=10000", "--dump-dom", probe.as_uri()],
                         capture_output=True, text=True, timeout=120, check=True).stdout
    count = len(parser.sources)
    assert count >= 4
    assert f'data-loaded="{count}/{count}"' in dom


def test_accuracy_tables_get_their_rows_and_plot(tmp_path):
    """A ``missions accuracy`` CSV (columns as missions.studies.accuracy writes them) and
    the PNG beside it: the rows appear in the Markdown and HTML reports, the plot embedded."""
    import csv

    from PIL import Image

    from missions.studies.accuracy import COLUMNS

    table = tmp_path / "sheet_accuracy.csv"
    with open(table, "w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=COLUMNS, restval="")
        writer.writeheader()
        writer.writerow({"label": "reference alpha tol=1e-07 m", "wall_time_s": 4.5312,
                         "position_max_m": 0.0, "note": "reference"})
        writer.writerow({"label": "alpha tol=1e-03 m", "wall_time_s": 0.7264,
                         "position_max_m": 1.5126e-4, "final_shape_m": 6.08e-5})
    Image.new("RGB", (400, 300), "white").save(table.with_suffix(".png"))
    md, page = tmp_path / "a.md", tmp_path / "a.html"
    for out in (md, page):
        done = subprocess.run([sys.executable, "-m", "missions.cli", "report", str(table), "-o",
                               str(out)], capture_output=True, text=True, timeout=120)
        assert done.returncode == 0, done.stderr
    rows = [_cells(line) for line in md.read_text().splitlines() if line.startswith("| ")]
    assert rows[1][:3] == ["reference alpha tol=1e-07 m", "4.53", "0"]
    assert rows[2][:4] == ["alpha tol=1e-03 m", "0.726", "0.000151", "6.08e-05"]
    parser = _Images()
    parser.feed(page.read_text())
    assert parser.headings == ["Studies"]
    [image] = _decoded_images(parser.sources)
    assert image.size == (400, 300)
