"""`(robot-last-action NAME)` (issue 23, part 5: domains/gobot_variant.ppddl's state): off
by default (the paper's atoms, the paper's JSON), sensed with `sensing.last_action = true`
or for a tree that reads it; it names the last of the paper's actions that ended before the
tick, so it holds still while an action runs and changes only between decisions, and
sensing it changes nothing else."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from bt_runtime.mocks.gobot import LAST_ACTIONS, GobotRun, simulate_gobot
from bt_runtime.mocks.gobot_config import World, load_world
from bt_runtime.mocks.gobot_population import sample_child
from bt_runtime.spec import Tree, from_xml
from bt_synth import fit as fitting

ROOT = Path(__file__).resolve().parents[3]
WORLD = load_world()
LAST = load_world("[sensing]\nlast_action = true\n")
SBT = from_xml((ROOT / "docs/gobot.xml").read_text(), "docs/gobot.xml")
MBT = from_xml((ROOT / "domains/gobot_manual.xml").read_text(), "domains/gobot_manual.xml")


def run(tree: Tree | None, world: World, seed: int = 5, seconds: float = 60.0) -> GobotRun:
    rng = np.random.default_rng(seed)
    return simulate_gobot(tree, world, sample_child(world, rng), rng, seconds=seconds)


def lasts(step_atoms: tuple[str, ...]) -> list[str]:
    return [a for a in step_atoms if a in LAST_ACTIONS]


def test_off_by_default_and_out_of_the_worlds_json() -> None:
    assert not WORLD.sensing.last_action
    sensing = WORLD.as_json()["sensing"]
    assert isinstance(sensing, dict) and "last_action" not in sensing
    assert LAST.as_json()["sensing"] == {"dsi": 0.91, "sp": 1.83, "motion_floor": 0.02,
                                         "last_action": True}
    for tree in (None, SBT):
        assert not any(lasts(s.true_atoms) for s in run(tree, WORLD).steps)


def test_sensing_it_changes_nothing_else() -> None:
    for tree in (None, SBT, MBT):
        plain, seen = run(tree, WORLD), run(tree, LAST)
        assert len(plain.steps) == len(seen.steps)
        for a, b in zip(plain.steps, seen.steps):
            assert set(b.true_atoms) - set(LAST_ACTIONS) == set(a.true_atoms)
            assert a.actions == b.actions and a.state == b.state
        assert plain.steps_walked == seen.steps_walked


def test_it_names_the_previous_decisions_action() -> None:
    for tree in (SBT, MBT):
        steps = run(tree, LAST, seconds=120.0).steps
        logged = [{"true_atoms": list(s.true_atoms), "actions": list(s.actions),
                   "status": str(s.status)} for s in steps]
        decisions = fitting.decisions(logged, "run")
        assert len(decisions) > 10
        assert not lasts(decisions[0].true_atoms)  # nothing done yet
        for before, now in zip(decisions, decisions[1:]):
            assert lasts(now.true_atoms) == [f"(robot-last-action {before.actions[0][1:-1]})"]
            # and the same atom while the decision's action runs
            start = int(now.where.split("step ")[-1])
            for step in steps[start:start + 5]:
                if step.actions != steps[start].actions:
                    break
                assert lasts(step.true_atoms) == lasts(now.true_atoms)
        assert not any(len(lasts(s.true_atoms)) > 1 for s in steps)


def test_a_tree_that_reads_it_turns_it_on() -> None:
    tree = from_xml('<root BTCPP_format="4" main_tree_to_execute="T"><BehaviorTree ID="T">'
                    '<Fallback><Sequence><AfterBubbles name="(robot-last-action bubbles)"/>'
                    '<Lights name="(lights)"/></Sequence><Bubbles name="(bubbles)"/>'
                    '</Fallback></BehaviorTree><TreeNodesModel>'
                    '<Condition ID="AfterBubbles"/><Action ID="Bubbles"/>'
                    '<Action ID="Lights"/></TreeNodesModel></root>')
    actions = [s.actions for s in run(tree, WORLD, seconds=60.0).steps if s.actions]
    # bubbles, then lights (after bubbles), then bubbles again (after lights): alternating
    changes = [a for i, a in enumerate(actions) if i == 0 or a != actions[i - 1]]
    assert changes[:4] == [("(bubbles)",), ("(lights)",), ("(bubbles)",), ("(lights)",)]
