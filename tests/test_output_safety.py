"""Where and how files are written (missions/output/destination.py, docs/faults.md#output-files):
nothing but a regular file or a new name is replaced, a file that is not ours only with
--force, a folder means NAME.nc in it, a failed write is one line and leaves nothing, and
SIGINT/SIGTERM during a write wait for it (issue 20 §2–3).

The expected behaviours are those of POSIX rename(2) (it replaces any directory entry,
a device included, so the check must come first) and of signal(7) handlers."""

import errno
import os
import signal
import socket
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
from scenes import TINY

import missions
from missions.output import destination
from missions.output.dataset import write_dataset
from missions.output.destination import RefusedPath, WriteFailed


@pytest.fixture(scope="module")
def ours(tmp_path_factory):
    """A scene file and a dataset of it written by missions.run."""
    folder = tmp_path_factory.mktemp("ours")
    (folder / "tiny.toml").write_text(TINY)
    missions.run(folder / "tiny.toml", output=folder / "tiny.nc")
    return folder / "tiny.toml", folder / "tiny.nc"


def missions_cli(*args, cwd=None, script=None):
    """``python -m missions ARGS``, or ``python -c SCRIPT ARGS`` to patch first."""
    head = ["-c", script] if script else ["-m", "missions"]
    return subprocess.run([sys.executable, *head, *map(str, args)], capture_output=True,
                          text=True, cwd=cwd, timeout=300)


def one_line(result):
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in result.stderr, result.stderr
    return lines[0]


# ---------------------------------------------------------------- destinations

def _special(tmp_path, kind):
    """A non-regular file of ``kind`` in ``tmp_path``; returns (path, how to see it kept)."""
    path = tmp_path / kind
    if kind == "fifo":
        os.mkfifo(path)
        return path, lambda: path.is_fifo()
    if kind == "socket":
        sock = socket.socket(socket.AF_UNIX)
        sock.bind(str(path))
        return path, lambda: path.is_socket()
    if kind == "link-to-fifo":                    # as a link to /dev/null would be
        os.mkfifo(tmp_path / "target")
        path.symlink_to(tmp_path / "target")
        return path, lambda: path.is_symlink() and (tmp_path / "target").is_fifo()
    raise ValueError(kind)


@pytest.mark.parametrize("kind", ["fifo", "socket", "link-to-fifo"])
def test_a_non_regular_destination_is_refused_and_kept(tmp_path, kind):
    # rename(2) would have replaced it with a regular file (issue 20: -o /dev/null as root).
    path, kept = _special(tmp_path, kind)
    with pytest.raises(RefusedPath, match=r"is a (FIFO|socket|symbolic link); expected a "
                                          r"regular file or a new name"):
        destination.destination(path)
    assert kept()


def test_the_writer_itself_refuses_a_fifo(tmp_path, ours):
    # The last line of defence, for the sweep's datasets too: write_dataset checks again.
    path, kept = _special(tmp_path, "fifo")
    with pytest.raises(RefusedPath, match="is a FIFO"):
        write_dataset(xr.open_dataset(ours[1]).load(), path)
    assert kept() and sorted(p.name for p in tmp_path.iterdir()) == ["fifo"]


def test_the_cli_refuses_a_fifo_in_one_line_and_leaves_it(tmp_path, ours):
    path, kept = _special(tmp_path, "fifo")
    result = missions_cli("run", ours[0], "--quiet", "-o", path)
    assert result.returncode == 2
    assert one_line(result) == f"missions: {path}: is a FIFO; expected a regular file or a new name"
    assert kept()


def test_a_foreign_file_is_kept_unless_forced(tmp_path, ours):
    notes = tmp_path / "notes.txt"
    notes.write_text("my notes\n")
    with pytest.raises(RefusedPath, match="exists and is not a dataset written by missions; "
                                          "give --force"):
        destination.destination(notes)
    assert destination.destination(notes, force=True) == notes
    empty = tmp_path / "empty.nc"              # nothing to lose: accepted
    empty.touch()
    assert destination.destination(empty) == empty
    assert destination.destination(ours[1]) == ours[1]      # a dataset of ours: replaced


def test_run_keeps_a_foreign_file_and_force_replaces_it(tmp_path, ours):
    notes = tmp_path / "notes.nc"
    notes.write_text("my notes\n")
    refused = missions_cli("run", ours[0], "--quiet", "-o", notes)
    assert refused.returncode == 2 and "give --force" in one_line(refused)
    assert notes.read_text() == "my notes\n"
    forced = missions_cli("run", ours[0], "--quiet", "-o", notes, "--force")
    assert forced.returncode == 0, forced.stderr
    assert destination.is_dataset_of_ours(notes)


