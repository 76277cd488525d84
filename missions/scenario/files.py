"""Finding scenario files and merging ``extends`` chains.

A scene is named by a built-in name (``scenarios/NAME.toml``) or by a path.
``extends`` names a parent (a built-in name, or a path relative to the child):
tables merge key by key, every other value — including a ``[[schedule]]`` list —
is replaced by the child's.  Every key remembers the file it came from (its
*provenance*), so that an error names the file that wrote the bad value.
"""

from __future__ import annotations

import copy
import os
import tomllib
from importlib import resources
from pathlib import Path
from typing import Any

from missions.scenario.errors import FieldPath, ScenarioError
from missions.scenario.limits import MAX_EXTENDS_DEPTH, MAX_FILE_BYTES, MAX_NESTING, check_nesting

BUILTIN_PACKAGE = "scenarios"
#: The file (or ``--set`` override) each key of a merged scenario came from.
Provenance = dict[FieldPath, str]


def _builtin_dir() -> Path:
    return Path(str(resources.files(BUILTIN_PACKAGE)))


def list_scenes() -> list[str]:
    """Names of the built-in scenes (``scenarios/*.toml``), sorted."""
    return sorted(p.stem for p in _builtin_dir().glob("*.toml"))


def builtin_path(name: str) -> Path:
    """The file of built-in scene ``name``; :class:`ScenarioError` listing the names if unknown."""
    path = _builtin_dir() / f"{name}.toml"
    if not path.is_file():
        names = ", ".join(list_scenes()) or "(none installed)"
        raise ScenarioError(name, (), f"no built-in scene named {name!r}; built-in scenes: "
                            f"{names} (or give the path of a .toml file)")
    return path


def _is_path(text: str) -> bool:
    return text.endswith(".toml") or "/" in text or "\\" in text


def locate(reference: str, base_dir: Path | None) -> tuple[Path, str]:
    """(path, label) of a scene given by name or by path (relative to ``base_dir``)."""
    if _is_path(reference):
        path = Path(reference)
        if not path.is_absolute() and base_dir is not None:
            path = base_dir / path
        if not path.is_file():
            raise ScenarioError(reference, (), f"no such scenario file ({path})")
        return path, str(path) if base_dir is not None else reference
    path = builtin_path(reference)
    return path, str(path)


def _decode(raw: bytes, label: str) -> str:
    """The UTF-8 text of a scenario's bytes; one line naming the byte and its line if not UTF-8."""
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError as error:
        line = raw[:error.start].count(b"\n") + 1
        raise ScenarioError(label, (), f"not UTF-8 text (TOML files must be UTF-8): byte "
                            f"0x{raw[error.start]:02x} on line {line}; save the file as "
                            f"UTF-8") from None


def _read(path: Path, label: str) -> tuple[dict[str, Any], int]:
    """The TOML content of scenario file ``path`` and its size in bytes, within
    :mod:`missions.scenario.limits`."""
    try:
        size = os.path.getsize(path)
        if size > MAX_FILE_BYTES:
            raise ScenarioError(label, (), f"the file is {size:,} bytes; a scenario is at most "
                                f"{MAX_FILE_BYTES:,} bytes (it is copied into every dataset)")
        with open(path, "rb") as handle:
            text = _decode(handle.read(), label)
    except OSError as error:
        raise ScenarioError(label, (), f"cannot read the file: {error.strerror}") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        raise ScenarioError(label, (), f"not valid TOML: {error}") from None
    except RecursionError:
        raise ScenarioError(label, (), f"tables and arrays nested more than {MAX_NESTING} "
                            f"deep (a scenario needs at most 4)") from None
    if not data:
        raise ScenarioError(label, (), "the file is empty (no keys, only blanks or comments); "
                            "a scene needs at least [scene] duration and [structure], or extends")
    check_nesting(data, label)
    return data, size


def mark_provenance(provenance: Provenance, prefix: FieldPath, value: object, label: str) -> None:
    """Record ``label`` as the source of ``prefix`` and of every key of nested tables."""
    for key in [k for k in provenance if k[:len(prefix)] == prefix]:
        del provenance[key]
    provenance[prefix] = label
    if isinstance(value, dict):
        for key, item in value.items():
            mark_provenance(provenance, (*prefix, key), item, label)


