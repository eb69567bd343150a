"""The parser builds the AST that hand-written fixtures describe."""

from __future__ import annotations

from fractions import Fraction
from pathlib import Path

import pytest

from ppddl.ast import (
    Action,
    And,
    Arithmetic,
    AtMostOnce,
    Atom,
    Branch,
    Conjunction,
    Constant,
    ConstraintAnd,
    ConstraintForall,
    Delete,
    Domain,
    Equals,
    Exists,
    FluentValue,
    Forall,
    ForallEffect,
    Function,
    FunctionTerm,
    Imply,
    Metric,
    Not,
    OneOf,
    Or,
    Predicate,
    Probabilistic,
    Problem,
    Typed,
    Unsupported,
    Update,
    Variable,
    When,
)
from ppddl.dialect import Dialect
from ppddl.errors import PPDDLError
from ppddl.parser import decode, parse
from ppddl.printer import print_definition

x, y = Variable("x"), Variable("y")


def one(text: str) -> Domain | Problem:
    (definition,) = parse(text)
    return definition


def effect_of(text: str) -> object:
    domain = one(f"(define (domain d) (:action a :effect {text}))")
    assert isinstance(domain, Domain)
    return domain.actions[0].effect


def condition_of(text: str) -> object:
    domain = one(f"(define (domain d) (:action a :precondition {text}))")
    assert isinstance(domain, Domain)
    return domain.actions[0].precondition


def test_domain_sections() -> None:
    domain = one("""
        (define (domain Robot)          ; names are case-insensitive
          (:requirements :typing :probabilistic-effects)
          (:types car truck - vehicle vehicle place)
          (:constants home - place)
          (:predicates (at ?v - vehicle ?p - place) (raining))
          (:functions (total-cost) - number)
          (:action Drive
            :parameters (?v - vehicle ?to - (either place vehicle))
            :precondition (and (not (raining)) (at ?v home))
            :effect (and (at ?v ?to) (not (at ?v home)) (increase (total-cost) 2))))""")
    assert domain == Domain(
        name="robot",
        requirements=(":typing", ":probabilistic-effects"),
        types=(Typed("car", ("vehicle",)), Typed("truck", ("vehicle",)), Typed("vehicle"),
               Typed("place")),
        constants=(Typed("home", ("place",)),),
        predicates=(Predicate("at", (Typed("v", ("vehicle",)), Typed("p", ("place",)))),
                    Predicate("raining")),
        functions=(Function("total-cost", (), "number"),),
        actions=(Action(
            "drive",
            (Typed("v", ("vehicle",)), Typed("to", ("place", "vehicle"))),
            And((Not(Atom("raining")), Atom("at", (Variable("v"), Constant("home"))))),
            Conjunction((
                Atom("at", (Variable("v"), Variable("to"))),
                Delete(Atom("at", (Variable("v"), Constant("home")))),
                Update("increase", FunctionTerm("total-cost"), Fraction(2)),
            ))),),
    )


def test_original_spelling_and_spans_are_kept_for_messages() -> None:
    domain = one("(define (domain d)\n  (:predicates (Moving-Away)))")
    assert isinstance(domain, Domain)
    predicate = domain.predicates[0]
    assert predicate.name == "moving-away"
    assert predicate.spelling == "Moving-Away"
    assert predicate.span is not None
    assert (predicate.span.line, predicate.span.column) == (2, 16)


@pytest.mark.parametrize("text, value", [
    ("0.7", Fraction(7, 10)), (".7", Fraction(7, 10)), ("1", Fraction(1)),
    ("2/5", Fraction(2, 5)), ("1/3", Fraction(1, 3)), ("0.30000000000000004",
                                                       Fraction("0.30000000000000004")),
    ("2.5E-1", Fraction(1, 4)), ("5e-1", Fraction(1, 2)), ("1e0", Fraction(1)),
    (".25e+0", Fraction(1, 4)), ("1e-1/2", Fraction(1, 20)),
])
def test_probabilities_are_exact(text: str, value: Fraction) -> None:
    assert effect_of(f"(probabilistic {text} (p))") == Probabilistic(
        (Branch(value, Atom("p")),))


def test_rewards_in_every_spelling() -> None:
    bare = effect_of("(increase reward -2)")
    assert bare == Update("increase", FunctionTerm("reward"), Fraction(-2))
    assert effect_of("(increase (reward) -2)") == bare
    assert effect_of("(decrease (Reward) 1.5)") == Update("decrease", FunctionTerm("reward"),
                                                          Fraction(3, 2))


