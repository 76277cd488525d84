"""The notebooks of notebooks/: stored without outputs, and each executed (nbclient)
on a short version of its scene, its own checks (asserts against Clohessy–Wiltshire,
2PA, the spherical-mirror focus R/2...) included."""

import os
from pathlib import Path

import pytest

nbformat = pytest.importorskip("nbformat", reason="nbformat is in the test extra")
nbclient = pytest.importorskip("nbclient", reason="nbclient is in the test extra")

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOKS = ROOT / "notebooks"

#: notebook -> the parameters cell of its short version
SHORT = {
    "leo_beams.ipynb": 'DURATION = "1200 s"\nINTERVAL = "100 s"',
    "apophis_flyby.ipynb": 'DURATION = "120 s"',
    "shape_control.ipynb": "CYCLES = 4",
    "accuracy_cost.ipynb": 'SCENE = "inflate_sheet"\nDURATION = "0.1 s"\nBUDGET = 2',
}


def test_every_notebook_is_listed_and_stored_without_outputs():
    assert sorted(p.name for p in NOTEBOOKS.glob("*.ipynb")) == sorted(SHORT)
    for path in NOTEBOOKS.glob("*.ipynb"):
        book = nbformat.read(path, as_version=4)
        for cell in book.cells:
            if cell.cell_type == "code":
                assert cell.outputs == [] and cell.execution_count is None, path.name


@pytest.mark.parametrize("name", sorted(SHORT))
def test_notebook_executes_on_a_short_run(name, tmp_path, monkeypatch):
    book = nbformat.read(NOTEBOOKS / name, as_version=4)
    [parameters] = [c for c in book.cells if "parameters" in c.metadata.get("tags", [])]
    parameters.source = SHORT[name]
    monkeypatch.setenv("PYTHONPATH", os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]))
    monkeypatch.setenv("MPLBACKEND", "Agg")
    client = nbclient.NotebookClient(book, timeout=600, kernel_name="python3",
                                     resources={"metadata": {"path": str(tmp_path)}})
    client.execute()          # raises CellExecutionError with the cell's traceback
