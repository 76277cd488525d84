"""What the user waits for: ``missions run SCENE`` as a whole fresh process, against the
previous release in the same run, interleaved (a benchmark, not a test).

    python -m benchmarks.end_to_end [--previous DIR] [--repeats 3] [--large] [--quick]

Each case is the command a user types, ``missions run NAME [--set ...] --quiet -o FILE``,
started as a new process by the interpreter running this script, the console script's own
launcher (``from missions.cli import main``; the 0.1.0 release has no ``python -m
missions``), from an empty folder; the new and the previous code alternate (new,
previous, new, previous ...) so the load of a shared machine falls on both alike, after
one pair per case that is not counted (it compiles or loads Numba's caches). Every
child is timed from its start to its reaping: wall (a monotonic clock), CPU (user + system)
and peak RSS from the operating system's accounting of that child (``os.wait4``), so
start-up, imports, Numba's cache load, set-up, stepping and the dataset's writing are all
in. The median over the repeats is reported with the min-max; the ratio is the median of
the pairwise ratios new ÷ previous.

The previous release is 0.1.0 (CHANGELOG.md, 2026-12-15): commit :data:`PREVIOUS_COMMIT`,
the last before the first change under [Unreleased] (issue 18's reorganisation); its
``pyproject.toml`` says ``version = "0.1.0"``. ``--previous DIR`` names a checkout of it
(e.g. ``git worktree add --detach DIR fcf6129``); without it the tree is exported with
``git archive`` into the temporary folder (the repository's state is not touched). The
previous code runs with ``PYTHONPATH=DIR``: the editable install's finder comes after
``sys.path``, so the old packages win (checked before timing).
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from benchmarks import Row

ROOT = Path(__file__).resolve().parents[1]
#: The 0.1.0 release (module docstring).
PREVIOUS_COMMIT = "fcf6129"
#: The launcher of the ``missions`` console script (pyproject.toml, [project.scripts]).
LAUNCHER = "import sys; from missions.cli import main; sys.exit(main())"
#: The first 2 s of the inflation: the ``inflate_sheet`` schedule's 4 s linear inflation
#: alone (its pumps start at 100 s, after such a run's end, which ``check`` refuses).
INFLATION = 'schedule=[{kind="inflate", duration="4 s", profile="linear"}]'
TWO_SECONDS = 'scene.duration="2 s"'


@dataclass(frozen=True)
class Case:
    """One ``missions run`` command: its label, scene name and ``--set`` overrides;
    ``large`` cases run only with ``--large``."""

    label: str
    scene: str
    sets: tuple[str, ...] = ()
    large: bool = False


CASES = (
    Case("single_cell", "single_cell"),
    Case("leo_beam_x", "leo_beam_x"),
    Case("apophis_flyby", "apophis_flyby"),
    Case("inflate_sheet 11×11×2 (300 s)", "inflate_sheet"),
    Case("inflate_sheet 41×41×2, first 2 s", "inflate_sheet",
         ("structure.cells=[41,41,2]", TWO_SECONDS, INFLATION)),
    Case("inflate_sheet 41×41×2 (300 s)", "inflate_sheet", ("structure.cells=[41,41,2]",),
         large=True),
    Case("inflate_sheet 100×100×2, first 2 s", "inflate_sheet",
         ("structure.cells=[100,100,2]", TWO_SECONDS, INFLATION), large=True),
)


@dataclass(frozen=True)
class Sample:
    """One finished child: wall and CPU (user + system) seconds, peak RSS (MB), exit code."""

    wall: float
    cpu: float
    peak_mb: float
    code: int


def timed(command: Sequence[str], env: dict[str, str], cwd: Path) -> Sample:
    """Run ``command`` to its end; its own wall, CPU and peak RSS (``os.wait4``)."""
    start = time.perf_counter()
    child = subprocess.Popen(command, env=env, cwd=cwd, stdout=subprocess.DEVNULL,
                             stderr=subprocess.PIPE)
    assert child.stderr is not None
    message = child.stderr.read()         # read to the end so the child never blocks on it
    _, status, usage = os.wait4(child.pid, 0)
    wall = time.perf_counter() - start
    child.returncode = os.waitstatus_to_exitcode(status)
    if child.returncode:
        sys.stderr.write(message.decode(errors="replace")[-2000:])
    return Sample(wall, usage.ru_utime + usage.ru_stime, usage.ru_maxrss / 1024, child.returncode)


def environment(tree: Path | None) -> dict[str, str]:
    """The children's environment: this one, with ``PYTHONPATH=tree`` for the previous code."""
    env = dict(os.environ)
    env.pop("PYTHONPATH", None)
    if tree is not None:
        env["PYTHONPATH"] = str(tree)
    return env


