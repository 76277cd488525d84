"""Progress of a run on stderr: a tqdm bar in simulated seconds, shown only when
stderr is a terminal and the user did not ask for ``--quiet``."""

import contextlib
import sys


class _Silent:
    """The no-op progress object used off a terminal or with ``--quiet``."""

    def update_to(self, t):
        """Ignore the simulated time ``t`` (s)."""


class _Bar:
    """A tqdm bar counting simulated seconds."""

    def __init__(self, bar):
        self._bar = bar

    def update_to(self, t):
        """Move the bar to simulated time ``t`` (s since the epoch)."""
        t = min(float(t), self._bar.total)
        if t > self._bar.n:
            self._bar.update(t - self._bar.n)


@contextlib.contextmanager
def progress(total_seconds, quiet=False, stream=None):
    """Context manager yielding an object with ``update_to(t)``.

    Parameters
    ----------
    total_seconds : float
        Simulated duration of the run, s.
    quiet : bool
        No bar at all.
    stream : file, optional
        Where the bar goes (default ``sys.stderr``); a bar is drawn only if
        ``stream.isatty()``.
    """
    stream = sys.stderr if stream is None else stream
    if quiet or not stream.isatty():
        yield _Silent()
        return
    from tqdm import tqdm

    with tqdm(total=float(total_seconds), file=stream, unit="s", unit_scale=False,
              bar_format="{l_bar}{bar}| {n:.4g}/{total:.4g} s simulated [{elapsed}<{remaining}]",
              leave=False) as bar:
        yield _Bar(bar)
