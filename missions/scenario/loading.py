"""Scenario files -> validated scenes (plain data in SI units).

:func:`load_scene` reads a TOML scenario (a built-in name from the
``scenarios`` package, or a path), resolves ``extends`` chains
(:mod:`missions.scenario.files`), applies ``--set KEY=VALUE`` overrides
(:mod:`missions.scenario.overrides`), validates every field
(:mod:`missions.scenario.tables`) and the relations between them
(:mod:`missions.scenario.relations`).  Every problem is a one-line
:class:`~missions.scenario.errors.ScenarioError` naming the file (or
override) the bad value came from and its dotted field path.

The :class:`Scene` holds the merged file as written (``raw``), that merge
re-serialised as TOML (``resolved_text``), and the validated sections in SI
units with defaults and derived values filled in (cell weights of schedule
entries, cell kinds, gas amounts in kg), frozen: a section is a frozen
dataclass of :mod:`missions.scenario.sections` (``scene.solver.step``), its
lists tuples.  Building structure and orbit objects from it is
:mod:`missions.simulate.build`'s job.
"""

from __future__ import annotations

import os
from collections.abc import Iterable
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from missions import __version__
from missions.output.variables import VARIABLES
from missions.scenario import relations, run_bounds, tables
from missions.scenario.errors import ScenarioError, escape_controls
from missions.scenario.files import confined_output_path, load_chain, locate, relocate
from missions.scenario.overrides import apply_override
from missions.scenario.schedule import derive_schedule
from missions.scenario.sections import (
    AnalysisSection,
    ControlSection,
    EffectsSection,
    MaterialTable,
    OrbitSection,
    OutputSection,
    SceneSection,
    ScheduleEntry,
    SolverSection,
    StructureSection,
    build,
)
from missions.scenario.text_fields import is_naive_time
from missions.scenario.toml_writer import dumps_toml


def validated_sections(data: dict[str, Any], file: str) -> dict[str, Any]:
    """The frozen SI sections of a merged scenario ``data`` (fields, then their relations,
    then what the run would meet: :mod:`missions.scenario.run_bounds`), by section name
    (``"scene"``, ``"structure"``, ...), and ``"warnings"``: a tuple of one-line warnings."""
    sections = tables.validate(data, file)
    given = sections["scene"]
    meta = build(SceneSection, {**given, "title": given["name"] if given["title"] is None
                                else given["title"]})
    structure = relations.derive_structure(sections["structure"], file)
    control = sections["control"]
    analysis = sections["analysis"]
    orbit = sections["orbit"]
    derived: dict[str, Any] = {
        "scene": meta,
        "structure": structure,
        "schedule": derive_schedule(sections["schedule"], structure, meta.duration, file),
        "control": None if control is None else relations.check_control(control, file),
        "analysis": None if analysis is None else build(AnalysisSection, analysis),
        "orbit": None if orbit is None else relations.derive_orbit(orbit, file),
        "solver": relations.check_solver(sections["solver"], meta.duration, file),
        "output": relations.derive_output(sections["output"], meta, VARIABLES, file),
    }
    effects = relations.derive_effects(sections["effects"], derived["orbit"], tables.SRP,
                                       tables.DRAG, file)
    derived["effects"] = effects
    relations.check_start(structure, derived["orbit"], effects, meta, file)
    relations.check_flight_control(derived["control"], derived["orbit"], derived["analysis"], structure,
                                   meta, file)
    run_bounds.check_time_span(meta, file)
    run_bounds.check_samples(meta, derived["output"], sections["output"]["interval"] is not None,
                             file)
    run_bounds.check_fixed_steps(derived["solver"], derived["orbit"], meta.duration, file)
    warnings = run_bounds.check_rupture(structure, derived["schedule"], meta.duration, file)
    warnings += run_bounds.after_the_end(derived["schedule"], meta.duration)
    if is_naive_time(data.get("scene", {}).get("epoch")):
        warnings.insert(0, f"scene.epoch = {data['scene']['epoch']!s} has no time zone: taken "
                        "as UTC (write it with Z, e.g. 2026-01-01T00:00:00Z)")
    if effects.shadow != "none" and effects.srp is None and control is None:
        warnings.append(f"effects.shadow = {effects.shadow!r} without srp changes nothing: a "
                        "shadow acts on solar radiation pressure (and the sunlight of [control])")
    derived["warnings"] = tuple(escape_controls(w) for w in warnings)
    return derived


