"""``missions sweep`` faced with bad flags and faults (issue 20, docs/faults.md): each bad
flag is one line naming it, exit 2, before any run or folder; a killed worker keeps what
finished; ``--workers`` is capped at the runs and the cores; file names never come from
user text. Behaviours are exact (exit code, line count, files), from the CLI contract of
missions/cli.py (0 success, 1 a run failed, 2 bad input)."""

import subprocess
import sys
import textwrap

import pytest
import xarray as xr
from scenes import silicone_scene

#: 2 x 2 x 1 silicone cells inflated in 0.5 s and sampled every 0.25 s: a cheap run.
QUICK = silicone_scene("quick", "0.5 s", (2, 2, 1), output_interval="0.25 s",
                       rest='[[schedule]]\nkind = "inflate"\nduration = "0.5 s"\n')


def missions(*args, cwd=None, timeout=300):
    return subprocess.run([sys.executable, "-m", "missions.cli", *args], capture_output=True,
                          text=True, timeout=timeout, cwd=cwd)


@pytest.fixture
def scene(tmp_path):
    path = tmp_path / "quick.toml"
    path.write_text(QUICK)
    return path


TOLERANCES = ("--over", "solver.tolerance=1 mm|0.1 mm")

#: (extra arguments, the flag the one-line refusal names, words it must hold)
REFUSALS = {
    "workers -1": (["--workers", "-1", *TOLERANCES], "--workers", ">= 1"),
    "workers 0": (["--workers", "0", *TOLERANCES], "--workers", ">= 1"),
    "samples -3": (["--samples", "-3", "--random", "broken_cells=1"], "--samples", ">= 1"),
    "samples 0": (["--samples", "0", "--random", "broken_cells=1"], "--samples", ">= 1"),
    "seed -1": (["--samples", "2", "--seed", "-1", "--random", "broken_cells=1"], "--seed", ">= 0"),
    "samples without random": (["--samples", "2"], "--samples", "identical runs"),
    "over twice": ([*TOLERANCES, "--over", "solver.tolerance=2 mm|3 mm"], "--over", "twice"),
    "over inside over": (["--over", "structure.material={youngs_modulus = \"1 MPa\", "
                          "poisson_ratio = 0.4, density = \"1000 kg/m3\"}|{youngs_modulus = "
                          "\"2 MPa\", poisson_ratio = 0.4, density = \"1000 kg/m3\"}",
                          "--over", "structure.material.poisson_ratio=0.3|0.4"], "--over",
                         "structure.material"),
    "over against set": ([*TOLERANCES, "--set", 'solver.tolerance="5 mm"'], "--over", "--set"),
    "over against random": (["--over", "structure.kinds=[]|[]", "--samples", "2", "--random",
                             "broken_cells=1"], "--over", "--random"),
    "value twice": (["--over", "solver.tolerance=1 mm|0.001 m"], "--over", "given twice"),
    "random twice": (["--samples", "2", "--random", "broken_cells=1", "--random",
                      "broken_cells=2"], "--random", "more than once"),
    "broken cells 1000": (["--samples", "2", "--random", "broken_cells=1000"], "--random",
                          "from 1 to the scene's 4"),
    "broken cells 0.5": (["--samples", "2", "--random", "broken_cells=0.5"], "--random",
                         "whole number"),
    "workers with a remote scheduler": (["--workers", "2", "--scheduler", "tcp://127.0.0.1:9",
                                         *TOLERANCES], "--workers", "own workers"),
}


@pytest.mark.parametrize("case", REFUSALS, ids=list(REFUSALS))
def test_a_bad_flag_is_one_line_exit_2_before_any_folder(scene, tmp_path, case):
    extra, flag, words = REFUSALS[case]
    out = tmp_path / "out"
    done = missions("sweep", str(scene), "-o", str(out), "--quiet", *extra)
    lines = done.stderr.strip().splitlines()
    assert done.returncode == 2 and len(lines) == 1, done.stderr
    assert flag in lines[0] and words in lines[0], lines[0]
    assert not out.exists()


def test_o_naming_a_file_is_refused(scene, tmp_path):
    target = tmp_path / "taken.txt"
    target.write_text("the user's notes\n")
    done = missions("sweep", str(scene), *TOLERANCES, "-o", str(target), "--quiet")
    lines = done.stderr.strip().splitlines()
    assert done.returncode == 2 and len(lines) == 1 and "-o" in lines[0] and "folder" in lines[0]
    assert target.read_text() == "the user's notes\n"


