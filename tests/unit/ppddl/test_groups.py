"""Functional groups as `:constraints` declares them (ppddl/groups.py): one per binding of
the variables that pick a group, the reference's one-atom form gathering its members from
the `forall` around it; overlapping groups and an `:init` that breaks one are errors."""

from __future__ import annotations

import pytest

from ppddl.ast import Domain, Problem
from ppddl.check import check_domain, check_problem
from ppddl.groups import functional_groups
from ppddl.parser import parse

DOMAIN = """
(define (domain practice)
  (:requirements :typing :constraints)
  (:types skill level)
  (:constants c0 c1 c2 - level)
  (:predicates (streak ?s - skill ?c - level) (idle) (busy ?s - skill))
  (:constraints {constraints})
  (:action rest :parameters (?s - skill) :effect (streak ?s c0)))
"""
PROBLEM = """
(define (problem week) (:domain practice)
  (:objects talk sign - skill)
  (:init {init}))
"""


def model(constraints: str, init: str = "") -> tuple[Domain, Problem]:
    domain, problem = parse(DOMAIN.format(constraints=constraints)
                            + PROBLEM.format(init=init))
    assert isinstance(domain, Domain) and isinstance(problem, Problem)
    return domain, problem


def members(constraints: str) -> list[list[str]]:
    return [[" ".join(a[1:]) for a in g.members]
            for g in functional_groups(*model(constraints))]


def test_a_group_per_skill() -> None:
    assert members("(forall (?s - skill) (at-most-once (streak ?s c0) (streak ?s c1) "
                   "(streak ?s c2)))") == [["talk c0", "talk c1", "talk c2"],
                                           ["sign c0", "sign c1", "sign c2"]]


def test_the_reference_form_is_one_group_over_the_values() -> None:
    assert members("(forall (?s - skill) (at-most-once (busy ?s)))") == [["talk", "sign"]]


def test_an_outer_forall_picks_groups_and_the_inner_one_gathers_members() -> None:
    nested = members("(forall (?s - skill) (forall (?c - level) (at-most-once (streak ?s ?c))))")
    assert nested == [["talk c0", "talk c1", "talk c2"], ["sign c0", "sign c1", "sign c2"]]
    flat = members("(forall (?s - skill ?c - level) (at-most-once (streak ?s ?c)))")
    assert flat == [["talk c0", "talk c1", "talk c2", "sign c0", "sign c1", "sign c2"]]


def test_and_inside_a_forall_changes_nothing() -> None:
    assert members("(forall (?s - skill) (and (at-most-once (busy ?s)) "
                   "(at-most-once (streak ?s c0) (streak ?s c1))))") == [
        ["talk", "sign"], ["talk c0", "talk c1"], ["sign c0", "sign c1"]]


def test_the_same_group_declared_twice_is_one_group() -> None:
    assert members("(and (forall (?s - skill) (at-most-once (busy ?s))) "
                   "(at-most-once (busy sign) (busy talk)))") == [["talk", "sign"]]


def test_the_binding_names_the_group() -> None:
    groups = functional_groups(*model(
        "(forall (?s - skill) (at-most-once (streak ?s c0) (streak ?s c1)))"))
    assert [g.which() for g in groups] == ["for ?s = talk", "for ?s = sign"]


def errors(constraints: str, init: str) -> list[str]:
    domain, problem = model(constraints, init)
    assert not check_domain(domain).errors
    return [d.message for d in check_problem(problem, domain).errors]


PER_SKILL = "(forall (?s - skill) (at-most-once (streak ?s c0) (streak ?s c1) (streak ?s c2)))"


def test_an_init_with_one_member_per_group_passes() -> None:
    assert errors(PER_SKILL, "(streak talk c0) (streak sign c1)") == []


def test_an_init_that_breaks_one_group_names_the_atoms_and_the_group() -> None:
    assert errors(PER_SKILL, "(streak talk c0) (streak sign c0) (streak talk c2)") == [(
        ":init makes two atoms of one functional group true, (streak talk c0) and "
        "(streak talk c2); the group is (at-most-once (streak talk c0) (streak talk c1) "
        "(streak talk c2)) for ?s = talk, from line 7")]


def test_the_error_points_at_the_later_atom() -> None:
    text = DOMAIN.format(constraints=PER_SKILL) + PROBLEM.format(
        init="(streak talk c0) (streak talk c1)")
    domain, problem = parse(text)
    assert isinstance(domain, Domain) and isinstance(problem, Problem)
    (error,) = check_problem(problem, domain).errors
    assert error.span is not None
    assert text[error.span.start:error.span.end] == "(streak talk c1)"


@pytest.mark.parametrize(("init", "ok"), [
    ("(probabilistic 0.5 (streak talk c0) 0.5 (streak talk c1))", True),
    ("(streak talk c0) (probabilistic 0.5 (streak talk c1))", False),
    ("(probabilistic 0.5 (streak talk c0)) (probabilistic 0.5 (streak talk c1))", False),
    ("(probabilistic 0.5 (and (streak talk c0) (streak talk c1)))", False),
    ("(probabilistic 1 (and (streak talk c0) (streak sign c1)))", True),
])
def test_a_probabilistic_init_breaks_a_group_when_two_members_can_hold_together(
        init: str, ok: bool) -> None:
    found = errors(PER_SKILL, init)
    assert (found == []) is ok
    if not ok:
        assert found[0].startswith(":init can make two atoms of one functional group true")


def test_groups_that_share_an_atom_are_an_error() -> None:
    assert errors("(forall (?s - skill) (at-most-once (idle) (busy ?s)))", "") == [(
        "(idle) is in two functional groups, (at-most-once (idle) (busy talk)) for "
        "?s = talk and (at-most-once (idle) (busy sign)) for ?s = sign: btsynth reads "
        "each atom as a member of one group at most")]


def test_an_overlap_among_constants_is_the_domain_s_error_not_the_problem_s() -> None:
    domain, problem = parse(DOMAIN.replace("c0 c1 c2 - level", "c0 c1 c2 - level talk - skill")
                            .format(constraints="(and (at-most-once (streak talk c0) (idle)) "
                                                "(at-most-once (idle) (busy talk)))")
                            + PROBLEM.replace("talk sign - skill", "sign - skill")
                            .format(init=""))
    assert isinstance(domain, Domain) and isinstance(problem, Problem)
    assert [d.message.split(" from ")[0] for d in check_domain(domain).errors] == [
        "(idle) is in two functional groups, (at-most-once (streak talk c0) (idle))"]
    assert check_problem(problem, domain).errors == []
