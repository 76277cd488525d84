"""Physically impossible requests end a run plainly and lose nothing already computed.

A step that cannot converge makes ``missions run`` exit 1 with one line, and the dataset
holds every sample up to the failure with ``complete = "false: <reason>"``
(docs/datasets.md, README.md); a rupture the gas schedule causes, and an over-drawn gas
tank, are refused before the run (exit 2), and a rupture the scene accepts is recorded.
"""

import re
import subprocess
import sys

import pytest
import xarray as xr
from scenes import silicone_scene


def scenario(tmp_path, amount=1.0, structure_extra="", schedule_extra="", solver_extra=""):
    """A 2 x 2 x 2 silicone sheet inflated in 2 s to ``amount`` × its inflated gas mass."""
    path = tmp_path / "small.toml"
    path.write_text(silicone_scene(
        "small", "4 s", (2, 2, 2), output_interval="0.25 s",
        structure=f'rupture_radius = "25 cm"\nstop_on_rupture = true\n{structure_extra}',
        rest=f'[[schedule]]\nkind = "inflate"\nduration = "2 s"\namount = {amount}\n'
             f'{schedule_extra}\n\n[solver]\nstep = "1 ms"\n{solver_extra}'))
    return path


def missions(*args):
    return subprocess.run([sys.executable, "-m", "missions.cli", *args], capture_output=True,
                          text=True, timeout=300)


def test_a_rupture_the_schedule_causes_is_refused_before_the_run(tmp_path):
    # 6 × the inflated gas mass: r = 15 cm · 6^(1/3) = 27.3 cm > r_max = 25 cm.  The
    # radius passes 25 cm when the mass reaches (25/15)^3 = 4.63 of the inflated mass,
    # i.e. at t = 2 s · 4.63/6 = 1.543 s of the linear ramp.  The cell's radius follows its
    # gas alone, so check foresees it (issue 20: check refuses what the run would) with the
    # cell, the time and the gas mass, and nothing is written.  (The run used to stop there
    # with a partial dataset.)
    out = tmp_path / "small.nc"
    done = missions("run", str(scenario(tmp_path, amount=6.0)), "-o", str(out), "--quiet")
    assert done.returncode == 2
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and "schedule[0].amount" in lines[0], done.stderr
    found = re.search(r"passes rupture_radius = 0\.25 m at t = ([0-9.]+) s", lines[0])
    assert found and float(found.group(1)) == pytest.approx(2.0 * (25 / 15) ** 3 / 6.0, abs=1e-3)
    assert not out.exists()


def test_a_step_that_cannot_converge_fails_plainly(tmp_path):
    # One Newton iteration with a tolerance far below round-off never converges: the
    # step shrinks to min_step and the run stops with IntegrationFailed.
    path = scenario(tmp_path, solver_extra='newton_max_iter = 1\nnewton_tol = 1e-12\n'
                                          'tolerance = "1 nm"\nmin_step = "0.1 ms"')
    out = tmp_path / "diverged.nc"
    done = missions("run", str(path), "-o", str(out), "--quiet")
    assert done.returncode == 1 and "integration failed" in done.stderr
    assert "Traceback" not in done.stderr
    ds = xr.open_dataset(out, decode_times=False)
    assert ds.attrs["complete"].startswith("false: integration failed")
    assert ds.sizes["time"] >= 1          # the initial state at least


def test_an_overdrawn_tank_is_refused_before_the_run(tmp_path):
    path = scenario(tmp_path, structure_extra='tank_mass = "1 ug"',
                    schedule_extra='\n[[schedule]]\nkind = "pump"\nfrom = "tank"\nto = "cells"\n'
                                   'start = "2 s"\nduration = "1 s"\namount = 0.5')
    # It used to compute the inflation and stop at t = 2 s with exit 1 (issue 10): the
    # tank's budget is known before the run, so check and run refuse it with exit 2.
    out = tmp_path / "tank.nc"
    for command in (("check", str(path)), ("run", str(path), "-o", str(out), "--quiet")):
        done = missions(*command)
        assert done.returncode == 2, done.stderr
        line = done.stderr.strip()
        assert "\n" not in line and str(path) in line and "schedule[1].amount" in line
        assert "structure.tank_mass = 1e-09 kg" in line
    assert not out.exists()


