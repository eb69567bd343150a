"""Where the task is over the tree does not act (DESIGN.md §3), and episodic objectives.

The fixtures are models an HRI researcher would first write: an ADOS-2-style prompting
decision (tests/fixtures/prompting.ppddl) and an ABA discrete trial (aba_trial.ppddl).
"""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from compiled import ROOT, Compiled, compile_model, compile_text

import cli
from bt_runtime.engine import RUNNING, SUCCESS, Engine, Registry
from bt_runtime.spec import from_xml, to_xml
from bt_synth.build import STOP, synthesize, verify
from bt_synth.errors import SolverError, VerificationError
from bt_synth.options import Terminal
from bt_synth.solve import improper, other_objective, solve
from ppddl.ast import Domain, Problem
from ppddl.parser import parse

FIXTURES = ROOT / "tests" / "fixtures"


def fixture(name: str, **options: object) -> Compiled:
    definitions = parse((FIXTURES / name).read_text(encoding="utf-8"), str(FIXTURES / name))
    domain = next(d for d in definitions if isinstance(d, Domain))
    problem = next(d for d in definitions if isinstance(d, Problem))
    return compile_model(name, domain, problem, **options)  # type: ignore[arg-type]


@pytest.mark.parametrize("name", ["prompting.ppddl", "aba_trial.ppddl"])
def test_the_tree_ticks_no_action_where_the_task_is_over(name: str) -> None:
    compiled = fixture(name)
    mdp, solution = compiled.mdp, compiled.solution
    over = np.flatnonzero(solution.policy < 0)
    assert len(over) == compiled.synthesis.stop_states > 0
    assert (mdp.terminal | mdp.dead_end)[over].all()
    chosen = verify(compiled.synthesis.tree, mdp, solution)
    assert all(chosen[s] is None for s in over)
    assert any(c.action == STOP for c in compiled.synthesis.children)
    # and the engine agrees, state by state: nothing ticked, the tree returns SUCCESS
    for s in over:
        true = set(mdp.true_atoms(int(s)))
        ticked: list[str] = []
        registry = Registry()
        for model_id, kind in compiled.synthesis.tree.models:
            if kind == "Condition":
                registry.condition(model_id, lambda leaf: leaf.name in true)
            else:
                registry.action(model_id, lambda leaf: ticked.append(leaf.name) or SUCCESS)
        assert Engine(compiled.synthesis.tree, registry).tick() is SUCCESS
        assert ticked == [], (mdp.true_atoms(int(s)), ticked)


@pytest.mark.parametrize("name", ["prompting.ppddl", "aba_trial.ppddl"])
def test_dont_care_trees_may_act_there_and_are_no_larger(name: str) -> None:
    safe = fixture(name)
    loose = replace(safe, synthesis=synthesize(safe.mdp, safe.solution,
                                               terminal=Terminal.DONT_CARE))
    assert loose.synthesis.stop_states == 0
    assert loose.synthesis.nodes <= safe.synthesis.nodes
    chosen = verify(loose.synthesis.tree, safe.mdp, safe.solution, stop=False)
    acts_when_over = [s for s in np.flatnonzero(safe.solution.policy < 0)
                      if chosen[s] is not None]
    assert acts_when_over  # the defect DESIGN §3 names: that tree keeps prompting
    with pytest.raises(VerificationError, match="where the task is over"):
        verify(loose.synthesis.tree, safe.mdp, safe.solution)


