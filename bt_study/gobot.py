"""The GoBot study, simulated: the paper's within-subjects data collection (GoBot §4-§5).

An instance of the one study runner (`bt_study.within`).  Design (§4, §4.2): each simulated
child meets the paper's three phases — *control* (GoBot present, inactive), *M-BT* (the
manually designed tree), *S-BT* (the synthesized tree) — for five minutes each, back to
back in one session.  The LIDAR-policy robot the paper suggests (§6.2) and any other tree
are phases of the same session, and *every* condition is counterbalanced: the orders come
from a Williams design over all of them (DESIGN.md §10: an added baseline is never always
last, where its order and the child's habituation would be confounded).  "Back to back" is
taken literally: each phase starts where the previous one left the robot (pose) and the
child (position, habituation to each cue); the first phase starts from the world's `[robot]
start` and a free spot for the child.

Measures per phase (`bt_study.gobot_measures`, §4.4): mean child-robot distance and
ambulatory movement from the overhead tracker's centroids, exactly as the paper computes
them; the child's steps, in place of the ActiGraph's ankle movements (no inertial signal
is simulated); the time at social-interaction distance or closer, in place of the parents'
engagement rating (no parent is simulated).  Steps and time near are functions of the same
tracker positions as the other two: the study has two independent measures, not four.

Analysis (§4.4, §5): a one-way RM-ANOVA per measure over the three paper conditions, F(2,
2(n-1)), p, η², partial η², Mauchly and Greenhouse-Geisser reported, Tukey on paired
differences; the paper's counts ("k of n closer than control").  The other conditions are
described and compared with control beside the ANOVA (counts, Wilcoxon signed-rank).

Randomness: `bt_study.within` (one Generator; a stream per participant, one per phase).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from bt_runtime.mocks.gobot import Carry, GobotRun, GobotWorld
from bt_runtime.mocks.gobot_config import World
from bt_runtime.mocks.gobot_population import Child, sample_child
from bt_runtime.world import start
from bt_study.design import Progress, no_progress
from bt_study.errors import StudyError
from bt_study.gobot_measures import run_phase
from bt_study.stats import Relation
from bt_study.within import Condition, Design, Measure, Orders, WithinResult, run_within
from btsynth.precision import json_text

CONTROL, MANUAL, SYNTHESIZED, LIDAR = "control", "M-BT", "S-BT", "LIDAR"
PAPER_CONDITIONS = (CONTROL, MANUAL, SYNTHESIZED)
MEASURES = ("mean_distance", "ambulatory", "steps", "time_near")

# How the paper counts each measure against control (§5), and how the report says it.
COUNTS: dict[str, tuple[Relation, str]] = {
    "mean_distance": (Relation.LESS, "were closer to the robot"),
    "ambulatory": (Relation.GREATER, "moved farther"),
    "steps": (Relation.GREATER_EQUAL, "took equal or more steps"),
    "time_near": (Relation.GREATER, "spent more time near the robot"),
}
TITLES = {  # Fig. 9's panels, in its order; ours stand in for the two we cannot simulate
    "steps": ("Steps (for ankle movements)", "steps"),
    "ambulatory": ("Ambulatory movement", "m"),
    "mean_distance": ("Child–robot distance", "m"),
    "time_near": ("Time near (for engagement)", "s"),
}
UNITS = {"mean_distance": "m", "ambulatory": "m", "steps": "steps", "time_near": "s"}

# The paper's results (§5), for the report's comparison.
PAPER_RESULTS: dict[str, dict[str, Any]] = {
    "mean_distance": {"F": 16.5, "p": "p < .001", "eta2": 0.466, "counts": (9, 10),
                      "tukey": "control–M-BT, control–S-BT significant"},
    "ambulatory": {"F": None, "p": "p = .669", "eta2": None, "counts": (7, 7)},
    "steps": {"F": None, "p": "p = .226", "eta2": None, "counts": (7, 9)},
    "time_near": {"F": 7.8, "p": "p = .003", "eta2": 0.211, "counts": (7, 7),
                  "tukey": "control–M-BT, control–S-BT significant"},
}


MEASURE_LIST = tuple(Measure(m, TITLES[m][0], UNITS[m], COUNTS[m][0], COUNTS[m][1])
                     for m in MEASURES)


@dataclass
class GobotPhases:
    """The GoBot world as a study's phases (`bt_study.within.Phases`); `keep` sees every
    run (the GoBot loop records its decisions)."""

    world: World
    keep: Callable[[Condition, GobotRun], None] | None = None

    def person(self, rng: np.random.Generator) -> Child:
        return sample_child(self.world, rng)

    def describe(self, person: Child) -> dict[str, Any]:
        return {"age": round(person.age, 3), "child": person.as_json()}

    def check(self, condition: Condition) -> None:
        """Bind the tree now, so that a bad leaf fails before minutes of work."""
        if condition.tree is not None:
            probe = GobotWorld(self.world, sample_child(self.world, np.random.default_rng(0)),
                               np.random.default_rng(0), seconds=0.1, path=condition.source)
            start(condition.tree, probe, path=condition.source)

    def phase(self, condition: Condition, person: Child, rng: np.random.Generator,
              previous: Carry | None, design: Design) -> tuple[dict[str, float], Carry | None]:
        phase = run_phase(condition.tree, self.world, person, rng, design.phase_seconds,
                          design.hz, path=condition.source, carry=previous)
        if self.keep is not None:
            self.keep(condition, phase.run)
        return phase.measures.as_json(), phase.run.end


def check_conditions(conditions: Sequence[Condition]) -> None:
    """The paper's three first, control without a tree and every other with one."""
    names = [c.name for c in conditions]
    if tuple(names[:3]) != PAPER_CONDITIONS:
        raise StudyError(f"the study's first conditions are {', '.join(PAPER_CONDITIONS)}, "
                         f"not {', '.join(names[:3]) or 'none'}")
    for c in conditions:
        if c.name == CONTROL and c.tree is not None:
            raise StudyError("control is the inactive robot: it has no tree")
        if c.name != CONTROL and c.tree is None:
            raise StudyError(f"condition {c.name} has no tree")


