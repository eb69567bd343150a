"""Properties of the MDPs btsynth builds from random PPDDL models, and of their solutions."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from bt_synth import solve as solve_module
from bt_synth.ground import ground
from bt_synth.mdp import MDP, build
from bt_synth.options import Solver, StateSpace
from bt_synth.solve import _Stacked, solve
from ppddl import load, parse
from ppddl.ast import Domain, Problem

ATOMS = ["a", "b", "c", "d"]


@st.composite
def literal(draw: st.DrawFn, atoms: list[str]) -> str:
    atom = f"({draw(st.sampled_from(atoms))})"
    return atom if draw(st.booleans()) else f"(not {atom})"


@st.composite
def effect(draw: st.DrawFn, atoms: list[str], depth: int = 0) -> str:
    kinds = ["literal", "reward"] + (["and", "when", "probabilistic"] if depth < 3 else [])
    kind = draw(st.sampled_from(kinds))
    if kind == "literal":
        return draw(literal(atoms))
    if kind == "reward":
        return f"(increase (reward) {draw(st.integers(-5, 5))})"
    if kind == "and":
        parts = draw(st.lists(effect(atoms, depth + 1), min_size=1, max_size=3))
        return "(and " + " ".join(parts) + ")"
    if kind == "when":
        return f"(when {draw(literal(atoms))} {draw(effect(atoms, depth + 1))})"
    weights = draw(st.lists(st.integers(1, 10), min_size=1, max_size=3))
    total = sum(weights) + draw(st.integers(0, 5))  # leave some mass to "no change"
    branches = " ".join(f"{w}/{total} {draw(effect(atoms, depth + 1))}" for w in weights)
    return f"(probabilistic {branches})"


@st.composite
def domain_text(draw: st.DrawFn) -> str:
    atoms = ATOMS[:draw(st.integers(1, len(ATOMS)))]
    actions = []
    for i in range(draw(st.integers(1, 4))):
        pre = draw(st.lists(literal(atoms), max_size=2))
        precondition = f":precondition (and {' '.join(pre)})" if pre else ""
        actions.append(f"(:action act{i} {precondition} :effect {draw(effect(atoms))})")
    predicates = " ".join(f"({a})" for a in atoms)
    return f"(define (domain random) (:predicates {predicates}) {' '.join(actions)})"


def mdp_of(text: str) -> MDP:
    (domain,) = parse(text)
    assert isinstance(domain, Domain)
    load(domain)
    return build(ground(domain, None))


@settings(max_examples=150, deadline=None)
@given(domain_text(), st.sampled_from([0.5, 0.9, 0.99]))
def test_rows_stochastic_no_unavailable_action_exact_values(text: str, gamma: float) -> None:
    mdp = mdp_of(text)
    for a in range(mdp.n_actions):
        sums = np.asarray(mdp.P[a].sum(axis=1)).ravel()
        taken = mdp.available[a]
        assert np.allclose(sums[taken], 1.0, atol=1e-12)
        assert not sums[~taken].any()
        assert (mdp.P[a].data >= 0).all()
    solution = solve(mdp, gamma)
    for s in range(mdp.n_states):
        chosen = solution.policy[s]
        if mdp.dead_end[s]:
            assert chosen == -1 and solution.values[s] == 0.0
        else:
            assert mdp.available[chosen, s]
            assert chosen in solution.optimal[s]
    # The values are a fixed point of the Bellman operator, to rounding.
    model = _Stacked(mdp, gamma)
    TV, _ = model.backup(solution.values)
    scale = max(1.0, float(np.abs(solution.values).max(initial=0.0)))
    assert np.abs(TV - solution.values).max(initial=0.0) <= 1e-9 * scale


@settings(max_examples=100, deadline=None)
@given(domain_text(), st.sampled_from([0.5, 0.9, 0.95]), st.sampled_from([1e-2, 1e-4, 1e-6]),
       st.sampled_from([0, 30]))
def test_value_iteration_stops_with_an_epsilon_optimal_policy(text: str, gamma: float,
                                                             epsilon: float,
                                                             partial: int) -> None:
    mdp = mdp_of(text)
    model = _Stacked(mdp, gamma)
    policy, _, residual = model.value_iteration(epsilon, partial, None)
    assert residual < epsilon * (1 - gamma) / (2 * gamma)
    optimal = solve(mdp, gamma).optimal_values
    assert (model.evaluate(policy) >= optimal - epsilon).all()


GOAL = """(define (domain g) (:requirements :rewards :negative-preconditions)
  (:predicates (a) (b) (done))
  (:action go :precondition (and (a) (not (done)))
    :effect (probabilistic 0.5 (done) 0.25 (and (not (a)) (b))))
  (:action back :precondition (or (b) (and (not (a)) (not (done))))
    :effect (and (a) (not (b)) (decrease (reward) 1)
                 (when (or (b) (not (a))) (probabilistic 0.5 (increase (reward) 2))))))
