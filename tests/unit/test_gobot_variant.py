"""domains/gobot_variant.ppddl (issue 23, part 5): written by bench/gobot_variant.py and
equal to what it writes; 18 states (the paper's 9 × walking), one probabilistic per (state,
action) over all 18 successors; the loop senses walking for it and for nothing else."""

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
    assert mdp.n_states == 18 and len(mdp.grounding.actions) == 8
    assert (mdp.selectable.sum(axis=0) == 8).all()  # every action in every state
    world = load_world()
    assert sensing_for(variant, world).sensing.walking
    paper = Compiler((ROOT / "domains/gobot.ppddl").read_text(), "domains/gobot.ppddl").written()
    assert sensing_for(paper, world) is world