def test_a_foreign_file_in_the_folder_is_never_overwritten(scene, tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    (out / "run-0001.nc").write_text("not a dataset of ours\n")
    done = missions("sweep", str(scene), *TOLERANCES, "-o", str(out), "--quiet")
    lines = done.stderr.strip().splitlines()
    assert done.returncode == 2 and len(lines) == 1 and "run-0001.nc" in lines[0], done.stderr
    assert (out / "run-0001.nc").read_text() == "not a dataset of ours\n"
    assert sorted(p.name for p in out.iterdir()) == ["run-0001.nc"]


def test_a_scene_name_never_steers_a_file_out_of_the_folder(tmp_path):
    """The run files are named from their index: a name with ``../`` writes nothing outside
    ``-o`` (the schema may also refuse the name: then one line, exit 2)."""
    folder = tmp_path / "a" / "b"
    folder.mkdir(parents=True)
    path = folder / "quick.toml"
    path.write_text(QUICK.replace('name = "quick"', 'name = "../../escape"'))
    done = missions("sweep", str(path), *TOLERANCES, "-o", str(folder / "out"), "--quiet")
    assert done.returncode in (0, 2), done.stderr
    assert len(done.stderr.strip().splitlines()) <= 1
    outside = {p.relative_to(tmp_path) for p in tmp_path.rglob("*") if p.is_file()}
    assert all(str(p).startswith("a/b/out/") or p.name == "quick.toml" for p in outside), outside


def test_too_many_workers_are_capped_in_one_line(scene, tmp_path):
    done = missions("sweep", str(scene), *TOLERANCES, "--workers", "1000", "-o",
                    str(tmp_path / "out"), "--quiet")
    assert done.returncode == 0, done.stderr
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and "--workers 1000 capped at" in lines[0]
    assert "(2 run(s)" in lines[0]                      # never more workers than runs


def test_an_unreachable_scheduler_is_one_line(scene, tmp_path):
    """Port 9 (discard) on the loopback has no Dask scheduler: Client(timeout=10 s) gives up."""
    pytest.importorskip("distributed", reason="dask.distributed is the optional 'dask' extra")
    done = missions("sweep", str(scene), *TOLERANCES, "--scheduler", "tcp://127.0.0.1:9", "-o",
                    str(tmp_path / "out"), "--quiet", timeout=120)
    lines = done.stderr.strip().splitlines()
    assert done.returncode == 2 and len(lines) == 1, done.stderr
    assert "--scheduler" in lines[0] and "within 10 s" in lines[0]


#: Runs ``missions sweep`` with the worker's run function replaced by one that kills its
#: own process (SIGKILL, as the out-of-memory killer does) for the run with tolerance 0.1 mm.
KILLER = textwrap.dedent("""
    import os, signal, sys
    import missions.sweep.runs as runs
    from missions.cli import main

    original = runs.run_one

    def run_one(scene_ref, overrides):
        if any(o == "solver.tolerance=0.1 mm" for o in overrides):
            os.kill(os.getpid(), signal.SIGKILL)
        return original(scene_ref, overrides)

    runs.run_one = run_one
    sys.exit(main(sys.argv[1:]))
""")


def test_a_killed_worker_keeps_the_finished_runs(scene, tmp_path):
    """One worker runs the three runs in order: the first completes, the second kills the
    worker (BrokenProcessPool), the third is lost with it; sweep.nc holds all three."""
    out = tmp_path / "out"
    done = subprocess.run([sys.executable, "-c", KILLER, "sweep", str(scene), "--over",
                           "solver.tolerance=1 mm|0.1 mm|0.01 mm", "--workers", "1", "-o",
                           str(out), "--quiet"], capture_output=True, text=True, timeout=300)
    assert done.returncode == 1, done.stderr
    assert "2 of 3 runs failed" in done.stdout
    ds = xr.open_dataset(out / "sweep.nc")
    assert list(ds.complete.values) == [1, 0, 0]
    assert "worker process failed (BrokenProcessPool" in str(ds.reason.values[1])
    radius = ds.cell_radius.max("cell")
    assert bool(radius.isel(solver_tolerance=0).notnull().all())
    assert bool(radius.isel(solver_tolerance=1).isnull().all())
    assert sorted(p.name for p in out.glob("run-*.nc")) == ["run-0000.nc"]


def test_progress_is_a_bar_on_a_terminal_and_silent_elsewhere(monkeypatch):
    """tqdm writes its bar only to a terminal (the stream's isatty), and never with quiet."""
    import io

    from missions.sweep.runs import progress

    class Terminal(io.StringIO):
        def isatty(self):
            return True

    for stream, quiet, shown in ((Terminal(), False, True), (Terminal(), True, False),
                                 (io.StringIO(), False, False)):
        monkeypatch.setattr(sys, "stderr", stream)
        step = progress(2, quiet, "quick")
        step(True)
        step(False)
        assert ("2/2" in stream.getvalue()) == shown
        assert ("failed=1" in stream.getvalue()) == shown


def test_ctrl_c_keeps_the_finished_runs_and_exits_130(scene, tmp_path):
    """SIGINT to the process group, as a terminal's Ctrl-C, once the first run's file is
    written: the running run stops between steps, the queued one never starts, sweep.nc
    holds them all, and the exit code is the shell's 128 + SIGINT."""
    import os
    import signal
    import time

    out = tmp_path / "out"
    process = subprocess.Popen(
        [sys.executable, "-m", "missions.cli", "sweep", str(scene), "--set",
         'scene.output_interval="0.01 s"', "--over", "scene.duration=0.5 s|60 s|90 s",
         "--workers", "1", "-o", str(out), "--quiet"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True)
    try:
        while not (out / "run-0000.nc").exists() and process.poll() is None:
            time.sleep(0.2)
        os.killpg(process.pid, signal.SIGINT)
        _, stderr = process.communicate(timeout=300)
    finally:
        process.kill()
    assert process.returncode == 130, stderr
    assert stderr.strip().splitlines()[-1] == "missions: interrupted"
    ds = xr.open_dataset(out / "sweep.nc")
    assert ds.complete.values.tolist()[0] == 1 and ds.complete.values.tolist()[2] == 0
    assert str(ds.reason.values[2]) == "not run: the sweep was interrupted"
