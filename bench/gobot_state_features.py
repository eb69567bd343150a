"""Which richer GoBot state passes the GoBot loop's Markov check?  (Issue 23, part 5.)

    .venv/bin/python bench/gobot_state_features.py [SESSIONS PHASES]     # default 300 600

Records the loop's two world samples once, as `btsynth study gobot-loop --seed 0` draws
them (`bt_study.gobot_loop`: SESSIONS sessions of control, M-BT and S-BT from the seed's
stream 3, the paper's M-BT and S-BT; PHASES phases of a random robot from stream 4), and
for every decision the tracker's and the robot's own record around it.  Then, for each
candidate state, the decision's state and its successor are the paper's zone and motion
atoms plus the candidate's features, and `bt_study.gobot_loop.markov` compares the two
samples per (state, action) with at least 100 (the loop's threshold) and 30 decisions in
both: "differ of compared" (χ² p < .05), the count after Holm's correction over the pairs
compared (`Markov.different_holm`), mean total variation and the number of states seen.
Fewer pairs compared is less power: a state that leaves few pairs with enough decisions
has not passed, it was not tested.

Observable features (the tracker, the robot's own actions):
  walk       the tracked child moved more than 0.2 m over the last second (the world's
             `(infant-walking)`: sensing.motion_floor per frame, over sensing.walk_window)
  mot1       instead of the one-frame motion: toward / away / still from the last second's
             displacement (still under 0.2 m)
  band       the tracked distance in six bands (0.5, 0.91, 1.37, 1.83, 2.5 m)
  last       the robot's last action (the world's `(robot-last-action A)`), none at first
  lastc      its class: drove toward (F, F+S), drove away (KA, KA+B), cues only, none
  lastd      whether it drove toward, drove away, or neither
  face       the robot faces the child (heading within 90° of the bearing to it)
  bub        bubbles were on more than half of the last 60 s (the robot's own record)
Hidden, for the diagnosis only (the child's state in the mock; no robot observes it; a
feature marked `^` is added to the decision's state, not to its successor):
  mode       resting or walking a bout;  goal: where the bout goes (toy, floor, robot,
             bubbles, retreat);  hab: its habituation to bubbles in thirds
The child's habituation is read from the mock by wrapping `GobotWorld.state` here (the
world's own log leaves it out); nothing else is changed.
"""

from __future__ import annotations

import math
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import bt_runtime.mocks.gobot as gobot  # noqa: E402
from bt_runtime.mocks.gobot_config import load_world  # noqa: E402
from bt_runtime.mocks.gobot_population import sample_child  # noqa: E402
from bt_runtime.spec import from_xml  # noqa: E402
from bt_study.design import sample_participants  # noqa: E402
from bt_study.gobot import CONTROL, MANUAL, SYNTHESIZED, run_study  # noqa: E402
from bt_study.gobot_loop import EXPLORE, WORLD, Sample, _stream, markov, run_random  # noqa: E402
from bt_study.within import Condition  # noqa: E402
from bt_synth import fit as fitting  # noqa: E402
from bt_synth.fit import Transition  # noqa: E402

ACTIONS = tuple(f"({a})" for a in gobot.PAPER_ACTIONS)
ZONE = {z: short for z, short in zip(gobot.ZONES, ("DSI", "SI", "SP"))}
MOTION = {m: short for m, short in zip(gobot.MOTIONS, ("MT", "MA", "S"))}
CLASS = {"(follow)": "toward", "(follow-sounds)": "toward", "(keep-away)": "away",
         "(keep-away-bubbles)": "away", None: "none"}
BUBBLES = {"(bubbles)", "(keep-away-bubbles)", "(bubbles-lights-sounds)"}
BANDS = (0.5, 0.91, 1.37, 1.83, 2.5)
WINDOW, MOVED = 10, 0.2  # frames of the last second, and 0.02 m per frame over them
MINUTE = 600

