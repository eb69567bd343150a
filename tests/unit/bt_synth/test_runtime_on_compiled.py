"""Every tree the test suite compiles, run by btsynth's engine against the table mock.

The mock replays every state of the model, one per tick; in each, the engine must tick
exactly the action the verifier expects (and the policy's action where it acts).
"""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import replace
from pathlib import Path

import pytest
from compiled import REFERENCE_CASES, Compiled, compile_text, gobot, reference_case
from hypothesis import given, settings
from test_btcpp import SMALL
from test_build import random_domain

import cli
from bt_runtime.mocks.table import TableWorld
from bt_runtime.world import simulate
from bt_synth.build import synthesize, verify


def check(compiled: Compiled, action_ticks: int = 1) -> None:
    mdp = compiled.mdp
    static = ["(" + " ".join(a) + ")" for a in mdp.grounding.static]
    states = [tuple(mdp.true_atoms(s)) + tuple(static) for s in range(mdp.n_states)]
    steps, _ = simulate(compiled.synthesis.tree, TableWorld(states, action_ticks))
    assert len(steps) == mdp.n_states
    expected = verify(compiled.synthesis.tree, mdp, compiled.solution)
    names = [a.text for a in mdp.grounding.actions]
    for s, step in enumerate(steps):
        if compiled.solution.policy[s] < 0:  # the task is over: the tree does nothing
            assert step.actions == () and str(step.status) == "SUCCESS", states[s]
            continue
        a = expected[s]
        assert step.actions == ((names[a],) if a is not None else ()), states[s]
        assert str(step.status) == ("SUCCESS" if action_ticks == 1 else "RUNNING")
        assert a in compiled.solution.optimal[s]


def test_gobot_in_the_engine() -> None:
    check(gobot())


def test_a_small_model_in_the_engine() -> None:
    check(compile_text("lamp", SMALL))
    check(compile_text("lamp", SMALL, ties=False))


@pytest.mark.parametrize("case", REFERENCE_CASES)
@pytest.mark.parametrize("semantics", ["reference", "default"])
def test_reference_cases_in_the_engine(case: str, semantics: str, corpus: Path) -> None:
    check(reference_case(corpus.parent, case, semantics))


@settings(max_examples=25, deadline=None)
@given(random_domain())
def test_random_domains_in_the_engine(text: str) -> None:
    check(compile_text("random", text))


def test_actions_that_run_several_ticks_hold_the_tree() -> None:
    # Sequence and Fallback resume the RUNNING action: the tree decides again only when
    # it has finished, whatever the world does meanwhile (BT.CPP's memory semantics).
    compiled = gobot()
    mdp = compiled.mdp
    states = [tuple(mdp.true_atoms(s)) for s in range(mdp.n_states)]
    steps, _ = simulate(compiled.synthesis.tree, TableWorld(states, action_ticks=3))
    assert [str(s.status) for s in steps[:3]] == ["RUNNING", "RUNNING", "SUCCESS"]
    assert steps[0].actions == steps[1].actions == steps[2].actions


def test_simulate_replays_a_solve_json(tmp_path: Path, capsys: pytest.CaptureFixture[str]
                                       ) -> None:
    domain = cli.__file__.replace("cli.py", "domains/gobot.ppddl")
    tree, policy, run = tmp_path / "t.xml", tmp_path / "p.json", tmp_path / "run.json"
    assert cli.main(["compile", domain, "-o", str(tree)]) == 0
    assert cli.main(["solve", domain, "--json", str(policy)]) == 0
    capsys.readouterr()
    assert cli.main(["simulate", "table", str(tree), str(policy),
                     "--json", str(run)]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[0].split() == ["tick", "time", "status", "actions"]
    assert out[-1].startswith("9 ticks at 10 Hz; ")
    data = json.loads(run.read_text())
    solved = json.loads(policy.read_text())["states"]
    assert [step["actions"] for step in data["steps"]] == [[s["action"]] for s in solved]
    assert [step["true_atoms"] for step in data["steps"]] == [s["true_atoms"] for s in solved]
    assert list(data["steps"][0]) == ["tick", "time", "true_atoms", "actions", "status"]


def reactive(compiled: Compiled) -> Compiled:
    return replace(compiled, synthesis=synthesize(compiled.mdp, compiled.solution,
                                                  reactive=True))


@pytest.mark.parametrize("make", [gobot, lambda: compile_text("lamp", SMALL)])
def test_a_reactive_tree_re_decides_while_actions_run(make: Callable[[], Compiled]) -> None:
    compiled = reactive(make())
    root = compiled.synthesis.tree.root
    assert root.tag == "ReactiveFallback"
    assert compiled.synthesis.nodes == make().synthesis.nodes
    check(compiled, action_ticks=1000)  # every action still RUNNING when the state changes
