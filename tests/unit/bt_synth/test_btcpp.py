"""The real client: every tree the test suite compiles, loaded and ticked by BehaviorTree.CPP.

Each leaf is registered as a Python condition or action bound to the current state; in
every state of the model, BT.CPP must run the action btsynth's verifier expects.  Skipped
when the `behaviortreepy` wheel is not installed.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import pytest
from compiled import REFERENCE_CASES, ROOT, Compiled, compile_text, gobot, reference_case

from bt_runtime.spec import to_xml
from bt_synth.build import synthesize, verify
from bt_synth.options import Terminal

bt = pytest.importorskip("behaviortreepy")

SMALL = """(define (domain lamp) (:requirements :negative-preconditions)
  (:predicates (on) (broken) (dark))
  (:action switch :precondition (and (not (broken)) (dark))
    :effect (probabilistic 0.9 (and (on) (not (dark)) (increase (reward) 2)) 0.1 (broken)))
  (:action repair :precondition (broken) :effect (and (not (broken)) (increase (reward) -1)))
  (:action wait :effect (when (on) (increase (reward) 1))))"""


def ticked_by_btcpp(compiled: Compiled) -> list[str | None]:
    """The action BT.CPP runs in each state of the model."""
    factory = bt.BehaviorTreeFactory()
    state = {"true": set()}  # type: dict[str, set[str]]
    ran: list[str] = []
    for model_id, kind in compiled.synthesis.tree.models:
        if kind == "Condition":
            factory.register_simple_condition(
                model_id, lambda node: bt.NodeStatus.SUCCESS if node.name() in state["true"]
                else bt.NodeStatus.FAILURE)
        else:
            def act(node: object) -> object:
                ran.append(node.name())  # type: ignore[attr-defined]
                return bt.NodeStatus.SUCCESS
            factory.register_simple_action(model_id, act)
    tree = factory.create_tree_from_text(to_xml(compiled.synthesis.tree))
    result: list[str | None] = []
    for s in range(compiled.mdp.n_states):
        state["true"] = set(compiled.mdp.true_atoms(s))
        ran.clear()
        tree.tick_once()
        result.append(ran[0] if ran else None)
        assert len(ran) <= 1
    return result


def check(compiled: Compiled) -> None:
    expected = verify(compiled.synthesis.tree, compiled.mdp, compiled.solution)
    names = [a.text for a in compiled.mdp.grounding.actions]
    ours = ticked_by_btcpp(compiled)
    for s, a in enumerate(expected):
        if compiled.mdp.terminal[s] or compiled.mdp.dead_end[s]:
            continue
        assert ours[s] == (names[a] if a is not None else None), compiled.mdp.true_atoms(s)


def test_gobot_in_btcpp() -> None:
    check(gobot())


def test_a_small_model_in_btcpp() -> None:
    check(compile_text("lamp", SMALL))
    check(compile_text("lamp", SMALL, ties=False))


@pytest.mark.parametrize("case", REFERENCE_CASES)
@pytest.mark.parametrize("semantics", ["reference", "default"])
def test_reference_cases_in_btcpp(case: str, semantics: str, corpus: Path) -> None:
    check(reference_case(corpus.parent, case, semantics))


NOTHING_APPLIES = """(define (domain idle) (:predicates (a) (b))
  (:action act :precondition (a) :effect (b)))"""


@pytest.mark.parametrize("terminal, leaf, status", [
    (Terminal.NO_ACTION, "AlwaysSuccess", bt.NodeStatus.SUCCESS),  # the task is over
    (Terminal.DONT_CARE, "AlwaysFailure", bt.NodeStatus.FAILURE)])  # nothing to do
def test_a_tree_that_does_nothing_still_loads_in_btcpp(terminal: Terminal, leaf: str,
                                                       status: object) -> None:
    base = compile_text("idle", NOTHING_APPLIES)  # (a) never holds: no action applies
    compiled = replace(base, synthesis=synthesize(base.mdp, base.solution, terminal=terminal))
    assert [n.tag for n in compiled.synthesis.tree.root.walk()] == ["Fallback", leaf]
    check(compiled)
    tree = bt.BehaviorTreeFactory().create_tree_from_text(to_xml(compiled.synthesis.tree))
    assert tree.tick_exactly_once() == status


def test_a_reactive_tree_preempts_running_actions_in_btcpp() -> None:
    # Actions stay RUNNING; the world moves through every state, one per tick: BT.CPP must
    # run the verifier's action in each, halting the previous one when it changes.
    base = gobot()
    synthesis = synthesize(base.mdp, base.solution, reactive=True)
    expected = verify(synthesis.tree, base.mdp, base.solution)
    names = [a.text for a in base.mdp.grounding.actions]
    state: dict[str, set[str]] = {"true": set()}
    log: list[tuple[str, str]] = []
    factory = bt.BehaviorTreeFactory()
    for model_id, kind in synthesis.tree.models:
        if kind == "Condition":
            factory.register_simple_condition(
                model_id, lambda node: bt.NodeStatus.SUCCESS if node.name() in state["true"]
                else bt.NodeStatus.FAILURE)
        else:
            def start(node: object) -> object:
                log.append(("start", node.name()))  # type: ignore[attr-defined]
                return bt.NodeStatus.RUNNING

            def running(node: object) -> object:
                log.append(("running", node.name()))  # type: ignore[attr-defined]
                return bt.NodeStatus.RUNNING

            factory.register_simple_stateful_action(
                model_id, start, running,
                lambda node: log.append(("halted", node.name())))
    tree = factory.create_tree_from_text(to_xml(synthesis.tree))
    previous = None
    for s in range(base.mdp.n_states):
        state["true"] = set(base.mdp.true_atoms(s))
        log.clear()
        assert tree.tick_exactly_once() == bt.NodeStatus.RUNNING
        action = names[expected[s]]  # type: ignore[index]
        if previous is None:
            assert log == [("start", action)]
        elif previous == action:
            assert log == [("running", action)]
        else:
            assert ("start", action) in log and ("halted", previous) in log
        previous = action
    tree.halt_tree()


def test_a_hit_mid_press_halts_the_press_in_btcpp() -> None:
    # The prompting fixture compiled --reactive: a press runs (RUNNING) while the child is
    # prompted; when the Wizard signals the hit, the next tick halts the press and the tree,
    # where the task is over, returns SUCCESS without ticking an action.  As in the engine.
    base = compile_text("prompting", (ROOT / "tests" / "fixtures" / "prompting.ppddl").read_text())
    reactive = synthesize(base.mdp, base.solution, reactive=True)
    mdp = base.mdp
    start = next(s for s in range(mdp.n_states) if base.solution.policy[s] >= 0
                 and "(attending)" in mdp.true_atoms(s))
    world = {"true": set(mdp.true_atoms(start))}
    log: list[tuple[str, str]] = []
    factory = bt.BehaviorTreeFactory()
    for model_id, kind in reactive.tree.models:
        if kind == "Condition":
            factory.register_simple_condition(
                model_id, lambda node: bt.NodeStatus.SUCCESS if node.name() in world["true"]
                else bt.NodeStatus.FAILURE)
        else:
            def start_press(node: object) -> object:
                log.append(("start", node.name()))  # type: ignore[attr-defined]
                return bt.NodeStatus.RUNNING

            def running(node: object) -> object:
                log.append(("running", node.name()))  # type: ignore[attr-defined]
                return bt.NodeStatus.RUNNING

            factory.register_simple_stateful_action(
                model_id, start_press, running, lambda node: log.append(("halted", node.name())))
    tree = factory.create_tree_from_text(to_xml(reactive.tree))
    assert tree.tick_exactly_once() == bt.NodeStatus.RUNNING
    assert tree.tick_exactly_once() == bt.NodeStatus.RUNNING
    press = log[0][1]
    assert log == [("start", press), ("running", press)]
    log.clear()
    world["true"] = world["true"] | {"(hit)"}
    assert tree.tick_exactly_once() == bt.NodeStatus.SUCCESS
    assert log == [("halted", press)]
