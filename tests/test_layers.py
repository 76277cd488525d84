"""The package layers of docs/architecture.md: the cores never import ``missions``
or each other, and no module of ``missions`` imports one from a higher layer.

The imports are read from the source (``ast``), so a lazy import inside a
function counts as much as one at the top.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

#: Layers from the bottom up; a module may import from its own layer and those below.
LAYERS = ["structure", "orbit", "missions.output", "missions.scenario", "missions.run",
          "missions.studies", "missions.api", "missions.sweep", "missions.cli"]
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


def test_missions_files_stay_small():
    """No file of ``missions/`` holds more than 400 lines (issue 7)."""
    sizes = {str(p.relative_to(ROOT)): len(p.read_text().splitlines())
             for p in (ROOT / "missions").rglob("*.py")}
    assert max(sizes.values()) <= 400, {k: v for k, v in sizes.items() if v > 400}
