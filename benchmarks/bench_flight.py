"""The cost of control in flight (issue 19): each controlled scene against its uncontrolled
twin, end to end, in the same run (a benchmark, not a test).

    python -m benchmarks.bench_flight [--quick] [--no-write]

For each pair of :data:`PAIRS` — ``apophis_concentrator`` (shape control every 20 s and
reaction-wheel pointing through the flyby) against ``apophis_concentrator_passive`` (shaped
in its first 160 s, then free), and ``leo_beam_libration_control`` (libration damping by
cell length) against ``leo_beam_libration_free`` — both scenes run with their defaults as
``missions run NAME`` in a fresh process each (so the figures include the start-up, the
Numba cache load and the dataset write), the baseline first. Measured: the process's wall
time (``time.perf_counter`` around it) and CPU time (``RUSAGE_CHILDREN``), the run's own
``wall_time`` and simulated time from its dataset, the wall time per simulated second, the
control cycles the run recorded (:func:`missions.output.run_cost.control_cycles`), and the
ratios controlled ÷ baseline of the wall and of the CPU time per simulated second, both
measured here (on a machine shared with other jobs the wall time also counts the waits
for a core: the CPU ratio is then the one to read).
``--quick`` shortens every scene (a smoke test of this script; the ratios then mean
little). The table goes between the ``flight`` markers of ``benchmarks/README.md``.
"""

from __future__ import annotations

import argparse
import datetime
import os
import resource
import subprocess
import sys
import tempfile
import time
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

from benchmarks import write_results

BEGIN, END = "<!-- flight: begin -->", "<!-- flight: end -->"

#: (controlled scene, uncontrolled baseline).
PAIRS = (("apophis_concentrator", "apophis_concentrator_passive"),
         ("leo_beam_libration_control", "leo_beam_libration_free"))

#: ``--quick``: overrides of each scene (short runs, control cycles that fit in them).
QUICK = {"apophis_concentrator": ('scene.duration="60 s"', "control.cycles=3"),
         "apophis_concentrator_passive": ('scene.duration="60 s"', "control.cycles=3"),
         "leo_beam_libration_control": ('scene.duration="300 s"',),
         "leo_beam_libration_free": ('scene.duration="300 s"',)}


def fresh_run(scene: str, overrides: Iterable[str], directory: str) -> dict[str, Any]:
    """``missions run scene`` in a fresh process: its wall and CPU time (s), the dataset's
    simulated time and ``wall_time`` (s), and the control cycles it recorded."""
    from missions.output.report import open_dataset
    from missions.output.run_cost import control_cycles

    path = Path(directory) / f"{scene}.nc"
    command = [sys.executable, "-m", "missions", "run", scene, "-o", str(path), "--quiet"]
    for override in overrides:
        command += ["--set", override]
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    done = subprocess.run(command, capture_output=True, text=True)
    if done.returncode:
        raise RuntimeError(f"{' '.join(command)}: exit {done.returncode}: {done.stderr[-2000:]}")
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    with open_dataset(path) as ds:
        simulated = float(ds.time.values[-1] - ds.time.values[0])
        cycles = {name: count for name, (count, _) in control_cycles(ds).items()}
        run_wall = float(ds.wall_time.values[-1])
    return {"process_s": wall, "cpu_s": (after.ru_utime + after.ru_stime)
            - (before.ru_utime + before.ru_stime), "simulated_s": simulated,
            "run_wall_s": run_wall, "per_second": wall / simulated, "cycles": cycles}


#: A row: scene, its measurement, and the ratios of the wall and of the CPU time per
#: simulated second to the baseline's (1 for the baseline itself).
FlightRow = tuple[str, dict[str, Any], float, float]


def flight_table(quick: bool = False) -> list[FlightRow]:
    """The rows of every pair of :data:`PAIRS` (baseline first), measured in this run."""
    rows: list[FlightRow] = []
    with tempfile.TemporaryDirectory() as tmp:
        for controlled, baseline in PAIRS:
            base = fresh_run(baseline, QUICK[baseline] if quick else (), tmp)
            ours = fresh_run(controlled, QUICK[controlled] if quick else (), tmp)
            cpu = (ours["cpu_s"] / ours["simulated_s"]) / (base["cpu_s"] / base["simulated_s"])
            rows += [(baseline, base, 1.0, 1.0),
                     (controlled, ours, ours["per_second"] / base["per_second"], cpu)]
            print(f"{controlled}: {ours['per_second']:.4f} s/s, {baseline}: "
                  f"{base['per_second']:.4f} s/s", file=sys.stderr, flush=True)
    return rows


def markdown(rows: Iterable[FlightRow], start_load: str, end_load: str) -> str:
    """The rows as the markdown table of benchmarks/README.md, with the run's conditions."""
    lines = [f"Latest run: {datetime.date.today()}, {os.cpu_count()} CPUs, load average (1, 5, "
             f"15 min) at the start {start_load}, at the end {end_load}. Each scene with its "
             "defaults, `missions run NAME` in a fresh process, the uncontrolled baseline "
             "first; ratios in the same run.", "",
             "| scene | simulated | process wall | CPU | run's wall_time | wall per simulated "
             "s | wall ÷ baseline | CPU ÷ baseline | control cycles |",
             "| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | --- |"]
    for scene, m, ratio, cpu in rows:
        cycles = ", ".join(f"{n} {c}" for n, c in m["cycles"].items()) or "none"
        lines.append(f"| {scene} | {m['simulated_s']:.0f} s | {m['process_s']:.1f} s | "
                     f"{m['cpu_s']:.1f} s | {m['run_wall_s']:.1f} s | "
                     f"{m['per_second']:.4f} s/s | {ratio:.2f} | {cpu:.2f} | {cycles} |")
    return "\n".join(lines)


def main(argv: Sequence[str] | None = None) -> None:
    """Measure the pairs and write the table into benchmarks/README.md."""
    parser = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="short runs (smoke test)")
    parser.add_argument("--no-write", action="store_true", help="print only")
    args = parser.parse_args(argv)
    start = ", ".join(f"{v:.1f}" for v in os.getloadavg())
    rows = flight_table(args.quick)
    end = ", ".join(f"{v:.1f}" for v in os.getloadavg())
    text = f"{BEGIN}\n{markdown(rows, start, end)}\n{END}"
    print(text)
    if not args.no_write and not args.quick:
        write_results(text, BEGIN, END, "Results of `python -m benchmarks.bench_flight`")


if __name__ == "__main__":
    main()
