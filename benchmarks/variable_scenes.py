"""Which scene writes which dataset variable: every built-in scene run briefly (a script).

    python -m benchmarks.variable_scenes [--only NAME ...]

Each scene of ``scenarios/`` runs through :func:`missions.run` cut short (:func:`short_run`;
an ``[analysis]`` scene as it is, being a study of its own), and its ``list(ds.data_vars)``
and coordinates are recorded in :data:`OUTPUT` (``docs/variable_scenes.json``: scene -> variable names), which
``python -m missions.output.variables_doc`` reads for the "scenes" column of
``docs/variables.md``.  A scene that fails is reported on stderr and left out of the
file's update (its previous list is kept).  Variables written only under a condition the
short runs do not reach (a cell ruptures, a shadow event) are listed by no scene.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path

import missions
from missions.scenario.loading import load_scene
from missions.simulate.control_loop import DEFAULT_PERIOD
from missions.studies.accuracy import shortened

ROOT = Path(__file__).resolve().parent.parent
OUTPUT = ROOT / "docs" / "variable_scenes.json"
#: output intervals, coupling steps or control cycles of each short run
STEPS = 2


def short_run(name: str, directory: str) -> tuple[str | Path, list[str]]:
    """The scene ``name`` cut to :data:`STEPS` of its coupling steps or output intervals, and
    at least :data:`STEPS` control cycles (:func:`missions.studies.accuracy.shortened`
    drops the later schedule entries): the scenario to run and its ``--set`` overrides."""
    scene = load_scene(name)
    if scene.analysis is not None:
        return name, []
    step = next((float(v) for v in (scene.solver.coupling_step, scene.output.interval)
                 if v is not None), scene.duration / 10)
    duration, overrides = STEPS * step, []
    if scene.control is not None:
        duration = max(duration, STEPS * (scene.control.period or DEFAULT_PERIOD))
        overrides.append(f"control.cycles={STEPS}")
    return shortened(scene, min(duration, scene.duration), directory), overrides


def written(name: str) -> list[str]:
    """Names of the data variables and coordinates of a short run of ``name``."""
    with tempfile.TemporaryDirectory() as directory:
        path, overrides = short_run(name, directory)
        ds = missions.run(path, overrides=overrides)
    return sorted({*map(str, ds.data_vars), *map(str, ds.coords)})


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--only", nargs="*", metavar="NAME", help="these scenes only")
    args = parser.parse_args(argv)
    names = args.only or sorted(p.stem for p in (ROOT / "scenarios").glob("*.toml"))
    table = json.loads(OUTPUT.read_text()) if OUTPUT.exists() else {}
    for name in names:
        start = time.perf_counter()
        try:
            table[name] = written(name)
        except Exception as error:      # a broken scene is reported and skipped: keep going
            print(f"{name}: FAILED {type(error).__name__}: {error}", file=sys.stderr, flush=True)
            continue
        print(f"{name}: {len(table[name])} variables, {time.perf_counter() - start:.1f} s",
              file=sys.stderr, flush=True)
        OUTPUT.write_text(json.dumps(dict(sorted(table.items())), indent=1) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