def design_of(conditions: Sequence[Condition], *, participants: int, seconds: float,
              hz: float, fresh: bool = False) -> Design:
    """The study's design: every condition counterbalanced, the paper's three analysed."""
    check_conditions(conditions)
    return Design(tuple(conditions), participants, seconds, hz, Orders.WILLIAMS,
                  back_to_back=not fresh, control=CONTROL, analysed=PAPER_CONDITIONS)


def run_study(conditions: Sequence[Condition], world: World, *, participants: int = 11,
              seconds: float = 300.0, hz: float = 10.0, seed: int = 0, fresh: bool = False,
              progress: Progress = no_progress,
              keep: Callable[[Condition, GobotRun], None] | None = None,
              rng: np.random.Generator | None = None, prefix: str = "P"
              ) -> WithinResult[Child]:
    """Run and analyse the study (`bt_study.gobot_report` draws and reports it)."""
    design = design_of(conditions, participants=participants, seconds=seconds, hz=hz,
                       fresh=fresh)
    meta = {"name": "gobot",
            "orders_note": "a Williams design (balanced Latin square) over every condition",
            "session": ("fresh: every phase starts with the robot at [robot] start and the "
                        "child at a free spot" if fresh else
                        "back to back: each phase starts where the previous one left the "
                        "robot and the child"),
            "world": world.as_json()}
    return run_within(design, GobotPhases(world, keep), MEASURE_LIST,
                      seed=seed if rng is None else rng, progress=progress, meta=meta,
                      prefix=prefix)


def results_json(results: Mapping[str, Any]) -> str:
    """results.json's text: stable key order, one-space indent, non-finite numbers null."""
    return json_text(results) + "\n"
