"""Write ``docs/thesis.md``: every numbered result of chapters 3 and 4 of the thesis (T. Sinn,
*Smart Deployable Space Structures*, PhD thesis, University of Strathclyde, 2016) beside the
project's value, the scene and command that give it, the difference and a verdict; then the
figures other pages quote (:mod:`benchmarks.thesis_quoted`).

    python benchmarks/thesis_table.py [--expensive] [--datasets DIR] [--keep DIR]
                                       [--output PATH [--force]]

Without ``--expensive`` only the cheap rows (scenes of a few seconds, and the code's own
formulas) are computed, and the expensive rows are carried over from the file already
written; ``--expensive`` runs every scene (about 10 minutes on 2 cores).  ``--datasets DIR``
reads ``DIR/<scene>.nc`` (datasets of this code) instead of running a scene without
overrides; ``--keep DIR`` keeps the datasets the runs write.  The rows and their thesis
values: :mod:`benchmarks.thesis_chapter3`, :mod:`benchmarks.thesis_chapter4`.

Verdicts: *reproduced* when the project's value is within the row's tolerance of the
thesis's; otherwise *differs-explained*, which needs the row's reason (a row that differs
without one stops the script); *not modelled* when the project has no scene for it.
``tests/test_thesis_table.py`` recomputes the cheap rows and compares them with the file.
"""

from __future__ import annotations

import argparse
import math
import re
import sys
import tempfile
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from benchmarks.thesis_runs import Row, Runs

ROOT = Path(__file__).resolve().parents[1]
PAGE = ROOT / "docs" / "thesis.md"
HEADER = ("| id | thesis | quantity | unit | thesis value | project | scene, command | difference "
          "| verdict | reason |")
QUOTED_HEADER = "| id | quoted in | quantity | unit | value | scene, command |"
#: The page's first line: an existing ``--output`` is replaced only if it begins so.
TITLE = "# The thesis, result by result"


def fmt(value: float) -> str:
    """A value to 5 significant digits (``inf`` as ∞)."""
    return "∞" if math.isinf(value) else f"{value:.5g}"


def difference(thesis: float | None, value: float | None) -> str:
    """The project's value relative to the thesis's: a signed percentage, or a ratio beyond 10×."""
    if thesis is None or value is None or not math.isfinite(value) or thesis == 0.0:
        return "—"
    ratio = value / thesis
    return f"{ratio - 1.0:+.1%}" if 0.1 <= ratio <= 10.0 else f"×{ratio:.3g}"


def verdict(row: Row, value: float | None) -> str:
    """The row's verdict (module docstring); a differing row without a reason is an error."""
    if row.measure is None:
        return "not modelled"
    if row.thesis is not None and value is not None and math.isfinite(value) \
            and abs(value / row.thesis - 1.0) <= row.tolerance:
        return "reproduced"
    if not row.reason:
        raise SystemExit(f"thesis_table: row {row.key} ({row.ref}) differs ({fmt(value or 0.0)} "
                         f"against {row.printed}) and has no reason")
    return "differs-explained"


def render_row(row: Row, runs: Runs) -> str:
    """One markdown line of the thesis table (runs the row's measure)."""
    value: float | None = None
    facts: dict[str, float] = {}
    if row.measure is not None:
        measured = row.measure(runs)
        value, facts = measured if isinstance(measured, tuple) else (measured, {})
    shown = "—" if value is None else fmt(value)
    reason = row.reason.format(value=value, **facts)
    if row.tolerance != 0.05 and row.measure is not None:
        stated = f"tolerance {row.tolerance * 100:g} %"
        reason = f"{reason} ({stated})" if reason else stated
    return line(row.key, row.ref, row.quantity, row.unit, row.printed, shown, f"{row.scene}: {row.how}",
                difference(row.thesis, value), verdict(row, value), reason)


def line(*cells: str) -> str:
    """A markdown table line, a ``|`` inside a cell escaped."""
    return "| " + " | ".join(cell.replace("|", "\\|") for cell in cells) + " |"


def committed_lines(path: Path) -> dict[str, str]:
    """The table lines of an existing page by id (first column)."""
    if not path.exists():
        return {}
    lines = {}
    for line in path.read_text().splitlines():
        m = re.match(r"\| ([\w.\-]*[0-9A-Za-z][\w.\-]*) \|", line)
        if m and not line.startswith("| id |"):
            lines[m.group(1)] = line
    return lines


