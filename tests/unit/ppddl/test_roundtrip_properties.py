"""Property tests: the printer's text parses back to the AST it came from.

The strategies build random ASTs in *parseable form*: every node the parser can produce and
nothing it cannot.  What they leave out, and why:

- a keyword is a keyword only where the parser can take it (Lark's contextual lexer), so
  names may be `and` or `domain` except as the predicate of an atom, where `(and …)`,
  `(when …)` or `(increase …)` would start a formula or an effect;
- in a typed list, untyped names come last: the printer shares one `- type` among
  consecutive names, so an untyped name just before a typed one would take its type
  (the same holds for `:functions` without a type);
- `(either t)` prints as `t`, so `either` has at least two types; a function's type is a
  plain name, since the parser keeps only the first type of an `either` there;
- the parser writes `()` as `And(())` / `Conjunction(())` and a bare `p` as `Atom("p")`,
  so those spellings are not separate nodes here.
"""

from __future__ import annotations

from fractions import Fraction
from functools import cache
from typing import TypeVar

from hypothesis import example, given, settings
from hypothesis import strategies as st

from ppddl.ast import (
    Action,
    And,
    Arithmetic,
    AtMostOnce,
    Atom,
    Branch,
    Comparison,
    Conjunction,
    Constant,
    Constraint,
    ConstraintAnd,
    ConstraintForall,
    Definition,
    Delete,
    Domain,
    Effect,
    Equals,
    Exists,
    Expression,
    FluentValue,
    Forall,
    ForallEffect,
    Formula,
    Function,
    FunctionTerm,
    Imply,
    InitElement,
    Metric,
    Not,
    OneOf,
    Or,
    Predicate,
    Probabilistic,
    Problem,
    Term,
    Typed,
    Unsupported,
    Update,
    Variable,
    When,
)
from ppddl.parser import parse
from ppddl.printer import print_definition, print_definitions

KEYWORDS = (
    "and", "or", "not", "imply", "forall", "exists", "either", "when", "probabilistic",
    "increase", "decrease", "assign", "scale-up", "scale-down", "at-most-once", "define",
    "domain", "problem", "maximize", "minimize", "oneof",
)
# The words that open a condition, an effect or an :init element.
HEADS = frozenset({
    "and", "or", "not", "imply", "forall", "exists", "when", "probabilistic", "oneof",
    "increase", "decrease", "assign", "scale-up", "scale-down",
})

# Names that a careless lexer would split or misread: keyword prefixes, digits, '-', '_'.
TRICKY_NAMES = (
    "at", "over", "object", "number", "reward", "total-cost", "android", "order", "nota",
    "not-at", "and_then", "forall2", "either-way", "whenever", "increased", "define-x",
    "problems", "domain1", "e", "x-", "a--b", "q_",
)

UPDATE_OPS = ("increase", "decrease", "assign", "scale-up", "scale-down")
ARITHMETIC_OPS = ("+", "-", "*", "/")
COMPARISON_OPS = ("<", "<=", ">", ">=", "=")
UNSUPPORTED = (":durative-action", ":derived", ":process", ":event")
REQUIREMENTS = (
    ":strips", ":typing", ":equality", ":probabilistic-effects", ":conditional-effects",
    ":rewards", ":negative-preconditions", ":disjunctive-preconditions", ":constraints",
    ":universal-preconditions", ":existential-preconditions", ":fluents", ":adl",
)

MAX_DEPTH = 4
MAX_LIST = 3

T = TypeVar("T")

LETTERS = "abcdefghijklmnopqrstuvwxyz"
short_names: st.SearchStrategy[str] = st.builds(  # [a-z][a-z0-9_-]{0,7}
    str.__add__, st.sampled_from(LETTERS), st.text(LETTERS + "0123456789_-", max_size=7))
names: st.SearchStrategy[str] = st.one_of(
    st.sampled_from(TRICKY_NAMES + KEYWORDS),
    short_names,
    short_names.map(lambda n: (n + "-") * 12),  # long enough that lines must break
)
predicate_names: st.SearchStrategy[str] = names.filter(lambda n: n not in HEADS)

