"""docs/faults.md tells the truth: every row of its tables whose first cell begins with a
``missions …`` command in backticks is run as written, and must give the exit code of its
"Exit" cell and the message of its "What the user sees" cell (the first backticked text,
each ``…``-separated piece in order), in at most 3 lines of stderr without a traceback,
and must leave its folder as it was. Source of the expectations: the rules of
docs/faults.md and the exit codes of the command line (missions/cli.py docstring).

Speed: loading a scene imports seconds of modules (``missions.scenario.loading``), and the
page has dozens of rows.  One Python process imports the package once, then forks a child
per row that runs ``missions/__main__.py`` as ``python -m missions ARGS`` does (runpy,
``sys.argv``), with its own stdout, stderr and exit status: the process a shell starts,
without the import per row.  Where ``os.fork`` is missing each row is a plain
``python -m missions`` subprocess.  One row is also run as a plain subprocess, and must
give the same exit code and stderr.
"""

import json
import os
import re
import shlex
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
from scenes import BASE

ROOT = Path(__file__).resolve().parents[1]
PAGE = ROOT / "docs" / "faults.md"
#: A table cell boundary: a pipe not escaped as ``\|``.
CELL = re.compile(r"(?<!\\)\|")
CODE = re.compile(r"`([^`]+)`")


def documented_rows() -> list[tuple[str, int, str]]:
    """(command, exit code, message) of every table row that begins with a command."""
    rows = []
    for line in PAGE.read_text(encoding="utf-8").splitlines():
        if not line.startswith("| `missions "):
            continue
        cells = [c.strip().replace("\\|", "|") for c in CELL.split(line)[1:-1]]
        command = CODE.match(cells[0])
        message = CODE.search(cells[1])
        assert command and message and cells[2].isdigit(), f"malformed row: {line}"
        rows.append((command.group(1), int(cells[2]), message.group(1)))
    return rows


ROWS = documented_rows()

#: Run by ``python -c`` in the test folder: JSON list of argument lists on stdin; on stdout
#: JSON [the folder's listing, [[exit code, stdout, stderr, the listing after the row], ...]].
RUNNER = r"""
import json, os, runpy, signal, subprocess, sys, tempfile
from pathlib import Path

def listing():
    return sorted(f"{p}:{p.stat().st_size if p.is_file() else p.is_fifo()}"
                  for p in Path(".").rglob("*"))

def forked(args, out, err):
    sys.stdout.flush(); sys.stderr.flush()
    pid = os.fork()
    if pid == 0:
        os.dup2(out.fileno(), 1); os.dup2(err.fileno(), 2)
        signal.alarm(120)                          # a row that runs away is killed, and fails
        sys.argv = ["missions", *args]
        code = 1
        try:
            runpy.run_module("missions", run_name="__main__", alter_sys=True)
            code = 0
        except SystemExit as stop:
            code = stop.code if isinstance(stop.code, int) else int(stop.code is not None)
        finally:
            sys.stdout.flush(); sys.stderr.flush()
            os._exit(code)
    return os.waitstatus_to_exitcode(os.waitpid(pid, 0)[1])

def spawned(args, out, err):
    return subprocess.run([sys.executable, "-m", "missions", *args], stdout=out, stderr=err,
                          timeout=120).returncode

if hasattr(os, "fork"):
    import missions.cli, missions.scenario.loading, missions.api, missions.sweep  # noqa: F401
    import missions.output.report, missions.output.export  # noqa: F401
run = forked if hasattr(os, "fork") else spawned
results, start = [], listing()
with tempfile.TemporaryDirectory() as scratch:
    for args in json.loads(sys.stdin.read()):
        with open(Path(scratch, "out"), "w+b") as out, open(Path(scratch, "err"), "w+b") as err:
            code = run(args, out, err)
            out.seek(0); err.seek(0)
            results.append([code, out.read().decode(), err.read().decode(), listing()])
print(json.dumps([start, results]))
"""


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    """The folder the rows run in, as docs/faults.md describes it."""
    path = tmp_path_factory.mktemp("faults")
    (path / "s.toml").write_text(BASE)
    (path / "notes.txt").write_text("my notes\n")
    os.mkfifo(path / "fifo")
    xr.Dataset({"a": ("x", np.arange(3.0))}, attrs={"source": "another model"}).to_netcdf(
        path / "foreign.nc")
    (path / "garbage.toml").write_bytes(bytes(range(128, 256)))
    (path / "empty.toml").write_text("")
    return path


def argv(command: str) -> list[str]:
    words = shlex.split(command)
    assert words[0] == "missions"
    return words[1:]


@pytest.fixture(scope="module")
def results(folder):
    """Each documented row's [exit code, stdout, stderr, listing after, listing before],
    by command."""
    before = sorted(p.name for p in folder.iterdir())
    done = subprocess.run([sys.executable, "-c", RUNNER], cwd=folder, capture_output=True,
                          text=True, timeout=600,
                          input=json.dumps([argv(command) for command, _, _ in ROWS]))
    assert done.returncode == 0, done.stderr[-3000:]
    assert sorted(p.name for p in folder.iterdir()) == before
    start, rows = json.loads(done.stdout)
    return {command: [*row, start] for (command, _, _), row in zip(ROWS, rows, strict=True)}


def test_the_page_has_rows_to_check():
    """Exact behaviour: at least 25 rows of docs/faults.md are commands the test runs."""
    assert len(ROWS) >= 25
    assert len({command for command, _, _ in ROWS}) == len(ROWS)


@pytest.mark.parametrize("command, code, message", ROWS, ids=[r[0][9:60] for r in ROWS])
def test_a_documented_row_gives_what_the_page_says(results, folder, command, code, message):
    got_code, _, stderr, after, before = results[command]
    lines = stderr.strip().splitlines()
    assert got_code == code, stderr
    assert 1 <= len(lines) <= 3 and "Traceback" not in stderr, stderr
    position = 0
    for piece in (p.strip() for p in message.split("…")):
        found = stderr.find(piece, position)
        assert found >= 0, f"{piece!r} not in {stderr!r} after position {position}"
        position = found + len(piece)
    assert after == before, "the row wrote into its folder"
    assert (folder / "notes.txt").read_text() == "my notes\n" and (folder / "fifo").is_fifo()


def test_the_runner_gives_what_python_m_missions_gives(results, folder):
    """The forked child and a plain ``python -m missions`` agree on one row (a refusal of
    report, whose command imports little)."""
    command = "missions report notes.txt"
    assert command in results
    plain = subprocess.run([sys.executable, "-m", "missions", *argv(command)], cwd=folder,
                           capture_output=True, text=True, timeout=120)
    assert [plain.returncode, plain.stderr] == results[command][:3:2]
