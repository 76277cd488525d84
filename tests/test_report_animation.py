"""The animated structure view of the report (issue 23 §2, missions/output/animation.py):
a self-contained HTML fragment, one frame per sample taken, frames that show the
structure's motion, colours that map back to the cells' pressure, the shadow shaded on
its timeline, and the player as headless Chromium draws it.

The runs are short runs of built-in scenes: ``mylar_array_5x2`` (5 × 2 film cells
inflated from packed in 1 s: the cells' pressure rises from 100 Pa to 152.5 Pa, the same
in every cell, and the array unfolds by 0.3 m; docs/modelling.md#fixed-surface-film-cells)
sampled every 0.1 s, and ``sphere_control`` cut to 4 × 4 × 2 cells and 4 control cycles."""

import base64
import io
import re
import subprocess
from html.parser import HTMLParser

import matplotlib.image
import numpy as np
import pytest
from test_report_html import _browser, _Images

import missions
from missions.output import animation, flight_panels
from missions.output.figures import snapshot_indices
from missions.output.plot_style import applied


@pytest.fixture(scope="module")
def inflation():
    return missions.run("mylar_array_5x2", overrides=['scene.output_interval="0.1 s"'])


@pytest.fixture(scope="module")
def fragment(inflation):
    """The view of the inflation in 11 frames: every other sample of the 21."""
    return animation.structure_animation(inflation, frames=11)


def _frame(uri):
    """A frame's pixels (rows, columns, RGBA in 0…1) decoded by matplotlib."""
    return matplotlib.image.imread(io.BytesIO(base64.b64decode(uri.split(",", 1)[1])),
                                   format="png")


def _structure_region(image):
    """The pixels of the 3-D axes (animation.PLACES) below the clock line at the top."""
    left, bottom, width, _ = animation.PLACES["structure"]
    rows, cols = image.shape[:2]
    return image[int(rows * 0.06):int(rows * (1 - bottom)), int(cols * left):int(cols * width)]


def test_the_fragment_is_self_contained(fragment, inflation):
    """Nothing to fetch (no http(s) anywhere, every <img> a data: URI: the first frame,
    shown before the script runs), every player icon replaced by a glyph, and
    min(11 frames, 21 samples) frames."""
    assert "http://" not in fragment and "https://" not in fragment
    parser = _Images()
    parser.feed(fragment)
    assert parser.external == []
    frames = animation.frame_uris(fragment)
    assert parser.sources == [frames[0]]
    assert len(frames) == min(11, inflation.sizes["time"]) == 11
    assert "fa fa-" not in fragment and "·" not in fragment
    buttons = re.findall(r"<button[^>]*>\s*([^<\s]+)\s*</button>", fragment)
    assert buttons == list(animation.GLYPHS.values())


@pytest.mark.parametrize(("frames", "samples", "expected"), [(8, 21, 8), (50, 4, 4), (1, 4, 1)])
def test_the_frames_are_min_of_frames_and_samples(inflation, frames, samples, expected):
    ds = inflation.isel(time=slice(0, samples))
    assert len(animation.frame_uris(animation.structure_animation(ds, frames=frames))) == expected


def test_frames_differ_where_the_structure_moved(fragment, inflation):
    """Inflated, the array covers more of the 3-D axes than packed: ≥ 2 % of their pixels
    change from the first frame to the last. The same run with the structure and the
    pressures frozen at the first sample changes none of them (the clock and the cursor
    lie outside)."""
    frames = animation.frame_uris(fragment)
    first, last = _structure_region(_frame(frames[0])), _structure_region(_frame(frames[-1]))
    assert np.mean(np.any(first != last, axis=2)) > 0.02
    still = inflation.isel(time=slice(0, 3)).copy(deep=True)
    for name in ("node_position", "cell_pressure"):
        still[name].values[:] = still[name].values[:1]
    frozen = animation.frame_uris(animation.structure_animation(still))
    assert np.array_equal(_structure_region(_frame(frozen[0])),
                          _structure_region(_frame(frozen[-1])))


def test_the_colour_bar_spans_the_pressures_and_the_pixels_map_back(fragment, inflation):
    """The colour bar's limits are the run's pressure min and max exactly. At the frame
    whose (common) cell pressure lies nearest mid-range (the sample at 0.8 s), the colour
    most pixels of the 3-D axes hold among those within 4/255 of a colormap entry maps
    back, through the 256 entries, to that pressure within 2 entries (2 × 52.5 Pa / 255 =
    0.41 Pa)."""
    p = np.asarray(inflation.cell_pressure.values)
    with applied():
        view = animation.structure_view(inflation, [0])
    assert (view.colour.norm.vmin, view.colour.norm.vmax) == (p.min(), p.max())
    assert view.figure.axes[-1].get_ylabel() == "cell pressure (Pa)"
    samples = snapshot_indices(inflation.sizes["time"], 11)
    k = int(np.argmin(np.abs(p[samples].mean(axis=1) - 0.5 * (p.min() + p.max()))))
    pk = p[samples[k]]
    assert np.ptp(pk) < 1e-9 * pk[0] and 0.2 < (pk[0] - p.min()) / np.ptp(p) < 0.8
    pixels = _structure_region(_frame(animation.frame_uris(fragment)[k]))[..., :3]
    colours, counts = np.unique(pixels.reshape(-1, 3), axis=0, return_counts=True)
    table = view.colour.cmap(np.linspace(0.0, 1.0, 256))[:, :3]
    distance = np.linalg.norm(colours[:, None] - table[None], axis=2)
    nearest, close = distance.argmin(axis=1), distance.min(axis=1) < 4 / 255
    entry = np.bincount(nearest[close], weights=counts[close], minlength=256).argmax()
    assert p.min() + entry / 255 * np.ptp(p) == pytest.approx(pk[0], abs=2 * np.ptp(p) / 255)


