"""``missions sweep NAME --over KEY=V1|V2|... [--over ...] [-o DIR]``: one run per
combination of the listed values (their Cartesian product), one dataset each,
a CSV index of the runs and the comparison report of all of them
(:mod:`missions.output.report`).

Every combination is loaded and validated before the first run starts, so a
bad value is reported (exit 2) without any time spent.
"""

from __future__ import annotations

import csv
import itertools
import re
from pathlib import Path

from missions.scenario.errors import ScenarioError


def parse_over(text: str) -> tuple[str, list[str]]:
    """``"KEY=V1|V2"`` → ``("KEY", ["V1", "V2"])``."""
    key, sep, values = text.partition("=")
    if not sep or not key.strip() or not values:
        raise ScenarioError("--over", (), f"expected KEY=V1|V2|...; found {text!r}")
    return key.strip(), [v.strip() for v in values.split("|")]


def _tag(assignments) -> str:
    """A file-name-safe tag of a combination, e.g. ``solver.tolerance=1mm``."""
    text = "__".join(f"{k}={v}" for k, v in assignments)
    return re.sub(r"[^A-Za-z0-9_.=+-]", "", text)


def combinations(overs) -> list[list[tuple[str, str]]]:
    """All combinations of the ``--over`` values, as lists of (key, value)."""
    axes = [parse_over(o) for o in overs]
    return [list(zip([k for k, _ in axes], values))
            for values in itertools.product(*[v for _, v in axes])]


def main(args) -> int:
    from missions.output.report import markdown
    from missions.api import run_scene
    from missions.scenario.loading import load_scene

    out = Path(args.output or "sweep")
    combos = combinations(args.over)
    scenes = [load_scene(args.scene, [*args.overrides, *(f"{k}={v}" for k, v in combo)])
              for combo in combos]
    out.mkdir(parents=True, exist_ok=True)
    rows, paths, failed = [], [], 0
    for combo, scene in zip(combos, scenes):
        path = out / f"{scene.name}__{_tag(combo)}.nc"
        result = run_scene(scene, path, quiet=args.quiet)
        failed += not result.complete
        paths.append(path)
        rows.append({**dict(combo), "complete": result.complete, "reason": result.reason or "",
                     "dataset": str(path)})
    with open(out / "sweep.csv", "w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    report = out / "report.md"
    report.write_text(f"# Sweep of {args.scene}\n\n" + markdown(paths))
    print(f"wrote {len(paths)} datasets, {out / 'sweep.csv'} and {report}")
    return 1 if failed else 0
