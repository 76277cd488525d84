"""Bounds on what a scenario may ask for, each with its reason (docs/scenario_format.md,
"Limits").  A file or lattice beyond them is refused with one line before any
work is spent on it.

* :data:`MAX_FILE_BYTES` — a scenario is read whole and copied whole into every
  dataset (``scenario_toml``); the built-in scenes are 1–3 kB.
* :data:`MAX_NESTING` — the deepest table/array nesting a scenario needs is 4
  (``structure.kinds[0].cells.center``); Python's TOML parser recurses once
  per level and fails at about 1,000.
* :data:`BASE_BYTES`, :data:`BYTES_PER_DOF` — the memory a run needs, a base and per degree
  of freedom (6 per node, ``6 (nx+1)(ny+1)(nz+1)`` for a lattice of ``nx × ny × nz``
  cells): the sparse tangent matrix and its factor, the integrator's state
  vectors and the recorder's samples.  A lattice is refused when
  ``BASE_BYTES + BYTES_PER_DOF × DOF`` exceeds the memory available on this machine.
* :data:`MAX_FIXED_STEPS`, :data:`STEP_RESOLUTION` — a step that cannot finish
  the scene (``step = 1e-30 s``) is refused by ``check``.
* :data:`MAX_SAMPLES` — the dataset samples a run records (``output_interval = 1e-12 s``).
* :data:`MIN_DENSITY`, :data:`MIN_YOUNGS_MODULUS`, :data:`MAX_WALL_RATIO` — the physical
  range of the wall material and of the thin-shell cell law, each with its reason.
"""

from __future__ import annotations

import os
from collections.abc import Sequence

from missions.scenario.errors import FieldPath, ScenarioError

#: Largest scenario file read, bytes.
MAX_FILE_BYTES = 1_000_000
#: Most ``extends`` parents above a scenario: a chain is a few files (a scene, the scene it
#: varies, a shared base); each is read and merged, and a longer one is a generated loop.
MAX_EXTENDS_DEPTH = 32
#: Deepest nesting of tables and arrays in a scenario (or a ``--set`` value).
MAX_NESTING = 16
#: Estimated peak memory of a run: :data:`BASE_BYTES` (the interpreter and its libraries)
#: plus :data:`BYTES_PER_DOF` per degree of freedom, bytes.  Measured (peak RSS of
#: ``inflate_sheet`` over the first 2 s of its inflation, docs/scaling.md): 0.29 GB with
#: nothing loaded; above it 5.9 kB/DOF at 100 × 100 × 2 cells (183,618 DOF, 1.37 GB) and
#: 6.2 kB/DOF at 236 × 236 × 2 (1,011,042 DOF, 6.58 GB; PARDISO's single-precision factor
#: 2.5 GB of it); 10 kB leaves room for a double-precision factor's fill.
BASE_BYTES = 300_000_000
BYTES_PER_DOF = 10_000
#: Most fixed steps a run may take: at >= 1 ms of wall time per step on the smallest
#: lattice, 1e8 steps are more than a day of computing.
MAX_FIXED_STEPS = 1e8
#: Most dataset samples a run may record (``duration / interval + 1``): the recorder holds
#: them in memory until the write; 1e6 samples of the smallest lattice (8 nodes, positions
#: and velocities in float64) are already 0.4 GB with the per-sample diagnostics.
MAX_SAMPLES = 1e6
#: Lightest wall material, kg/m3: the lightest solid made, aerographene, is 0.16 kg/m3;
#: a wall lighter than that is a unit mistake, and its nanosecond structural periods
#: (axial wave speed sqrt(E/rho) over a centimetre edge) would take the run for ever.
MIN_DENSITY = (0.1, "the lightest solid made, aerographene, is 0.16 kg/m3")
#: Softest wall material, Pa: silicone rubber is ~1 MPa, the softest gels ~10-100 Pa.
MIN_YOUNGS_MODULUS = (1.0, "softer than the softest gels (~10-100 Pa); silicone rubber is ~1 MPa")
#: Thickest wall relative to the reference radius, t_ref / r_ref: the cell law (thesis
#: Eq. 3-26, 3-27) is the thin shell's, valid for r/t >= 10.
MAX_WALL_RATIO = 0.1
#: Smallest step as a fraction of the duration: below 4 ulp of the end time,
#: ``t + step == t`` in float64 and the run never ends.
STEP_RESOLUTION = 4 * 2.220446049250313e-16

#: Degrees of freedom of a node (3 translations, 3 rotations).
DOF_PER_NODE = 6


def available_memory() -> int | None:
    """Memory available now for a new process, bytes: Linux's ``MemAvailable``
    (``/proc/meminfo``: free memory plus the page cache and reclaimable slabs it can take
    back), else the free physical pages; ``None`` where the OS says neither."""
    try:
        with open("/proc/meminfo", encoding="ascii") as meminfo:
            for line in meminfo:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    try:
        return os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (ValueError, OSError, AttributeError):
        return None


def lattice_dof(shape: Sequence[int]) -> int:
    """Degrees of freedom of a lattice of ``shape = (nx, ny, nz)`` cells: 6 (nx+1)(ny+1)(nz+1)."""
    nx, ny, nz = shape
    return DOF_PER_NODE * (nx + 1) * (ny + 1) * (nz + 1)


def check_lattice(shape: Sequence[int], file: str, parts: FieldPath,
                  memory: int | None = None) -> None:
    """Refuse a lattice whose estimated memory (:data:`BASE_BYTES` + :data:`BYTES_PER_DOF`
    per DOF) exceeds ``memory`` (default: :func:`available_memory`)."""
    memory = available_memory() if memory is None else memory
    if memory is None:
        return
    dof = lattice_dof(shape)
    need = BASE_BYTES + BYTES_PER_DOF * dof
    if need > memory:
        raise ScenarioError(file, parts, f"a lattice of {shape[0]} x {shape[1]} x {shape[2]} "
                            f"cells has {dof:.3g} degrees of freedom and needs about "
                            f"{need / 1e9:.3g} GB ({BASE_BYTES / 1e9:.1f} GB and {BYTES_PER_DOF // 1000} "
                            f"kB per degree of freedom); this machine has {memory / 1e9:.3g} GB available")


def nesting_depth(value: object) -> int:
    """Depth of nested tables/arrays in ``value`` (0 for a scalar), without recursion."""
    deepest, stack = 0, [(value, 0)]
    while stack:
        item, depth = stack.pop()
        if isinstance(item, dict):
            item = list(item.values())
        elif not isinstance(item, list):
            continue
        deepest = max(deepest, depth + 1)
        if depth + 1 <= MAX_NESTING:
            stack.extend((child, depth + 1) for child in item)
    return deepest


def check_nesting(value: object, file: str, parts: FieldPath = ()) -> None:
    """Refuse tables/arrays nested deeper than :data:`MAX_NESTING`."""
    if nesting_depth(value) > MAX_NESTING:
        raise ScenarioError(file, parts, f"tables and arrays nested more than {MAX_NESTING} "
                            f"deep (a scenario needs at most 4)")
