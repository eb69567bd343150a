"""Writes domains/gobot_variant.ppddl: the GoBot model whose reward is what the study
measures and whose state adds what the loop's Markov check asked for (issue 23, part 5).

    .venv/bin/python bench/gobot_variant.py            # rewrites domains/gobot_variant.ppddl

The state: the paper's zone and motion atoms, `(infant-walking)` (the world's
`sensing.walking`: the child's tracked centroid moved more than 0.2 m over the last second)
and `(robot-last-action A)` (the world's `sensing.last_action`: the last of the paper's
eight actions that ended; none before the first): 18 × 9 = 162 states.  Each action sets
its own `robot-last-action` and clears the others, and has one `probabilistic` per state
(162), over the 18 (zone, motion, walking) successors, so `fit` explains every transition
the world makes and estimates each (state, action) on its own.  The written numbers do not
depend on the last action (fitting learns whether it matters): 0.9 × the paper's model
(domains/gobot.ppddl, its compiled successor distribution for the same zone and motion) × a
guess of the walking successor (a child seen moving in the last frame is walking with 0.8, a
standing one with 0.2), + 0.1 spread evenly over the 18 successors — the paper's guesses,
with every successor possible.  The
reward (chosen before any run, not tuned): +1 when the child ends within 0.91 m (DSI),
+0.5 within 1.83 m (SI: the paper's "time near"), +0.5 when it ends walking (its
ambulatory movement), less the paper's action costs (0.05 a cue, 0.1 a drive, 0.15 a
combination).
"""

from __future__ import annotations

import sys
from fractions import Fraction
from itertools import product
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from bt_synth import pipeline  # noqa: E402
from bt_synth.pipeline import Stage  # noqa: E402

ZONES = ("direct-social-interaction", "social-interaction", "solitary-play")
MOTIONS = ("moving-toward", "moving-away", "stationary")
NEAR = {"direct-social-interaction": Fraction(1), "social-interaction": Fraction(1, 2),
        "solitary-play": Fraction(0)}
WALK_REWARD = Fraction(1, 2)
WALKS = {"moving-toward": Fraction(4, 5), "moving-away": Fraction(4, 5),
         "stationary": Fraction(1, 5)}
COSTS = {"follow": "0.1", "keep-away": "0.1", "bubbles": "0.05", "lights": "0.05",
         "sounds": "0.05", "keep-away-bubbles": "0.15", "follow-sounds": "0.15",
         "bubbles-lights-sounds": "0.15"}
PLACES = 4


def paper_successors() -> dict[tuple[str, str, str], dict[tuple[str, str], float]]:
    """(action, zone, motion) → the paper's model's successor distribution over (zone, motion)."""
    path = ROOT / "domains" / "gobot.ppddl"
    run = pipeline.compile_text(path.read_text(), "domains/gobot.ppddl", until=Stage.SOLVE)
    mdp = run.mdp
    def zm(s: int) -> tuple[str, str]:
        atoms = mdp.true_atoms(s)
        zone = next(z for z in ZONES if f"(infant-robot-distance {z})" in atoms)
        motion = next(m for m in MOTIONS if f"(infant-activity {m})" in atoms)
        return zone, motion
    found = {}
    for a, action in enumerate(mdp.grounding.actions):
        name = action.text.strip("()")
        for s in range(mdp.n_states):
            row = mdp.P[a].getrow(s)
            dist: dict[tuple[str, str], float] = {}
            for j, p in zip(row.indices.tolist(), row.data.tolist()):
                dist[zm(j)] = dist.get(zm(j), 0.0) + p
            found[(name, *zm(s))] = dist
    return found


def rounded(values: list[float]) -> list[str]:
    """Decimals at PLACES places summing to exactly 1 (largest remainder), none 0."""
    unit = 10 ** PLACES
    scaled = [v * unit for v in values]
    whole = [max(1, int(x)) for x in scaled]
    order = sorted(range(len(values)), key=lambda i: -(scaled[i] - int(scaled[i])))
    k = 0
    while sum(whole) < unit:
        whole[order[k % len(order)]] += 1
        k += 1
    while sum(whole) > unit:
        i = max(range(len(whole)), key=lambda i: whole[i])
        whole[i] -= 1
    return [f"{w / unit:.{PLACES}f}".rstrip("0").rstrip(".") for w in whole]


def reward(zone: str, walking: bool) -> Fraction:
    return NEAR[zone] + (WALK_REWARD if walking else 0)


def after(last: str | None) -> str:
    """The condition on the robot's last action (None: it has done nothing yet)."""
    if last is None:
        return "(forall (?b - behaviour) (not (robot-last-action ?b)))"
    return f"(robot-last-action {last})"


