"""The GoBot study, simulated: the paper's within-subjects data collection (GoBot §4-§5).

Design (§4, §4.2): each simulated child meets the paper's three phases — *control* (GoBot
present, inactive), *M-BT* (the manually designed tree), *S-BT* (the synthesized tree) —
for five minutes each, back to back in one session, in an order from a balanced Latin
square (`bt_study.design`: the six orders of three conditions, each at least once among
11 children).  Extra conditions — the LIDAR-policy robot the paper suggests (§6.2) and any
other tree — come *after* the three, in the order given, for every child: the paper's part
of each session is then exactly what it would be without them, and so are the children.
"Back to back" is taken literally: each phase starts where the previous one left the robot
(pose) and the child (position, habituation to each cue); the session's first phase starts
from the world's `[robot] start` and a free spot for the child.

Measures per phase (`bt_study.gobot_measures`, §4.4): mean child-robot distance and
ambulatory movement from the overhead tracker's centroids, exactly as the paper computes
them; the child's steps, in place of the ActiGraph's ankle movements (no inertial signal
is simulated); the time at social-interaction distance or closer, in place of the parents'
engagement rating (no parent is simulated).

Analysis (§4.4, §5): a one-way RM-ANOVA per measure over the three paper conditions, F(2,
2(n-1)), p, η², partial η², Mauchly and Greenhouse-Geisser reported, Tukey on paired
differences; the paper's counts ("k of n closer than control").  Extra conditions are
described and compared with control beside the ANOVA (counts, Wilcoxon signed-rank), never
inside it.

Randomness: one `numpy.random.Generator(seed)`; the plan (orders, children) from its first
spawned stream (`plan_study`), the phases from its second: each participant has a stream of
its own, and each phase of its session one spawned from that (one Generator per run), so
adding a condition or a participant changes no child and no phase already there.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from bt_runtime.mocks.gobot import Carry, GobotWorld
from bt_runtime.mocks.gobot_config import World
from bt_runtime.mocks.gobot_population import Child, sample_child
from bt_runtime.spec import Tree
from bt_runtime.world import start
from bt_study.design import Progress, StudyPlan, no_progress, plan_study
from bt_study.errors import StudyError
from bt_study.gobot_measures import PhaseMeasures, run_phase
from bt_study.stats import Analysis, Relation, analyse, count_paired, describe, signed_rank
from btsynth.precision import json_text

if TYPE_CHECKING:
    from ppddl.ast import Domain, Problem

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


@dataclass(frozen=True, slots=True)
class Condition:
    """One condition of the study: its name, its tree (None: the robot inactive; its leaves
    named through any label map already), and where the tree came from."""

    name: str
    tree: Tree | None
    source: str = ""
    nodes: int | None = None


@dataclass(frozen=True, slots=True)
class Session:
    """One child's session: who, in which order, and each phase's measures."""

    id: str
    child: Child
    order: tuple[str, ...]
    phases: Mapping[str, PhaseMeasures]

    def as_json(self) -> dict[str, Any]:
        return {"id": self.id, "age": round(self.child.age, 3), "child": self.child.as_json(),
                "order": list(self.order),
                "phases": {c: self.phases[c].as_json() for c in self.order}}


@dataclass(frozen=True, slots=True)
class StudyRun:
    """A finished study: results.json's data, and the analyses behind its tests (one per
    measure; none with fewer than 3 participants) for the figure and the report."""

    results: dict[str, Any]
    analyses: dict[str, Analysis]


# ---------------------------------------------------------------- the trees


def synthesized_tree(domain: Domain, problem: Problem | None) -> Tree:
    """The S-BT: the tree `bt_synth.pipeline` compiles from the GoBot model, with the
    default options (as `btsynth compile domains/gobot.ppddl` writes docs/gobot.xml)."""
    from bt_synth import pipeline
    from bt_synth.options import Options

    synthesis = pipeline.run(domain, problem, Options()).synthesis
    if synthesis is None:
        raise StudyError(f"{domain.name}: the pipeline built no tree")
    return synthesis.tree


def check_conditions(conditions: Sequence[Condition], world: World) -> None:
    """The paper's three first, names distinct, every tree's leaves bound in the world."""
    names = [c.name for c in conditions]
    if tuple(names[:3]) != PAPER_CONDITIONS:
        raise StudyError(f"the study's first conditions are {', '.join(PAPER_CONDITIONS)}, "
                         f"not {', '.join(names[:3]) or 'none'}")
    if len(set(names)) != len(names):
        raise StudyError(f"conditions must be distinct: {', '.join(names)}")
    for c in conditions:
        if c.name == CONTROL and c.tree is not None:
            raise StudyError("control is the inactive robot: it has no tree")
        if c.name != CONTROL and c.tree is None:
            raise StudyError(f"condition {c.name} has no tree")
        if c.tree is not None:  # bind now, so that a bad leaf fails before minutes of work
            probe = GobotWorld(world, sample_child(world, np.random.default_rng(0)),
                               np.random.default_rng(0), seconds=0.1, path=c.source)
            start(c.tree, probe, path=c.source)


# ---------------------------------------------------------------- the study


def plan(world: World, participants: int, seed: int) -> tuple[StudyPlan[Child],
                                                                np.random.Generator]:
    """The orders and children of a study with this seed, and the stream of its phases."""
    if participants < 1:
        raise StudyError(f"a study needs at least one participant, not {participants}")
    plan_rng, phase_rng = np.random.default_rng(seed).spawn(2)
    return (plan_study(PAPER_CONDITIONS, participants, plan_rng,
                       lambda g: sample_child(world, g)), phase_rng)


def run_sessions(conditions: Sequence[Condition], world: World, *, participants: int,
                 seconds: float, hz: float, seed: int, fresh: bool = False,
                 progress: Progress = no_progress) -> tuple[Session, ...]:
    """Run every child's session (see the module docstring) and measure each phase;
    `fresh` starts every phase as the first (robot at `[robot] start`, child anywhere)."""
    check_conditions(conditions, world)
    if not seconds > 0 or not hz > 0:
        raise StudyError(f"phases need a positive length and rate, not {seconds} s at {hz} Hz")
    by_name = {c.name: c for c in conditions}
    extra = tuple(c.name for c in conditions[3:])
    design, phase_rng = plan(world, participants, seed)
    total = participants * len(conditions)
    progress(0, total, f"{design.assignments[0].id} {design.assignments[0].order[0]}")
    done = 0
    sessions = []
    for assignment, stream in zip(design.assignments, phase_rng.spawn(participants)):
        order = assignment.order + extra
        phases: dict[str, PhaseMeasures] = {}
        carry: Carry | None = None
        for name, rng in zip(order, stream.spawn(len(order))):
            c = by_name[name]
            phase = run_phase(c.tree, world, assignment.participant, rng, seconds, hz,
                              path=c.source, carry=carry)
            phases[name] = phase.measures
            carry = None if fresh else phase.run.end
            done += 1
            progress(done, total, f"{assignment.id} {name}")
        sessions.append(Session(assignment.id, assignment.participant, order, phases))
    return tuple(sessions)


def table(sessions: Sequence[Session], measure: str,
          conditions: Sequence[str]) -> dict[str, list[float]]:
    """condition → one value of `measure` per participant, in participant order, as
    results.json stores it (so that its tests can be recomputed from its numbers)."""
    return {c: [float(s.phases[c].as_json()[measure]) for s in sessions] for c in conditions}


def test_of(data: Mapping[str, Sequence[float]]) -> tuple[Analysis | None, dict[str, Any]]:
    """The RM-ANOVA and Tukey of one measure over the paper's conditions, as results.json
    stores them; with fewer than 3 participants the numbers are null and a note says why."""
    n = len(data[CONTROL])
    if n >= 3:
        analysis = analyse(data, PAPER_CONDITIONS)
        return analysis, analysis.as_json()
    k = len(PAPER_CONDITIONS)
    return None, {"conditions": list(PAPER_CONDITIONS), "n": n, "F": None,
                  "df": [k - 1, (k - 1) * (n - 1)], "p": None, "eta2": None,
                  "partial_eta2": None, "tukey": [],
                  "note": f"a repeated-measures test needs at least 3 participants, got {n}"}


def analyse_sessions(sessions: Sequence[Session], conditions: Sequence[Condition],
                     meta: Mapping[str, Any]) -> tuple[dict[str, Any], dict[str, Analysis]]:
    """results.json's data, and the analyses (None-free) for the figure and the report."""
    names = [c.name for c in conditions]
    extra = names[3:]
    tests: dict[str, Any] = {}
    counts: dict[str, Any] = {}
    beside: dict[str, Any] = {name: {} for name in extra}
    analyses: dict[str, Analysis] = {}
    for measure in MEASURES:
        data = table(sessions, measure, names)
        analysis, tests[measure] = test_of(data)
        if analysis is not None:
            analyses[measure] = analysis
        relation = COUNTS[measure][0]
        counts[measure] = {c: count_paired(data, c, CONTROL, relation).as_json()
                           for c in names[1:]}
        for name in extra:
            beside[name][measure] = {
                "descriptives": describe(name, data[name]).as_json(),
                "vs_control": {"count": counts[measure][name],
                               "signed_rank": signed_rank(data[name],
                                                          data[CONTROL]).as_json()}}
    results = {"study": dict(meta), "participants": [s.as_json() for s in sessions],
               "tests": tests, "counts": counts, "extra": beside}
    return results, analyses


