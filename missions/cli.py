"""The ``missions`` command line (README.md).

``missions list | show NAME | check FILE | doctor | run NAME|FILE [-o PATH]
[--set KEY=VALUE]... [--quiet] [--force] | report RUN.nc... [-o X.html|X.md] |
export RUN.nc --vtk DIR [--stride N] | sweep NAME --over KEY=V1|V2 |
accuracy NAME|FILE [-o TABLE.csv] [--set KEY=VALUE]... [--duration TIME] [--quick]
[--budget SECONDS] [--com-error LENGTH] [--shape-error LENGTH] | effects NAME|FILE
[--set KEY=VALUE]... [--duration TIME] [--repeats N] [-o OUT.nc]``.

Exit codes: 0 success; 1 the run failed or ended early (the partial dataset is
still written); 2 bad usage or a bad scenario (one line naming the file and the
field, no traceback); 130 stopped by SIGINT/SIGTERM. Every command that writes
refuses a destination that is not a regular file or a new name, and a file it did
not write unless ``--force`` (:mod:`missions.output.destination`). Heavy modules
are imported only by the commands that need them.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING

from missions import __version__

if TYPE_CHECKING:
    from pathlib import Path

    from missions.scenario.loading import Scene

EXIT_OK, EXIT_RUN_FAILED, EXIT_BAD_INPUT = 0, 1, 2
#: Exit code of a run stopped by Ctrl-C or SIGTERM (128 + SIGINT, the shell's convention).
EXIT_INTERRUPTED = 130

def _error(message: str) -> None:
    print(f"missions: {message}", file=sys.stderr)


def _cmd_list(args: argparse.Namespace) -> int:
    import tomllib

    from missions.scenario.files import builtin_path, list_scenes

    names = list_scenes()
    if not names:
        _error("no built-in scenes are installed (scenarios/*.toml)")
        return EXIT_OK
    width = max(len(n) for n in names)
    for name in names:
        try:
            with open(builtin_path(name), "rb") as handle:
                scene = tomllib.load(handle).get("scene", {})
            title = scene.get("title", "") if isinstance(scene, dict) else ""
        except tomllib.TOMLDecodeError as error:
            title = f"(not valid TOML: {error})"
        print(f"{name:<{width}}  {title}".rstrip())
    return EXIT_OK


def _cmd_show(args: argparse.Namespace) -> int:
    from missions.scenario.loading import load_scene

    sys.stdout.write(load_scene(args.scene, args.overrides).resolved_text)
    return EXIT_OK


def _cmd_check(args: argparse.Namespace) -> int:
    from missions.scenario.loading import load_scene

    scene = load_scene(args.scene, args.overrides)
    for line in getattr(scene, "warnings", ()):
        _error(f"warning: {line}")
    print(f"ok: {scene.name}")
    return EXIT_OK


def _default_output(scene: Scene) -> str:
    """``NAME.nc`` in the working folder (the schema keeps the scene name one plain file-name
    part: :class:`missions.scenario.text_fields.SceneName`)."""
    return f"{scene.name}.nc"


def _ask_where(message: str, path: Path) -> str | None:
    """After a failed write, on a terminal: where to write the run kept in memory (Enter:
    ``path`` again, after freeing space); None on end of input (Ctrl-D)."""
    print(f"missions: {message}; free some space and press Enter to try again, or type another "
          f"path (Ctrl-D gives up): ", end="", file=sys.stderr, flush=True)
    try:
        return input().strip() or str(path)
    except EOFError:
        print(file=sys.stderr)
        return None


def _cmd_run(args: argparse.Namespace) -> int:
    from missions.scenario.errors import ScenarioError
    from missions.scenario.loading import load_scene
    from missions.scenario.quantities import parse_quantity

    scene = load_scene(args.scene, args.overrides)
    output = args.output or scene.output.path or _default_output(scene)
    limit = None if args.max_wall_time is None else parse_quantity(
        args.max_wall_time, "time", file="--max-wall-time", field=())
    if limit is not None and not 0.0 < limit < float("inf"):
        raise ScenarioError("--max-wall-time", (), f'expected a finite time > 0, e.g. "10 min"; '
                            f"found {args.max_wall_time!r}")

    from missions.api import run_scene
    from orbit.errors import OrbitError
    from structure.errors import StructureError

    try:
        result = run_scene(scene, output, quiet=args.quiet, max_wall_time=limit, force=args.force,
                           retry=_ask_where if sys.stdin.isatty() else None)
    except (StructureError, OrbitError) as error:
        _error(f"run of {scene.name!r} failed: {error} (partial dataset: {output})")
        return EXIT_RUN_FAILED
    if result.signals and not result.interrupted:
        _error(f"run of {scene.name!r} finished; {result.signals[0]} came while writing and "
               f"waited for it (dataset: {result.path})")
        return EXIT_INTERRUPTED
    if result.interrupted:
        _error(f"run of {scene.name!r} {result.reason} (partial dataset: {result.path})")
        return EXIT_INTERRUPTED
    if not result.complete:
        _error(f"run of {scene.name!r} ended early: {result.reason} "
               f"(partial dataset: {result.path})")
        return EXIT_RUN_FAILED
    if result.ruptures:
        first_t, first_cells = result.ruptures[0]
        cells = sorted({c for _, ids in result.ruptures for c in ids})
        _error(f"warning: {len(result.ruptures)} rupture event(s), first at t = {first_t:g} s "
               f"(cells {first_cells}); cells past rupture_radius: {len(cells)}; the run went "
               f"on (structure.stop_on_rupture = false); see rupture_* in the dataset")
    print(f"wrote {result.path}")
    return EXIT_OK


def _cmd_dataset_files(args: argparse.Namespace) -> int:
    """``report`` and ``export``: the ``main`` of the module ``args.module``
    (:mod:`missions.output.report`, :mod:`missions.output.export`); a dataset that is
    missing, unreadable or not written by ``missions run``, or an output it refuses
    (:mod:`missions.output.destination`), is bad input (one line, exit 2)."""
    from missions.output import destination

    try:
        for path in getattr(args, "datasets", [getattr(args, "dataset", None)]):
            if not str(path).endswith(".csv"):      # report: accuracy tables go as they are
                destination.require_dataset(path)
        if getattr(args, "output", None):           # report -o
            destination.destination(args.output, force=args.force,
                                    recognise=destination.is_report_of_ours,
                                    what="a report written by missions report")
        return int(importlib.import_module(args.module).main(args))
    except (OSError, ValueError) as error:
        _error(str(error))
        return EXIT_BAD_INPUT


def _cmd_sweep(args: argparse.Namespace) -> int:
    from missions.sweep import main as sweep

    return sweep(args)


def _duration(args: argparse.Namespace) -> float | None:
    """The ``--duration`` of a study (s), if given."""
    from missions.scenario.quantities import parse_quantity

    return None if args.duration is None else parse_quantity(args.duration, "time",
                                                             file="--duration", field=())


def _cmd_accuracy(args: argparse.Namespace) -> int:
    from pathlib import Path

    from missions.output.destination import study_destinations
    from missions.scenario.errors import ScenarioError
    from missions.scenario.loading import load_scene
    from missions.studies import accuracy

    duration = _duration(args)
    if args.budget is not None and not 0.0 < args.budget < float("inf"):
        raise ScenarioError("--budget", (), f"expected a finite wall time > 0 s per run, e.g. 60; "
                            f"found {args.budget!r}")

    def show(row: accuracy.Row) -> None:
        state = row.note or ", ".join(f"{k} {v:.2e}" for k, v in row.errors.items())
        print(f"  {row.rung.label}: {row.trajectory.wall_time:.1f} s wall; {state}",
              file=sys.stderr, flush=True)

    scene = load_scene(args.scene, args.overrides)
    flight = scene.control is not None or scene.orbit is not None    # their own default name
    if args.output or not flight:
        study_destinations(args.output or f"{scene.name}_accuracy.nc", args.force,
                           ",".join(accuracy.COLUMNS))
    if flight:
        from missions.studies.work_precision import run_and_present

        if scene.control is not None:
            from missions.studies.control_accuracy import STUDY as row_study
            limit = args.shape_error
        else:
            from missions.studies.orbit_accuracy import STUDY as row_study
            limit = args.com_error
        return run_and_present(row_study, args.scene, args.overrides, duration, args.budget,
                               args.output, limit, quick=args.quick)
    study = accuracy.run_study(args.scene, args.overrides, duration=duration, quick=args.quick,
                               budget=args.budget, on_rung=show)
    output = args.output or f"{study.scene_name}_accuracy.nc"
    if Path(output).suffix == ".csv":
        accuracy.write_csv(study, output)
    else:
        accuracy.write_study(study, load_scene(args.scene, args.overrides), output)
    print(accuracy.format_table(study))
    print(f"wrote {output}")
    print(accuracy.plot(study, str(Path(output).with_suffix(".png"))))
    return EXIT_OK


def _cmd_effects(args: argparse.Namespace) -> int:
    from pathlib import Path

    from missions.output.destination import study_destinations
    from missions.scenario.errors import ScenarioError
    from missions.studies import effects

    def show(line: effects.Line) -> None:
        print(f"  {line.effect.name}: {line.note or 'measured'}", file=sys.stderr, flush=True)

    repeats = effects.REPEATS if args.repeats is None else args.repeats
    if repeats < 1:
        raise ScenarioError("--repeats", (), f"expected a number of runs >= 1; found {repeats}")
    if args.output:
        study_destinations(args.output, args.force)
    budget = effects.run_budget(args.scene, args.overrides, duration=_duration(args), on_line=show,
                                repeats=repeats)
    output = args.output or f"{budget.scene_name}_effects.nc"
    effects.write_dataset(budget, output)
    print(effects.format_table(budget))
    print(f"wrote {output}")
    print(effects.plot(budget, str(Path(output).with_suffix(".png"))))
    return EXIT_OK


def _cmd_doctor(args: argparse.Namespace) -> int:
    from missions.doctor import main as doctor

    return doctor()


def _parser() -> argparse.ArgumentParser:
    """The parser of every command.  Help style (tests/test_cli_help.py): lower case, no
    final period, units named (``e.g. "10 min"``), and every option with a value ends with
    ``(default: X)`` or ``(required)``."""
    parser = argparse.ArgumentParser(
        prog="missions", description="Mission analysis of inflatable cellular structures.",
        epilog="exit codes: 0 success, 1 run failed (partial dataset written), "
               "2 bad usage or bad scenario")
    parser.add_argument("--version", action="version",
                        version=f"cellular-inflatables {__version__}")
    commands = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    def command(name: str, text: str, handler: Callable[[argparse.Namespace], int],
                scene: str | None = None, **defaults: str) -> argparse.ArgumentParser:
        """The subcommand ``name`` run by ``handler``, with the positional ``scene`` (its
        metavar) if given."""
        sub = commands.add_parser(name, help=text, description=text)
        if scene is not None:
            sub.add_argument("scene", metavar=scene, help="a built-in scene name or a scenario file")
        sub.set_defaults(handler=handler, **defaults)
        return sub

    def add_overrides(sub: argparse.ArgumentParser) -> None:
        sub.add_argument("--set", dest="overrides", action="append", default=[],
                         metavar="KEY=VALUE", help='override a scenario field, e.g. --set '
                         'solver.step="0.05 s"; repeatable (default: the scenario\'s values)')

    def add_force(sub: argparse.ArgumentParser) -> None:
        sub.add_argument("--force", action="store_true",
                         help="overwrite an existing file that missions did not write")

    command("list", "list the built-in scenes", _cmd_list)
    add_overrides(command("show", "print a scene's fully resolved TOML", _cmd_show, "NAME|FILE"))
    add_overrides(command("check", "validate a scenario file", _cmd_check, "FILE|NAME"))
    command("doctor", "report library versions and data coverage", _cmd_doctor)

    sub = command("run", "run a scene and write its dataset", _cmd_run, "NAME|FILE")
    sub.add_argument("-o", "--output", metavar="PATH",
                     help="dataset path (default: the scene's [output] path, else NAME.nc)")
    add_overrides(sub)
    sub.add_argument("--quiet", action="store_true", help="no progress bar")
    add_force(sub)
    sub.add_argument("--max-wall-time", metavar="TIME",
                     help='stop after TIME of computing, e.g. "10 min"; the dataset is kept and '
                          'marked incomplete, exit 1 (default: no limit)')

    def study(name: str, text: str, handler: Callable[[argparse.Namespace], int], output: str,
              output_help: str, duration_help: str) -> argparse.ArgumentParser:
        """A study of a scene: its dataset ``-o``, ``--set`` overrides and ``--duration``."""
        sub = command(name, text, handler, "NAME|FILE")
        sub.add_argument("-o", "--output", metavar=output, help=output_help)
        add_overrides(sub)
        sub.add_argument("--duration", metavar="TIME", help=duration_help)
        add_force(sub)
        return sub

    sub = study("accuracy", "work-precision study of a scene's solver settings", _cmd_accuracy,
                "FILE", "dataset, or with a .csv name a CSV table for a structure-only scene; "
                "the plot goes beside it as .png (default: NAME_accuracy.nc)",
                'simulate only the first TIME, e.g. "10 s"; later schedule entries dropped '
                "(default: the whole scene)")
    sub.add_argument("--quick", action="store_true",
                     help="short study, a 5 s budget per run: structure scenes the first 1 s, "
                          "orbit scenes 5 coupling steps, control scenes 3 cycles")
    sub.add_argument("--budget", type=float, metavar="SECONDS",
                     help="wall-time limit of each run in s (default: 300, with --quick 5)")
    for flag, scenes, what in (("--com-error", "orbit", "COM"), ("--shape-error", "control",
                                                                 "final shape")):
        sub.add_argument(flag, metavar="LENGTH", help=f"{scenes} scenes: print the cheapest "
                         f'setting within this {what} error, e.g. "1 mm" (default: none)')

    sub = study("effects", "effect budget: what each effect changes and costs", _cmd_effects,
                "OUT.nc", "dataset; the plot goes beside it as .png (default: NAME_effects.nc)",
                'simulate only the first TIME, e.g. "600 s" (default: the whole scene)')
    sub.add_argument("--repeats", type=int, metavar="N",   # the default: effects.REPEATS
                     help="runs of each distinct scene: the wall times are their median, shown "
                          "with the min-max (default: 3)")

    sub = command("report", "orbit-attitude comparison report of datasets", _cmd_dataset_files,
                  module="missions.output.report")
    sub.add_argument("datasets", nargs="+", metavar="RUN.nc",
                     help="run datasets, and missions accuracy tables (.csv) to include")
    sub.add_argument("-o", "--output", metavar="PATH",
                     help="write the report here: X.html (self-contained, with figures) or X.md "
                          "(tables) (default: the Markdown to standard output)")
    add_force(sub)

    sub = command("export", "write a dataset as ParaView (VTK) time series", _cmd_dataset_files,
                  module="missions.output.export")
    sub.add_argument("dataset", metavar="RUN.nc", help="a run dataset")
    sub.add_argument("--vtk", required=True, metavar="DIR",
                     help="directory of the .pvd series and their .vtu files (required)")
    sub.add_argument("--stride", type=int, default=1, metavar="N",
                     help="every N-th time sample (default: %(default)s, all)")
    add_force(sub)

    sub = command("sweep", "run a scene over combinations of field values", _cmd_sweep, "NAME|FILE")
    sub.add_argument("--over", action="append", default=[], metavar="KEY=V1|V2|...",
                     help='values of one field, e.g. --over "solver.tolerance=1 mm|0.1 mm"; '
                          "repeatable, the runs cover every combination (default: none)")
    sub.add_argument("--samples", type=int, metavar="N",
                     help="number of Monte Carlo samples per combination, each with its own seed "
                          "(default: none, a grid sweep)")
    sub.add_argument("--seed", type=int, default=0, metavar="S",
                     help="seed from which the samples' seeds are spawned (default: %(default)s)")
    sub.add_argument("--random", action="append", default=[], metavar="FIELD=VALUE",
                     help='a random field of the samples: attitude_error="1 deg" (normal '
                          'rotation-vector components), srp_spread=0.05 (relative normal '
                          'spread of the SRP pressure), broken_cells=2 (cells drawn broken); '
                          "repeatable (default: none)")
    sub.add_argument("--workers", type=int, metavar="N", help="worker processes of the "
                     "local pool or LocalCluster (default: one per core)")
    sub.add_argument("--scheduler", metavar="ADDRESS|local",
                     help="run on a Dask cluster: a scheduler address (tcp://host:8786), or "
                          "local for a LocalCluster, with the dask extra (default: a local "
                          "process pool)")
    sub.add_argument("-o", "--output", metavar="DIR",
                     help="directory of the datasets (default: sweep/)")
    add_overrides(sub)
    sub.add_argument("--quiet", action="store_true", help="no line per finished run")
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``missions`` command; returns the exit code."""
    from missions.output.destination import RefusedPath, WriteFailed
    from missions.scenario.errors import ScenarioError

    args = _parser().parse_args(argv)
    handler: Callable[[argparse.Namespace], int] = args.handler
    try:
        return handler(args)
    except (ScenarioError, RefusedPath) as error:
        _error(str(error))
        return EXIT_BAD_INPUT
    except WriteFailed as error:
        _error(f"{error} (nothing was left there)")
        return EXIT_RUN_FAILED
    except KeyboardInterrupt:
        _error("interrupted")
        return EXIT_INTERRUPTED


if __name__ == "__main__":
    sys.exit(main())
