"""Run the benchmarks and write their table into ``benchmarks/README.md``.

    python -m benchmarks [--quick] [--large] [--dask] [--growth] [--previous DIR]
                         [--sizes 5 11 21 41 100] [--no-write]

One table. Its first rows are **end to end**: ``missions run NAME`` as a fresh process
with the scene's defaults, against the previous release (0.1.0) in the same run,
interleaved (:mod:`benchmarks.end_to_end`; ``--large`` adds the long cases, the
41×41×2 sheet's 300 s and the 100×100×2 sheet's first 2 s). With ``--dask``, a row for
a 16-run sweep on a 2-worker Dask ``LocalCluster`` against the same sweep sequential
(:mod:`benchmarks.bench_dask_sweep`). With ``--growth``, the end-to-end cost per
simulated second of the inflating sheet against its DOF, fitted
(:func:`benchmarks.end_to_end.growth_rows`, docs/scaling.md). The rows labelled **part** isolate the stepping
(generalised-α ``advance`` or fixed steps, set-up excluded): against the code before
issue 8 (:mod:`benchmarks.structure_speed`) and against Exudyn
(:mod:`benchmarks.bench_exudyn`, skipped when the optional ``bench`` extra is not
installed). ``--quick`` shortens the runs (a smoke test: one pair per end-to-end case).
"""

from __future__ import annotations

import argparse
import datetime
import os
import platform
from collections.abc import Iterable, Sequence

from benchmarks import Row, cpu_model, write_results
from benchmarks.bench_dask_sweep import dask_sweep_row
from benchmarks.bench_exudyn import exudyn_table
from benchmarks.end_to_end import GROWTH_SIZES, end_to_end_table, growth_rows, previous_tree
from benchmarks.structure_speed import fixed_step_table, scaling_table
from missions.output.tables import markdown_table

BEGIN, END = "<!-- results: begin -->", "<!-- results: end -->"
#: How the rows of a whole command and of one part of it begin.
END_TO_END, PART = "end to end", "part"


def markdown(rows: Iterable[Row]) -> str:
    """The rows as the markdown table of benchmarks/README.md."""
    def shown(name: str, value: float | None) -> str:
        if value is None:
            return ""
        if name.startswith(END_TO_END):
            return f"{value:.2f} s"
        return f"{value:.2f} ms/step" if "fixed step" in name else f"{value:.2f} s/s"

    return markdown_table(["measurement", "value", "ratio to baseline", "details"],
                          [(name, shown(name, value), ratio, details)
                           for name, value, ratio, details in rows],
                          align=["left", "right", "right", "left"])


def main(argv: Sequence[str] | None = None) -> None:
    """Run the tables (module docstring) and write them into benchmarks/README.md."""
    parser = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="short runs (smoke test)")
    parser.add_argument("--large", action="store_true", help="the long end-to-end cases too")
    parser.add_argument("--dask", action="store_true", help="the 16-run Dask sweep too")
    parser.add_argument("--growth", action="store_true",
                        help=f"the end-to-end growth fit over n = {GROWTH_SIZES} too (+ 100 with --large)")
    parser.add_argument("--previous", help="a checkout of 0.1.0 (default: git archive into /tmp)")
    parser.add_argument("--sizes", type=int, nargs="+", default=[5, 11, 21, 41, 100])
    parser.add_argument("--no-write", action="store_true", help="print only")
    args = parser.parse_args(argv)
    start_loadavg = os.getloadavg()
    steps, repeats, span = (20, 1, 0.05) if args.quick else (100, 5, 2.0)
    rows = end_to_end_table(previous_tree(args.previous), 1 if args.quick else 3, args.large)
    if args.growth:
        rows += growth_rows(GROWTH_SIZES + ((100,) if args.large else ()))
    if args.dask:
        rows.append(dask_sweep_row(quick=args.quick))
    parts = fixed_step_table(steps=steps, repeats=repeats)
    parts += exudyn_table(steps=steps, repeats=min(repeats, 3))
    parts += scaling_table(tuple(args.sizes), span=span)
    rows += [(f"{PART}, stepping alone: {name}", value, ratio, details)
             for name, value, ratio, details in parts]
    load = ", ".join(f"{v:.1f}" for v in os.getloadavg())
    start_load = ", ".join(f"{v:.1f}" for v in start_loadavg)
    mode = (" with `--quick` (a smoke run: one pair per end-to-end case; the parts' 20 fixed "
            "steps and 0.05 s spans, whose exponents mean nothing)" if args.quick else "")
    text = (f"{BEGIN}\nLatest run{mode}: {datetime.date.today()}, {os.cpu_count()} CPUs, {cpu_model()}, "
            f"Python {platform.python_version()}, load average (1, 5, 15 min) at the start "
            f"{start_load}, at the end {load}. Baselines, each in the same run, interleaved: "
            f"for the end-to-end rows the 0.1.0 release; for the parts the "
            f"NumPy kernel and SuperLU (the code before issue 8), or Exudyn where named.\n\n"
            f"{markdown(rows)}\n{END}")
    print(text)
    if not args.no_write:
        write_results(text, BEGIN, END, "Results of `python -m benchmarks`")


if __name__ == "__main__":
    main()
