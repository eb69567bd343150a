"""`(infant-walking)` (issue 23, part 5: domains/gobot_variant.ppddl's state): off by
default (the paper's atoms, the paper's JSON), sensed with `sensing.walking = true` or for a
tree that reads it, and sensing it changes nothing else: the same atoms, the same run."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from bt_runtime.mocks.gobot import WALKING, GobotRun, simulate_gobot
from bt_runtime.mocks.gobot_config import World, load_world
from bt_runtime.mocks.gobot_population import sample_child
from bt_runtime.spec import Tree, from_xml

ROOT = Path(__file__).resolve().parents[3]
WORLD = load_world()
WALKS = load_world("[sensing]\nwalking = true\n")
SBT = from_xml((ROOT / "docs/gobot.xml").read_text(), "docs/gobot.xml")


def run(tree: Tree | None, world: World, seed: int = 5, seconds: float = 60.0) -> GobotRun:
    rng = np.random.default_rng(seed)
    return simulate_gobot(tree, world, sample_child(world, rng), rng, seconds=seconds)


def test_off_by_default_and_out_of_the_worlds_json() -> None:
    assert not WORLD.sensing.walking and WORLD.sensing.walk_window == 1.0
    sensing = WORLD.as_json()["sensing"]
    assert isinstance(sensing, dict) and set(sensing) == {"dsi", "sp", "motion_floor"}
    assert WALKS.as_json()["sensing"] == {"dsi": 0.91, "sp": 1.83, "motion_floor": 0.02,
                                          "walking": True, "walk_window": 1.0}
    for tree in (None, SBT):
        assert not any(WALKING in s.true_atoms for s in run(tree, WORLD).steps)


def test_sensing_it_changes_nothing_else() -> None:
    for tree in (None, SBT):
        plain, walks = run(tree, WORLD), run(tree, WALKS)
        assert len(plain.steps) == len(walks.steps)
        for a, b in zip(plain.steps, walks.steps):
            assert set(b.true_atoms) - {WALKING} == set(a.true_atoms)
            assert a.actions == b.actions and a.state == b.state
        assert plain.steps_walked == walks.steps_walked


def test_walking_is_a_bout_over_the_window() -> None:
    found = run(SBT, WALKS, seconds=120.0)
    window = round(WALKS.sensing.walk_window * WALKS.tracking.hz)
    floor = WALKS.sensing.motion_floor
    seen = {True: 0, False: 0}
    for i, step in enumerate(found.steps):
        if i < window:
            continue
        assert step.state is not None
        then = found.steps[i - window].state
        assert then is not None
        (x0, y0), (x1, y1) = then["tracked"]["child"], step.state["tracked"]["child"]  # type: ignore[index]
        walking = math.hypot(x1 - x0, y1 - y0) > floor * window
        assert (WALKING in step.true_atoms) == walking, i
        seen[walking] += 1
    assert seen[True] and seen[False]  # the child walks in bouts


def test_a_tree_that_reads_it_turns_it_on() -> None:
    tree = from_xml('<root BTCPP_format="4" main_tree_to_execute="T"><BehaviorTree ID="T">'
                    '<Fallback><Sequence><InfantWalking name="(infant-walking)"/>'
                    '<Bubbles name="(bubbles)"/></Sequence><Lights name="(lights)"/>'
                    '</Fallback></BehaviorTree><TreeNodesModel><Condition ID="InfantWalking"/>'
                    '<Action ID="Bubbles"/><Action ID="Lights"/></TreeNodesModel></root>')
    found = run(tree, WORLD, seconds=120.0)
    walking = [WALKING in s.true_atoms for s in found.steps]
    assert any(walking) and not all(walking)
