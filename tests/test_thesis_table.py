"""``docs/thesis.md``, the thesis (T. Sinn, *Smart Deployable Space Structures*, PhD thesis,
University of Strathclyde, 2016) result by result: the committed page against a fresh run of
its cheap rows (``python benchmarks/thesis_table.py``, a subprocess: scenes of a few seconds
and the code's own formulas), and the figures other pages quote from it.

The source of every expected value is the generator's own run of the scenes; the tolerance,
relative 1e-3, is what the page's 5 significant digits leave (5e-5) plus room for the last
digits of an adaptive integration on another machine's BLAS.
"""

import math
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PAGE = ROOT / "docs" / "thesis.md"
VERDICTS = ("reproduced", "differs-explained", "not modelled")


def table(text: str) -> dict[str, list[str]]:
    """The page's table lines by id (first column) → their cells (a ``\\|`` stays in its cell)."""
    rows = {}
    for line in text.splitlines():
        m = re.match(r"\| ([\w.\-]*[0-9A-Za-z][\w.\-]*) \|", line)
        if m and m.group(1) != "id":
            rows[m.group(1)] = [cell.strip() for cell in re.split(r"(?<!\\) \| ", line.strip()[2:-2])]
    return rows


def number(cell: str) -> float | None:
    """A cell's value (∞ as inf), ``None`` if it is not a number."""
    if cell == "∞":
        return math.inf
    try:
        return float(cell)
    except ValueError:
        return None


@pytest.fixture(scope="module")
def fresh(tmp_path_factory):
    """The page as the generator writes it now, cheap rows recomputed, the rest carried over."""
    out = tmp_path_factory.mktemp("thesis") / "thesis.md"
    done = subprocess.run([sys.executable, "benchmarks/thesis_table.py", "--output", str(out)],
                          cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-2000:]
    return table(out.read_text())


def test_the_page_has_every_result_with_a_verdict():
    """At least 35 results (issue 21), each with one of the three verdicts, a reason unless it is
    reproduced, and the tally line counting them."""
    text = PAGE.read_text()
    rows = {k: v for k, v in table(text).items() if not k.startswith("Q-")}
    assert len(rows) >= 35
    for key, cells in rows.items():
        assert cells[8] in VERDICTS, key
        assert cells[8] == "reproduced" or cells[9], f"{key}: {cells[8]} without a reason"
    counts = {v: sum(cells[8] == v for cells in rows.values()) for v in VERDICTS}
    assert f"{len(rows)} results: " + ", ".join(f"{n} {v}" for v, n in counts.items()) in text


def test_cheap_rows_match_the_committed_page(fresh):
    """Every value of the fresh run equals the committed page's to 1e-3 (module docstring)."""
    committed = table(PAGE.read_text())
    assert fresh.keys() == committed.keys()
    for key, cells in fresh.items():
        column = 4 if key.startswith("Q-") else 5
        ours, theirs = number(cells[column]), number(committed[key][column])
        assert (ours is None) == (theirs is None), key
        if ours is not None and theirs is not None:
            assert ours == pytest.approx(theirs, rel=1e-3, abs=1e-12), key
        if not key.startswith("Q-"):
            assert cells[8] == committed[key][8], key


def words(pattern: str) -> str:
    """A regular expression whose spaces match any run of white space (lines wrap)."""
    return pattern.replace(" ", r"\s+")


def quoted(rows: dict[str, list[str]], key: str) -> float:
    value = number(rows[key][4])
    assert value is not None, key
    return value


def test_outputs_page_quotes_the_generated_libration_periods(fresh):
    """docs/outputs.md's leo_beam_x periods are the run's (fitted; T/√3; the pendulum of the start
    and of the measured amplitude), to the 0.1 s it prints."""
    text = (ROOT / "docs" / "outputs.md").read_text()
    m = re.search(words(r"gives ([\d.]+) s against T/√3 = ([\d.]+) s and the pendulum's ([\d.]+) s "
                        r"for its start \(sin²θ_max = 1/3; ([\d.]+) s at the measured amplitude\)"), text)
    assert m, "docs/outputs.md: the libration sentence"
    keys = ("Q-libration", "Q-small", "Q-pendulum", "Q-pendulum-measured")
    for printed, key in zip(m.groups(), keys, strict=True):
        assert float(printed) == pytest.approx(quoted(fresh, key), abs=0.051), key