def previous_tree(given: str | None) -> Path:
    """The previous release's tree: ``given``, or exported by ``git archive`` (docstring)."""
    if given:
        return Path(given).resolve()
    tree = Path(tempfile.gettempdir()) / f"cellular-inflatables-{PREVIOUS_COMMIT}"
    if not (tree / "missions" / "cli.py").exists():
        try:                    # a new folder: never extract into one (or a link) not ours
            tree.mkdir(parents=True)
        except FileExistsError:
            raise SystemExit(f"{tree} exists and holds no release: remove it, or give "
                             "--previous DIR") from None
        archive = subprocess.run(["git", "-C", str(ROOT), "archive", PREVIOUS_COMMIT],
                                 capture_output=True, check=True).stdout
        subprocess.run(["tar", "-x", "-C", str(tree)], input=archive, check=True)
    return tree


def imported_from(env: dict[str, str]) -> Path:
    """The folder the ``missions`` package is imported from under ``env``."""
    out = subprocess.run([sys.executable, "-c", "import missions; print(missions.__file__)"],
                         env=env, capture_output=True, text=True, check=True, cwd=tempfile.gettempdir())
    return Path(out.stdout.strip()).parents[1]


def command(case: Case, output: Path) -> list[str]:
    """``missions run`` of ``case`` writing ``output``."""
    sets = [arg for s in case.sets for arg in ("--set", s)]
    return [sys.executable, "-c", LAUNCHER, "run", case.scene, *sets, "--quiet", "-o", str(output)]


def spread(values: Sequence[float], unit: str, digits: int = 2) -> str:
    """``median (min–max) unit``."""
    return (f"{statistics.median(values):.{digits}f} ({min(values):.{digits}f}–"
            f"{max(values):.{digits}f}) {unit}")


def end_to_end_table(tree: Path, repeats: int = 3, large: bool = False,
                     cases: Sequence[Case] = CASES) -> list[Row]:
    """One row per case (module docstring): the new code's median wall, its ratio to the
    previous release's, with CPU, peak RSS and the previous figures in the details."""
    new_env, old_env = environment(None), environment(tree)
    for env, where in ((new_env, ROOT), (old_env, tree)):
        found = imported_from(env)
        if found != where:
            raise SystemExit(f"missions imported from {found}, expected {where}")
    rows: list[Row] = []
    chosen = [c for c in cases if large or not c.large]
    with tempfile.TemporaryDirectory(prefix="end-to-end-") as folder:
        work = Path(folder)
        for case in chosen:
            runs: dict[str, list[Sample]] = {"new": [], "previous": []}
            for k in range(-1, repeats):        # k = -1: compile or load Numba's caches, not counted
                for side, env in (("new", new_env), ("previous", old_env)):
                    output = work / f"{side}-{k}.nc"
                    sample = timed(command(case, output), env, work)
                    output.unlink(missing_ok=True)
                    if k >= 0:
                        runs[side].append(sample)
            rows.append(_row(case, runs["new"], runs["previous"]))
            print(rows[-1], flush=True)
    return rows


def _row(case: Case, new: list[Sample], old: list[Sample]) -> Row:
    """The table row of ``case`` from its interleaved samples."""
    sets = "".join(f" --set '{s}'" for s in case.sets)
    name = f"end to end: {case.label}, `missions run {case.scene}{sets}`"
    failed = [s.code for s in new if s.code] or None
    if failed:
        return name, None, "", f"the new code failed (exit {failed[0]})"
    details = (f"wall {spread([s.wall for s in new], 's')}, CPU {spread([s.cpu for s in new], 's')}, "
               f"peak {max(s.peak_mb for s in new):.0f} MB")
    if any(s.code for s in old):
        code = next(s.code for s in old if s.code)
        return name, statistics.median(s.wall for s in new), "", (
            f"{details}; 0.1.0 cannot run it (exit {code}: the scene or a flag is not in 0.1.0)")
    wall = statistics.median(n.wall / o.wall for n, o in zip(new, old, strict=True))
    cpu = statistics.median(n.cpu / o.cpu for n, o in zip(new, old, strict=True))
    details += (f"; 0.1.0: wall {spread([s.wall for s in old], 's')}, CPU "
                f"{spread([s.cpu for s in old], 's')}, peak {max(s.peak_mb for s in old):.0f} MB; "
                f"CPU ratio {cpu:.2f}; pairs: {len(new)}")
    return name, statistics.median(s.wall for s in new), f"{wall:.2f}", details


