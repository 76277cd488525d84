"""The project's one table writer: GitHub-flavoured Markdown pipe tables and HTML tables,
both rendered by `tabulate <https://github.com/astanin/python-tabulate>`_.

Cells are text, laid out as given (``disable_numparse``: ``"1.50"`` stays ``"1.50"``) and
never padded, so that a row reads ``| a | b |`` whatever the other rows hold. Markdown:
the header row, the delimiter row (``---``, ``---:`` right-aligned, ``:---:`` centred;
GitHub Flavored Markdown spec, "Tables (extension)"), the rows; a ``|`` inside a cell is
escaped as ``\\|`` and a line break becomes a space, so no cell can split or end a row.
Cells are Markdown (a cell may hold ``code`` or **emphasis**); :func:`markdown_text` makes
plain text literal. HTML: tabulate's ``"html"`` format, which escapes every cell (``<``,
``>``, ``&``, quotes) and puts the header in ``<thead>``.
"""

from __future__ import annotations

from collections.abc import Sequence

from tabulate import DataRow, TableFormat, tabulate

#: Column alignments (tabulate's names) → the cells of the Markdown delimiter row.
DELIMITERS = {"left": "---", "right": "---:", "center": ":---:"}

#: Table cells: anything printed with ``str``.
Row = Sequence[object]


def markdown_text(text: object) -> str:
    """Plain text as literal Markdown: backslashes doubled (so that the ``\\|`` written by
    :func:`markdown_table` stays an escaped pipe after a literal backslash), ``<`` and ``&``
    backslash-escaped (no raw HTML or entity; CommonMark spec, "Backslash escapes")."""
    return str(text).replace("\\", "\\\\").replace("<", "\\<").replace("&", "\\&")


def _markdown_cell(text: object) -> str:
    return " ".join(str(text).replace("|", "\\|").splitlines())


def _format(rule: str) -> TableFormat:
    """Pipe rows padded by one space, the given delimiter row below the header."""
    row = DataRow("|", "|", "|")
    return TableFormat(lineabove=None, linebelowheader=lambda _widths, _aligns: rule,
                       linebetweenrows=None, linebelow=None, headerrow=row, datarow=row,
                       padding=1, with_header_hide=None)


def _render(header: list[str], rows: list[list[str]], fmt: str | TableFormat) -> str:
    return str(tabulate(rows, header, tablefmt=fmt,
                        disable_numparse=True, stralign=None, numalign=None, missingval=""))


def markdown_table(header: Row, rows: Sequence[Row], align: Sequence[str] | None = None) -> str:
    """``rows`` under ``header`` as a Markdown table (module docstring); ``align`` names
    each column's alignment, ``"left"`` (the default), ``"right"`` or ``"center"``."""
    aligns = list(align) if align is not None else ["left"] * len(header)
    if len(aligns) != len(header):
        raise ValueError(f"align: expected {len(header)} alignments, got {len(aligns)}")
    rule = "|" + "|".join(DELIMITERS[a] for a in aligns) + "|"
    return _render([_markdown_cell(h) for h in header],
                   [[_markdown_cell(c) for c in r] for r in rows], _format(rule))


def html_table(header: Row, rows: Sequence[Row]) -> str:
    """``rows`` under ``header`` as an HTML ``<table>``, every cell escaped."""
    return _render([str(h) for h in header], [[str(c) for c in r] for r in rows], "html")