def test_a_controlled_run_is_coloured_by_its_control_error():
    """Shape control: the cells coloured by the control error on one symmetric diverging
    scale, ±max |error| over the run exactly."""
    ds = missions.run("sphere_control", overrides=["structure.cells=[4,4,2]", "control.cycles=4",
                                                   'scene.duration="4 s"'])
    with applied():
        view = animation.structure_view(ds, [0, 4])
    top = float(np.nanmax(np.abs(ds.control_error.values)))
    assert (view.colour.norm.vmin, view.colour.norm.vmax) == (-top, top)
    assert view.colour.cmap.name == "RdBu_r"
    assert view.figure.axes[-1].get_ylabel() == "shape-control error (m)"


def test_the_timeline_shades_the_shadow_and_moves_its_cursor(inflation):
    """Hand-made illumination, sampled every 0.1 s (every face 1, then 0.5 from 0.5 s, 0
    from 1.0 s, 1 from 1.5 s): partial shadow 0.5…1.4 s, umbra 1.0…1.4 s, to the samples
    (flight_panels.shadow_intervals), drawn as two spans of flight_panels' shading; the
    cursor sits at each frame's time."""
    t = inflation.elapsed_time.values
    nu = np.where((t >= 0.5) & (t < 1.5), np.where(t >= 1.0, 0.0, 0.5), 1.0)
    ds = inflation.assign(face_illumination=(("time", "face"),
                                             np.repeat(nu[:, None], inflation.sizes["face"], 1)))
    with applied():
        view = animation.structure_view(ds, [0, 20])
    strip = view.figure.axes[1]
    spans = sorted((p.get_x(), p.get_x() + p.get_width(), p.get_alpha()) for p in strip.patches)
    np.testing.assert_allclose(spans, [(0.5, 1.4, flight_panels.SHADING["partial"][1]),
                                       (1.0, 1.4, flight_panels.SHADING["umbra"][1])], atol=1e-12)
    view.update(1)
    assert list(strip.lines[-1].get_xdata()) == [t[20], t[20]]


def test_without_lattice_or_cells_the_nodes_are_drawn_uncoloured(inflation):
    """No element_nodes nor cell_nodes: the 36 nodes as points, moved each frame, no colour
    bar (the 3-D axes and the timeline only)."""
    ds = inflation.drop_vars(["element_nodes", "cell_nodes"])
    with applied():
        view = animation.structure_view(ds, [0, 20])
    assert view.colour is None and len(view.figure.axes) == 2
    [nodes] = view.figure.axes[0].collections
    view.update(1)
    np.testing.assert_array_equal(nodes.get_offsets(), ds.node_position.values[20][:, :2])


def test_nothing_to_draw_gives_none_and_a_bad_frame_count_is_refused(inflation):
    assert animation.structure_animation(inflation.drop_vars("node_position")) is None
    assert animation.structure_animation(inflation.isel(time=slice(0, 0))) is None
    lost = inflation.isel(time=slice(0, 2)).copy(deep=True)
    lost["node_position"].values[:] = np.nan
    assert animation.structure_animation(lost) is None
    with pytest.raises(ValueError, match="frames must be at least 1, got 0"):
        animation.structure_animation(inflation, frames=0)


class _Slider(HTMLParser):
    def __init__(self):
        super().__init__()
        self.max = None

    def handle_starttag(self, tag, attrs):
        if tag == "input" and dict(attrs).get("type") == "range":
            self.max = dict(attrs).get("max")


def test_the_player_renders_in_headless_chromium(fragment, inflation, tmp_path):
    """A page holding the fragment, as Chromium draws it: the animation image (512 × 416
    px at the top left) holds lines, text and cells (dark pixels, grey < 100, over 1 % to
    25 % of it), the player's controls beneath it are drawn (dark pixels in the band below
    the image), and its script ran (the slider's max set to the last frame, 10)."""
    browser = _browser()
    if browser is None:
        pytest.skip("no headless browser found")
    page = tmp_path / "animation.html"
    page.write_text(f"<!DOCTYPE html><html><head><meta charset='utf-8'><style>body{{margin:0}}"
                    f"</style></head><body>{fragment}</body></html>")
    flags = [browser, "--headless", "--no-sandbox", "--disable-gpu", "--no-first-run",
             "--disable-background-networking", f"--user-data-dir={tmp_path / 'profile'}"]
    shot = tmp_path / "shot.png"
    subprocess.run([*flags, f"--screenshot={shot}", "--window-size=800,700", page.as_uri()],
                   capture_output=True, timeout=120, check=True)
    from PIL import Image

    pixels = np.asarray(Image.open(shot).convert("L"), float)
    height, width = _frame(animation.frame_uris(fragment)[0]).shape[:2]
    assert 0.01 < (pixels[:height, :width] < 100).mean() < 0.25
    assert (pixels[height + 2:height + 80, :width] < 100).mean() > 0.005
    dom = subprocess.run([*flags, "--virtual-time-budget=2000", "--dump-dom", page.as_uri()],
                         capture_output=True, text=True, timeout=120, check=True).stdout
    slider = _Slider()
    slider.feed(dom)
    assert slider.max == "10"
