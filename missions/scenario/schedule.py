"""Relations of the ``[[schedule]]`` entries: each entry's cell weights, the source and
destination cells of a pump, gas amounts in kilograms, and a gas budget the cells and
the tank can supply.

:func:`derive_schedule` turns the validated entries (dicts of SI values) into the frozen
entries of :mod:`missions.scenario.sections`; :func:`gas_components` and
:func:`gas_schedule` turn those into the :mod:`structure.cells.gas` objects that both the
budget check here and :mod:`missions.simulate.build` use (docs/scenario_format.md,
"Schedule semantics").
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from missions.scenario.errors import ScenarioError
from missions.scenario.sections import (
    SCHEDULE_ENTRIES,
    GasEntry,
    ImpactEntry,
    ScheduleEntry,
    StructureSection,
    build,
)
from missions.scenario.selections import selection, selection_weights
from structure.cells.gas import GasSchedule
from structure.cells.gas_components import (
    CentralTank,
    GasComponent,
    Inflation,
    Leak,
    PumpTransfer,
    ValveFeed,
    Vent,
)
from structure.errors import StructureError
from structure.kinds import KINDS

#: Pump routes: ``from`` -> (the ``to`` it needs, layer step from source to destination).
PUMP_ROUTES = {"top": ("below", -1), "bottom": ("above", 1), "tank": ("cells", 0)}


def derive_schedule(schedule: Sequence[Mapping[str, Any]], structure: StructureSection,
                    duration: float, file: str) -> tuple[ScheduleEntry, ...]:
    """The schedule entries with ``weights`` (per cell), ``pairs`` (pumps) and
    ``amount`` in kg (a ``fraction`` of the inflated gas mass converted)."""
    nx, ny, nz = structure.cells
    nodes = (nx + 1) * (ny + 1) * (nz + 1)
    derived: list[ScheduleEntry] = []
    for index, given in enumerate(schedule):
        entry = dict(given)
        where = ("schedule", index)
        if entry["kind"] == "impact":
            if entry["node"] >= nodes:
                raise ScenarioError(file, (*where, "node"), f"expected a node id 0..{nodes - 1}; "
                                    f"found {entry['node']}")
            derived.append(build(ImpactEntry, entry))
            continue
        entry["cells"] = selection(given["cells"])
        weights = selection_weights(entry["cells"], structure.cells, structure.cell_kinds,
                                    file, (*where, "cells"))
        if entry["kind"] == "inflate":
            weights = [0.0 if kind == "broken" else w
                       for w, kind in zip(weights, structure.cell_kinds, strict=False)]
        if entry["kind"] == "pump":
            weights, entry["pairs"] = pump_pairs(entry, weights, structure, file, where)
        if not any(weights):
            raise ScenarioError(file, (*where, "cells"), f"selects no cells "
                                f"(cells = {given['cells']!r})")
        entry["weights"] = tuple(weights)
        if "amount" in entry:
            unit, value = entry["amount"]
            entry["amount"] = value * structure.inflated_gas_mass if unit == "fraction" else value
        derived.append(build(SCHEDULE_ENTRIES[entry["kind"]], entry))
    check_gas_budget(derived, structure, file)
    return tuple(derived)


def gas_components(schedule: Sequence[ScheduleEntry],
                   tank_mass: float | None) -> list[tuple[int, GasComponent]]:
    """(schedule index, :mod:`structure.cells.gas` component) of every gas entry of a derived
    schedule (inflate, pump, vent, leak); the pumps from the tank share one
    :class:`structure.cells.gas.CentralTank` of ``tank_mass`` kg."""
    out: list[tuple[int, GasComponent]] = []
    tank = None
    for index, entry in enumerate(schedule):
        if not isinstance(entry, GasEntry):
            continue
        weights = np.asarray(entry.weights, dtype=float)
        ids = np.flatnonzero(weights)
        if entry.kind == "leak":
            end = math.inf if entry.duration is None else entry.start + entry.duration
            out.append((index, Leak(ids, entry.rate * weights[ids], entry.start, end)))
            continue
        window = (entry.start, entry.duration, entry.profile)
        if entry.kind == "inflate":
            out.append((index, Inflation(ids, entry.amount * weights[ids], *window)))
        elif entry.kind == "vent":
            out.append((index, Vent(ids, entry.amount * weights[ids], *window)))
        elif entry.pairs[0][0] is None:
            assert tank_mass is not None        # pump_pairs: a pump from the tank needs it
            tank = tank or CentralTank(tank_mass)
            cells = np.array([p[1] for p in entry.pairs])
            amount = entry.amount * np.array([p[2] for p in entry.pairs])
            out.append((index, ValveFeed(tank, cells, amount, *window)))
        else:
            pairs = np.array([(p[0], p[1]) for p in entry.pairs], dtype=np.int64)
            amount = entry.amount * np.array([p[2] for p in entry.pairs])
            out.append((index, PumpTransfer(pairs, amount, *window)))
    return out


def gas_schedule(structure: StructureSection, components: Sequence[GasComponent]) -> GasSchedule:
    """The :class:`structure.cells.gas.GasSchedule` of ``components`` on the lattice of
    ``[structure]`` (initial gas, cell kinds); raises what its checks raise."""
    n_cells = int(np.prod(structure.cells))
    kinds = np.array([KINDS.index(k) for k in structure.cell_kinds])
    initial = structure.inflated_gas_mass if structure.initial == "inflated" else 0.0
    return GasSchedule(n_cells, components, initial_mass=initial, kind=kinds)


def check_gas_budget(schedule: Sequence[ScheduleEntry], structure: StructureSection,
                     file: str) -> None:
    """Refuse a schedule that vents or pumps more gas than a cell holds, or draws more
    than ``structure.tank_mass`` from the tank.

    The check is :class:`structure.cells.gas.GasSchedule`'s own (exact, at every
    breakpoint and interior extremum), run on the scene's entries; the entry
    blamed is one whose addition to the entries before it makes the schedule
    fail (a bisection over the prefixes: ``log2(n)`` schedules built).
    """
    entries = gas_components(schedule, structure.tank_mass)
    if not entries:
        return

    def failure(count: int) -> StructureError | None:
        try:
            gas_schedule(structure, [c for _, c in entries[:count]])
        except StructureError as error:
            return error
        return None

    error = failure(len(entries))
    if error is None:
        return
    good, bad = 0, len(entries)        # prefix `good` builds, prefix `bad` fails
    while bad - good > 1:
        middle = (good + bad) // 2
        good, bad = (good, middle) if failure(middle) else (middle, bad)
    error = failure(bad)
    index = entries[bad - 1][0]
    blamed = schedule[index]
    raise ScenarioError(file, ("schedule", index, "amount"), f"the gas schedule up to this "
                        f"entry cannot be run: {error}" + (
                            f" (structure.tank_mass = {structure.tank_mass:.6g} kg)"
                            if blamed.kind == "pump" and blamed.pairs[0][0] is None else ""))


def pump_pairs(entry: Mapping[str, Any], weights: list[float], structure: StructureSection,
               file: str, where: tuple[str | int, ...]
               ) -> tuple[list[float], tuple[tuple[int | None, int, float], ...]]:
    """(weights used, ((source, destination, weight), ...)) of a validated pump entry.

    The source is ``None`` for the central tank.
    """
    nx, ny, nz = structure.cells
    layer = nx * ny
    route, step = PUMP_ROUTES[entry["from"]]
    if entry["to"] != route:
        raise ScenarioError(file, (*where, "to"), f"expected to = {route!r} with from = "
                            f"{entry['from']!r}; found {entry['to']!r}")
    if entry["from"] == "tank":
        if structure.tank_mass is None:
            raise ScenarioError(file, (*where, "from"), "a pump from the tank needs "
                                "structure.tank_mass")
        if entry["amount"][1] < 0:
            raise ScenarioError(file, (*where, "amount"), "expected an amount >= 0 with from = "
                                "'tank': the tank has no return valve (a negative amount "
                                f"reverses pumps between layers only); found {entry['amount'][1]:g}")
        return weights, tuple((None, c, w) for c, w in enumerate(weights) if w)
    if nz < 2:
        raise ScenarioError(file, (*where, "from"), f"a pump between layers needs nz >= 2; "
                            f"structure.cells has nz = {nz}")
    k = nz - 1 if entry["from"] == "top" else 0
    used = [w if c // layer == k else 0.0 for c, w in enumerate(weights)]
    return used, tuple((c, c + step * layer, w) for c, w in enumerate(used) if w)