def test_a_folder_means_the_scene_name_inside_it(tmp_path):
    existing = tmp_path / "results"
    existing.mkdir()
    assert destination.destination(existing, folder_name="tiny.nc") == existing / "tiny.nc"
    # a trailing slash names a folder, created if its parent exists
    assert destination.destination(f"{tmp_path}/new/", folder_name="tiny.nc") == \
        tmp_path / "new" / "tiny.nc"
    assert (tmp_path / "new").is_dir()
    with pytest.raises(RefusedPath, match="does not exist"):
        destination.destination(f"{tmp_path}/no/such/", folder_name="tiny.nc")
    with pytest.raises(RefusedPath, match="names a folder; expected a file name"):
        destination.destination(f"{tmp_path}/report/")          # where a folder makes no sense


def test_run_into_a_new_folder_with_a_trailing_slash(tmp_path, ours):
    result = missions_cli("run", ours[0], "--quiet", "-o", "out/", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == "wrote out/tiny.nc"
    assert destination.is_dataset_of_ours(tmp_path / "out" / "tiny.nc")


def test_a_foreign_netcdf_is_not_ours(tmp_path, ours):
    foreign = tmp_path / "foreign.nc"
    xr.Dataset({"a": ("x", np.arange(3.0))}, attrs={"source": "another model"}).to_netcdf(foreign)
    assert not destination.is_dataset_of_ours(foreign) and destination.is_dataset_of_ours(ours[1])
    with pytest.raises(RefusedPath, match="netCDF file from another program"):
        destination.require_dataset(foreign)


# ---------------------------------------------------------------- failed writes

def _full_disk(self, path, *args, **kwargs):
    """A netCDF write that fills the disk: half a file, then ENOSPC."""
    Path(path).write_bytes(b"\x89HDF\r\n\x1a\n" + bytes(100))
    raise OSError(errno.ENOSPC, "No space left on device")


def test_a_full_disk_leaves_the_old_dataset_and_no_temporary(tmp_path, ours, monkeypatch):
    target = tmp_path / "run.nc"
    target.write_bytes(ours[1].read_bytes())
    before = target.read_bytes()
    dataset = xr.open_dataset(ours[1]).load()
    monkeypatch.setattr(xr.Dataset, "to_netcdf", _full_disk)
    with pytest.raises(WriteFailed) as caught:
        write_dataset(dataset, target)
    assert str(caught.value) == f"no space left on device writing {target}"
    assert target.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.nc"]


def test_hdf5s_full_disk_error_is_named_from_the_free_space(tmp_path, ours, monkeypatch):
    # netCDF4 reports a full disk as RuntimeError("NetCDF: HDF error"), without errno
    # (seen on a 200 kB tmpfs): the free space tells.
    dataset = xr.open_dataset(ours[1]).load()

    def hdf_error(self, path, *args, **kwargs):
        raise RuntimeError("NetCDF: HDF error")

    monkeypatch.setattr(xr.Dataset, "to_netcdf", hdf_error)
    with pytest.raises(WriteFailed, match=r"^cannot write .*run\.nc: NetCDF: HDF error$"):
        write_dataset(dataset, tmp_path / "run.nc")
    full = os.statvfs_result((4096, 4096, 100, 0, 0, 100, 0, 0, 0, 255))
    monkeypatch.setattr(os, "statvfs", lambda path: full)
    with pytest.raises(WriteFailed, match=r"^no space left on device writing .*run\.nc$"):
        write_dataset(dataset, tmp_path / "run.nc")
    assert not list(tmp_path.iterdir())


def test_any_exit_from_a_write_removes_the_temporary(tmp_path):
    def stopped(temporary):
        temporary.write_text("half")
        raise KeyboardInterrupt
    with pytest.raises(KeyboardInterrupt):
        destination.write_atomically(tmp_path / "out.txt", stopped)
    assert not list(tmp_path.iterdir())


PATCHED_RUN = r"""
import errno, os, signal, sys
import xarray as xr
from missions import api, cli
from missions.simulate import progress as progress_module
scene, out, during_run, during_write = sys.argv[1:5]
real_write, real_progress = xr.Dataset.to_netcdf, api.progress

def send(names):
    for name in filter(None, names.split(",")):
        os.kill(os.getpid(), getattr(signal, name))

failures = []

def to_netcdf(self, path, *args, **kwargs):
    if during_write == "ENOSPC" or (during_write == "ENOSPC-once" and not failures):
        failures.append(path)
        open(path, "wb").write(b"partial")
        raise OSError(errno.ENOSPC, "No space left on device")
    if during_write == "ENOSPC-once":
        return real_write(self, path, *args, **kwargs)
    send(during_write)                    # handled before the write goes on
    return real_write(self, path, *args, **kwargs)

class Bar:
    def __init__(self, bar): self.bar, self.sent = bar, False
    def update_to(self, t):
        if t >= 0.5 and not self.sent:
            self.sent = True
            send(during_run)
        self.bar.update_to(t)

import contextlib
@contextlib.contextmanager
def progress(total, quiet):
    with real_progress(total, quiet) as bar:
        yield Bar(bar)

xr.Dataset.to_netcdf, api.progress = to_netcdf, progress
sys.exit(cli.main(["run", scene, "-o", out, "--quiet"]))
"""


def test_a_full_disk_is_one_line_and_exit_1(tmp_path, ours):
    out = tmp_path / "run.nc"
    result = missions_cli(ours[0], out, "", "ENOSPC", script=PATCHED_RUN)
    assert result.returncode == 1
    assert one_line(result) == f"missions: no space left on device writing {out} " \
                               "(nothing was left there)"
    assert not list(tmp_path.iterdir())


@pytest.mark.parametrize("answer, returncode", [(b"\n", 0), (b"\x04", 1)],
                         ids=["enter-retries", "ctrl-d-gives-up"])
def test_on_a_terminal_a_full_disk_asks_and_retries(tmp_path, ours, answer, returncode):
    # The samples stay in memory: Enter writes them again once space is freed (here the
    # second write succeeds); Ctrl-D (end of input) gives up with the one line.
    import pty

    out = tmp_path / "run.nc"
    master, slave = pty.openpty()
    try:
        os.write(master, answer)                       # typed ahead: read by input()
        result = subprocess.run([sys.executable, "-c", PATCHED_RUN, str(ours[0]), str(out), "",
                                 "ENOSPC-once"], stdin=slave, capture_output=True, text=True,
                                timeout=300)
    finally:
        os.close(master)
        os.close(slave)
    assert result.returncode == returncode, result.stderr
    assert result.stderr.startswith(f"missions: no space left on device writing {out}; free "
                                    "some space and press Enter to try again")
    assert "Traceback" not in result.stderr
    if returncode == 0:
        assert result.stdout.strip() == f"wrote {out}"
        with xr.open_dataset(out) as ds:
            assert ds.attrs["complete"] == "true" and ds.sizes["time"] == 5
        assert sorted(p.name for p in tmp_path.iterdir()) == ["run.nc"]
    else:
        assert not list(tmp_path.iterdir())


@pytest.mark.parametrize("during_write", ["SIGINT", "SIGTERM", "SIGINT,SIGTERM,SIGINT"])
def test_a_signal_during_the_write_waits_for_it(tmp_path, ours, during_write):
    # Before: SIGINT raised KeyboardInterrupt inside the write (run lost), SIGTERM killed
    # the process mid-write.  Now the complete dataset is written, then exit 130.
    out = tmp_path / "run.nc"
    result = missions_cli(ours[0], out, "", during_write, script=PATCHED_RUN)
    assert result.returncode == 130, result.stderr
    first = during_write.split(",")[0]
    assert one_line(result) == f"missions: run of 'tiny' finished; {first} came while " \
                               f"writing and waited for it (dataset: {out})"
    with xr.open_dataset(out) as ds:
        assert ds.attrs["complete"] == "true" and ds.sizes["time"] == 5
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.nc"]


def test_a_second_ctrl_c_still_writes_the_partial_dataset(tmp_path, ours):
    # The first SIGINT stops the run at t = 0.5 s; the second, during the write, used to
    # raise KeyboardInterrupt there and lose the run ("missions: interrupted").
    out = tmp_path / "run.nc"
    result = missions_cli(ours[0], out, "SIGINT", "SIGINT", script=PATCHED_RUN)
    assert result.returncode == 130, result.stderr
    assert one_line(result).startswith("missions: run of 'tiny' interrupted at t = ")
    with xr.open_dataset(out, decode_times=False) as ds:
        assert ds.attrs["complete"] == f"false: interrupted at t = {ds.time.values[-1]:g} s"
        assert 1 <= ds.sizes["time"] < 5


def test_held_signals_are_noted_and_the_handlers_restored():
    before = signal.getsignal(signal.SIGINT)
    with destination.stop_signals_deferred() as held:
        with destination.stop_signals_deferred() as inner:    # nested: the same hold
            signal.raise_signal(signal.SIGINT)
        assert inner is held
    assert held.received == ["SIGINT"]
    assert signal.getsignal(signal.SIGINT) is before