def test_a_bad_field_names_file_field_and_expectation(tmp_path):
    path = scenario(tmp_path, structure_extra='wall_thickness_typo = "1 mm"')
    done = missions("check", str(path))
    assert done.returncode == 2
    line = done.stderr.strip()
    assert str(path) in line and "structure.wall_thickness_typo" in line and "\n" not in line


def run_in_a_terminal_until_it_steps(args, timeout=300.0):
    """Start ``args`` with stderr on a pseudo-terminal, as a person at a terminal would,
    and return ``(process, master_fd, text_so_far)`` once the progress bar shows a
    simulated time above zero: the run is then past its set-up (imports, the first
    compilation of the kernels on a fresh clone) and inside its time loop."""
    import fcntl
    import os
    import pty
    import select
    import struct
    import termios
    import time

    master, slave = pty.openpty()
    # A terminal of 24 rows and 100 columns: tqdm draws nothing on a window of size 0.
    fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", 24, 100, 0, 0))
    process = subprocess.Popen(args, stderr=slave, stdout=subprocess.DEVNULL)
    os.close(slave)
    text, deadline = "", time.monotonic() + timeout
    stepping = re.compile(r"\| *([0-9.eE+-]+)/[0-9.eE+-]+ s simulated")
    try:
        while not any(float(n) > 0 for n in stepping.findall(text)):
            assert time.monotonic() < deadline, f"no progress in {timeout:g} s: {text!r}"
            assert process.poll() is None, f"the run ended before it was signalled: {text!r}"
            if select.select([master], [], [], 1.0)[0]:
                text += os.read(master, 65536).decode(errors="replace")
    except BaseException:              # a failed wait leaves no run behind
        process.kill()
        process.wait()
        os.close(master)
        raise
    return process, master, text


def read_to_the_end(master, process, timeout=120.0):
    """The rest of what the process writes to the pseudo-terminal ``master`` until it
    exits, and its exit code; after ``timeout`` s the process is killed and the test
    fails.  The terminal is closed afterwards."""
    import os
    import select
    import time

    chunks, deadline = [], time.monotonic() + timeout
    try:
        while time.monotonic() < deadline:
            if not select.select([master], [], [], 1.0)[0]:
                continue
            try:
                chunk = os.read(master, 65536)
            except OSError:                # EIO: the process closed its end
                break
            if not chunk:
                break
            chunks.append(chunk.decode(errors="replace"))
        else:
            process.kill()
        return "".join(chunks), process.wait(timeout=timeout)
    finally:
        os.close(master)


@pytest.mark.parametrize("scene, overrides, signal_name", [
    # REBOUND installs its own SIGINT handler while it integrates the orbit: the run
    # used to ignore Ctrl-C and go to the end.
    ("apophis_flyby", (), "SIGINT"),
    # A structure-only run used to print "interrupted" and write nothing.
    ("inflate_sheet", ("scene.duration=1e5 s", "solver.adaptive=false"), "SIGTERM"),
], ids=["orbit-sigint", "structure-sigterm"])
def test_a_signal_writes_the_partial_dataset_and_exits_130(tmp_path, scene, overrides,
                                                          signal_name):
    # The signal is sent once the progress bar has moved, not after a fixed sleep: on a
    # fresh clone the first compilation of the kernels took longer than the 8 s the test
    # used to wait, and the signal landed in the set-up ("missions: interrupted").
    import signal

    out = tmp_path / "stopped.nc"
    args = [sys.executable, "-m", "missions.cli", "run", scene, "-o", str(out),
            *(a for o in overrides for a in ("--set", o))]
    process, master, _ = run_in_a_terminal_until_it_steps(args)
    process.send_signal(getattr(signal, signal_name))
    rest, returncode = read_to_the_end(master, process)
    assert returncode == 130, rest
    lines = [line.strip() for line in re.split(r"[\r\n]+", rest) if line.strip()]
    assert "Traceback" not in rest and [line for line in lines if "missions:" in line] == [
        lines[-1]] and f"missions: run of {scene!r} interrupted at t = " in lines[-1], rest
    ds = xr.open_dataset(out, decode_times=False)
    assert ds.attrs["complete"] == f"false: interrupted at t = {ds.time.values[-1]:g} s"
    assert ds.sizes["time"] >= 1