CANDIDATES = (  # (label, features): observable first, then the diagnosis
    ("the paper's (zone, motion)", ""),
    ("+ walking (the previous variant)", "walk"),
    ("one-second motion instead of one frame's", "mot1"),
    ("+ six distance bands", "band"),
    ("+ walking + six distance bands", "walk+band"),
    ("+ walking + robot faces the child", "walk+face"),
    ("+ walking + bubbles > half of the last minute", "walk+bub"),
    ("+ the robot's last action", "last"),
    ("+ walking + the last action's class (toward, away, cues)", "walk+lastc"),
    ("+ walking + whether the last action drove toward or away", "walk+lastd"),
    ("+ walking + the robot's last action (this variant)", "walk+last"),
    ("+ walking + last action + faces the child", "walk+last+face"),
    ("hidden: + walking + the child's mode", "walk+^mode"),
    ("hidden: + walking + the child's mode and goal", "walk+^goal"),
    ("hidden: + walking + the child's habituation to bubbles", "walk+^hab"),
    ("hidden: the same, in the successor too", "walk+hab"),
    ("hidden: + walking + last action + mode and goal", "walk+last+^goal"),
)


@dataclass
class Phase:
    """One phase's decisions and the per-tick record they are read from."""

    rows: list[dict[str, Any]]
    child: np.ndarray  # (ticks, 2) float: the tracked child, m
    robot: np.ndarray  # (ticks, 2) float: the tracked robot, m
    heading: np.ndarray  # (ticks,) float: the robot's heading, rad
    bubbles: np.ndarray  # (ticks,) bool: bubbles on
    hidden: dict[int, tuple[str, float]]  # tick → (mode:goal, habituation to bubbles)


def _state_with_habituation(self: gobot.GobotWorld) -> dict[str, object]:
    found = _plain_state(self)
    found["habituation"] = self.kid.habituation[0]
    return found


_plain_state = gobot.GobotWorld.state
gobot.GobotWorld.state = _state_with_habituation  # type: ignore[method-assign]


def phase_of(run: gobot.GobotRun, label: str) -> Phase:
    steps = run.steps
    logged = [{"true_atoms": list(s.true_atoms), "actions": list(s.actions),
               "status": str(s.status)} for s in steps]
    decisions = fitting.decisions(logged, label)
    starts = [int(d.where.split("step ")[-1]) for d in decisions]
    rows: list[dict[str, Any]] = []
    last: str | None = None
    for k, (i, d) in enumerate(zip(starts, decisions)):
        j = starts[k + 1] if k + 1 < len(starts) else len(steps) - 1
        if len(d.actions) == 1 and d.next_true_atoms is not None and not d.cut:
            rows.append({"s": d.true_atoms, "a": d.actions[0], "t": d.next_true_atoms,
                         "i": i, "j": j, "last": last})
        last = d.actions[0] if len(d.actions) == 1 else last
    states: list[Any] = [s.state for s in steps]
    hidden = {}
    for r in rows:
        for at in (r["i"], r["j"]):
            state = states[at]
            hidden[at] = (str(state["child_state"]), float(state["habituation"]))
    return Phase(rows, np.array([s["tracked"]["child"] for s in states]),
                 np.array([s["tracked"]["robot"] for s in states]),
                 np.array([s["robot"]["theta"] for s in states]),
                 np.array(["bubbles" in s["cues"] for s in states]), hidden)


def record(sessions: int, phases: int) -> tuple[list[Phase], list[Phase]]:
    """The loop's two world samples (its streams 3 and 4 for seed 0)."""
    world = load_world()
    world = replace(world, sensing=replace(world.sensing, walking=True))
    manual = from_xml((ROOT / "domains/gobot_manual.xml").read_text(), "gobot_manual.xml")
    sbt = from_xml((ROOT / "docs/gobot.xml").read_text(), "docs/gobot.xml")
    study: list[Phase] = []

    def keep(condition: Condition, run: gobot.GobotRun) -> None:
        if condition.name != CONTROL:
            study.append(phase_of(run, f"{condition.name} {len(study)}"))

    conditions = [Condition(CONTROL, None), Condition(MANUAL, manual),
                  Condition(SYNTHESIZED, sbt)]
    run_study(conditions, world, participants=sessions, seconds=300.0, hz=10.0, keep=keep,
              rng=_stream(0, WORLD), prefix="W")
    people_rng, explore_rng = _stream(0, EXPLORE).spawn(2)
    people = sample_participants(lambda g: sample_child(world, g), phases, people_rng)
    explored = []
    for j, (child, stream) in enumerate(zip(people, explore_rng.spawn(phases))):
        world_rng, picks = stream.spawn(2)
        run = run_random(ACTIONS, world, child, world_rng, picks, 300.0, 10.0)
        explored.append(phase_of(run, f"random robot {j + 1}"))
    return study, explored


