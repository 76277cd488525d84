"""A scene imports only the libraries of the effects it calls for (the project's rule: simulate
only the effects a scene calls for; docs/performance.md#import-time-and-the-parallel-kernel).

Exact behaviour, machine-independent: which modules ``sys.modules`` holds after a run, in a
fresh interpreter. A structure-only scene never imports the orbit libraries (REBOUND, the
astropy time scales and ERFA, skyfield, pymsis); a flying scene with SRP, the DE421 Sun and
an MSIS atmosphere imports each of them.
"""

from __future__ import annotations

import json
import subprocess
import sys

from astropy import constants

from orbit import constants as orbit_constants

#: The libraries only a flying scene needs (orbit.propagator, orbit.sun, orbit.atmosphere).
ORBIT_ONLY = ("rebound", "astropy.time", "erfa", "skyfield", "pymsis")


def _modules_after_run(scene: str, overrides: list[str]) -> set[str]:
    code = ("import json, sys, missions\n"
            f"missions.run({scene!r}, overrides={overrides!r})\n"
            "print(json.dumps(sorted(sys.modules)))\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True)
    return set(json.loads(out.stdout.strip().splitlines()[-1]))


def test_structure_only_scene_imports_no_orbit_library():
    modules = _modules_after_run("single_cell", [])
    assert "structure.mechanics.model" in modules          # the run did build the structure
    assert [name for name in ORBIT_ONLY if name in modules] == []


def test_flying_scene_imports_the_orbit_libraries_it_calls_for():
    modules = _modules_after_run("leo_single_cell", [
        'scene.duration="1 s"', 'scene.output_interval="1 s"', "effects.srp=true",
        'effects.drag={model="msis2.1"}'])
    assert [name for name in ORBIT_ONLY if name in modules] == list(ORBIT_ONLY)


def test_orbit_constants_are_astropys_values():
    # peer library: astropy.constants (CODATA 2022 G, exact c, IAU 2012 au), bit for bit
    assert float(constants.G.si.value) == orbit_constants.G
    assert float(constants.c.si.value) == orbit_constants.SPEED_OF_LIGHT
    assert float(constants.au.si.value) == orbit_constants.AU
