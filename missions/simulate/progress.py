"""Progress of a run: a tqdm bar in simulated seconds, unless the user asked for
``--quiet`` (``progress=False`` in :func:`missions.run`).  On the command line the bar goes
to stderr and is drawn only when stderr is a terminal; in a Jupyter kernel (where stderr is
never a terminal) it is ``tqdm.auto``'s bar, an ipywidgets widget where ipywidgets is
installed (the ``notebooks`` extra), else text in the cell's output.  And its
interruption: Ctrl-C (SIGINT) or SIGTERM stop the run between two steps so that
what was computed is written (docs/faults.md)."""

from __future__ import annotations

import contextlib
import ctypes
import signal
import sys
import threading
from collections.abc import Callable, Iterator
from types import FrameType
from typing import Any, Protocol, TextIO


class Progress(Protocol):
    """What :func:`progress` yields."""

    def update_to(self, t: float) -> None:
        """Show the run at simulated time ``t`` (s)."""


class Guard(Protocol):
    """What :func:`interruptible` yields."""

    def check(self) -> None:
        """Raise :class:`Interrupted` if a stop signal came that Python did not see."""


class _Silent:
    """The no-op progress object used off a terminal or with ``--quiet``."""

    def update_to(self, t: float) -> None:
        """Ignore the simulated time ``t`` (s)."""


class _Bar:
    """A tqdm bar counting simulated seconds."""

    def __init__(self, bar: Any) -> None:    # a tqdm.tqdm (tqdm ships no type information)
        self._bar = bar

    def update_to(self, t: float) -> None:
        """Move the bar to simulated time ``t`` (s since the epoch)."""
        t = min(float(t), self._bar.total)
        if t > self._bar.n:
            self._bar.update(t - self._bar.n)


def in_jupyter_kernel() -> bool:
    """Whether this Python is a Jupyter kernel (an IPython shell with a ``kernel``: the
    notebook, JupyterLab, VS Code; not the terminal IPython).  IPython is not imported
    here: a kernel has imported it already."""
    ipython = sys.modules.get("IPython")
    shell = ipython.get_ipython() if ipython is not None else None
    return getattr(shell, "kernel", None) is not None


@contextlib.contextmanager
def progress(total_seconds: float, quiet: bool = False,
             stream: TextIO | None = None) -> Iterator[Progress]:
    """Context manager yielding an object with ``update_to(t)``.

    Parameters
    ----------
    total_seconds : float
        Simulated duration of the run, s.
    quiet : bool
        No bar at all.
    stream : file, optional
        Where the bar goes (default ``sys.stderr``); a bar is drawn only if
        ``stream.isatty()``, or, with the default stream, in a Jupyter kernel
        (:func:`in_jupyter_kernel`: then the bar is ``tqdm.auto``'s).
    """
    notebook = stream is None and in_jupyter_kernel()
    stream = sys.stderr if stream is None else stream
    if quiet or not (notebook or stream.isatty()):
        yield _Silent()
        return
    if notebook:
        from tqdm.auto import tqdm
    else:
        from tqdm import tqdm

    with tqdm(total=float(total_seconds), file=stream, unit="s", unit_scale=False,
              bar_format="{l_bar}{bar}| {n:.4g}/{total:.4g} s simulated [{elapsed}<{remaining}]",
              leave=False) as bar:
        yield _Bar(bar)


class Interrupted(Exception):
    """The run was stopped by a signal (SIGINT from Ctrl-C, or SIGTERM)."""

    def __init__(self, name: str) -> None:
        super().__init__(name)
        self.signal_name = name


#: The signals that stop a run, keeping what was computed.
STOP_SIGNALS = ("SIGINT", "SIGTERM")


def _rebound_sigint_count() -> ctypes.c_int | None:
    """REBOUND's own Ctrl-C counter (``reb_sigint``), if REBOUND is loaded; else None.

    REBOUND replaces the SIGINT handler while it integrates and counts the
    signals itself: a Ctrl-C during an orbit step lands there, not in Python.
    """
    rebound = sys.modules.get("rebound")
    if rebound is None:
        return None
    try:
        return ctypes.c_int.in_dll(rebound.clibrebound, "reb_sigint")
    except (AttributeError, ValueError):
        return None


class _Guard:
    """Raises :class:`Interrupted` on the stop signals; :meth:`check` between stops."""

    def __init__(self, handler: Callable[[int, FrameType | None], None]) -> None:
        self._handler = handler

    def check(self) -> None:
        """Re-assert the handler (REBOUND replaces it) and raise if REBOUND caught a Ctrl-C."""
        counter = _rebound_sigint_count()
        if counter is not None and counter.value > 0:
            counter.value = 0
            raise Interrupted("SIGINT")
        signal.signal(signal.SIGINT, self._handler)


class _Unguarded:
    def check(self) -> None:
        """Off the main thread signals cannot be handled: nothing to do."""


@contextlib.contextmanager
def interruptible() -> Iterator[Guard]:
    """Context manager: inside it SIGINT and SIGTERM raise :class:`Interrupted`;
    the previous handlers come back on exit.  Yields an object whose
    ``check()`` the run calls between stops."""
    if threading.current_thread() is not threading.main_thread():
        yield _Unguarded()
        return

    def handler(signum: int, frame: FrameType | None) -> None:
        raise Interrupted(signal.Signals(signum).name)

    numbers = [getattr(signal, name) for name in STOP_SIGNALS if hasattr(signal, name)]
    previous = {number: signal.getsignal(number) for number in numbers}
    for number in numbers:
        signal.signal(number, handler)
    try:
        yield _Guard(handler)
    finally:
        for number, old in previous.items():
            signal.signal(number, old if old is not None else signal.SIG_DFL)
