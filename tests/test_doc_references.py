"""Paths and modules that the scene files, the docs and the code name exist (issue 21 §5: stale
references to ``docs/materials.md``, ``missions.optics_report``, ``missions/isede.py``,
``valve_analysis.py``).  Exact behaviour: every ``docs/*.md`` page, repository ``.py`` file
and ``python -m`` module named in scenarios/*.toml, docs/*.md, README.md, benchmarks/*.py and
the packages' sources is found in the working tree."""

import importlib.util
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("missions", "structure", "orbit", "benchmarks", "tests", "scenarios")
#: docs/x.md, or a .py path under one of the repository's packages
_NAMES = "|".join(PACKAGES)
PATH = re.compile(r"(?<![\w/.])((?:docs/[\w\-/]+\.md)|(?:(?:" + _NAMES + r")/[\w/]+\.py))")
MODULE = re.compile(r"python -m ((?:" + _NAMES + r")(?:\.\w+)*)")


def sources() -> list[Path]:
    files = [*ROOT.glob("scenarios/*.toml"), *ROOT.glob("docs/*.md"), ROOT / "README.md",
             *ROOT.glob("benchmarks/*.py")]
    for package in ("missions", "structure", "orbit"):
        files += (ROOT / package).rglob("*.py")
    return files


def test_every_named_path_and_module_exists():
    missing = []
    for file in sources():
        text, name = file.read_text(), file.relative_to(ROOT)
        missing += [f"{name}: {path}" for path in PATH.findall(text) if not (ROOT / path).exists()]
        missing += [f"{name}: python -m {module}" for module in MODULE.findall(text)
                    if importlib.util.find_spec(module) is None]
    assert not missing, "\n".join(missing)


def test_the_checker_finds_a_stale_path():
    """The patterns catch the stale forms the audit found."""
    text = "see docs/materials.md; `python -m missions.optics_report x.nc`; missions/isede.py"
    assert PATH.findall(text) == ["docs/materials.md", "missions/isede.py"]
    assert MODULE.findall(text) == ["missions.optics_report"]
