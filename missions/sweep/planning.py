"""The plan of a sweep: every run, its place in the grid, its overrides and its file.

The runs are the Cartesian product of the ``--over`` axes (:mod:`missions.sweep.axes`),
times ``--samples`` Monte Carlo samples (:mod:`missions.sweep.random_fields`), in C
order (the last axis, then the sample, varies fastest). Each run's scene is loaded and
validated here, before anything runs, so a bad value costs no simulation time. A run's
file name is generated from its index alone (``run-0007.nc``), never from a scene name
or a value, so that no user text can steer it out of the sweep's folder.
"""

from __future__ import annotations

import itertools
import math
import os
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

from missions.scenario.errors import ScenarioError
from missions.sweep.axes import Axis, axis, check_fields, parse_over
from missions.sweep.random_fields import RANDOM_FIELDS, Draw, draw, sample_seeds

if TYPE_CHECKING:
    from missions.scenario.loading import Scene

#: Most runs one sweep may plan: each is loaded and validated before the first starts
#: (about 10 ms each), and each writes a file.
MAX_RUNS = 10_000


@dataclass(frozen=True)
class PlannedRun:
    """One run of a sweep."""

    index: int                      #: 0-based, in the plan's C order
    position: tuple[int, ...]       #: index along each axis, then the sample's
    values: dict[str, str]          #: swept and drawn fields, key → value as written
    seed: int | None                #: the sample's seed (None without --samples)
    overrides: tuple[str, ...]      #: every ``--set`` of the run, in order
    draws: tuple[Draw, ...]         #: the numbers its random fields drew
    file: str                       #: its dataset's file name, ``run-0007.nc``


@dataclass(frozen=True)
class SweepPlan:
    """A planned sweep: the runs, the grid's axes, and the samples' seeds."""

    runs: tuple[PlannedRun, ...]
    axes: tuple[Axis, ...]
    seeds: tuple[int, ...] | None   #: one per sample (None without --samples)
    seed: int | None                #: the --seed they were spawned from

    @property
    def dims(self) -> tuple[str, ...]:
        """The grid's dimensions: one per axis, then ``sample`` for a Monte Carlo sweep."""
        return (*(a.name for a in self.axes), *(("sample",) if self.seeds is not None else ()))

    @property
    def shape(self) -> tuple[int, ...]:
        """The grid's size along :attr:`dims`."""
        sizes = [len(a.texts) for a in self.axes]
        return (*sizes, *((len(self.seeds),) if self.seeds is not None else ()))


def check_positive(flag: str, value: int | None, what: str) -> None:
    """Refuse a count flag below 1 (one line naming the flag)."""
    if value is not None and value < 1:
        raise ScenarioError(flag, (), f"expected {what} >= 1; found {value}")


def _load(scene_ref: str | os.PathLike[str], overrides: Sequence[str], swept: int) -> Scene:
    """The scene with ``overrides``, the last ``swept`` of them from ``--over``: an error
    in one of those names ``--over``, not ``--set``."""
    from missions.api import load_scene

    try:
        return load_scene(scene_ref, overrides)
    except ScenarioError as error:
        ours = {f"--set {text}" for text in overrides[len(overrides) - swept:]} if swept else set()
        if error.path in ours:
            raise error.relocated("--over " + error.path.removeprefix("--set ")) from None
        raise


def plan(scene_ref: str | os.PathLike[str], overs: Sequence[str], overrides: Sequence[str] = (),
         samples: int | None = None, seed: int = 0,
         randoms: Sequence[tuple[str, float]] = ()) -> SweepPlan:
    """Plan and validate the sweep of ``scene_ref`` (module docstring)."""
    check_positive("--samples", samples, "a number of Monte Carlo samples")
    if seed < 0:
        raise ScenarioError("--seed", (), f"expected an integer >= 0; found {seed}")
    if randoms and not samples:
        raise ScenarioError("--random", (), "needs --samples N (the number of random draws)")
    if samples and not randoms:
        raise ScenarioError("--samples", (), "needs --random FIELD=VALUE: without a random "
                            "field the samples would be identical runs")
    check_fields(overs, overrides, [RANDOM_FIELDS[name].sets for name, _ in randoms])
    sizes = [len(parse_over(text)[1]) for text in overs]
    count = math.prod(sizes) * (samples or 1)
    if count > MAX_RUNS:
        raise ScenarioError("--over" if sizes else "--samples", (), f"expected at most "
                            f"{MAX_RUNS} runs in one sweep; these values make {count}")
    base = _load(scene_ref, overrides, 0)
    axes = tuple(axis(text, base.raw) for text in overs)
    seeds = sample_seeds(seed, samples) if samples else None
    width = max(4, len(str(count - 1)))
    runs: list[PlannedRun] = []
    for position in itertools.product(*(range(n) for n in sizes)):
        combo = {a.field: a.texts[i] for a, i in zip(axes, position, strict=True)}
        swept = (*overrides, *(f"{k}={v}" for k, v in combo.items()))
        scene = _load(scene_ref, swept, len(combo)) if combo else base
        for sample, s in enumerate(seeds if seeds is not None else [None]):
            drawn, draws = draw(scene, randoms, s) if s is not None else ({}, [])
            full = (*swept, *(f"{k}={v}" for k, v in drawn.items()))
            if drawn:
                _load(scene_ref, full, 0)
            index = len(runs)
            runs.append(PlannedRun(index, (*position, *((sample,) if s is not None else ())),
                                   {**combo, **drawn}, s, full, tuple(draws),
                                   f"run-{index:0{width}d}.nc"))
    return SweepPlan(tuple(runs), axes, None if seeds is None else tuple(seeds),
                     seed if samples else None)