def test_nested_effects() -> None:
    assert effect_of("""
        (forall (?x) (when (p ?x)
          (probabilistic 0.5 (and (q ?x) (probabilistic 1/3 (not (p ?x))))
                         0.25 (and))))""") == ForallEffect(
        (Typed("x"),),
        When(Atom("p", (x,)), Probabilistic((
            Branch(Fraction(1, 2), Conjunction((
                Atom("q", (x,)),
                Probabilistic((Branch(Fraction(1, 3), Delete(Atom("p", (x,)))),)),
            ))),
            Branch(Fraction(1, 4), Conjunction(())),
        ))))


def test_every_condition_form() -> None:
    assert condition_of("""
        (and (or (p) (not (q)))
             (imply (p) (= ?x ?y))
             (forall (?x - t) (exists (?y) (r ?x ?y))))""") == And((
        Or((Atom("p"), Not(Atom("q")))),
        Imply(Atom("p"), Equals(x, y)),
        Forall((Typed("x", ("t",)),), Exists((Typed("y"),), Atom("r", (x, y)))),
    ))


def test_empty_condition_and_effect() -> None:
    assert condition_of("()") == And(())
    assert effect_of("()") == Conjunction(())
    assert effect_of("(and)") == Conjunction(())


def test_bare_names_are_zero_ary_atoms_as_in_mdpsim() -> None:
    assert effect_of("(probabilistic 0.5 a 0.5 (and b c))") == Probabilistic((
        Branch(Fraction(1, 2), Atom("a")),
        Branch(Fraction(1, 2), Conjunction((Atom("b"), Atom("c")))),
    ))


def test_keywords_are_names_where_the_grammar_expects_a_name() -> None:
    domain = one("(define (domain d) (:predicates (at ?x) (over) (problem ?p)))")
    assert isinstance(domain, Domain)
    assert [p.name for p in domain.predicates] == ["at", "over", "problem"]


def test_functional_groups_from_constraints() -> None:
    domain = one("""
        (define (domain d)
          (:constraints (and
            (forall (?a - activity) (at-most-once (infant-activity ?a)))
            (at-most-once (near) (far)))))""")
    assert isinstance(domain, Domain)
    assert domain.constraints == (ConstraintAnd((
        ConstraintForall((Typed("a", ("activity",)),),
                         AtMostOnce((Atom("infant-activity", (Variable("a"),)),))),
        AtMostOnce((Atom("near"), Atom("far"))),
    )),)


def test_problem_sections() -> None:
    problem = one("""
        (define (problem p) (:domain d)
          (:objects a b - block c)
          (:init (on a b) (probabilistic 0.5 (and (clear a) (= (total-cost) 0)) 0.5 (clear b)))
          (:goal (on b a))
          (:goal-reward 100)
          (:metric maximize (reward)))""")
    assert problem == Problem(
        name="p", domain="d",
        objects=(Typed("a", ("block",)), Typed("b", ("block",)), Typed("c")),
        init=(Atom("on", (Constant("a"), Constant("b"))), Probabilistic((
            Branch(Fraction(1, 2), Conjunction((
                Atom("clear", (Constant("a"),)),
                FluentValue(FunctionTerm("total-cost"), Fraction(0)),
            ))),
            Branch(Fraction(1, 2), Atom("clear", (Constant("b"),))),
        ))),
        goal=Atom("on", (Constant("b"), Constant("a"))),
        goal_reward=Fraction(100),
        metric=Metric("maximize", FunctionTerm("reward")),
    )


def test_several_definitions_and_a_problem_without_domain() -> None:
    definitions = parse("(define (domain d)) ; two in one file\n(define (problem p) (:goal ()))")
    assert definitions == (Domain("d"), Problem("p", goal=And(())))


def test_unsupported_sections_are_read_so_they_can_be_named() -> None:
    domain = one("(define (domain d) (:durative-action a :duration (= ?duration 5)))")
    assert isinstance(domain, Domain)
    assert domain.unsupported == (Unsupported(":durative-action"),)


def test_path_is_recorded() -> None:
    (domain,) = parse("(define (domain d))", "models/d.ppddl")
    assert domain.path == "models/d.ppddl"


def test_decode_falls_back_to_latin1() -> None:
    assert decode("; é\n".encode("latin-1")) == "; é\n"
    assert decode("; é\n".encode("utf-8")) == "; é\n"