def run_study(conditions: Sequence[Condition], world: World, *, participants: int = 11,
              seconds: float = 300.0, hz: float = 10.0, seed: int = 0, fresh: bool = False,
              progress: Progress = no_progress) -> StudyRun:
    """Run and analyse the study (`bt_study.gobot_report` draws and reports it)."""
    sessions = run_sessions(conditions, world, participants=participants, seconds=seconds,
                            hz=hz, seed=seed, fresh=fresh, progress=progress)
    meta = {
        "name": "gobot", "seed": seed, "participants": participants,
        "phase_seconds": seconds, "hz": hz,
        "conditions": [c.name for c in conditions],
        "anova_conditions": list(PAPER_CONDITIONS),
        "extra_conditions": [c.name for c in conditions[3:]],
        "orders": "balanced Latin square (Williams design) over control, M-BT, S-BT; extra "
                  "conditions after them, in the order given",
        "session": ("fresh: every phase starts with the robot at [robot] start and the child "
                    "at a free spot" if fresh else
                    "back to back: each phase starts where the previous one left the robot "
                    "and the child"),
        "trees": {c.name: {"source": c.source, "nodes": c.nodes} for c in conditions},
        "world": world.as_json(),
    }
    return StudyRun(*analyse_sessions(sessions, conditions, meta))


def results_json(results: Mapping[str, Any]) -> str:
    """results.json's text: stable key order, one-space indent, non-finite numbers null."""
    return json_text(results) + "\n"
