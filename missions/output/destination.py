"""Where the commands write, and how (docs/faults.md#output-files).

A destination (``missions run -o``, ``report -o``, ``export --vtk``, a scenario's
``[output] path``) is checked before anything is computed:

- it must be a regular file or a new name: a directory, a device (``/dev/null``), a FIFO,
  a socket or a symbolic link is refused, since the final rename would replace it;
- an existing file is overwritten only if it is empty or one of ours (a dataset whose
  ``source`` attribute names this program, a report we wrote), else only with ``--force``;
- for ``missions run``, a name ending in ``/`` or naming an existing folder means
  ``NAME.nc`` inside that folder (created if its parent exists), as ``cp FILE DIR/``.

Every file is written into a temporary file in the target's own folder and renamed over
the target (:func:`write_atomically`): the target is never half-written, the temporary
file is removed on every exit path, and SIGINT/SIGTERM arriving during the write are held
until it ends (:func:`stop_signals_deferred`).  A failed write (a full disk, an I/O error)
is one line, :class:`WriteFailed`.
"""

from __future__ import annotations

import contextlib
import errno
import os
import signal
import stat
import tempfile
import threading
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from types import FrameType

from missions import DISTRIBUTION

#: First bytes of the files netCDF4 writes: HDF5 (netCDF-4) and the classic formats.
NETCDF_SIGNATURES = (b"\x89HDF\r\n\x1a\n", b"CDF\x01", b"CDF\x02", b"CDF\x05")
#: First bytes of a PNG image (ISO/IEC 15948 section 5.2).
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
#: The signals a run stops on (missions.simulate.progress) and a write holds back.
STOP_SIGNALS = ("SIGINT", "SIGTERM")
#: Free space (bytes) under which a failed write is reported as a full disk: HDF5 reports
#: ENOSPC as "NetCDF: HDF error" without the errno.
FULL_DISK_BYTES = 1 << 20


class RefusedPath(ValueError):
    """A file the command will not read or write: ``str()`` is one line ``"PATH: why"``."""

    def __init__(self, path: str | os.PathLike[str], message: str) -> None:
        self.path, self.message = str(path), " ".join(message.split())
        super().__init__(f"{self.path}: {self.message}")


class WriteFailed(Exception):
    """Writing ``path`` failed mid-way; nothing was left there.  ``str()`` is one line:
    ``"no space left on device writing PATH"`` or ``"cannot write PATH: <error>"``.
    ``kept`` is set by the caller to what it still holds in memory (the run's dataset)."""

    def __init__(self, path: str | os.PathLike[str], error: BaseException) -> None:
        self.path, self.error = str(path), error
        self.kept: object | None = None
        folder = Path(path).parent
        try:
            usage = os.statvfs(folder)
            full = usage.f_bavail * usage.f_frsize < FULL_DISK_BYTES
        except OSError:
            full = False
        if getattr(error, "errno", None) in (errno.ENOSPC, errno.EDQUOT) or full:
            text = f"no space left on device writing {path}"
        else:
            reason = getattr(error, "strerror", None) or str(error) or type(error).__name__
            text = f"cannot write {path}: {reason}"
        super().__init__(text)


def _has_signature(path: Path) -> bool:
    with open(path, "rb") as handle:
        head = handle.read(8)
    return any(head.startswith(s) for s in NETCDF_SIGNATURES)


def dataset_source(path: str | os.PathLike[str]) -> str | None:
    """The global ``source`` attribute of the netCDF file ``path`` ('' if it has none);
    None if ``path`` is not a netCDF/HDF5 file."""
    path = Path(path)
    if not _has_signature(path):
        return None
    import netCDF4

    try:
        with netCDF4.Dataset(path, "r") as dataset:
            return str(getattr(dataset, "source", ""))
    except OSError:
        return None


