"""The report's HTML is escaped by default (jinja2 autoescape, tabulate's "html" table
format), and the one table writer (missions.output.tables) against tables written out by
hand from the GitHub Flavored Markdown spec ("Tables (extension)") and the HTML spec's
escaping of text (``&`` → ``&amp;``, ``<`` → ``&lt;``, ``>`` → ``&gt;``)."""

from html.parser import HTMLParser

import pytest
import tomli_w
import xarray as xr

from missions.output.report import html_report, markdown
from missions.output.tables import html_table, markdown_table, markdown_text

SCRIPT = "<script>alert(1)</script>"


class _Page(HTMLParser):
    """The start tags of a page and its text (entities decoded, as a browser shows it)."""

    def __init__(self):
        super().__init__(convert_charrefs=True)
        self.tags, self.text = [], []

    def handle_starttag(self, tag, attrs):
        self.tags.append(tag)

    def handle_data(self, data):
        self.text.append(data)


@pytest.fixture(scope="module")
def hostile_runs(tmp_path_factory):
    """Two run datasets (a time axis, the attributes the report reads) whose scene name
    and embedded scenario title hold markup and ``&``; they hold nothing to plot."""
    out = tmp_path_factory.mktemp("hostile")
    paths = []
    for k, scene in enumerate([{"name": "tiny<b>&amp;", "title": f"{SCRIPT} & co"},
                               {"name": "tiny"}]):
        ds = xr.Dataset(coords={"time": ("time", [0.0, 0.5, 1.0])},
                        attrs={"scene_name": scene["name"], "complete": "true",
                               "scenario": tomli_w.dumps({"scene": scene})})
        paths.append(out / f"run{k}.nc")
        ds.to_netcdf(paths[-1], engine="netcdf4")
    return paths


def test_html_report_escapes_scene_names_titles_and_field_values(hostile_runs):
    page = _Page()
    page.feed(html_report(hostile_runs, title=f"report {SCRIPT} & more"))
    assert "script" not in page.tags and "b" not in page.tags      # no element was created
    text = "".join(page.text)
    assert f"report {SCRIPT} & more" in text                         # the title, as text
    assert "tiny<b>&amp;" in text                                    # the scene name row
    assert f'"{SCRIPT} & co"' in text                                # the scene.title diff
    assert page.tags.count("table") == 3          # headline, compute cost, scenario diff


def test_animation_fragments_go_in_as_they_are_under_their_heading(hostile_runs, monkeypatch):
    """The one fragment inserted unescaped is the animation's (a stand-in here), one
    figure per run after the figure sections, captioned with the run's (escaped) name."""
    from missions.output import animation

    monkeypatch.setattr(animation, "structure_animation",
                        lambda ds: f'<div class="animation">{ds.attrs["scene_name"]}</div>'
                        if ds.attrs["scene_name"] == "tiny" else None)
    page = _Page()
    page.feed(html_report(hostile_runs))
    assert page.tags.count("div") == 1 and page.tags.count("figure") == 1
    texts = [t.strip() for t in page.text if t.strip()]
    assert texts[-3:] == ["Structure animation", "run1.nc", "tiny"]   # the page's end


def test_markdown_report_keeps_the_same_text_literal(hostile_runs):
    """In Markdown ``<`` and ``&`` are backslash-escaped: literal text, no raw HTML."""
    rows = [line for line in markdown(hostile_runs).splitlines() if line.startswith("| scene")]
    assert rows == ["| scene | tiny\\<b>\\&amp; | tiny |",
                    '| scene.name | "tiny\\<b>\\&amp;" | "tiny" |',
                    '| scene.title | "\\<script>alert(1)\\</script> \\& co" |  |']


def test_markdown_table_against_a_hand_written_table():
    got = markdown_table(["", "a|b", "n"], [["x", "1.50", "two\nlines"], ["`y`", "", "3"]],
                         align=["left", "right", "center"])
    assert got == ("|  | a\\|b | n |\n"
                   "|---|---:|:---:|\n"
                   "| x | 1.50 | two lines |\n"
                   "| `y` |  | 3 |")
    assert markdown_table(["a", "b"], [["1", "2"]]) == "| a | b |\n|---|---|\n| 1 | 2 |"
    assert markdown_text("C:\\dir|x") == "C:\\\\dir|x"
    with pytest.raises(ValueError, match="align: expected 2 alignments, got 1"):
        markdown_table(["a", "b"], [], align=["left"])


def test_html_table_against_a_hand_written_table():
    got = html_table(["", "a & b"], [["<x>", "1.50"], ["y", '"q"']])
    assert got == ("<table>\n<thead>\n<tr><th></th><th>a &amp; b</th></tr>\n</thead>\n"
                   "<tbody>\n<tr><td>&lt;x&gt;</td><td>1.50</td></tr>\n"
                   "<tr><td>y</td><td>&quot;q&quot;</td></tr>\n</tbody>\n</table>")