numbers: st.SearchStrategy[Fraction] = st.one_of(
    st.integers(-1000, 1000).map(Fraction),
    st.fractions(min_value=-1000, max_value=1000, max_denominator=1000),  # p/q and decimals
    st.integers(0, 10 ** 6).map(lambda n: Fraction(n, 2 ** 20)),  # long finite decimals
    st.integers(-(10 ** 30), 10 ** 30).map(lambda n: Fraction(n, 7)),  # big numerators
    st.builds(lambda m, e: m * Fraction(10) ** e,  # near the ends of a float's range
              st.integers(-999, 999), st.integers(-300, 300)),
)

probabilities: st.SearchStrategy[Fraction] = st.one_of(
    st.sampled_from([Fraction(0), Fraction(1), Fraction(1, 2), Fraction(7, 10),
                     Fraction(1, 3), Fraction(2, 3), Fraction(1, 8)]),
    st.fractions(min_value=0, max_value=1, max_denominator=100),
    st.fractions(min_value=0, max_value=5, max_denominator=12),  # sums are not checked
)


def small_lists(elements: st.SearchStrategy[T], min_size: int = 0,
                max_size: int = MAX_LIST) -> st.SearchStrategy[tuple[T, ...]]:
    """Draw a short tuple of `elements`."""
    return st.lists(elements, min_size=min_size, max_size=max_size).map(tuple)


# ---------------------------------------------------------------- terms and typed lists

variables: st.SearchStrategy[Variable] = st.builds(Variable, names)
constants: st.SearchStrategy[Constant] = st.builds(Constant, names)
terms: st.SearchStrategy[Term] = st.one_of(variables, constants)

# `t` (one type) or `(either t u …)` (two or more).
type_lists: st.SearchStrategy[tuple[str, ...]] = st.one_of(
    names.map(lambda n: (n,)),
    small_lists(names, min_size=2, max_size=3),
)


@st.composite
def typed_lists(draw: st.DrawFn, max_size: int = 2) -> tuple[Typed, ...]:
    """Typed names first, then untyped ones: `a b - t c - (either u v) d e`."""
    typed = draw(small_lists(st.builds(Typed, names, type_lists), max_size=max_size))
    untyped = draw(small_lists(st.builds(Typed, names), max_size=max_size))
    return typed + untyped


# ---------------------------------------------------------------- numeric expressions

function_terms: st.SearchStrategy[FunctionTerm] = st.one_of(
    st.sampled_from(["reward", "total-cost"]).map(FunctionTerm),
    st.builds(FunctionTerm, names, small_lists(terms)),
)


@cache
def expressions(depth: int) -> st.SearchStrategy[Expression]:
    """Draw numbers, fluents and arithmetic nested at most `depth` deep."""
    leaves: st.SearchStrategy[Expression] = st.one_of(numbers, function_terms)
    if depth <= 0:
        return leaves
    return st.one_of(leaves, st.builds(Arithmetic, st.sampled_from(ARITHMETIC_OPS),
                                       small_lists(expressions(depth - 1), min_size=1)))


# ---------------------------------------------------------------- conditions

atoms: st.SearchStrategy[Atom] = st.builds(Atom, predicate_names, small_lists(terms))


@cache
def formulas(depth: int) -> st.SearchStrategy[Formula]:
    """Draw conditions of every form nested at most `depth` deep."""
    leaves: st.SearchStrategy[Formula] = st.one_of(
        atoms,
        st.builds(Equals, terms, terms),
        st.builds(Comparison, st.sampled_from(COMPARISON_OPS), expressions(1), expressions(1)),
        st.just(And(())),
    )
    if depth <= 0:
        return leaves
    sub = formulas(depth - 1)
    return st.one_of(
        leaves,
        st.builds(Not, sub),
        st.builds(And, small_lists(sub)),
        st.builds(Or, small_lists(sub)),
        st.builds(Imply, sub, sub),
        st.builds(Forall, typed_lists(), sub),
        st.builds(Exists, typed_lists(), sub),
    )


# ---------------------------------------------------------------- effects

updates: st.SearchStrategy[Update] = st.builds(
    Update, st.sampled_from(UPDATE_OPS), function_terms, expressions(2))