def test_a_hit_mid_press_halts_the_press_in_a_reactive_tree() -> None:
    compiled = fixture("prompting.ppddl")
    reactive = synthesize(compiled.mdp, compiled.solution, reactive=True)
    tree = from_xml(to_xml(reactive.tree))
    mdp = compiled.mdp
    start = next(s for s in range(mdp.n_states) if compiled.solution.policy[s] >= 0
                 and "(attending)" in mdp.true_atoms(s))
    world = {"true": set(mdp.true_atoms(start))}
    log: list[tuple[str, str]] = []
    registry = Registry()
    for model_id, kind in tree.models:
        if kind == "Condition":
            registry.condition(model_id, lambda leaf: leaf.name in world["true"])
        else:
            registry.stateful_action(
                model_id, lambda leaf: log.append(("start", leaf.name)) or RUNNING,
                lambda leaf: log.append(("running", leaf.name)) or RUNNING,
                lambda leaf: log.append(("halted", leaf.name)))
    engine = Engine(tree, registry)
    assert engine.tick() is RUNNING and engine.tick() is RUNNING
    press = log[0][1]
    assert log == [("start", press), ("running", press)]
    log.clear()
    world["true"] = world["true"] | {"(hit)"}  # the Wizard: a hit, while the press runs
    assert engine.tick() is SUCCESS
    assert log == [("halted", press)]


def test_discount_one_on_a_proper_model_is_the_expected_total_reward() -> None:
    compiled = fixture("prompting.ppddl")
    assert improper(compiled.mdp) is None
    total = solve(compiled.mdp, 1.0)
    assert total.discount == 1 and "total" in total.solver
    # by hand: at most four presses, so the value is a finite sum; check the Bellman
    # equation of the optimal value instead of a table
    mdp, V = compiled.mdp, total.optimal_values
    for s in range(mdp.n_states):
        if total.policy[s] < 0:
            assert V[s] == 0.0
            continue
        q = [mdp.R[a, s] + mdp.P[a][s] @ V for a in range(mdp.n_actions) if mdp.selectable[a, s]]
        assert V[s] == pytest.approx(max(q), abs=1e-9)


def test_discount_one_is_refused_where_some_policy_never_ends() -> None:
    looping = """(define (domain loop) (:requirements :rewards)
      (:predicates (done) (here))
      (:action stay :precondition (not (done)) :effect (and (here) (increase (reward) 1)))
      (:action finish :precondition (not (done)) :effect (done)))
    (define (problem p) (:domain loop) (:init) (:goal (done)) (:goal-reward 1))"""
    compiled = compile_text("loop", looping)
    found = improper(compiled.mdp)
    assert found is not None and compiled.mdp.grounding.actions[found[1][0]].text == "(stay)"
    with pytest.raises(SolverError, match=r"from state .* keeps taking \(stay\) never"):
        solve(compiled.mdp, 1.0)


def test_solve_says_when_the_objective_decides_the_answer(tmp_path: Path,
                                                          capsys: pytest.CaptureFixture[str]
                                                          ) -> None:
    # quick: 1 now; slow: two more steps, then 1.05.  The total reward prefers slow
    # (1.05 > 1); γ = 0.96 prefers quick (0.96² × 1.05 = 0.968 < 1).
    text = """(define (domain choice) (:requirements :rewards :negative-preconditions)
      (:predicates (a) (b) (done))
      (:action quick :precondition (and (not (a)) (not (b)) (not (done)))
        :effect (and (done) (increase (reward) 1)))
      (:action slow :precondition (and (not (a)) (not (b)) (not (done))) :effect (a))
      (:action on :precondition (a) :effect (and (not (a)) (b)))
      (:action last :precondition (b) :effect (and (not (b)) (done) (increase (reward) 1.05))))
    (define (problem p) (:domain choice) (:init) (:goal (done)) (:goal-reward 0))"""
    compiled = compile_text("choice", text)
    flips = other_objective(compiled.mdp, compiled.solution)
    assert flips is not None and flips[0] == 1.0 and len(flips[1]) == 1
    path = tmp_path / "choice.ppddl"
    path.write_text(text)
    assert cli.main(["solve", str(path)]) == 0
    out = capsys.readouterr().out
    assert "objective: expected discounted reward, discount 0.96" in out
    assert "note: the objective decides the answer: under the expected total reward" in out
    assert cli.main(["compile", str(path), "--discount", "1", "--report",
                     str(tmp_path / "r.json")]) == 0
    report = json.loads((tmp_path / "r.json").read_text())
    assert report["objective"] == "total" and report["discount"] == 1
    assert report["terminal"] == "no-action"
    assert report["stop_states"] == sum(1 for state in report["states"]
                                        if state["action"] is None) == 4