@pytest.mark.parametrize("encoding", ["utf-8-sig", "utf-16", "utf-16-le", "utf-16-be"])
def test_decode_drops_a_byte_order_mark(encoding: str) -> None:
    text = "; é\n(define (domain d))"
    data = text.encode(encoding)
    if encoding in ("utf-16-le", "utf-16-be"):
        data = "\ufeff".encode(encoding) + data
    assert decode(data) == text
    # A UTF-8 BOM before bytes that are not UTF-8 is dropped before the Latin-1 reading.
    assert decode(b"\xef\xbb\xbf; \xe9") == "; é"


def test_a_byte_order_mark_is_skipped_and_columns_are_those_of_the_text() -> None:
    text = "\ufeff(define (domain d) (:action a :effect {p}))"
    with pytest.raises(PPDDLError) as caught:
        parse(text, "bom.ppddl")
    assert str(caught.value).splitlines()[:2] == [
        "bom.ppddl:1:39: error: unexpected character '{'",
        "    (define (domain d) (:action a :effect {p}))"]
    # where two files were concatenated, the second file's mark is whitespace
    assert len(parse("(define (domain a))\n\ufeff(define (domain b))")) == 2


def test_scientific_notation_in_rewards_and_values() -> None:
    assert effect_of("(increase (reward) 1e10)") == Update(
        "increase", FunctionTerm("reward"), Fraction(10 ** 10))
    problem = one("(define (problem p) (:init (= (price g) 2.5E-3)))")
    assert isinstance(problem, Problem)
    assert problem.init == (FluentValue(FunctionTerm("price", (Constant("g"),)),
                                        Fraction(1, 400)),)


def test_static_fluents_and_arithmetic_in_amounts() -> None:
    assert effect_of("(increase (total-cost) (* 2 (price ?g ?m)))") == Update(
        "increase", FunctionTerm("total-cost"),
        Arithmetic("*", (Fraction(2), FunctionTerm("price", (Variable("g"), Variable("m"))))))


FOND = "(define (domain d) (:action a :effect (and (q) (oneof (p) (not (p)) (and)))))"


def test_oneof_is_read_as_a_oneof_node_by_default() -> None:
    assert effect_of("(oneof (p) (not (p)))") == OneOf((Atom("p"), Delete(Atom("p"))))
    (domain,) = parse(FOND)
    assert "(oneof (p) (not (p)) (and))" in print_definition(domain)
    assert condition_of("(oneof)") == Atom("oneof")  # in a condition it is a name


def test_oneof_uniform_is_a_uniform_probabilistic_effect() -> None:
    (domain,) = parse(FOND, dialect=Dialect(oneof="uniform"))
    assert isinstance(domain, Domain)
    third = Fraction(1, 3)
    effect = domain.actions[0].effect
    assert effect == Conjunction((Atom("q"), Probabilistic((
        Branch(third, Atom("p")), Branch(third, Delete(Atom("p"))),
        Branch(third, Conjunction(()))))))
    assert isinstance(effect, Conjunction) and isinstance(effect.effects[1], Probabilistic)
    assert effect.effects[1].oneof
    assert "(probabilistic 1/3 (p) 1/3 (not (p)) 1/3 (and))" in print_definition(domain)
    with pytest.raises(ValueError, match="unknown reading of oneof"):
        Dialect(oneof="weighted")  # type: ignore[arg-type]


@pytest.mark.parametrize("text, line, column", [
    ("(define (domain d) (:predicates (p))", 1, 1),
    ("(define (domain d)\n  (:action a\n    :effect (and (p)\n  )\n)", 3, 13),
    ("(define (domain d)))", 1, 20),
    ("(define (domain d) (:action a :effect ((p))))", 1, 39),
    ("(define (domain d) (:types - t))", 1, 28),
])
def test_errors_are_located(text: str, line: int, column: int) -> None:
    with pytest.raises(PPDDLError) as caught:
        parse(text, "x.ppddl")
    assert caught.value.span is not None
    assert (caught.value.span.line, caught.value.span.column) == (line, column)
    assert str(caught.value).startswith(f"x.ppddl:{line}:{column}: error: ")


def test_the_grammar_cache_lives_in_the_users_cache_folder_or_nowhere(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from ppddl.parser import _cache_folder
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    assert _cache_folder() == str(tmp_path / "cache" / "btsynth")
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    monkeypatch.setenv("XDG_CACHE_HOME", str(blocker))
    assert _cache_folder() is None  # no cache, and no error
