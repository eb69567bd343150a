"""domains/gobot_variant.ppddl (issue 23, part 5): written by bench/gobot_variant.py and
equal to what it writes; 162 states (the paper's 9 × walking × the robot's last action, or
none), one probabilistic per (state, action) over the 18 (zone, motion, walking)
successors, the last action set by the action; the loop senses walking and the last action
for it and for nothing else."""

from __future__ import annotations

import importlib.util
from pathlib import Path
from types import ModuleType

from bt_runtime.mocks.gobot_config import load_world
from bt_study.gobot_loop import sensing_for
from bt_study.models import Compiler

ROOT = Path(__file__).resolve().parents[2]
VARIANT = ROOT / "domains" / "gobot_variant.ppddl"


def generator() -> ModuleType:
    spec = importlib.util.spec_from_file_location("gobot_variant", ROOT / "bench" /
                                                  "gobot_variant.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_file_is_what_the_generator_writes() -> None:
    assert generator().text() == VARIANT.read_text()


def test_the_variant_compiles_and_the_loop_senses_walking_for_it() -> None:
    variant = Compiler(VARIANT.read_text(), "domains/gobot_variant.ppddl").written()
    mdp = variant.run.mdp
    assert mdp.n_states == 162 and len(mdp.grounding.actions) == 8
    assert (mdp.selectable.sum(axis=0) == 8).all()  # every action in every state
    for a, action in enumerate(mdp.grounding.actions):  # it sets its own last action
        name = action.text.strip("()")
        row = mdp.P[a].tocsr()
        for j in set(row.indices.tolist()):
            assert f"(robot-last-action {name})" in mdp.true_atoms(j)
    world = load_world()
    sensed = sensing_for(variant, world).sensing
    assert sensed.walking and sensed.last_action
    paper = Compiler((ROOT / "domains/gobot.ppddl").read_text(), "domains/gobot.ppddl").written()
    assert sensing_for(paper, world) is world