def _motion(p: Phase, i: int) -> str:
    a, b = p.child[max(0, i - WINDOW)], p.child[i]
    dx, dy = b - a
    if math.hypot(dx, dy) <= MOVED:
        return "still1"
    rx, ry = p.robot[i] - a
    return "toward1" if dx * rx + dy * ry > 0 else "away1"


def _faces(p: Phase, i: int) -> str:
    (cx, cy), (rx, ry) = p.child[i], p.robot[i]
    off = math.atan2(cy - ry, cx - rx) - p.heading[i]
    return "faces" if abs((off + math.pi) % (2 * math.pi) - math.pi) < math.pi / 2 else "not"


FEATURES: dict[str, Callable[[Phase, dict[str, Any], int, bool], str]] = {
    "walk": lambda p, r, i, start: str(gobot.WALKING in (r["s"] if start else r["t"])),
    "band": lambda p, r, i, start: str(sum(float(np.hypot(*(p.child[i] - p.robot[i]))) >= b
                                           for b in BANDS)),
    "last": lambda p, r, i, start: str(r["last"] if start else r["a"]),
    "lastc": lambda p, r, i, start: CLASS.get(r["last"] if start else r["a"], "cues"),
    "lastd": lambda p, r, i, start: CLASS.get(r["last"] if start else r["a"], "none"),
    "face": lambda p, r, i, start: _faces(p, i),
    "bub": lambda p, r, i, start: str(p.bubbles[max(0, i - MINUTE):i].mean() > 0.5
                                      if i else False),
    "mode": lambda p, r, i, start: p.hidden[i][0].split(":")[0],
    "goal": lambda p, r, i, start: p.hidden[i][0],
    "hab": lambda p, r, i, start: str(min(2, int(p.hidden[i][1] * 3))),
}


def state(p: Phase, row: dict[str, Any], start: bool, features: Sequence[str]) -> tuple[str, ...]:
    i = row["i"] if start else row["j"]
    atoms = row["s"] if start else row["t"]
    zone = next(ZONE[a] for a in atoms if a in ZONE)
    motion = _motion(p, i) if "mot1" in features else next(MOTION[a] for a in atoms
                                                            if a in MOTION)
    found = [zone, motion]
    for f in features:
        if f == "mot1":
            continue
        if f.startswith("^"):
            if start:
                found.append(f"{f[1:]}={FEATURES[f[1:]](p, row, i, start)}")
            continue
        found.append(f"{f}={FEATURES[f](p, row, i, start)}")
    return tuple(found)


def transitions(phases: Sequence[Phase], features: Sequence[str]) -> tuple[Transition, ...]:
    return tuple(Transition(state(p, r, True, features), r["a"], state(p, r, False, features))
                 for p in phases for r in p.rows)


def main() -> None:
    sessions, phases = (int(sys.argv[1]), int(sys.argv[2])) if len(sys.argv) > 2 else (300, 600)
    began = time.perf_counter()
    study, explored = record(sessions, phases)
    print(f"recorded {sum(len(p.rows) for p in study):,} decisions of the study's trees "
          f"({sessions} sessions) and {sum(len(p.rows) for p in explored):,} of the random "
          f"robot ({phases} phases) in {time.perf_counter() - began:.0f} s\n")
    print("| state | ≥ 100 in both: differ of compared (Holm) | mean TV | "
          "≥ 30: differ of compared (Holm) | states |")
    print("|:---|---:|---:|---:|---:|")
    for label, kind in CANDIDATES:
        features = [f for f in kind.split("+") if f]
        a, b = transitions(study, features), transitions(explored, features)
        seen = len({t.true_atoms for t in a + b} | {t.next_true_atoms for t in a + b})
        cells = []
        for least in (100, 30):
            m = markov(Sample("study's trees", "", a, None),  # type: ignore[arg-type]
                       Sample("random robot", "", b, None), least)  # type: ignore[arg-type]
            tv = "–" if m.mean_tv is None else f"{m.mean_tv:.3f}"
            cells.append((f"{m.different} of {m.compared} ({m.different_holm})", tv))
        print(f"| {label} | {cells[0][0]} | {cells[0][1]} | {cells[1][0]} | {seen} |",
              flush=True)


if __name__ == "__main__":
    main()