def _merge(base: dict[str, Any], top: dict[str, Any], provenance: Provenance, label: str,
           prefix: FieldPath = ()) -> None:
    """Deep-merge ``top`` into ``base`` in place: tables merge, everything else is replaced."""
    for key, value in top.items():
        path = (*prefix, key)
        if isinstance(value, dict) and isinstance(base.get(key), dict):
            provenance[path] = label
            _merge(base[key], value, provenance, label, path)
        else:
            base[key] = copy.deepcopy(value)
            mark_provenance(provenance, path, value, label)


def load_chain(path: Path, label: str) -> tuple[dict[str, Any], Provenance, list[str]]:
    """Merged content of ``path`` and its ``extends`` ancestors, with provenance and the files
    merged, farthest first.  A cycle, a chain of more than :data:`MAX_EXTENDS_DEPTH` parents
    or more than :data:`MAX_FILE_BYTES` in all the files of the chain is refused."""
    files: list[tuple[str, dict[str, Any]]] = []
    seen: list[Path] = []
    total = 0
    while True:
        resolved = path.resolve()
        if resolved in seen:
            cycle = " -> ".join(str(p) for p in (*seen, resolved))
            raise ScenarioError(files[-1][0], ("extends",), f"extends forms a cycle: {cycle}")
        if len(seen) > MAX_EXTENDS_DEPTH:
            raise ScenarioError(files[-1][0], ("extends",), f"a chain of more than "
                                f"{MAX_EXTENDS_DEPTH} extends (from {files[0][0]}); a scene "
                                f"needs a few")
        seen.append(resolved)
        data, size = _read(path, label)
        total += size
        if total > MAX_FILE_BYTES:
            raise ScenarioError(label, (), f"the files of the extends chain from {files[0][0]} "
                                f"hold {total:,} bytes; a scenario and its ancestors are at "
                                f"most {MAX_FILE_BYTES:,} bytes in all (copied into every "
                                f"dataset)")
        parent_name = data.pop("extends", None)
        files.append((label, data))
        if parent_name is None:
            break
        if not isinstance(parent_name, str) or not parent_name.strip():
            raise ScenarioError(label, ("extends",), "expected a built-in scene name or a path "
                                f"relative to this file; found {parent_name!r}")
        try:
            path, label = locate(parent_name, path.parent)
        except ScenarioError as error:
            raise ScenarioError(label, ("extends",), error.message) from None
    provenance: Provenance = {}
    merged: dict[str, Any] = {}
    for label, data in reversed(files):
        _merge(merged, data, provenance, label)
    return merged, provenance, [label for label, _ in reversed(files)]


def relocate(error: ScenarioError, provenance: Provenance, default: str) -> ScenarioError:
    """Attribute ``error`` to the source of the longest written prefix of its field."""
    for n in range(len(error.parts), 0, -1):
        source = provenance.get(error.parts[:n])
        if source is not None:
            return error.relocated(source)
    return error.relocated(default)


def confined_output_path(text: str, source: str, scenario: Path) -> str:
    """``[output] path`` = ``text`` resolved against the folder of the file that wrote it
    (``source``; for a ``--set`` override, the folder of ``scenario``), and refused unless
    it names a file inside that folder: a scenario from elsewhere cannot steer the dataset
    over a file outside its own folder (no absolute path outside, no ``..`` escaping it,
    no symbolic link leading out)."""
    folder = (scenario if source.startswith("--set") else Path(source)).parent
    target = folder / text
    inside = folder.resolve()
    resolved = target.resolve()
    if text.endswith(("/", "\\")) or resolved == inside or not resolved.is_relative_to(inside):
        raise ScenarioError(source, ("output", "path"), f"expected a file name inside the "
                            f"scenario's folder {str(inside)!r} (a relative path without '..' "
                            f"leaving it; -o chooses any other place); found {text!r}")
    return str(target)
