"""One sweep of 16 short runs on a local Dask cluster against the same sweep run
sequentially, both as whole ``missions sweep`` processes (a benchmark, not a test).

    python -m benchmarks.bench_dask_sweep [--quick] [--repeats 1]

The sweep is ``leo_beam_x`` with 16 Monte Carlo samples of a 1° initial attitude error
(``--samples 16 --seed 1 --random attitude_error="1 deg"``), each run shortened to
:data:`DURATION`. Sequential: ``--workers 1`` (a pool of one process, the runs one after
another); Dask: ``--scheduler local --workers 2``, a ``dask.distributed.LocalCluster`` of
two single-threaded worker processes (:mod:`missions.sweep.runs`), its start-up included.
The two commands alternate, each timed from its start to its reaping
(:func:`benchmarks.end_to_end.timed`: wall, CPU of the process and its workers, peak RSS),
with the 1-minute load average before each. The two ``sweep.nc`` are compared value by
value (``xarray.Dataset.equals``: the same variables, coordinates and values), all but
:data:`TIMING`, the compute cost each run records; attributes are not compared. Needs the
``dask`` extra.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import tempfile
from collections.abc import Sequence
from pathlib import Path

from benchmarks import Row
from benchmarks.end_to_end import LAUNCHER, ROOT, Sample, environment, spread, timed

#: Simulated time of each run of the sweep (``leo_beam_x``'s default is 6000 s).
DURATION, QUICK_DURATION = "3000 s", "300 s"
#: The variables that record how long a run took, not what it computed.
TIMING = ("wall_time",)
#: Runs of the sweep and Dask workers.
RUNS, WORKERS = 16, 2


def sweep_command(folder: Path, duration: str, dask: bool) -> list[str]:
    """``missions sweep`` of the 16 samples into ``folder``, sequential or on Dask."""
    executor = ["--scheduler", "local", "--workers", str(WORKERS)] if dask else ["--workers", "1"]
    return [sys.executable, "-c", LAUNCHER, "sweep", "leo_beam_x", "--samples", str(RUNS),
            "--seed", "1", "--random", "attitude_error=1 deg", "--set",
            f'scene.duration="{duration}"', *executor, "--quiet", "-o", str(folder)]


def compared(a: Path, b: Path) -> str:
    """``"yes"`` where the two sweep datasets hold the same variables, coordinates and
    values (all but :data:`TIMING`), else the variables that differ and by how much."""
    import numpy as np
    import xarray as xr

    with xr.open_dataset(a) as first, xr.open_dataset(b) as second:
        one, two = (d.drop_vars(TIMING, errors="ignore").load() for d in (first, second))
    if one.equals(two):
        return "yes"
    if set(one.variables) != set(two.variables):
        return f"NO: variables {sorted(set(one.variables) ^ set(two.variables))} in one only"
    differing = [f"{name} by {float(np.nanmax(np.abs(one[name].values - two[name].values))):.1e}"
                 if np.issubdtype(one[name].dtype, np.number) else name
                 for name in one.variables if not one[name].equals(two[name])]
    return "NO: " + ", ".join(differing[:3])


def dask_sweep_row(quick: bool = False, repeats: int = 1, duration: str | None = None) -> Row:
    """The table row: Dask's median wall, its ratio to sequential (speed-up = 1/ratio);
    ``duration`` of each run (default :data:`DURATION`, :data:`QUICK_DURATION` if ``quick``)."""
    duration = duration or (QUICK_DURATION if quick else DURATION)
    env = environment(None)
    legs: dict[bool, list[Sample]] = {False: [], True: []}
    loads: dict[bool, list[float]] = {False: [], True: []}
    equal: list[str] = []
    with tempfile.TemporaryDirectory(prefix="dask-sweep-") as tmp:
        work = Path(tmp)
        for k in range(repeats):
            folders = {}
            for dask in (False, True):
                folders[dask] = work / f"{'dask' if dask else 'sequential'}-{k}"
                loads[dask].append(os.getloadavg()[0])
                legs[dask].append(timed(sweep_command(folders[dask], duration, dask), env, work))
            codes = [leg[-1].code for leg in legs.values()]
            equal.append(compared(folders[False] / "sweep.nc", folders[True] / "sweep.nc")
                         if not any(codes) else f"NO: exit codes {codes[0]} and {codes[1]}")
    seq, par = legs[False], legs[True]
    ratio = statistics.median(p.wall / s.wall for s, p in zip(seq, par, strict=True))
    details = (f"{RUNS} runs of leo_beam_x ({duration}, 1° attitude error), LocalCluster of "
               f"{WORKERS} workers: wall {spread([s.wall for s in par], 's')}, CPU "
               f"{spread([s.cpu for s in par], 's')}; sequential (--workers 1): wall "
               f"{spread([s.wall for s in seq], 's')}, CPU {spread([s.cpu for s in seq], 's')}; "
               f"speed-up {1 / ratio:.2f}; 1-min load before the legs "
               f"{', '.join(f'{v:.1f}' for v in loads[False] + loads[True])} ({os.cpu_count()} "
               f"cores); sweep.nc equal: {'; '.join(equal)}")
    return ("end to end: 16-run sweep on a 2-worker Dask LocalCluster ÷ sequential, "
            f"`missions sweep leo_beam_x --samples {RUNS} --scheduler local`",
            statistics.median(p.wall for p in par), f"{ratio:.2f}", details)


def main(argv: Sequence[str] | None = None) -> None:
    """Print the row (module docstring)."""
    parser = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    parser.add_argument("--quick", action="store_true", help=f"runs of {QUICK_DURATION}")
    parser.add_argument("--repeats", type=int, default=1)
    parser.add_argument("--duration", help=f"of each run (default {DURATION})")
    args = parser.parse_args(argv)
    os.chdir(ROOT)
    print(" | ".join(str(v) for v in dask_sweep_row(args.quick, args.repeats, args.duration)))


if __name__ == "__main__":
    main()
