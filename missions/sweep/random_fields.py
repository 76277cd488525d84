"""The random fields of a Monte Carlo sweep (``--samples N --seed S --random FIELD=VALUE``).

Each sample's seed is spawned from ``--seed`` by :class:`numpy.random.SeedSequence`
(independent streams, NumPy's recommended way to seed parallel work); each run draws
its fields with ``numpy.random.default_rng(seed)``. The same N seeds serve every
``--over`` combination (common random numbers: the combinations are compared on the
same draws). A draw gives the ``--set`` overrides of its run and the drawn numbers, in
SI units, that the combined dataset holds as coordinates along ``sample``
(docs/outputs.md, "Sweeps").
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence
from typing import TYPE_CHECKING, Any, NamedTuple

import numpy as np

from missions.scenario.errors import ScenarioError

if TYPE_CHECKING:
    from missions.scenario.loading import Scene


class Draw(NamedTuple):
    """Numbers a random field drew for one run: a coordinate of the combined dataset."""

    name: str                   #: coordinate name, a valid identifier
    value: np.ndarray           #: the drawn numbers, SI, along ``dims``
    dims: tuple[str, ...]       #: the value's own dimensions (beyond ``sample``)
    attrs: dict[str, Any]       #: units, long_name and the scenario field it sets


#: What a random field's function returns: the overrides (key → TOML text) and the draws.
Drawn = tuple[dict[str, str], list[Draw]]


def _attitude_error(scene: Scene, sigma: float, rng: np.random.Generator) -> Drawn:
    """Initial attitude error: a rotation vector with independent normal components of
    standard deviation ``sigma`` (rad), as ``orbit.attitude_offset``."""
    if scene.orbit is None:
        raise ScenarioError("--random", ("attitude_error",), f"needs a scene with [orbit]; "
                            f"{scene.name} has none")
    offset = rng.normal(0.0, sigma, 3)
    components = ", ".join(f'"{float(v)!r} rad"' for v in offset)
    return ({"orbit.attitude_offset": f"[{components}]"},
            [Draw("orbit_attitude_offset", offset, ("xyz",),
                  {"units": "rad", "field": "orbit.attitude_offset",
                   "long_name": "drawn initial attitude error (rotation vector)"})])


def _srp_spread(scene: Scene, relative: float, rng: np.random.Generator) -> Drawn:
    """SRP coefficient spread: the radiation pressure times 1 + ``relative``·N(0, 1),
    floored at 0.

    The scene must fix ``effects.srp.pressure``: without it the pressure follows the
    solar flux at the Sun distance (:func:`orbit.srp.solar_pressure`), not one number
    to spread."""
    srp = scene.effects.srp
    if srp is None:
        raise ScenarioError("--random", ("srp_spread",), f"needs effects.srp; {scene.name} "
                            "has none")
    if srp.pressure is None:
        raise ScenarioError("--random", ("srp_spread",), "needs a fixed effects.srp.pressure "
                            f"to spread ({scene.name} takes it from the solar flux)")
    pressure = float(srp.pressure * max(1.0 + relative * rng.normal(), 0.0))
    return ({"effects.srp.pressure": f'"{pressure!r} Pa"'},
            [Draw("effects_srp_pressure", np.array(pressure), (),
                  {"units": "Pa", "field": "effects.srp.pressure",
                   "long_name": "drawn radiation pressure"})])


def _broken_cells(scene: Scene, count: float, rng: np.random.Generator) -> Drawn:
    """``count`` cells drawn uniformly without replacement, given the kind ``broken``."""
    nx, ny, nz = scene.structure.cells
    if scene.structure.kinds:
        raise ScenarioError("--random", ("broken_cells",), f"needs a scene without "
                            f"[[structure.kinds]] (it would replace {scene.name}'s)")
    if count != int(count) or not 1 <= count <= nx * ny * nz:
        raise ScenarioError("--random", ("broken_cells",), f"expected a whole number of cells "
                            f"from 1 to the scene's {nx * ny * nz}; found {count:g}")
    cells = sorted(rng.choice(nx * ny * nz, size=int(count), replace=False).tolist())
    return ({"structure.kinds": f'[{{kind = "broken", cells = {cells}}}]'},
            [Draw("broken_cells", np.array(cells), ("broken_cell",),
                  {"field": "structure.kinds", "long_name": "cells drawn broken (0-based "
                   "cell ids, lexicographic i, j, k order)"})])


class RandomField(NamedTuple):
    """A ``--random`` field: the quantity kind of its VALUE, the scenario field it sets,
    and the function drawing it."""

    kind: str
    sets: str
    draw: Callable[[Scene, float, np.random.Generator], Drawn]


#: ``--random FIELD=VALUE`` → what it draws.
RANDOM_FIELDS: dict[str, RandomField] = {
    "attitude_error": RandomField("angle", "orbit.attitude_offset", _attitude_error),
    "srp_spread": RandomField("dimensionless", "effects.srp.pressure", _srp_spread),
    "broken_cells": RandomField("dimensionless", "structure.kinds", _broken_cells),
}


def parse_random(text: str) -> tuple[str, float]:
    """``"attitude_error=1 deg"`` → ``("attitude_error", 0.01745...)`` (SI)."""
    from missions.scenario.quantities import parse_quantity

    name, sep, value = text.partition("=")
    name = name.strip()
    if not sep or name not in RANDOM_FIELDS:
        raise ScenarioError("--random", (), f"expected FIELD=VALUE with FIELD one of "
                            f"{', '.join(RANDOM_FIELDS)}; found {text!r}")
    si = parse_quantity(value.strip(), RANDOM_FIELDS[name].kind, file="--random", field=(name,))
    if si < 0:
        raise ScenarioError("--random", (name,), f"expected a value >= 0 (a spread or a count); "
                            f"found {value.strip()!r}")
    return name, si


def parse_randoms(texts: Sequence[str]) -> list[tuple[str, float]]:
    """Every ``--random``, each field at most once."""
    randoms = [parse_random(text) for text in texts]
    names = [name for name, _ in randoms]
    for name in dict.fromkeys(names):
        if names.count(name) > 1:
            raise ScenarioError("--random", (name,), "given more than once; give each random "
                                "field once")
    return randoms


def sample_seeds(seed: int, samples: int) -> list[int]:
    """One independent 63-bit seed per sample, spawned from ``seed``."""
    return [int(s.generate_state(1, np.uint64)[0] >> np.uint64(1))
            for s in np.random.SeedSequence(seed).spawn(samples)]


def draw(scene: Scene, randoms: Iterable[tuple[str, float]], seed: int) -> Drawn:
    """The overrides and draws of the ``randoms`` [(field, value)] for ``seed``."""
    rng = np.random.default_rng(seed)
    overrides: dict[str, str] = {}
    draws: list[Draw] = []
    for name, value in randoms:
        more, numbers = RANDOM_FIELDS[name].draw(scene, value, rng)
        overrides.update(more)
        draws += numbers
    return overrides, draws


def random_overrides(scene: Scene, randoms: Iterable[tuple[str, float]], seed: int) -> dict[str, str]:
    """The ``--set`` overrides the ``randoms`` [(field, value)] draw for ``seed``."""
    return draw(scene, randoms, seed)[0]