@cache
def effects(depth: int) -> st.SearchStrategy[Effect]:
    """Draw effects of every form nested at most `depth` deep."""
    leaves: st.SearchStrategy[Effect] = st.one_of(
        atoms, st.builds(Delete, atoms), updates, st.just(Conjunction(())))
    if depth <= 0:
        return leaves
    sub = effects(depth - 1)
    return st.one_of(
        leaves,
        st.builds(Conjunction, small_lists(sub)),
        st.builds(When, formulas(2), sub),
        st.builds(ForallEffect, typed_lists(), sub),
        st.builds(Probabilistic, small_lists(st.builds(Branch, probabilities, sub),
                                             min_size=1)),
        st.builds(OneOf, small_lists(sub, min_size=1)),
    )


# ---------------------------------------------------------------- constraints


@cache
def constraints(depth: int) -> st.SearchStrategy[Constraint]:
    """Draw `and` / `forall` / `at-most-once` nested at most `depth` deep."""
    leaves: st.SearchStrategy[Constraint] = st.builds(
        AtMostOnce, small_lists(formulas(1), min_size=1))
    if depth <= 0:
        return leaves
    sub = constraints(depth - 1)
    return st.one_of(
        leaves,
        st.builds(ConstraintAnd, small_lists(sub)),
        st.builds(ConstraintForall, typed_lists(), sub),
    )


# ---------------------------------------------------------------- domains

requirements: st.SearchStrategy[tuple[str, ...]] = small_lists(st.one_of(
    st.sampled_from(REQUIREMENTS), names.map(lambda n: ":" + n)))


@st.composite
def function_declarations(draw: st.DrawFn) -> tuple[Function, ...]:
    """Typed functions first, as for typed names: an untyped one before `- t` would take t."""
    declaration = st.builds(Function, names, typed_lists(2))
    typed = draw(small_lists(declaration.flatmap(
        lambda f: names.map(lambda t: Function(f.name, f.parameters, t)))))
    untyped = draw(small_lists(declaration))
    return typed + untyped


actions: st.SearchStrategy[Action] = st.builds(
    Action, names, typed_lists(),
    st.none() | formulas(MAX_DEPTH - 1),
    st.none() | effects(MAX_DEPTH),
)

domains: st.SearchStrategy[Domain] = st.builds(
    Domain,
    name=names,
    requirements=requirements,
    types=typed_lists(),
    constants=typed_lists(),
    predicates=small_lists(st.builds(Predicate, names, typed_lists())),
    functions=function_declarations(),
    constraints=small_lists(constraints(2), max_size=2),
    actions=small_lists(actions),
    unsupported=small_lists(st.builds(Unsupported, st.sampled_from(UNSUPPORTED)), max_size=2),
)


# ---------------------------------------------------------------- problems


@cache
def init_elements(depth: int) -> st.SearchStrategy[InitElement | Conjunction]:
    """`:init` takes atoms, deletes, `(= (f) v)` and, nested, probabilistic and `and`."""
    leaves: st.SearchStrategy[InitElement | Conjunction] = st.one_of(
        atoms, st.builds(Delete, atoms), st.builds(FluentValue, function_terms, numbers))
    if depth <= 0:
        return leaves
    sub = init_elements(depth - 1)
    branches = st.builds(Branch, probabilities, sub)
    return st.one_of(
        leaves,
        st.builds(Probabilistic, small_lists(branches, min_size=1)),
        st.builds(Conjunction, small_lists(sub)),
    )


problems: st.SearchStrategy[Problem] = st.builds(
    Problem,
    name=names,
    domain=st.none() | names,
    requirements=requirements,
    objects=typed_lists(),
    init=small_lists(init_elements(3), max_size=5),
    goal=st.none() | formulas(MAX_DEPTH - 1),
    goal_reward=st.none() | numbers,
    metric=st.none() | st.builds(Metric, st.sampled_from(["maximize", "minimize"]),
                                 expressions(2)),
    constraints=small_lists(constraints(2), max_size=2),
)

definitions: st.SearchStrategy[Definition] = st.one_of(domains, problems)


# ---------------------------------------------------------------- fixed examples
# One domain and one problem holding every node type, so that each run covers them all
# whatever hypothesis draws.