(define (problem gp) (:domain g) (:init (a)) (:goal (done)) (:goal-reward 10))"""


def assembled_both_ways(text: str, monkeypatch: pytest.MonkeyPatch) -> tuple[MDP, MDP]:
    definitions = parse(text)
    domain = next(d for d in definitions if isinstance(d, Domain))
    problem = next((d for d in definitions if isinstance(d, Problem)), None)
    load(domain, problem)
    grounding = ground(domain, problem)
    return build(grounding), build(grounding, vectorized=False)


def assert_same(fast: MDP, slow: MDP) -> None:
    assert fast.states == slow.states
    for a in range(len(fast.P)):
        assert fast.P[a].shape == slow.P[a].shape
        assert abs(fast.P[a] - slow.P[a]).sum() <= 1e-12
    assert np.array_equal(fast.available, slow.available)
    assert np.allclose(fast.R, slow.R, rtol=0, atol=1e-12)
    assert np.array_equal(fast.terminal, slow.terminal)
    assert np.array_equal(fast.dead_end, slow.dead_end)


@settings(max_examples=60, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(text=domain_text())
def test_vectorized_assembly_equals_the_per_state_loop(text: str,
                                                       monkeypatch: pytest.MonkeyPatch) -> None:
    assert_same(*assembled_both_ways(text, monkeypatch))


def test_vectorized_assembly_with_groups_and_a_goal(monkeypatch: pytest.MonkeyPatch) -> None:
    gobot = (Path(__file__).resolve().parents[3] / "domains" / "gobot.ppddl").read_text()
    for text in (gobot, GOAL):
        fast, slow = assembled_both_ways(text, monkeypatch)
        assert fast.terminal.any() or text is gobot
        assert_same(fast, slow)


@st.composite
def problem_text(draw: st.DrawFn) -> str:
    domain = draw(domain_text())
    atoms = [a for a in ATOMS if f"({a})" in domain.split(":predicates", 1)[1].split(")", 1)[0]
             + ")"] or ["a"]
    init = draw(st.lists(st.sampled_from(atoms), unique=True))
    goal = draw(st.one_of(st.none(), literal(atoms)))
    goal_text = f"(:goal {goal}) (:goal-reward 5)" if goal else ""
    return (domain + "\n(define (problem p) (:domain random) (:init " +
            " ".join(f"({a})" for a in init) + f") {goal_text})")


def reachable_both_ways(text: str, monkeypatch: pytest.MonkeyPatch) -> tuple[MDP, MDP]:
    definitions = parse(text)
    domain = next(d for d in definitions if isinstance(d, Domain))
    problem = next(d for d in definitions if isinstance(d, Problem))
    load(domain, problem)
    grounding = ground(domain, problem)
    return (build(grounding, StateSpace.REACHABLE),
            build(grounding, StateSpace.REACHABLE, vectorized=False))


@settings(max_examples=80, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(text=problem_text())
def test_vectorized_search_meets_states_in_the_same_order(
        text: str, monkeypatch: pytest.MonkeyPatch) -> None:
    assert_same(*reachable_both_ways(text, monkeypatch))


def test_vectorized_search_on_corpus_problems(corpus: Path,
                                              monkeypatch: pytest.MonkeyPatch) -> None:
    base = corpus / "luisenp__mdp-lib" / "data" / "ppddl"
    for domain_file, problem_file in [
            ("ippc2008/triangle-tireworld/p01.pddl", None),
            ("ippc2008/sysAdmin-SLP/domain.pddl", "ippc2008/sysAdmin-SLP/p01-n4-l1-s1.pddl"),
            ("ippc2008/search-and-rescue/domain.pddl",
             "ippc2008/search-and-rescue/p01-z4.pddl"),
            ("ippc2006/elevators/p01.pddl", None)]:
        text = (base / domain_file).read_text()
        if problem_file is not None:
            text += "\n" + (base / problem_file).read_text()
        fast, slow = reachable_both_ways(text, monkeypatch)
        assert fast.n_states > 10
        assert_same(fast, slow)


@settings(max_examples=100, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(text=problem_text(), gamma=st.sampled_from([0.5, 0.9, 0.99]),
       solver=st.sampled_from([Solver.MPI, Solver.VI, Solver.PI]))
def test_pairs_and_stacked_models_solve_alike(text: str, gamma: float, solver: Solver,
                                              monkeypatch: pytest.MonkeyPatch) -> None:
    # The solver keeps one row per selectable (action, state) pair when most are not; the
    # dense stacking is the other layout.  Both must give the same exact answer.
    fast, _ = reachable_both_ways(text, monkeypatch)
    results = []
    for layout in ("_Pairs", "_Stacked"):
        with monkeypatch.context() as patch:
            patch.setattr(solve_module, "_model", getattr(solve_module, layout))
            results.append(solve(fast, gamma, solver=solver))
    pairs, stacked = results
    assert np.array_equal(pairs.policy, stacked.policy)
    assert pairs.optimal == stacked.optimal
    assert np.allclose(pairs.values, stacked.values, rtol=0, atol=1e-9)
    assert np.array_equal(np.isinf(pairs.q), np.isinf(stacked.q))
    finite = np.isfinite(stacked.q)
    assert np.allclose(pairs.q[finite], stacked.q[finite], rtol=0, atol=1e-9)
