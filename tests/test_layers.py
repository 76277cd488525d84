"""The package layers of docs/architecture.md: the cores never import ``missions``
or each other, no module of ``missions`` imports one from a higher layer, and the
wings of ``structure`` keep their order (geometry, then mechanics, then cells,
solvers and control side by side, then the factory).

The imports are read from the source (``ast``), so a lazy import inside a
function counts as much as one at the top.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

#: Layers from the bottom up; a module may import from its own layer and those below.
LAYERS = ["structure", "orbit", "missions.output", "missions.scenario", "missions.simulate",
          "missions.studies", "missions.api", "missions.sweep", "missions.doctor", "missions.cli",
          "missions.__main__"]
#: The two cores are peers that never import each other.
PEERS = {"structure": "orbit", "orbit": "structure"}


def layer_of(module: str) -> str | None:
    for layer in sorted(LAYERS, key=len, reverse=True):
        if module == layer or module.startswith(layer + "."):
            return layer
    return "missions" if module == "missions" else None


def imports(path: Path) -> set[str]:
    package = ".".join(path.relative_to(ROOT).with_suffix("").parts[:-1])
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            found |= {alias.name for alias in node.names}
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[:len(package.split(".")) - node.level + 1]
                found.add(".".join([*base, node.module] if node.module else base))
            else:
                found.add(node.module)
                found |= {f"{node.module}.{alias.name}" for alias in node.names}
    return found


SOURCES = sorted(p for top in ("structure", "orbit", "missions") for p in (ROOT / top).rglob("*.py"))


@pytest.mark.parametrize("path", SOURCES, ids=lambda p: str(p.relative_to(ROOT)))
def test_no_import_from_a_higher_layer(path):
    module = ".".join(path.relative_to(ROOT).with_suffix("").parts).removesuffix(".__init__")
    own = layer_of(module)
    for target in imports(path):
        other = layer_of(target)
        if other is None or other == own or other == "missions":
            continue
        assert PEERS.get(own) != other, f"{module} imports {target}: the cores are peers"
        assert LAYERS.index(other) < LAYERS.index(own), \
            f"{module} ({own}) imports {target} from the higher layer {other}"


#: The wings of ``structure`` from the bottom up; the modules at the package's root
#: (``structure.errors``, ``structure.kinds``) are the floor every wing may use.
#: Wings in one tuple are peers that never import each other.
WINGS = [("structure.geometry",), ("structure.mechanics",),
         ("structure.cells", "structure.solvers", "structure.control"), ("structure.factory",)]
FLOOR = {"structure", "structure.errors", "structure.kinds"}


def wing_of(module: str) -> int | None:
    """Index in :data:`WINGS` of the wing that holds ``module``; None for the floor and
    for modules outside ``structure``."""
    for level, wings in enumerate(WINGS):
        if any(module == w or module.startswith(w + ".") for w in wings):
            return level
    return None


STRUCTURE = sorted((ROOT / "structure").rglob("*.py"))


@pytest.mark.parametrize("path", STRUCTURE, ids=lambda p: str(p.relative_to(ROOT)))
def test_structure_wings_keep_their_order(path):
    module = ".".join(path.relative_to(ROOT).with_suffix("").parts).removesuffix(".__init__")
    own = wing_of(module)
    for target in imports(path):
        if not target.startswith("structure") or target in FLOOR:
            continue
        other = wing_of(target)
        if other is None:       # an attribute of a floor module (structure.errors.InvalidInput)
            assert target.rsplit(".", 1)[0] in FLOOR, f"{module} imports {target}: no such wing"
            continue
        assert own is not None, f"{module} is on the floor but imports the wing module {target}"
        same_wing = target.split(".")[1] == module.split(".")[1]
        assert other < own or same_wing, \
            f"{module} imports {target}: a wing imports only from the wings below it"


def test_the_structure_wings_exist():
    """Every module of ``structure`` is on the floor or in one of the wings (no stray file)."""
    stray = [str(p.relative_to(ROOT)) for p in STRUCTURE
             if wing_of(".".join(p.relative_to(ROOT).with_suffix("").parts).removesuffix(".__init__"))
             is None and ".".join(p.relative_to(ROOT).with_suffix("").parts).removesuffix(".__init__")
             not in FLOOR]
    assert not stray, stray


@pytest.mark.parametrize("top", ["structure", "orbit", "missions"])
def test_files_stay_small(top):
    """No file of the package holds more than 400 lines (issues 7 and 18)."""
    sizes = {str(p.relative_to(ROOT)): len(p.read_text().splitlines())
             for p in (ROOT / top).rglob("*.py")}
    assert max(sizes.values()) <= 400, {k: v for k, v in sizes.items() if v > 400}