def text() -> str:
    paper = paper_successors()
    successors = [(z, m, w) for z in ZONES for m in MOTIONS for w in (True, False)]
    lines = [HEADER]
    for action, cost in COSTS.items():
        lines.append(f"  (:action {action}")
        others = " ".join(f"(not (robot-last-action {b}))" for b in COSTS if b != action)
        lines.append(f"    :effect (and (decrease (reward) {cost}) (robot-last-action {action})")
        lines.append(f"      {others}")
        for last, z, m, w in product((*COSTS, None), ZONES, MOTIONS, (True, False)):
            walk = "(infant-walking)" if w else "(not (infant-walking))"
            lines.append(f"      (when (and (infant-robot-distance {z}) "
                         f"(infant-activity {m}) {walk} {after(last)})")
            dist = paper[(action, z, m)]
            values = []
            for z2, m2, w2 in successors:
                walks = float(WALKS[m2]) if w2 else 1 - float(WALKS[m2])
                values.append(0.9 * dist.get((z2, m2), 0.0) * walks + 0.1 / 18)
            numbers = rounded(values)
            for k, ((z2, m2, w2), p) in enumerate(zip(successors, numbers)):
                r = reward(z2, w2)
                parts = [f"(infant-robot-distance {z2})", f"(infant-activity {m2})",
                         "(infant-walking)" if w2 else "(not (infant-walking))"]
                if r:
                    parts.append(f"(increase (reward) {float(r):g})")
                lead = "        (probabilistic " if k == 0 else "                       "
                end = ")" if k == len(successors) - 1 else ""
                lines.append(f"{lead}{p} (and {' '.join(parts)}){end}")
            lines[-1] += ")"
        lines[-1] += "))"
        lines.append("")
    lines.append(")\n")
    lines.append(PROBLEM)
    return "\n".join(lines)


HEADER = """\
; GoBot, a variant (issue 23, part 5): the model whose reward is what the GoBot study
; measures and whose state adds what the loop's Markov check asked for.  Not the paper's
; model (domains/gobot.ppddl is, and stays as it is).  Written by bench/gobot_variant.py;
; edit that, not this file.
;
; State: the paper's zone (DSI < 0.91 m <= SI <= 1.83 m < SP) and motion (toward, away,
; stationary, from one tracker frame); (infant-walking): the child's tracked centroid moved
; more than 0.2 m over the last second (the GoBot world's sensing.walking); and
; (robot-last-action A): the last of the paper's eight actions that ended, none before the
; first (sensing.last_action: what the robot knows of what it did).  `btsynth study
; gobot-loop` turns both on for a model that has them.  18 x 9 = 162 states.  Of the
; features tried against the loop's Markov check (the world under the study's trees against
; a random robot, same (state, action); bench/RESULTS.md), walking and the last action
; together left the fewest pairs that differ; the check still finds some (see
; docs/gobot_loop_variant/report.md).
;
; Reward, per decision, by where it leaves the child: +1 within 0.91 m (direct social
; interaction), +0.5 within 1.83 m (social interaction: the paper's "time near"), +0.5 when
; it is walking (the paper's ambulatory movement); less each action's effort as in
; domains/gobot.ppddl (0.05 a cue, 0.1 a drive, 0.15 a combination).  Chosen before any run.
;
; Numbers: every action sets its own robot-last-action and has one probabilistic per state
; (162), over the 18 (zone, motion, walking) successors, so `fit` explains every transition
; and estimates each (state, action) on its own.  Written: 0.9 x the paper's model's
; successor distribution for the same zone and motion x a guess of walking next (0.8 after a
; moving frame, 0.2 after a still one), + 0.1 spread over the 18 successors, whatever the
; last action: the paper's guesses, every successor possible.  Fitted to no child.
(define (domain gobot-variant)
  (:requirements :typing :negative-preconditions :disjunctive-preconditions
                 :universal-preconditions :conditional-effects :probabilistic-effects
                 :rewards :constraints)
  (:types activity distance behaviour)
  (:constants
    moving-away moving-toward stationary - activity
    direct-social-interaction social-interaction solitary-play - distance
    follow keep-away bubbles lights sounds keep-away-bubbles follow-sounds
    bubbles-lights-sounds - behaviour)
  (:predicates
    (infant-activity ?a - activity)
    (infant-robot-distance ?d - distance)
    (infant-walking)
    (robot-last-action ?b - behaviour))
  (:constraints
    (and (forall (?a - activity) (at-most-once (infant-activity ?a)))
         (forall (?d - distance) (at-most-once (infant-robot-distance ?d)))
         (forall (?b - behaviour) (at-most-once (robot-last-action ?b)))))
"""

PROBLEM = """\
(define (problem gobot-variant-session)
  (:domain gobot-variant)
  (:init (infant-robot-distance solitary-play) (infant-activity moving-away))
  (:goal (infant-activity moving-toward)))
"""

if __name__ == "__main__":
    out = ROOT / "domains" / "gobot_variant.ppddl"
    out.write_text(text())
    print(f"wrote {out}")
