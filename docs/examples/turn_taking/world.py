"""A turn-taking game as a btsynth world: a robot and a child roll a ball to each other.

Written against the documented protocol alone (`bt_runtime.world`, DESIGN.md §9).  The
robot senses whose turn it is, the child's attention, and whether the child has just
played; the child knows nothing of the tree.  The parameters, each with what it means,
are world.toml beside this file (a `--world FILE` is merged over them).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from functools import partial
from pathlib import Path

import numpy as np

from bt_runtime.world import RUNNING, SUCCESS, Leaf, Parameters, Registration, Status, Step, World

TURN, PROMPT, CALL, PRAISE = "(take-turn)", "(prompt)", "(call-back)", "(praise)"


class TurnTaking(World):
    defaults = (Path(__file__).parent / "world.toml").read_text(encoding="utf-8")

    @classmethod
    def draw_person(cls, parameters: Parameters, rng: np.random.Generator) -> dict[str, float]:
        return {key: round(float(rng.uniform(*parameters.pair(f"population.{key}", low=0.0))), 3)
                for key in parameters.table("population")}

    def __init__(self, parameters: Parameters, rng: np.random.Generator,
                 person: Mapping[str, float] | None = None) -> None:
        self.rng = rng
        self.child = dict(person or self.draw_person(parameters, rng))
        times = parameters.numbers("robot.durations", 4, low=0.1)
        self.durations = dict(zip((TURN, PROMPT, CALL, PRAISE), times))
        self.turn, self.attending, self.played = "robot", True, False
        self.now, self.prompted_until, self.on_task = 0.0, -1.0, 0.0
        self.doing: dict[int, tuple[str, float]] = {}  # leaf → (action, when it ends)
        self.turns = self.prompts = 0

    def registration(self) -> Registration:
        r = Registration()
        for atom in ("(turn robot)", "(turn child)", "(attention on-task)",
                     "(attention off-task)", "(just-played)"):  # true when the robot senses it
            r.condition(atom, lambda leaf, atom=atom: atom in self.observe())
        for action in (TURN, PROMPT, CALL, PRAISE):
            r.action(action, partial(self._start, action), self._running, self._halted)
        return r.sync_action("(wait)", lambda leaf: SUCCESS)

    def _start(self, action: str, leaf: Leaf) -> Status:
        self.played = self.played and action != TURN
        self.prompts += action == PROMPT
        self.doing[leaf.uid] = (action, self.now + self.durations[action])
        return self._running(leaf)

    def _halted(self, leaf: Leaf) -> None:  # the robot stops at once
        self.doing.pop(leaf.uid, None)

    def _running(self, leaf: Leaf) -> Status:
        action, end = self.doing[leaf.uid]
        if self.now + 1e-9 < end:
            return RUNNING
        del self.doing[leaf.uid]
        if action == TURN:
            self.turn = "child"
        elif action == PROMPT:
            self.prompted_until = self.now + 3.0
        elif action == PRAISE:
            self.played = False
        if action in (CALL, PRAISE) and not self.attending:
            chance = self.child["call_chance" if action == CALL else "praise_chance"]
            self.attending = bool(self.rng.random() < chance)
        return SUCCESS

    def observe(self) -> tuple[str, ...]:
        atoms = [f"(turn {self.turn})", f"(attention {'on' if self.attending else 'off'}-task)"]
        return tuple(sorted(atoms + (["(just-played)"] if self.played else [])))

    def advance(self, period: float) -> bool:
        c, draw = self.child, self.rng.random
        if self.attending:
            self.on_task += period
            self.attending = draw() >= 1 - math.exp(-period / c["drift_s"])
            gain = c["prompt_gain"] if self.now < self.prompted_until else 1.0
            if self.turn == "child" and draw() < 1 - math.exp(-period * gain / c["turn_s"]):
                self.turn, self.played, self.turns = "robot", True, self.turns + 1
        elif draw() < 1 - math.exp(-period / c["return_s"]):
            self.attending = True
        self.now += period
        return True

    def state(self) -> dict[str, object]:  # recorded with every step
        return {"child_turns": self.turns, "robot": [a for a, _ in self.doing.values()]}

    def measures(self, steps: Sequence[Step]) -> dict[str, float]:
        seconds = max(self.now, 1e-9)
        return {"turns_per_minute": 60.0 * self.turns / seconds,
                "prompts_per_turn": self.prompts / max(self.turns, 1),
                "time_on_task": self.on_task / seconds}
