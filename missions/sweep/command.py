"""``missions sweep``: check the flags and the folder, plan, run, and write the results.

Written to ``-o DIR`` (default ``sweep/``, a folder; created if new): one dataset per
run (``run-0007.nc``, the name generated from the run's index), ``sweep.nc`` (the
labelled grid of :mod:`missions.sweep.combining`), ``sweep.csv`` (the index of the
runs: file, values as written, seed, complete, reason) and ``report.md``
(:mod:`missions.output.report`). Every flag and every run's scene is checked before
the first run starts (one line, exit 2); each existing target must be a regular file
this program wrote (:mod:`missions.output.destination`). A failed run, or a run whose
worker died, is recorded and the others kept: ``sweep.nc`` is written and the exit
code is 1 (docs/faults.md).
"""

from __future__ import annotations

import argparse
import csv
import io
import sys
from collections.abc import Callable, Sequence
from pathlib import Path

from missions.output.destination import (
    RefusedPath,
    WriteFailed,
    destination,
    is_dataset_of_ours,
    write_text,
)
from missions.scenario.errors import ScenarioError
from missions.simulate.progress import interruptible
from missions.sweep.combining import combine
from missions.sweep.planning import SweepPlan, plan
from missions.sweep.random_fields import parse_randoms
from missions.sweep.runs import (
    RunResult,
    SweepInterrupted,
    executor,
    progress,
    run_sweep,
    worker_count,
)

#: The sweep's own files beside the runs', and the first line that marks each as ours.
INDEX, REPORT, GRID = "sweep.csv", "report.md", "sweep.nc"
INDEX_HEADER, REPORT_HEADER = "run_file,", "# Sweep of "


def _say(line: str) -> None:
    print(f"missions sweep: {line}", file=sys.stderr, flush=True)


def output_folder(text: str | None) -> Path:
    """The ``-o`` folder, refused if it names anything but a folder or a new name."""
    folder = Path(text or "sweep")
    if folder.exists() and not folder.is_dir():
        raise ScenarioError("-o", (), f"expected a folder for the sweep's files (run-NNNN.nc, "
                            f"{GRID}, {INDEX}, {REPORT}); {folder} exists and is not a folder")
    return folder


def _starts_with(prefix: str) -> Callable[[Path], bool]:
    """A recogniser of our text files: they begin with ``prefix``."""
    def recognise(path: Path) -> bool:
        with open(path, "rb") as handle:
            return handle.read(len(prefix)).decode("utf-8", "replace") == prefix
    return recognise


def targets(folder: Path, sweep: SweepPlan) -> None:
    """Create ``folder`` and check every file the sweep will write in it: an existing
    file must be one of ours (never overwritten otherwise)."""
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        raise ScenarioError("-o", (), f"cannot create the folder {folder}: "
                            f"{error.strerror or error}") from None
    checks = [(run.file, is_dataset_of_ours) for run in sweep.runs] + [
        (GRID, is_dataset_of_ours), (INDEX, _starts_with(INDEX_HEADER)),
        (REPORT, _starts_with(REPORT_HEADER))]
    for name, recognise in checks:
        try:
            destination(folder / name, recognise=recognise, what="a file of a sweep written by missions")
        except RefusedPath as error:
            raise ScenarioError(error.path, (), error.message.replace(
                "give --force to overwrite it, or another name", "choose another -o folder")) from None


def _index(sweep: SweepPlan, results: Sequence[RunResult], written: set[int]) -> str:
    """``sweep.csv``: one row per run."""
    rows = [{"run_file": run.file, **run.values,
             **({"seed": run.seed} if run.seed is not None else {}),
             "complete": result[1], "reason": result[2] or "",
             "dataset": run.file if k in written else ""}
            for k, (run, result) in enumerate(zip(sweep.runs, results, strict=True))]
    text = io.StringIO()
    writer = csv.DictWriter(text, fieldnames=list(dict.fromkeys(k for row in rows for k in row)),
                            restval="", lineterminator="\n")
    writer.writeheader()
    writer.writerows(rows)
    return text.getvalue()


def main(args: argparse.Namespace) -> int:
    """``missions sweep`` (module docstring); returns the exit code, 1 if any run failed
    or a file could not be written."""
    from missions.output.dataset import write_dataset
    from missions.output.report import markdown

    folder = output_folder(args.output)
    sweep = plan(args.scene, args.over, args.overrides, args.samples, args.seed,
                 parse_randoms(args.random))
    workers = worker_count(args.workers, len(sweep.runs), args.scheduler, _say)
    paths = [folder / run.file for run in sweep.runs]
    written: set[int] = set()
    unwritten = 0

    def done(k: int, result: RunResult) -> None:
        nonlocal unwritten
        dataset, complete, reason = result
        if not complete and not args.quiet:
            _say(f"{sweep.runs[k].file} failed: {reason}")
        if dataset is not None:
            try:
                write_dataset(dataset, paths[k])
                written.add(k)
            except WriteFailed as error:     # kept in memory: it still goes into sweep.nc
                unwritten += 1
                _say(str(error))
        step(complete)

    try:     # the folder once the executor is up (an unreachable scheduler creates nothing)
        with interruptible(), executor(workers, args.scheduler) as pool:
            targets(folder, sweep)
            step = progress(len(sweep.runs), args.quiet, Path(str(args.scene)).stem)
            results = run_sweep(args.scene, sweep.runs, pool, done)
        interrupted = False
    except SweepInterrupted as stop:
        results, interrupted = stop.results, True
    grid = folder / GRID
    try:
        write_dataset(combine(sweep, results), grid)
        write_text(folder / INDEX, _index(sweep, results, written))
        report = [paths[k] for k in sorted(written)]
        write_text(folder / REPORT, f"{REPORT_HEADER}{args.scene}\n\n" + (
            markdown(report) if report else "(no run produced a dataset)\n"))
    except WriteFailed as error:
        _say(str(error))
        return 1
    failed = sum(not r[1] for r in results)
    if interrupted:          # the command's exit code for Ctrl-C (130) and its line
        _say(f"interrupted: wrote what finished ({len(written)} run datasets, {grid})")
        raise KeyboardInterrupt
    print(f"wrote {len(written)} run datasets, {grid}, {folder / INDEX} and {folder / REPORT}"
          + (f"; {failed} of {len(results)} runs failed" if failed else ""))
    return 1 if failed or unwritten else 0