def test_control_page_quotes_the_generated_sun_image_and_facets(fresh):
    """docs/control.md's Sun image (perfect concentrator, on the axis, optical-law dish) and
    facet sides are the generated ones, to the 0.1 mm and 0.01 m it prints."""
    text = (ROOT / "docs" / "control.md").read_text()
    committed = table(PAGE.read_text())
    m = re.search(words(r"RMS radius over the dish ([\d.]+) mm \(([\d.]+) mm for a face on the axis; "
                        r"([\d.]+) mm on `paraboloid_fd066_optical`'s final shape\)"), text)
    assert m, "docs/control.md: the Sun image sentence"
    for printed, key in zip(m.groups(), ("Q-sunimage", "Q-sunimage-axis", "Q-sunimage-optical"),
                            strict=True):
        assert float(printed) == pytest.approx(quoted(committed, key) * 1e3, abs=0.051), key
    assert quoted(fresh, "Q-sunimage") == pytest.approx(quoted(committed, "Q-sunimage"), rel=1e-3)
    m = re.search(words(r"the top faces measure ([\d.]+)–([\d.]+) m"), text)
    assert m, "docs/control.md: the facet sizes"
    assert float(m.group(1)) == pytest.approx(quoted(committed, "Q-facet-min"), abs=0.0051)
    assert float(m.group(2)) == pytest.approx(quoted(committed, "Q-facet-max"), abs=0.0051)


def test_the_two_body_sun_error_quoted_in_datasets_and_scene_is_the_generated_one(fresh):
    """The `sun` solver setting of the Apophis datasets (missions.simulate.orbit_scene.
    KEPLER_SUN_ERROR) and apophis_flyby_physical.toml quote the two-body Sun's error; both
    equal the fresh N-body comparison (REBOUND, DE421) to the digits they print."""
    from missions.simulate.orbit_scene import KEPLER_SUN_ERROR

    two_body, nbody = quoted(fresh, "Q-sun-kepler"), quoted(fresh, "Q-sun-nbody")
    m = re.search(words(r"([\d.]+) au away against ([\d.]+) au from an N-body integration of the "
                        r"same elements, \+([\d.]+) % in distance, -([\d.]+) % in SRP, ([\d.]+) mrad"),
                  KEPLER_SUN_ERROR)
    assert m
    printed = [float(v) for v in m.groups()]
    assert printed[0] == pytest.approx(two_body, abs=5e-5)
    assert printed[1] == pytest.approx(nbody, abs=5e-5)
    assert printed[2] == pytest.approx((two_body / nbody - 1) * 100, abs=0.005)
    assert printed[3] == pytest.approx(-quoted(fresh, "Q-sun-srp"), abs=0.005)
    assert printed[4] == pytest.approx(quoted(fresh, "Q-sun-angle"), abs=0.05)
    toml = " ".join(line.lstrip("# ") for line in
                    (ROOT / "scenarios" / "apophis_flyby_physical.toml").read_text().splitlines())
    m = re.search(words(r"the distance is ([\d.]+) % long against an N-body integration from the same "
                        r"elements \(SRP ([\d.]+) % low, direction ([\d.]+) mrad off"), toml)
    assert m, "apophis_flyby_physical.toml: the two-body Sun's error"
    assert [float(v) for v in m.groups()] == pytest.approx(printed[2:], abs=0.05)


def test_the_generator_refuses_a_foreign_output_before_running(tmp_path):
    """``--output`` over a file that is not a thesis page is refused in one line, exit 2, the
    file unchanged, before any scene runs (docs/faults.md: never over a file not ours)."""
    foreign = tmp_path / "notes.md"
    foreign.write_text("my notes\n")
    done = subprocess.run([sys.executable, "benchmarks/thesis_table.py", "--output", str(foreign)],
                          cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert done.returncode == 2 and done.stdout == ""
    assert done.stderr.splitlines() == [f"thesis_table: {foreign}: exists and is not a thesis table "
                                        "page; give --force to overwrite it, or another name"]
    assert foreign.read_text() == "my notes\n"
