"""The run's progress bar (missions/simulate/progress.py): on the command line it is drawn on
stderr only when stderr is a terminal (tests/test_cli.py checks an explicit stream); in a
Jupyter kernel, where stderr is never a terminal, ``missions.run(..., progress=True)`` shows
``tqdm.auto``'s bar (issue 23 §3: it used to be silent there)."""

import sys
import types

import pytest
from helpers import RecordingStream

from missions.simulate import progress as progress_module


def _walk(bar):
    for t in (0.0, 5.0, 10.0):
        bar.update_to(t)


def _fake_ipython(monkeypatch, kernel):
    """An ``IPython`` module whose shell has a kernel (Jupyter) or none (terminal IPython)."""
    shell = types.SimpleNamespace(kernel=object() if kernel else None)
    monkeypatch.setitem(sys.modules, "IPython",
                        types.SimpleNamespace(get_ipython=lambda: shell))


@pytest.mark.parametrize("tty, drawn", [(True, True), (False, False)])
def test_off_a_kernel_the_default_stream_draws_only_on_a_terminal(monkeypatch, tty, drawn):
    # The CLI's behaviour, unchanged: stderr piped to a file or CI log -> no bar at all.
    monkeypatch.delitem(sys.modules, "IPython", raising=False)
    stream = RecordingStream(tty)
    monkeypatch.setattr(sys, "stderr", stream)
    with progress_module.progress(10.0) as bar:
        _walk(bar)
    assert ("/10 s simulated" in stream.text) == drawn


def test_terminal_ipython_is_not_a_kernel(monkeypatch):
    _fake_ipython(monkeypatch, kernel=False)
    assert progress_module.in_jupyter_kernel() is False
    stream = RecordingStream(False)
    monkeypatch.setattr(sys, "stderr", stream)
    with progress_module.progress(10.0) as bar:
        _walk(bar)
    assert stream.text == ""


@pytest.mark.parametrize("quiet, drawn", [(False, True), (True, False)])
def test_in_a_kernel_the_bar_is_drawn_although_stderr_is_no_terminal(monkeypatch, quiet, drawn):
    # tqdm.auto falls back to the text bar here (no ipykernel.zmqshell loaded), on stderr.
    _fake_ipython(monkeypatch, kernel=True)
    assert progress_module.in_jupyter_kernel() is True
    stream = RecordingStream(False)
    monkeypatch.setattr(sys, "stderr", stream)
    with progress_module.progress(10.0, quiet) as bar:
        _walk(bar)
    assert ("/10 s simulated" in stream.text) == drawn


def test_a_real_kernel_shows_the_bar_of_missions_run(tmp_path):
    """Executed by nbclient: the cell's outputs hold the bar, an ipywidgets widget if the
    kernel has ipywidgets (tqdm.notebook), else tqdm's text on stderr."""
    nbformat = pytest.importorskip("nbformat", reason="nbformat is in the test extra")
    nbclient = pytest.importorskip("nbclient", reason="nbclient is in the test extra")
    book = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell(
        "import importlib.util\n"
        "import missions\n"
        "ds = missions.run('leo_beam_x', overrides=['scene.duration=\"40 s\"'], progress=True)\n"
        "print('widgets', importlib.util.find_spec('ipywidgets') is not None)")])
    nbclient.NotebookClient(book, timeout=120, kernel_name="python3",
                            resources={"metadata": {"path": str(tmp_path)}}).execute()
    outputs = book.cells[0].outputs
    printed = "".join(o.get("text", "") for o in outputs if o.get("name") == "stdout")
    widget = any("application/vnd.jupyter.widget-view+json" in o.get("data", {})
                 for o in outputs)
    text_bar = any("/40 s simulated" in o.get("text", "") for o in outputs
                   if o.get("name") == "stderr")
    assert (widget if "widgets True" in printed else text_bar), outputs
