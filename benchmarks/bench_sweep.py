"""A 16-run Monte Carlo sweep on 2 worker processes against the same 16 runs on 1,
measured in one run of this script (a script, not a test).

    python benchmarks/bench_sweep.py [--duration "3000 s"] [--workers 2]

The sweep is ``leo_beam_x`` with 16 samples of a 1° initial attitude error
(``--samples 16 --random attitude_error="1 deg"``), each run shortened to
``--duration``. Both legs go through :func:`missions.sweep.run_sweep` on a local
process pool (pool start-up included), so the ratio is the parallel speed-up of the
sweep machinery itself; the machine's other load is the same for both legs only on
average, so the script alternates them (1, N, 1, N) and reports each ratio.
Writes ``benchmarks/sweep.md``.
"""

import argparse
import os
import resource
import sys
import time
from collections.abc import Sequence
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))   # the checkout, not installed

from missions.sweep import PlannedRun, executor, parse_random, plan, run_sweep


def timed(runs: Sequence[PlannedRun], workers: int) -> tuple[float, float, float]:
    """(wall s, CPU s of the workers, 1-min load average before) of the sweep."""
    load = os.getloadavg()[0]
    cpu = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    with executor(workers) as pool:          # leaving it joins the workers: CPU counted
        results = run_sweep("leo_beam_x", runs, pool)
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    assert all(r[1] for r in results), [r[2] for r in results if not r[1]]
    return wall, after.ru_utime + after.ru_stime - cpu.ru_utime - cpu.ru_stime, load


def main() -> None:
    """Time the sweep on 1 and N workers, alternately, and write benchmarks/sweep.md."""
    parser = argparse.ArgumentParser()
    parser.add_argument("--duration", default="3000 s")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--repeats", type=int, default=2)
    args = parser.parse_args()
    runs = plan("leo_beam_x", [], [f'scene.duration="{args.duration}"'], samples=16, seed=1,
                randoms=[parse_random("attitude_error=1 deg")]).runs
    rows = []
    for _ in range(args.repeats):
        serial, parallel = timed(runs, 1), timed(runs, args.workers)
        rows.append((serial, parallel))
        print(f"1 worker {serial[0]:.1f} s, {args.workers} workers {parallel[0]:.1f} s, "
              f"ratio {parallel[0] / serial[0]:.3f}", flush=True)
    lines = ["# 16-run sweep: 2 workers against 1", "",
             f"`python benchmarks/bench_sweep.py --duration \"{args.duration}\"` — leo_beam_x, "
             "16 samples of a 1° attitude error, local process pool, on this 2-core machine "
             "(shared with other jobs).", "",
             f"| leg | 1 worker: wall (s) | CPU (s) | load | {args.workers} workers: wall (s) "
             "| CPU (s) | load | wall ratio | cores used, 1 / N workers |",
             "|---|---|---|---|---|---|---|---|---|"]
    lines += [f"| {k + 1} | {s[0]:.1f} | {s[1]:.1f} | {s[2]:.1f} | {p[0]:.1f} | {p[1]:.1f} "
              f"| {p[2]:.1f} | {p[0] / s[0]:.3f} | {s[1] / s[0]:.2f} / {p[1] / p[0]:.2f} |"
              for k, (s, p) in enumerate(rows)]
    lines += ["", "load: the machine's 1-minute load average when the leg started (2 cores); "
              "CPU: user + system time of the worker processes; cores used: CPU / wall."]
    Path(__file__).with_name("sweep.md").write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