def rupture_scene(tmp_path, structure_extra=""):
    """The 2 x 2 x 2 sheet inflated to 6 × its gas mass (radius 27.3 cm > r_max = 25 cm),
    ``stop_on_rupture`` left at its default unless ``structure_extra`` sets it."""
    path = tmp_path / "burst.toml"
    path.write_text(silicone_scene(
        "burst", "4 s", (2, 2, 2), output_interval="0.25 s",
        structure=f'rupture_radius = "25 cm"\n{structure_extra}',
        rest='[[schedule]]\nkind = "inflate"\nduration = "2 s"\namount = 6.0\n\n'
             '[solver]\nstep = "1 ms"\n'))
    return path


def test_a_rupture_is_refused_by_default(tmp_path):
    # It used to pass silently (exit 0, complete = "true"), then stopped the run at the
    # rupture; now check foresees it from the gas schedule (stop_on_rupture defaults to
    # true): one line, exit 2, nothing written.
    out = tmp_path / "burst.nc"
    done = missions("run", str(rupture_scene(tmp_path)), "-o", str(out), "--quiet")
    assert done.returncode == 2 and "passes rupture_radius" in done.stderr, done.stderr
    assert len(done.stderr.strip().splitlines()) == 1 and not out.exists()


def test_a_rupture_the_scene_accepts_is_recorded_and_reported(tmp_path):
    # All 8 cells get the same gas: a free sphere would pass r_max = 25 cm at
    # t = (25/15)^3 / 6 × 2 s = 1.54 s of the linear ramp; the lattice cell's wall lags
    # the gas (measured 1.69 s), within one output interval (0.25 s) as in the test above.
    out = tmp_path / "burst.nc"
    done = missions("run", str(rupture_scene(tmp_path, "stop_on_rupture = false")), "-o",
                    str(out), "--quiet")
    assert done.returncode == 0, done.stderr
    assert "warning:" in done.stderr and "rupture event" in done.stderr
    ds = xr.open_dataset(out, decode_times=False)
    assert ds.attrs["complete"] == "true"
    assert int(ds.rupture_count) == ds.sizes["rupture"] >= 1
    assert ds.rupture_time.values[0] == pytest.approx(1.54, abs=0.25)
    assert ds.rupture_cells.values[0].sum() == 8


def test_a_fixed_step_run_keeps_its_last_sample(tmp_path):
    # 30 s at a fixed 5 ms step, sampled every 0.1 s: the round-off of 6000 steps left
    # the integrator at 30 s - O(1e-11) s, and the dataset ended at 29.9 s with
    # complete = "true".  Now 301 samples, 0.1 s apart, the last at 30 s.
    # One cell instead of the base scene's 18: a fixed step's time arithmetic does not
    # depend on the structure (the run still ends at 30 s - 2.8e-12 s, measured), and the
    # 6000 steps take 7 s of CPU instead of over 100 s, which on a loaded machine ran past
    # the 300 s hang guard (docs/testing.md).
    from scenes import BASE

    path = tmp_path / "base.toml"
    path.write_text(BASE)
    out = tmp_path / "fixed.nc"
    done = missions("run", str(path), "-o", str(out), "--quiet", "--set", "structure.cells=[1, 1, 1]",
                    "--set", "scene.duration=30 s",
                    "--set", "solver.step=5 ms", "--set", "solver.adaptive=false",
                    "--set", "scene.output_interval=0.1 s")
    assert done.returncode == 0, done.stderr
    ds = xr.open_dataset(out, decode_times=False)
    assert ds.attrs["complete"] == "true"
    assert ds.sizes["time"] == 301 and ds.time.values[-1] == 30.0
    assert ds.time.diff("time").values == pytest.approx(0.1, rel=1e-9)


ADAPTIVE = 'adaptive = true\ntolerance = "1 mm"\nstep = "1 ms"\n'
FIXED = 'adaptive = false\nstep = "1 ms"\n'


def impact_scene(tmp_path, impulse="1000 N s", duration="2 s", interval="0.1 s",
                 solver=ADAPTIVE):
    """One inflated silicone cell (8 nodes of 36 g: wall 1030 kg/m3 · 4π (15 cm)² · 1 mm
    = 0.291 kg, an eighth each) hit on node 0 at t = 0.5 s."""
    path = tmp_path / "impact.toml"
    path.write_text(silicone_scene(
        "impact", duration, (1, 1, 1), initial="inflated", output_interval=interval,
        rest=f'[[schedule]]\nkind = "impact"\nstart = "0.5 s"\nnode = 0\n'
             f'impulse = ["{impulse}", 0, 0]\n\n[solver]\n{solver}'))
    return path


