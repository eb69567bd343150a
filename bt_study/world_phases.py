"""A world of one's own as a study's phases: the `bt_study.within.Phases` of any World.

A participant is the world's `draw_person(parameters, rng)`; a phase builds the world of
that person (`World(parameters, rng, person)`), ticks the condition's tree in it for the
phase's length (the control: the world with no tree, `bt_runtime.world.idle`), and
measures it with `world.measures(steps)`; with `record`, it keeps every phase's steps (the
log `btsynth fit` reads).  Phases are fresh: a user's world starts each
phase anew (a world that can carry its state from one phase to the next is a bundled
world's own instance, as GoBot's is).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from bt_runtime.parameters import Parameters
from bt_runtime.world import World, idle, run, start
from bt_study.errors import StudyError
from bt_study.within import Condition, Design


@dataclass(frozen=True)
class WorldPhases:
    """The phases of a study in `world`, a World subclass, with its `parameters`."""

    world: type[World]
    parameters: Parameters
    name: str = "the world"
    record: bool = False  # keep every phase's steps (`records`, in the order run)
    records: list[tuple[str, list[dict[str, object]]]] = field(default_factory=list)

    def make(self, rng: np.random.Generator, person: Mapping[str, object]) -> World:
        """The world of one phase (the user's constructor: what it raises, it raises)."""
        return self.world(self.parameters, rng, person)  # type: ignore[call-arg]

    def person(self, rng: np.random.Generator) -> Mapping[str, object]:
        return self.world.draw_person(self.parameters, rng)

    def describe(self, person: Mapping[str, object]) -> dict[str, Any]:
        return {"person": dict(person)}

    def check(self, condition: Condition) -> None:
        if condition.tree is not None:
            probe = self.make(np.random.default_rng(0),
                              self.world.draw_person(self.parameters, np.random.default_rng(0)))
            start(condition.tree, probe, path=condition.source)

    def phase(self, condition: Condition, person: Mapping[str, object],
              rng: np.random.Generator, previous: None, design: Design
              ) -> tuple[dict[str, float], None]:
        world = self.make(rng, person)
        ticks = max(1, round(design.phase_seconds * design.hz))
        if condition.tree is None:
            steps = idle(world, design.hz, ticks)
        else:
            engine = start(condition.tree, world, hz=design.hz, path=condition.source)
            steps = run(engine, world, max_ticks=ticks)
        if self.record:
            self.records.append((condition.name, [step.as_json() for step in steps]))
        found = dict(world.measures(steps))
        bad = [k for k, v in found.items()
               if isinstance(v, bool) or not isinstance(v, (int, float)) or v != v]
        if not found or bad:
            raise StudyError(f"{self.name}: measures() must give numbers by name, got "
                             f"{found!r}")
        return {k: float(v) for k, v in found.items()}, None