X, Y = Variable("x"), Variable("y")
A = Constant("a")
REWARD = FunctionTerm("reward")
EVERY_NODE_DOMAIN = Domain(
    name="every-node",
    requirements=(":typing", ":probabilistic-effects", ":rewards"),
    types=(Typed("room", ("place",)), Typed("box", ("thing", "place")), Typed("place")),
    constants=(Typed("a", ("room",)), Typed("b")),
    predicates=(Predicate("lit"), Predicate("at", (Typed("x", ("box",)), Typed("y")))),
    functions=(Function("fuel", (Typed("x", ("box",)),), "number"), Function("total-cost")),
    constraints=(
        ConstraintAnd((AtMostOnce((Atom("lit"), Atom("at", (A, A)))),
                       ConstraintForall((Typed("x", ("room",)),),
                                        AtMostOnce((Atom("at", (X, A)),))))),
    ),
    actions=(
        Action("noop"),
        Action(
            "move", (Typed("x", ("box",)), Typed("y", ("room", "place"))),
            And((Atom("at", (X, Y)), Not(Equals(X, Y)), Or(()), Imply(Atom("lit"), And(())),
                 Forall((Typed("x"),), Exists((Typed("y", ("room",)),), Atom("at", (X, Y)))),
                 Comparison(">=", FunctionTerm("fuel", (X,)),
                            Arithmetic("-", (Fraction(1, 3), FunctionTerm("total-cost")))))),
            ForallEffect((Typed("y", ("room",)),), When(Atom("lit"), Probabilistic((
                Branch(Fraction(7, 10), Conjunction((Atom("at", (X, Y)),
                                                     Delete(Atom("at", (X, A)))))),
                Branch(Fraction(1, 5), Update("increase", REWARD, Fraction(-5, 2))),
                Branch(Fraction(0), Conjunction(())),
            )))),
        ),
        Action("pay", (), None, Conjunction((
            Update("decrease", FunctionTerm("total-cost"), Fraction(1)),
            Update("scale-up", FunctionTerm("fuel", (A,)),
                   Arithmetic("*", (Fraction(2), Arithmetic("/", (REWARD, Fraction(3)))))),
        ))),
    ),
    unsupported=(Unsupported(":durative-action"), Unsupported(":derived")),
)
EVERY_NODE_PROBLEM = Problem(
    name="every-node-1",
    domain="every-node",
    requirements=(":rewards",),
    objects=(Typed("c", ("box",)), Typed("d", ("box",)), Typed("e")),
    init=(
        Atom("lit"), Delete(Atom("at", (A, A))), FluentValue(REWARD, Fraction(0)),
        Probabilistic((
            Branch(Fraction(1, 3), Atom("at", (A, Constant("c")))),
            Branch(Fraction(1, 2), Conjunction((
                Atom("lit"), FluentValue(FunctionTerm("fuel", (A,)), Fraction(4))))),
        )),
        Conjunction((Atom("at", (Constant("c"), A)),)),
    ),
    goal=And((Atom("lit"), Not(Atom("at", (A, A))))),
    goal_reward=Fraction(100),
    metric=Metric("maximize", Arithmetic("+", (REWARD, Fraction(1, 10)))),
    constraints=(AtMostOnce((Atom("lit"),)),),
)
EMPTY_PROBLEM = Problem(name="p", goal=And(()))


# ---------------------------------------------------------------- properties


@settings(max_examples=120, deadline=None)
@given(definitions)
@example(EVERY_NODE_DOMAIN)
@example(EVERY_NODE_PROBLEM)
@example(EMPTY_PROBLEM)
def test_print_then_parse_gives_the_same_ast(definition: Definition) -> None:
    assert parse(print_definition(definition)) == (definition,)


@settings(max_examples=80, deadline=None)
@given(definitions)
@example(EVERY_NODE_DOMAIN)
@example(EVERY_NODE_PROBLEM)
def test_printing_is_a_fixpoint(definition: Definition) -> None:
    text = print_definition(definition)
    (reparsed,) = parse(text)
    assert print_definition(reparsed) == text


@settings(max_examples=15, deadline=None)
@given(small_lists(definitions, min_size=1))
def test_several_definitions_in_one_file(many: tuple[Definition, ...]) -> None:
    assert parse(print_definitions(many)) == many