#: Sheets of the growth fit (n of n×n×2) and the set-up's duration (one step).
GROWTH_SIZES, SET_UP = (11, 16, 21, 31, 41), 'scene.duration="0.001 s"'


def growth_rows(sizes: Sequence[int] = GROWTH_SIZES) -> list[Row]:
    """End-to-end growth of ``inflate_sheet`` with the sheet (new code only): for each
    n×n×2, ``missions run`` of the first 2 s and of one step (the set-up), each a fresh
    process; the cost per simulated second is the CPU of the first less that of the
    second, over 2 s, fitted as ``c · DOF^p`` by least squares on the logarithms, with the
    standard error of ``p`` from the fit's residuals; peak RSS fitted alike."""
    env, rows, dof, cost, peak = environment(None), [], [], [], []
    with tempfile.TemporaryDirectory(prefix="growth-") as folder:
        work = Path(folder)
        warm = Case("", "inflate_sheet", (f"structure.cells=[{sizes[0]},{sizes[0]},2]", TWO_SECONDS,
                                          INFLATION))
        timed(command(warm, work / "g.nc"), env, work)     # Numba's caches, not counted
        for n in sizes:
            cells = f"structure.cells=[{n},{n},2]"
            run, setup = (timed(command(Case("", "inflate_sheet", (cells, d, INFLATION)), work / "g.nc"),
                                env, work)
                          for d in (TWO_SECONDS, SET_UP))
            dof.append(6 * 3 * (n + 1) ** 2)   # the lattice's (n+1)² × 3 nodes of 6 DOF
            cost.append((run.cpu - setup.cpu) / 2.0)
            peak.append(run.peak_mb)
            rows.append((f"end to end: growth, `missions run inflate_sheet --set '{cells}' --set "
                         f"'{TWO_SECONDS}' --set '{INFLATION}'` less the set-up (`--set "
                         f"'{SET_UP}'`), {dof[-1]} DOF",
                         cost[-1], "", f"CPU per simulated s; 2 s run: wall {run.wall:.1f} s, CPU "
                         f"{run.cpu:.1f} s, peak {run.peak_mb:.0f} MB; set-up: wall {setup.wall:.1f} s, "
                         f"CPU {setup.cpu:.1f} s, peak {setup.peak_mb:.0f} MB"))
            print(rows[-1], flush=True)
    for label, values in (("CPU per simulated s", cost), ("peak RSS of the 2 s run", peak)):
        if len(sizes) >= 4:
            (slope, _), cov = np.polyfit(np.log(dof), np.log(values), 1, cov=True)
            rows.append((f"end to end: growth exponent of the {label} against DOF, n = "
                         f"{sizes[0]}…{sizes[-1]}", None, f"{slope:.2f} ± {np.sqrt(cov[0, 0]):.2f}",
                         "least squares on the logarithms, ± one standard error; issue 22 target "
                         "≤ 1.10 for the cost (11…100)" if label.startswith("CPU") else
                         "least squares on the logarithms, ± one standard error"))
    return rows


def main(argv: Sequence[str] | None = None) -> None:
    """Print the end-to-end rows (module docstring)."""
    parser = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    parser.add_argument("--previous", help="a checkout of 0.1.0 (default: git archive into /tmp)")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--large", action="store_true", help="also the long cases")
    parser.add_argument("--growth", type=int, nargs="*", metavar="N",
                        help=f"only the growth fit over these n (default {GROWTH_SIZES})")
    args = parser.parse_args(argv)
    rows = (growth_rows(args.growth or GROWTH_SIZES) if args.growth is not None else
            end_to_end_table(previous_tree(args.previous), args.repeats, args.large))
    for row in rows:
        print(" | ".join(str(v) for v in row))


if __name__ == "__main__":
    main()
