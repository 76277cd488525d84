"""docs/variables.md is generated (issue 23 §3): the committed page is exactly what
``python -m missions.output.variables_doc`` prints from the registry
(missions/output/variables.toml) and the committed scene map docs/variable_scenes.json
(written by benchmarks/variable_scenes.py); regenerate it after changing either."""

import subprocess
import sys
from pathlib import Path

from missions.output.variables import VARIABLES
from missions.output.variables_doc import SCENE_MAP, markdown, read_scene_map, writers

ROOT = Path(__file__).resolve().parents[1]
PAGE = ROOT / "docs" / "variables.md"


def test_the_committed_page_is_the_generated_one():
    expected = markdown(read_scene_map())
    assert PAGE.read_text(encoding="utf-8") == expected, (
        "docs/variables.md is stale: python -m missions.output.variables_doc > docs/variables.md")


def test_every_registered_variable_has_one_row_and_the_scene_map_only_registered_names():
    rows = [line.split("|")[1].strip().strip("`") for line in PAGE.read_text().splitlines()
            if line.startswith("| `")]
    assert rows == list(VARIABLES)
    recorded = {name for names in read_scene_map(SCENE_MAP).values() for name in names}
    assert recorded <= VARIABLES.keys(), sorted(recorded - VARIABLES.keys())


def test_writers_column():
    scenes = {"a": ["x", "y"], "b": ["x"], "c": ["x", "y"]}
    assert writers("x", scenes) == "every scene"
    assert writers("y", scenes) == "every scene but `b`"
    assert writers("z", scenes) == "—"
    assert writers("y", {**scenes, "d": [], "e": []}) == "`a`, `c`"


def test_the_command_prints_the_page():
    out = subprocess.run([sys.executable, "-m", "missions.output.variables_doc"], check=True,
                         capture_output=True, text=True, cwd=ROOT).stdout
    assert out == PAGE.read_text(encoding="utf-8")