def test_a_huge_impulse_stops_at_the_scaled_minimum_step(tmp_path):
    # 1000 N s on 36 g is Δv = 2.8e4 m/s, 700 × the wall's bar wave speed √(E/ρ) =
    # √(1.5 MPa / 1030 kg/m3) = 38 m/s.  With the old fixed minimum step (1e-8 s) the step
    # halved to ~5 µs and the run crawled for minutes with no output; the minimum is now
    # 1e-3 of the shortest element wave-transit time, and the run stops at the impact.
    out = tmp_path / "impact.nc"
    done = missions("run", str(impact_scene(tmp_path)), "-o", str(out), "--quiet")
    assert done.returncode == 1, done.stderr
    line = done.stderr.strip()
    assert "\n" not in line and "Traceback" not in line
    assert "integration failed after t = 0.5" in line and "minimum step" in line
    ds = xr.open_dataset(out, decode_times=False)
    assert ds.attrs["complete"].startswith("false: integration failed after t = 0.5")
    assert ds.time.values[-1] == pytest.approx(0.5)      # every sample before the impact
    assert ds.sizes["time"] == 6


def run_in_process(path, tmp_path, **kwargs):
    from missions.api import run_scene
    from missions.scenario.loading import load_scene

    out = tmp_path / "run.nc"
    result = run_scene(load_scene(path), out, quiet=True, **kwargs)
    return result, xr.open_dataset(out, decode_times=False)


def test_the_step_budget_stops_with_the_step_and_time_reached(tmp_path, monkeypatch):
    # 250 fixed 1 ms steps with the budget lowered to 250 attempts: the run stops at
    # t = 0.25 s (the samples at 0, 0.1 and 0.2 s kept), naming the budget and the step.
    import missions.simulate.simulation as simulation

    monkeypatch.setattr(simulation, "MAX_STEP_ATTEMPTS", 250)
    result, ds = run_in_process(impact_scene(tmp_path, impulse="1 mN s", solver=FIXED),
                                tmp_path)
    assert not result.complete
    assert result.reason == ("integration failed after t = 0.25 s: step limit reached: 250 "
                             "step attempts, the last step 0.001 s")
    assert ds.attrs["complete"] == f"false: {result.reason}"
    assert result.statistics["steps"] == 250
    assert ds.time.values.tolist() == pytest.approx([0.0, 0.1, 0.2])


def test_a_wall_time_limit_stops_between_steps(tmp_path):
    # A limit of 0 s is passed at the first report: the stop is deterministic.
    result, ds = run_in_process(impact_scene(tmp_path, impulse="1 mN s"), tmp_path,
                                max_wall_time=0.0)
    assert not result.complete
    assert result.reason.startswith("wall-time limit of 0 s reached at t = ")
    assert ", step " in result.reason
    assert ds.attrs["complete"] == f"false: {result.reason}" and ds.sizes["time"] >= 1


def test_the_cli_wall_time_limit_keeps_the_dataset_and_exits_1(tmp_path):
    # --max-wall-time "1 us" is passed at the first progress report (a step takes far
    # longer; 0 s is refused as absurd): the stop is deterministic, the dataset is written
    # and marked incomplete (docs/faults.md).
    out = tmp_path / "impact.nc"
    done = missions("run", str(impact_scene(tmp_path, impulse="1 mN s")), "-o", str(out),
                    "--quiet", "--max-wall-time", "1 us")
    assert done.returncode == 1, done.stderr
    line = done.stderr.strip()
    assert "\n" not in line and "ended early: wall-time limit of 1e-06 s reached at t = " in line
    ds = xr.open_dataset(out, decode_times=False)
    assert ds.attrs["complete"].startswith("false: wall-time limit of 1e-06 s") and ds.sizes["time"] >= 1
    bad = missions("run", str(impact_scene(tmp_path)), "--max-wall-time", "ten")
    assert bad.returncode == 2 and "--max-wall-time" in bad.stderr and "\n" not in bad.stderr.strip()