@dataclass(frozen=True)
class Scene:
    """A validated scene: plain data, SI units, every default filled in, read-only.

    Attributes
    ----------
    name : str
        The scene's name (``[scene] name`` of the file loaded, else its file name).
    path : pathlib.Path
        The file loaded.
    sources : tuple of str
        The files merged, the farthest ``extends`` ancestor first, then the
        ``--set`` overrides.
    raw : dict
        The merged scenario as written (units as strings), ``extends`` removed,
        ``scene.name`` set to :attr:`name`.
    resolved_text : str
        :attr:`raw` as TOML text; ``tomllib.loads(resolved_text) == raw``.
    meta, structure, material, schedule, control, analysis, orbit, effects, solver, output
        The validated sections, frozen dataclasses of :mod:`missions.scenario.sections`
        (their fields: docs/scenario_format.md). ``material`` is ``structure.material``;
        ``control``, ``analysis`` and ``orbit`` are ``None`` when the file has no such
        section; ``schedule`` is a tuple of entries, one dataclass per ``kind``.
    warnings : tuple of str
        One-line warnings of what was accepted but may not be what was meant (an epoch
        without a time zone taken as UTC, a shadow without SRP, a rupture the run records
        with ``stop_on_rupture = false``); the command line prints them, datasets record them.
    """

    name: str
    path: Path
    sources: tuple[str, ...]
    raw: dict[str, Any]
    resolved_text: str
    meta: SceneSection
    structure: StructureSection
    material: MaterialTable
    schedule: tuple[ScheduleEntry, ...]
    control: ControlSection | None
    analysis: AnalysisSection | None
    orbit: OrbitSection | None
    effects: EffectsSection
    solver: SolverSection
    output: OutputSection
    warnings: tuple[str, ...] = ()

    @property
    def duration(self) -> float:
        """Simulated time span, s."""
        return self.meta.duration

    @property
    def epoch(self) -> str:
        """Time zero, ISO 8601 UTC string (``"2026-01-01T00:00:00Z"``)."""
        return self.meta.epoch

    @property
    def effects_list(self) -> tuple[str, ...]:
        """The effects the scene simulates, e.g. ``("gravity=point", "srp", "shadow=conical")``."""
        effects = self.effects
        listed = []
        if effects.gravity != "none":
            listed.append(f"gravity={effects.gravity}")
        listed += [k for k, on in (("gravity_gradient", effects.gravity_gradient),
                                   ("extended_body", effects.extended_body)) if on]
        if effects.srp is not None:
            listed.append("srp")
        if effects.shadow != "none":
            listed.append(f"shadow={effects.shadow}")
        if effects.drag is not None:
            listed.append(f"drag={effects.drag.model}")
        if any(entry.kind == "thermal" for entry in self.schedule):
            listed.append("thermal")
        return tuple(listed)


def load_scene(name_or_path: str | os.PathLike[str], overrides: Iterable[str] = ()) -> Scene:
    """Load, merge, override and validate a scene.

    Parameters
    ----------
    name_or_path : str or os.PathLike
        A built-in scene name (``"inflate_sheet"``) or the path of a ``.toml`` file.
    overrides : iterable of str
        ``"KEY=VALUE"`` strings (``'solver.step=0.05 s'``, ``"structure.cells=[3,3,2]"``),
        applied in order after ``extends`` is resolved.

    Returns
    -------
    Scene

    Raises
    ------
    ScenarioError
        One line naming the file or override and the field.
    """
    reference = str(name_or_path)
    path, label = locate(reference, None)
    merged, provenance, sources = load_chain(path, label)
    overrides = tuple(overrides)
    for text in overrides:
        apply_override(merged, provenance, text)
    scene_table = merged.setdefault("scene", {})
    if not isinstance(scene_table, dict):
        raise relocate(ScenarioError(label, ("scene",), f"expected a table; found "
                                     f"{scene_table!r}"), provenance, label)
    own = provenance.get(("scene", "name"))
    if own is None or own in sources[:-1]:
        scene_table["name"] = path.stem
        provenance[("scene", "name")] = label
    try:
        sections = validated_sections(merged, label)
    except ScenarioError as error:
        raise relocate(error, provenance, label) from None
    output = sections["output"]
    if output.path is not None:
        source = provenance.get(("output", "path"), label)
        sections["output"] = replace(output, path=confined_output_path(output.path, source, path))
    chain = " <- ".join(sources)
    meta, structure = sections["scene"], sections["structure"]
    comment = (f"scene {meta.name!r}, resolved by cellular-inflatables "
               f"{__version__} from {chain}")
    if overrides:
        comment += "\noverrides: " + " ".join(overrides)
    return Scene(
        name=meta.name, path=path,
        sources=(*sources, *(f"--set {o}" for o in overrides)),
        raw=merged, resolved_text=dumps_toml(merged, comment),
        meta=meta, structure=structure, material=structure.material, schedule=sections["schedule"],
        control=sections["control"], analysis=sections["analysis"], orbit=sections["orbit"],
        effects=sections["effects"], solver=sections["solver"], output=sections["output"],
        warnings=sections["warnings"])
