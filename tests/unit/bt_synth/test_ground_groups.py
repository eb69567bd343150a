"""Functional groups in grounding: one group per binding of the variables that pick one
(ppddl/groups.py), each classified on its own; and a predicate no effect changes, but that
a group makes a state variable, is not static: its atoms vary over the valid states, so
the actions it binds must be grounded for every object, not only for those :init makes
true (bt_synth/ground.py `_is_static`)."""

from __future__ import annotations

from bt_synth import pipeline
from bt_synth.ground import atom_text, ground
from bt_synth.pipeline import Stage
from ppddl.parser import parse

TEXT = """
(define (domain d)
  (:requirements :typing :constraints)
  (:types thing)
  (:constants a b - thing)
  (:predicates (on ?x - thing) (done))
  (:constraints (forall (?x - thing) (at-most-once (on ?x))))
  (:action act :parameters (?x - thing) :precondition (on ?x) :effect (done)))
(define (problem p) (:domain d) (:init (on a)) (:goal (done)))
"""


def test_a_grouped_predicate_no_effect_changes_binds_every_object() -> None:
    domain, problem = parse(TEXT)
    g = ground(domain, problem)
    assert ("on", "b") in g.atoms  # a state variable: the group makes it one ...
    assert sorted(a.args for a in g.actions) == [("a",), ("b",)]  # ... so act(b) exists


PER_SKILL = """
(define (domain practice)
  (:requirements :typing :constraints :probabilistic-effects :rewards)
  (:types skill level)
  (:constants c0 c1 c2 - level)
  (:predicates (streak ?s - skill ?c - level))
  (:constraints
    (forall (?s - skill) (at-most-once (streak ?s c0) (streak ?s c1) (streak ?s c2))))
  (:action practise :parameters (?s - skill) :precondition (streak ?s c0)
    :effect (probabilistic 0.6 (and (streak ?s c1) (increase (reward) 1))))
  (:action rest :parameters (?s - skill) :precondition (streak ?s c1)
    :effect (streak ?s c0)))
(define (problem week) (:domain practice)
  (:objects talk sign point - skill)
  (:init (streak talk c0) (streak sign c0) (streak point c1)))
"""


def test_a_forall_over_skills_makes_one_exactly_one_group_per_skill() -> None:
    domain, problem = parse(PER_SKILL)
    g = ground(domain, problem)
    assert [" ".join(atom_text(g.atoms[v]) for v in group.members) for group in g.groups] == [
        f"(streak {s} c0) (streak {s} c1) (streak {s} c2)" for s in ("talk", "sign", "point")]
    assert all(group.exactly_one for group in g.groups)


def test_the_initial_state_is_one_of_the_valid_states() -> None:
    domain, problem = parse(PER_SKILL)
    run = pipeline.run(domain, problem, until=Stage.MDP)
    assert run.mdp is not None and run.grounding is not None
    assert run.mdp.n_states == 3 ** 3
    assert run.grounding.initial[0][1] in run.mdp.states
