"""The effect budget of an orbit-coupled scene: ``missions effects SCENE``
(docs/accuracy.md, "Effect budget").

The scene runs as given (the baseline) and once per effect with that effect
switched — off if the scene has it, on (its defaults) if not — or, for the
shadow, at the neighbouring fidelity level (none ↔ cylindrical ↔ conical).
For each variant: how far the COM moves from the baseline's (largest distance
over the output times, m), how far the attitude turns (largest angle between the
best-fit attitudes, deg), and what the effect costs in wall time (the baseline's
minus the variant's when the scene has it, the other way round when not).  An
effect whose COM change is below the scene's ``solver.tolerance`` and whose
attitude change is below 0.01° is flagged *negligible*.
"""

from __future__ import annotations

import math

from missions.scenario.errors import ScenarioError
from missions.scenario.loading import load_scene
from missions.studies.orbit_accuracy import orbit_errors, run_orbit_trajectory

#: Attitude change (deg) below which an effect counts as negligible.
NEGLIGIBLE_ATTITUDE_DEG = 0.01
#: Shadow models in order of fidelity.
SHADOW_LEVELS = ("none", "cylindrical", "conical")


def variants(effects) -> dict:
    """effect name -> (description, ``--set`` overrides, whether the scene has it); the
    overrides are ``None`` where the variant means nothing (a shadow without SRP)."""
    gradient, extended = effects["gravity_gradient"], effects["extended_body"]
    j2, srp, drag = effects["gravity"] == "j2", effects["srp"] is not None, effects["drag"] is not None
    level = SHADOW_LEVELS.index(effects["shadow"])
    other = SHADOW_LEVELS[level - 1] if level > 0 else SHADOW_LEVELS[1]
    return {
        "gravity_gradient": ("gravity gradient across the nodes",
                             (f"effects.gravity_gradient={str(not gradient).lower()}",), gradient),
        "extended_body": ("extended-body correction of the COM",
                          (f"effects.extended_body={str(not extended).lower()}",), extended),
        "j2": ("J2 of the primary", (f'effects.gravity="{"point" if j2 else "j2"}"',), j2),
        "srp": ("solar radiation pressure", (f"effects.srp={str(not srp).lower()}",), srp),
        "shadow": (f"shadow {effects['shadow']} against {other}",
                   (f'effects.shadow="{other}"',) if srp else None,
                   level > SHADOW_LEVELS.index(other)),
        "drag": ("drag, exponential atmosphere", (f"effects.drag={str(not drag).lower()}",), drag),
    }


def effect_budget(name_or_path, overrides=(), duration=None, on_row=lambda row: None):
    """Rows (dicts) of the effect budget: effect, description, in_scene, COM change (m),
    attitude change (deg), wall-time cost (s), note ("negligible", "not applicable: …")."""
    overrides = tuple(overrides)
    if duration is not None:
        overrides += (f'scene.duration="{duration!r} s"',)
    scene = load_scene(name_or_path, overrides)
    if scene.orbit is None:
        raise ScenarioError(scene.path, ("orbit",), "the effect budget needs an [orbit] scene")
    tolerance = scene.solver["tolerance"]
    baseline = run_orbit_trajectory(scene)
    rows = []
    for effect, (text, switch, present) in variants(scene.effects).items():
        row = {"effect": effect, "description": text, "in_scene": present,
               "com_change_m": math.nan, "attitude_change_deg": math.nan,
               "cost_s": math.nan, "note": ""}
        try:
            if switch is None:
                raise ScenarioError(scene.path, ("effects", "srp"), "the shadow acts through SRP")
            variant = run_orbit_trajectory(load_scene(name_or_path, [*overrides, *switch]))
        except ScenarioError as error:
            row["note"] = f"not applicable: {error}"
        else:
            change = orbit_errors(variant, baseline)
            cost = baseline.wall_time - variant.wall_time
            row.update(com_change_m=change["com_position_error"],
                       attitude_change_deg=change["attitude_error"],
                       cost_s=cost if present else -cost)
            if (row["com_change_m"] < tolerance
                    and row["attitude_change_deg"] < NEGLIGIBLE_ATTITUDE_DEG):
                row["note"] = f"negligible (below the {tolerance:g} m tolerance)"
        rows.append(row)
        on_row(row)
    return scene, baseline, rows


def format_budget(scene, baseline, rows) -> str:
    """The effect budget as markdown."""
    lines = [f"{scene.name}, {scene.duration:g} s: baseline {baseline.wall_time:.2f} s wall", "",
             "| effect | in scene | COM change (m) | attitude change (deg) | cost (s) | note |",
             "| --- | --- | ---: | ---: | ---: | --- |"]
    for r in rows:
        vals = " | ".join("—" if math.isnan(r[k]) else f"{r[k]:.2e}"
                          for k in ("com_change_m", "attitude_change_deg"))
        cost = "—" if math.isnan(r["cost_s"]) else f"{r['cost_s']:+.2f}"
        lines.append(f"| {r['description']} | {'yes' if r['in_scene'] else 'no'} | {vals} "
                     f"| {cost} | {r['note']} |")
    return "\n".join(lines)
