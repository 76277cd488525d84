"""The notebooks of notebooks/: stored without outputs, using only the public API
(``import missions``, then xarray; no private name, no import from inside the packages),
and each executed (nbclient) on a short version of its scene, its own checks (asserts
against Clohessy–Wiltshire, 2PA, the spherical-mirror focus R/2...) included."""

import ast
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
    "accuracy_cost.ipynb": ('SCENE = "inflate_sheet"\nDURATION = "0.05 s"\nBUDGET = 1\n'
                            'SETS = ["structure.cells=[5, 5, 2]"]'),
}

#: Packages of this project: a notebook imports ``missions`` itself, nothing inside them.
PROJECT = ("missions", "structure", "orbit")


def _code(path):
    return [cell.source for cell in nbformat.read(path, as_version=4).cells
            if cell.cell_type == "code"]


def private_uses(source):
    """What a cell uses beyond the public API: an import of a module inside the project's
    packages (``from missions.output import x``, ``import structure.y``), an imported
    name starting with ``_``, or an attribute ``obj._name`` (dunders aside)."""
    found = []
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import | ast.ImportFrom):
            modules = [a.name for a in node.names] if isinstance(node, ast.Import) else [node.module or ""]
            for module in modules:
                if module.split(".")[0] in PROJECT and module != "missions":
                    found.append(f"import of {module}")
                if any(part.startswith("_") for part in module.split(".")):
                    found.append(f"private module {module}")
            if isinstance(node, ast.ImportFrom):
                found += [f"private name {a.name}" for a in node.names if a.name.startswith("_")]
        elif isinstance(node, ast.Attribute) and node.attr.startswith("_") \
                and not node.attr.startswith("__"):
            found.append(f"private attribute .{node.attr}")
    return found


def test_the_private_use_check_finds_each_kind():
    # the checker itself, on one line of each kind it must refuse, and on public code
    assert private_uses("from missions.output import figures") == ["import of missions.output"]
    assert private_uses("import structure.kinds") == ["import of structure.kinds"]
    assert private_uses("from missions import _LAZY") == ["private name _LAZY"]
    assert private_uses("ds._data") == ["private attribute ._data"]
    assert private_uses("import missions\nds = missions.run('x').sel(xyz='x')\nds.__class__") == []


@pytest.mark.parametrize("name", sorted(SHORT))
def test_notebook_uses_only_the_public_api(name):
    uses = [use for source in _code(NOTEBOOKS / name) for use in private_uses(source)]
    assert uses == [], name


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