def test_progress_moves_between_output_times(tmp_path, monkeypatch):
    # One output time (the end, 1 s) and a fixed 1 ms step: 1000 steps in two segments
    # (the impact at 0.5 s is a stop).  The progress callback used to be called at the
    # two stops only; now after the steps too.
    import missions.simulate.simulation as simulation
    from missions.output.dataset import Recorder
    from missions.scenario.loading import load_scene

    monkeypatch.setattr(simulation, "PROGRESS_EVERY", 0.0)
    path = impact_scene(tmp_path, impulse="1 mN s", duration="1 s", interval="1 s",
                        solver=FIXED)
    sim = simulation.StructureSimulation(load_scene(path))
    seen = []
    sim.run(Recorder(), seen.append)
    assert len(seen) >= 1000 and seen == sorted(seen)
    assert len([t for t in seen if 0.001 < t < 0.499]) >= 490
    assert seen[-1] == pytest.approx(1.0)


def radial_fall(tmp_path, duration):
    """The leo_single_cell cell (12 cm Mylar, 0.24 m cube) let go at rest 100 km above the
    Earth's equatorial radius: a purely radial trajectory, sampled every 10 s."""
    from missions.scenario.files import builtin_path

    text = builtin_path("leo_single_cell").read_text()
    text = text.replace('circular_radius = "6771 km"',
                        'position = ["6478.137 km", 0, 0]\nvelocity = [0, 0, 0]')
    text = text.replace('duration = "5544.86 s"', f'duration = "{duration}"')
    text = text.replace('output_interval = "60 s"', 'output_interval = "10 s"')
    path = tmp_path / "fall.toml"
    path.write_text(text)
    return path


def test_a_radial_trajectory_warns_that_its_rsw_variables_are_nan(tmp_path):
    # r ∥ v: the RSW axes (R = r/|r|, W ∥ r × v) are undefined, and com_deviation and
    # attitude_rsw_angles were all NaN without a word.
    out = tmp_path / "fall.nc"
    done = missions("run", str(radial_fall(tmp_path, "60 s")), "-o", str(out), "--quiet")
    assert done.returncode == 0, done.stderr
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("missions: warning: the RSW axes are "
                                                   "undefined")
    assert "7 sample(s), the first at t = 0 s" in lines[0]
    ds = xr.open_dataset(out, decode_times=False)
    assert ds.attrs["complete"] == "true"
    assert "com_deviation and attitude_rsw_angles are NaN" in ds.attrs["warnings"]
    assert ds.com_deviation.isnull().all() and ds.attitude_rsw_angles.isnull().all()


def test_a_run_that_fails_mid_way_keeps_every_sample_before_the_fault(tmp_path):
    # The same fall hits the surface.  Radial Kepler fall time from r0 = 6478.137 km to
    # R = 6378.137 km (μ = 3.986004418e14 m³/s², WGS-84): t = √(r0³/2μ)·(√(x(1-x)) +
    # arccos √x), x = R/r0, = 144.8 s; the lowest node is 0.12 m below the COM (negligible).
    import math

    mu, r0, radius = 3.986004418e14, 6478137.0, 6378137.0
    x = radius / r0
    t_fall = math.sqrt(r0 ** 3 / (2 * mu)) * (math.sqrt(x * (1 - x)) + math.acos(math.sqrt(x)))
    out = tmp_path / "fall.nc"
    done = missions("run", str(radial_fall(tmp_path, "300 s")), "-o", str(out), "--quiet")
    assert done.returncode == 1, done.stderr
    assert "Traceback" not in done.stderr
    ds = xr.open_dataset(out, decode_times=False)
    assert ds.attrs["complete"].startswith("false: node ")
    hit = float(ds.attrs["complete"].split("t ≈ ")[1].split(" s")[0])
    assert hit == pytest.approx(t_fall, abs=1.0)          # linear in the 10 s coupling step
    assert ds.time.values.tolist() == pytest.approx([10.0 * k for k in range(16)])


def test_the_in_memory_run_carries_the_rsw_warning(tmp_path, capsys):
    # missions.run() returns the dataset without writing it: the attribute is set there too.
    import missions.api

    ds = missions.api.run(radial_fall(tmp_path, "20 s"))
    assert ds.attrs["complete"] == "true"
    assert "3 sample(s), the first at t = 0 s" in ds.attrs["warnings"]
    assert capsys.readouterr().err.startswith("missions: warning: the RSW axes are undefined")
