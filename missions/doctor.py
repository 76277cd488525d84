"""``missions doctor``: the Python, every runtime dependency with its version, and the
DE421 ephemeris coverage (README.md, docs/faults.md).

The dependencies are read from the installed distribution's metadata (the
``dependencies`` of ``pyproject.toml``), so the list is declared once; a dependency
whose environment marker does not apply here (pypardiso off x86-64) is listed as such.
"""

from __future__ import annotations

import functools
import importlib
import importlib.metadata
import os
import platform
import sys
import warnings

from packaging.requirements import Requirement

from missions import DISTRIBUTION, __version__


def runtime_requirements() -> list[Requirement]:
    """The distribution's dependencies without an ``extra`` (what ``pip install`` pulls)."""
    found = [Requirement(text) for text in importlib.metadata.requires(DISTRIBUTION) or ()]
    return [r for r in found if r.marker is None or "extra" not in str(r.marker)]


@functools.cache
def _owners() -> dict[str, list[str]]:
    """Top-level module -> the installed distributions providing it (read once)."""
    return dict(importlib.metadata.packages_distributions())


def _module(distribution: str) -> str | None:
    """The top-level module of the installed ``distribution``: the one named like it, else
    the first public one; None if its metadata lists none."""
    wanted = distribution.lower().replace("-", "_")
    modules = sorted(m for m, owners in _owners().items() if not m.startswith("_")
                     and wanted in (o.lower().replace("-", "_") for o in owners))
    return next((m for m in modules if m.lower() == wanted), modules[0] if modules else None)


def dependency_line(requirement: Requirement) -> tuple[bool, str]:
    """(ok, line) of one dependency: ``name version``, or why it is missing or broken."""
    name = requirement.name
    if requirement.marker is not None and not requirement.marker.evaluate():
        return True, f"{name}: not needed here ({requirement.marker})"
    try:
        version = importlib.metadata.version(name)
    except importlib.metadata.PackageNotFoundError:
        return False, f"{name}: not installed (needs {requirement})"
    module = _module(name)
    if module is not None:
        try:
            importlib.import_module(module)
        except Exception as error:   # any failure to import is what the doctor reports
            return False, f"{name} {version}: not importable ({type(error).__name__}: {error})"
    if not requirement.specifier.contains(version, prereleases=True):
        return False, f"{name} {version}: expected {requirement.specifier}"
    return True, f"{name} {version}"


def ephemeris_report() -> tuple[bool, str]:
    """(ok, line) about DE421 from skyfield-data, loaded offline."""
    try:
        import skyfield_data
        from skyfield.api import Loader
    except ImportError as error:
        return False, f"DE421 ephemeris: cannot check ({error})"
    with warnings.catch_warnings():
        # skyfield-data warns that its Earth-orientation file has expired; the
        # project uses timescale(builtin=True) and never reads that file.
        warnings.simplefilter("ignore", RuntimeWarning)
        directory = skyfield_data.get_skyfield_data_path()
    path = os.path.join(directory, "de421.bsp")
    if not os.path.isfile(path):
        return False, f"DE421 ephemeris: missing (expected {path})"
    loader = Loader(directory, verbose=False)
    timescale = loader.timescale(builtin=True)
    ephemeris = loader("de421.bsp")
    try:
        start = min(s.start_jd for s in ephemeris.spk.segments)
        end = max(s.end_jd for s in ephemeris.spk.segments)
    finally:
        ephemeris.close()
    first = timescale.tdb_jd(start).utc_strftime("%Y-%m-%d")
    last = timescale.tdb_jd(end).utc_strftime("%Y-%m-%d")
    return True, f"DE421 ephemeris: {path}, covers {first} to {last} (TDB)"


def main() -> int:
    """Print the report; 0 if every dependency imports and DE421 is there, else 1."""
    print(f"{DISTRIBUTION} {__version__}")
    print(f"python {platform.python_version()} ({sys.executable})")
    ok = True
    for requirement in runtime_requirements():
        fine, line = dependency_line(requirement)
        ok = ok and fine
        print(line)
    fine, line = ephemeris_report()
    print(line)
    return 0 if ok and fine else 1
