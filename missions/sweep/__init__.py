"""``missions sweep NAME --over KEY=V1|V2 [--over ...] [--samples N --seed S] [--random FIELD=VALUE]
[--workers N | --scheduler ADDRESS|local] [-o DIR]``.

One run per combination of the ``--over`` values (their Cartesian product), times
``--samples`` Monte Carlo samples, each with its own seed spawned from ``--seed``, that
sets the ``--random`` fields. The modules, in the order a sweep uses them:

- :mod:`missions.sweep.axes`: the swept fields, checked and typed;
- :mod:`missions.sweep.random_fields`: the seeds and the random fields;
- :mod:`missions.sweep.planning`: every run, validated before the first starts;
- :mod:`missions.sweep.runs`: the executor (process pool or Dask) and the runs on it;
- :mod:`missions.sweep.combining`: the runs as one labelled grid, ``sweep.nc``;
- :mod:`missions.sweep.command`: the command itself, its checks and its files.

docs/outputs.md ("Sweeps") describes the files; docs/faults.md what each fault gives.
"""

from missions.sweep.axes import Axis, parse_over
from missions.sweep.combining import combine
from missions.sweep.command import main
from missions.sweep.planning import PlannedRun, SweepPlan, plan
from missions.sweep.random_fields import RANDOM_FIELDS, parse_random, random_overrides
from missions.sweep.runs import RunResult, executor, run_one, run_sweep

__all__ = ["RANDOM_FIELDS", "Axis", "PlannedRun", "RunResult", "SweepPlan", "combine",
           "executor", "main", "parse_over", "parse_random", "plan", "random_overrides",
           "run_one", "run_sweep"]