def is_dataset_of_ours(path: str | os.PathLike[str]) -> bool:
    """Whether ``path`` is a netCDF file this program wrote: its ``source`` attribute is
    ``"cellular-inflatables <version>"`` (missions.output.dataset.SOURCE)."""
    source = dataset_source(path)
    return source is not None and source.startswith(DISTRIBUTION + " ")


def require_dataset(path: str | os.PathLike[str]) -> None:
    """Refuse (:class:`RefusedPath`) an input that is not a dataset written by ``missions``:
    missing, not netCDF, or a netCDF file of another program."""
    if not Path(path).is_file():
        raise RefusedPath(path, "no such dataset (expected a .nc file written by missions run)")
    source = dataset_source(path)
    if source is None:
        raise RefusedPath(path, "is not a netCDF file (expected a dataset written by "
                          "missions run)")
    if not source.startswith(DISTRIBUTION + " "):
        found = f"source = {source[:60]!r}" if source else "no source attribute"
        raise RefusedPath(path, f"is a netCDF file from another program ({found}); expected a "
                          f"dataset written by missions run (source = '{DISTRIBUTION} ...')")


def is_report_of_ours(path: str | os.PathLike[str]) -> bool:
    """Whether ``path`` is a report ``missions report`` wrote: Markdown beginning
    ``# Run report``, or HTML naming this program as its generator."""
    with open(path, "rb") as handle:
        head = handle.read(4096).decode("utf-8", "replace")
    return head.startswith("# Run report\n") or (
        head.startswith("<!DOCTYPE html>") and f'content="{DISTRIBUTION}' in head)


def _kind(mode: int) -> str | None:
    """What a non-regular file is, in a word; None for a regular file."""
    for test, word in ((stat.S_ISLNK, "a symbolic link"), (stat.S_ISDIR, "a directory"),
                       (stat.S_ISCHR, "a device"), (stat.S_ISBLK, "a device"),
                       (stat.S_ISFIFO, "a FIFO"), (stat.S_ISSOCK, "a socket")):
        if test(mode):
            return word
    return None if stat.S_ISREG(mode) else "not a regular file"


def check_replaceable(path: str | os.PathLike[str]) -> None:
    """Refuse a ``path`` that exists and is not a regular file: renaming a file over it
    would replace a device, a FIFO, a directory or a link (not what it points to)."""
    try:
        mode = os.lstat(path).st_mode
    except FileNotFoundError:
        return
    kind = _kind(mode)
    if kind is not None:
        raise RefusedPath(path, f"is {kind}; expected a regular file or a new name")


def destination(path: str | os.PathLike[str], *, force: bool = False,
                recognise: Callable[[Path], bool] = is_dataset_of_ours,
                folder_name: str | None = None, what: str = "a dataset written by missions") -> Path:
    """The file a command may write for the user's ``path``, checked (module docstring).

    ``folder_name`` (``"NAME.nc"``) makes a folder path (an existing folder, or a name
    ending in ``/``) mean that file inside it; the folder is created if its parent exists.
    An existing file is accepted if empty, if ``recognise(file)`` or with ``force``;
    ``what`` names the files recognised, for the message.  Raises :class:`RefusedPath`.
    """
    text = os.fspath(path)
    target = Path(text)
    ends_in_folder = text.endswith(("/", os.sep))
    if folder_name is not None and (ends_in_folder or (target.is_dir() and not target.is_symlink())):
        if not target.is_dir():
            if not target.parent.is_dir():
                raise RefusedPath(path, f"the folder {target.parent.resolve()} does not exist")
            try:
                target.mkdir()
            except OSError as error:
                raise RefusedPath(path, f"cannot create the folder: {error.strerror}") from None
        target = target / folder_name
    elif ends_in_folder:
        raise RefusedPath(path, "names a folder; expected a file name")
    check_replaceable(target)
    folder = target.parent.resolve()
    if not folder.is_dir():
        raise RefusedPath(target, f"the folder {folder} does not exist")
    if target.exists() and target.stat().st_size and not force and not recognise(target):
        raise RefusedPath(target, f"exists and is not {what}; give --force to overwrite it, "
                          "or another name")
    try:                                  # a real write: also a read-only file system
        with tempfile.TemporaryFile(dir=folder):
            pass
        if target.exists() and not os.access(target, os.W_OK):
            raise PermissionError(errno.EACCES, "permission denied")
    except OSError as error:
        raise RefusedPath(target, f"cannot write in {folder}: {error.strerror or error}") from None
    return target