def page(rows: Sequence[str], quoted: Sequence[str]) -> str:
    """The whole page from its table lines."""
    verdicts = [re.split(r"(?<!\\) \| ", row)[8] for row in rows]
    tally = ", ".join(f"{verdicts.count(v)} {v}" for v in ("reproduced", "differs-explained",
                                                          "not modelled"))
    return f"""{TITLE}

Every numbered result of chapters 3 and 4 of the thesis (T. Sinn, *Smart Deployable Space
Structures*, PhD thesis, University of Strathclyde, 2016: each figure, table, equation and
stated value with a number) beside the project's value. Generated by
`python benchmarks/thesis_table.py --expensive` (all rows, about 10 minutes); without
`--expensive` the cheap rows are recomputed and the others kept. `tests/test_thesis_table.py`
recomputes the cheap rows and compares them with this page (relative 1e-3). Do not edit by
hand: the thesis values are in `benchmarks/thesis_chapter3.py` and `thesis_chapter4.py`, each
with its reference, and every project value is read from a run.

- *thesis value* as the thesis prints it; a range is compared at its middle.
- *difference*: (project − thesis)/thesis, or the ratio beyond 10×.
- *reproduced*: within 5 % unless the reason states another tolerance; *differs-explained*:
  the reason says why, with a number where one settles it; *not modelled*: no scene, and why.
- Control errors (Fig. 3-34, 4-16): the thesis's convention, zero mean over the top cells, in %
  of their range, the centre positive.

{len(rows)} results: {tally}.

{HEADER}
| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |
""" + "\n".join(rows) + f"""

## Figures quoted elsewhere

The figures that scene comments and other pages quote, generated here with the same runs.

{QUOTED_HEADER}
| --- | --- | --- | --- | --- | --- |
""" + "\n".join(quoted) + "\n"


def main(argv: Sequence[str] | None = None) -> int:
    """Compute the rows (module docstring) and write the page."""
    parser = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    parser.add_argument("--expensive", action="store_true", help="run every scene (~10 min)")
    parser.add_argument("--datasets", type=Path, help="read DIR/<scene>.nc instead of running")
    parser.add_argument("--keep", type=Path, help="keep the datasets written in DIR")
    parser.add_argument("--output", type=Path, default=PAGE, help="the page (default docs/thesis.md)")
    parser.add_argument("--force", action="store_true",
                        help="write over an --output that is not a thesis table page")
    args = parser.parse_args(argv)
    from missions.output.destination import RefusedPath, destination, write_text

    try:                                   # checked before the runs: never over a foreign file
        target = destination(args.output, force=args.force, recognise=lambda p: p.read_text(
            encoding="utf-8", errors="replace").startswith(TITLE), what="a thesis table page")
    except RefusedPath as error:
        print(f"thesis_table: {error}", file=sys.stderr)
        return 2
    from benchmarks.thesis_chapter3 import ROWS as CHAPTER3
    from benchmarks.thesis_chapter4 import ROWS as CHAPTER4
    from benchmarks.thesis_quoted import QUOTED
    from benchmarks.thesis_runs import Runs

    old = committed_lines(PAGE)
    with tempfile.TemporaryDirectory() as tmp:
        out = args.keep or Path(tmp)
        out.mkdir(parents=True, exist_ok=True)
        runs = Runs(out, args.datasets)
        rows, quoted = [], []
        for row in (*CHAPTER3, *CHAPTER4):
            if row.expensive and not args.expensive:
                rows.append(old.get(row.key, f"| {row.key} | {row.ref} | {row.quantity} | | "
                                             f"{row.printed} | not computed: `--expensive` | | | | |"))
            else:
                rows.append(render_row(row, runs))
                print(rows[-1], flush=True)
        for q in QUOTED:
            if q.expensive and not args.expensive:
                quoted.append(old.get(q.key, f"| {q.key} | {q.page} | {q.quantity} | | "
                                             f"not computed: `--expensive` | |"))
            else:
                quoted.append(line(q.key, q.page, q.quantity, q.unit, fmt(q.measure(runs)),
                                   f"{q.scene}: {q.how}"))
                print(quoted[-1], flush=True)
    write_text(target, page(rows, quoted))
    print(f"wrote {target}")
    return 0


if __name__ == "__main__":
    sys.path.insert(0, str(ROOT))     # run as a script: the repository's packages
    raise SystemExit(main())