def study_destinations(output: str | os.PathLike[str], force: bool = False,
                       table_header: str | None = None) -> None:
    """Check, before a study runs, its ``-o`` (a dataset of ours, or with ``table_header`` a
    CSV table whose first line it is) and the ``.png`` plot written beside it."""
    def is_table(path: Path) -> bool:
        with open(path, encoding="utf-8", errors="replace") as handle:
            return table_header is not None and handle.readline().strip() == table_header

    def is_png(path: Path) -> bool:
        with open(path, "rb") as handle:
            return handle.read(8) == PNG_SIGNATURE

    table = table_header is not None and os.fspath(output).endswith(".csv")
    destination(output, force=force, recognise=is_table if table else is_dataset_of_ours,
                what="a table written by missions" if table else "a dataset written by missions")
    destination(Path(output).with_suffix(".png"), force=force, recognise=is_png,
                what="a PNG image")


@dataclass
class Deferred:
    """The stop signals that arrived while they were held (names, in order)."""

    received: list[str] = field(default_factory=list)


_held: Deferred | None = None


@contextlib.contextmanager
def stop_signals_deferred() -> Iterator[Deferred]:
    """Hold SIGINT and SIGTERM: inside, they are only noted in the yielded
    :class:`Deferred`; the previous handlers come back on exit.  Nested uses share the
    outer one.  Off the main thread (where Python cannot handle signals) nothing changes."""
    global _held
    if _held is not None or threading.current_thread() is not threading.main_thread():
        yield _held or Deferred()
        return
    held = Deferred()

    def note(signum: int, frame: FrameType | None) -> None:
        held.received.append(signal.Signals(signum).name)

    numbers = [getattr(signal, name) for name in STOP_SIGNALS if hasattr(signal, name)]
    previous = {number: signal.getsignal(number) for number in numbers}
    for number in numbers:
        signal.signal(number, note)
    _held = held
    try:
        yield held
    finally:
        _held = None
        for number, old in previous.items():
            signal.signal(number, old if old is not None else signal.SIG_DFL)


def write_atomically(path: str | os.PathLike[str], write: Callable[[Path], object]) -> Path:
    """Call ``write(temporary)`` on a new file in ``path``'s folder, then rename it over
    ``path`` (POSIX rename(2) is atomic), with the stop signals held.  The temporary file
    is removed on every exit path; an ``OSError`` or the ``RuntimeError`` of netCDF4/HDF5
    while writing raises :class:`WriteFailed`.  Returns ``path``."""
    path = Path(path)
    check_replaceable(path)
    with stop_signals_deferred():
        handle, name = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
        os.close(handle)
        temporary = Path(name)
        try:
            umask = os.umask(0)
            os.umask(umask)
            os.chmod(temporary, 0o666 & ~umask)  # mkstemp makes 0600; a plain file is 0666 - umask
            try:
                write(temporary)
            except (OSError, RuntimeError) as error:
                raise WriteFailed(path, error) from None
            check_replaceable(path)
            os.replace(temporary, path)
        finally:
            temporary.unlink(missing_ok=True)
    return path


def write_text(path: str | os.PathLike[str], text: str) -> Path:
    """Write ``text`` (UTF-8) to ``path`` through :func:`write_atomically`."""
    return write_atomically(path, lambda temporary: temporary.write_text(text, encoding="utf-8"))
