"""Print the AST as canonical PPDDL text: `parse(print_definition(d)) == (d,)`.

Canonical means lower-case names, one layout and exact numbers: a probability prints as a
decimal when it has one (`0.7`, or `1e-300` where that is shorter) and as a fraction
otherwise (`1/3`).  The text is built as
an s-expression first and laid out second: a list that fits in the line width stays on one
line, otherwise its arguments go one per line, indented.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from fractions import Fraction
from typing import TypeAlias

from ppddl.ast import (
    Action,
    And,
    Arithmetic,
    AtMostOnce,
    Atom,
    Comparison,
    Conjunction,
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
    Not,
    OneOf,
    Or,
    Predicate,
    Probabilistic,
    Problem,
    Term,
    Typed,
    Update,
    Variable,
    When,
)

WIDTH = 90
LONG = 24
"""A decimal longer than this prints in exponent form when that is shorter (`1e-300`)."""


@dataclass(frozen=True, slots=True)
class _Pair:
    """`key value` kept on one line: `:effect (…)`, `0.7 (…)`."""

    key: str
    value: Sexp


Sexp: TypeAlias = str | list["Sexp"] | _Pair


def print_definitions(definitions: Iterable[Definition]) -> str:
    """Return the canonical text of several definitions, separated by a blank line."""
    return "\n".join(print_definition(d) for d in definitions)


def print_definition(definition: Definition) -> str:
    """Return the canonical text of one domain or problem, ending with a newline."""
    sexp = _domain(definition) if isinstance(definition, Domain) else _problem(definition)
    return _layout(sexp, 0) + "\n"




def print_effect(effect: Effect) -> str:
    """Return an effect on one line."""
    return _flat(_effect(effect))


def print_expression(expression: Expression) -> str:
    """Return a numeric expression on one line: `(* 2 (price ?g ?m))`."""
    return _flat(_expression(expression))


def number(value: Fraction) -> str:
    """Write `value` exactly: as a decimal when it has a finite one, else as `p/q`."""
    sign = "-" if value < 0 else ""
    value = abs(value)
    denominator = value.denominator
    twos = fives = 0
    while denominator % 2 == 0:
        denominator //= 2
        twos += 1
    while denominator % 5 == 0:
        denominator //= 5
        fives += 1
    if denominator != 1:
        return f"{sign}{value.numerator}/{value.denominator}"
    places = max(twos, fives)
    scaled = value.numerator * 10 ** places // value.denominator  # value = scaled / 10**places
    digits = str(scaled).rjust(places + 1, "0")
    if places == 0:
        plain = sign + digits
    else:
        whole, fraction = digits[:-places], digits[-places:].rstrip("0")
        plain = f"{sign}{whole}.{fraction}" if fraction else sign + whole
    if len(plain) <= LONG or scaled == 0:
        return plain
    significant = str(scaled).rstrip("0")
    exponent = len(str(scaled)) - len(significant) - places
    short = f"{sign}{significant}e{exponent}"
    return short if len(short) < len(plain) else plain


# ---------------------------------------------------------------- to s-expressions


def _term(term: Term) -> str:
    return f"?{term.name}" if isinstance(term, Variable) else term.name


def _typed(items: tuple[Typed, ...], variables: bool) -> list[Sexp]:
    """`a b - t c - (either u v)`; consecutive names of one type share the `- type`."""
    out: list[Sexp] = []
    for i, item in enumerate(items):
        out.append(f"?{item.name}" if variables else item.name)
        last_of_group = i + 1 == len(items) or items[i + 1].types != item.types
        if item.types and last_of_group:
            out.append("-")
            out.append(item.types[0] if len(item.types) == 1 else ["either", *item.types])
    return out


def _function_term(f: FunctionTerm) -> Sexp:
    return [f.name, *(_term(t) for t in f.terms)]


def _expression(e: Expression) -> Sexp:
    match e:
        case Fraction():
            return number(e)
        case FunctionTerm():
            return _function_term(e)
        case Arithmetic(op, args):
            return [op, *(_expression(a) for a in args)]
    raise TypeError(f"not an expression: {e!r}")


def _atom(a: Atom) -> Sexp:
    return [a.predicate, *(_term(t) for t in a.terms)]


def _formula(f: Formula) -> Sexp:
    match f:
        case Atom():
            return _atom(f)
        case Equals(left, right):
            return ["=", _term(left), _term(right)]
        case Not(arg):
            return ["not", _formula(arg)]
        case And(args):
            return ["and", *(_formula(a) for a in args)]
        case Or(args):
            return ["or", *(_formula(a) for a in args)]
        case Imply(antecedent, consequent):
            return ["imply", _formula(antecedent), _formula(consequent)]
        case Forall(parameters, body):
            return ["forall", _typed(parameters, True), _formula(body)]
        case Exists(parameters, body):
            return ["exists", _typed(parameters, True), _formula(body)]
        case Comparison(op, left, right):
            return [op, _expression(left), _expression(right)]
    raise TypeError(f"not a formula: {f!r}")


def _effect(e: Effect | InitElement) -> Sexp:
    match e:
        case Atom():
            return _atom(e)
        case Delete(atom):
            return ["not", _atom(atom)]
        case Conjunction(effects):
            return ["and", *(_effect(x) for x in effects)]
        case When(condition, effect):
            return ["when", _formula(condition), _effect(effect)]
        case ForallEffect(parameters, effect):
            return ["forall", _typed(parameters, True), _effect(effect)]
        case Probabilistic(branches):
            return ["probabilistic",
                    *(_Pair(number(b.probability), _effect(b.effect)) for b in branches)]
        case OneOf(effects):
            return ["oneof", *(_effect(x) for x in effects)]
        case Update(op, fluent, value):
            return [op, _function_term(fluent), _expression(value)]
        case FluentValue(fluent, value):
            return ["=", _function_term(fluent), number(value)]
    raise TypeError(f"not an effect: {e!r}")


def _constraint(c: Constraint) -> Sexp:
    match c:
        case AtMostOnce(args):
            return ["at-most-once", *(_formula(a) for a in args)]
        case ConstraintAnd(args):
            return ["and", *(_constraint(a) for a in args)]
        case ConstraintForall(parameters, body):
            return ["forall", _typed(parameters, True), _constraint(body)]
    raise TypeError(f"not a constraint: {c!r}")


def _predicate(p: Predicate | Function) -> Sexp:
    return [p.name, *_typed(p.parameters, True)]


def _functions(functions: tuple[Function, ...]) -> list[Sexp]:
    out: list[Sexp] = []
    for i, f in enumerate(functions):
        out.append(_predicate(f))
        if f.type is not None and (i + 1 == len(functions) or functions[i + 1].type != f.type):
            out.extend(["-", f.type])
    return out


def _action(a: Action) -> Sexp:
    out: list[Sexp] = [":action", a.name, _Pair(":parameters", _typed(a.parameters, True))]
    if a.precondition is not None:
        out.append(_Pair(":precondition", _formula(a.precondition)))
    if a.effect is not None:
        out.append(_Pair(":effect", _effect(a.effect)))
    return out


def _domain(d: Domain) -> Sexp:
    out: list[Sexp] = ["define", ["domain", d.name]]
    if d.requirements:
        out.append([":requirements", *d.requirements])
    if d.types:
        out.append([":types", *_typed(d.types, False)])
    if d.constants:
        out.append([":constants", *_typed(d.constants, False)])
    if d.predicates:
        out.append([":predicates", *(_predicate(p) for p in d.predicates)])
    if d.functions:
        out.append([":functions", *_functions(d.functions)])
    out.extend([":constraints", _constraint(c)] for c in d.constraints)
    out.extend(_action(a) for a in d.actions)
    out.extend([u.construct] for u in d.unsupported)
    return out


def _problem(p: Problem) -> Sexp:
    out: list[Sexp] = ["define", ["problem", p.name]]
    if p.domain is not None:
        out.append([":domain", p.domain])
    if p.requirements:
        out.append([":requirements", *p.requirements])
    if p.objects:
        out.append([":objects", *_typed(p.objects, False)])
    if p.init:
        out.append([":init", *(_effect(e) for e in p.init)])
    if p.goal is not None:
        out.append([":goal", _formula(p.goal)])
    if p.goal_reward is not None:
        out.append([":goal-reward", number(p.goal_reward)])
    if p.metric is not None:
        out.append([":metric", p.metric.direction, _expression(p.metric.expression)])
    out.extend([":constraints", _constraint(c)] for c in p.constraints)
    return out


# ---------------------------------------------------------------- layout


def _flat(x: Sexp) -> str:
    if isinstance(x, str):
        return x
    if isinstance(x, _Pair):
        return f"{x.key} {_flat(x.value)}"
    return "(" + " ".join(_flat(y) for y in x) + ")"


def _layout(x: Sexp, indent: int) -> str:
    flat = _flat(x)
    if indent + len(flat) <= WIDTH or isinstance(x, str):
        return flat
    if isinstance(x, _Pair):
        return f"{x.key} {_layout(x.value, indent + len(x.key) + 1)}"
    if all(isinstance(y, str) for y in x):  # a long list of names: fill the lines
        return _fill([y for y in x if isinstance(y, str)], indent)
    # Keep the head on the first line: `(:action name`, `(define (domain d)`, `(forall (?x)`.
    head = 1
    while head < len(x) and (isinstance(x[head], str) or x[0] in ("define", "forall", "exists")
                             and head == 1):
        head += 1
    first = "(" + " ".join(_flat(y) for y in x[:head])
    inner = indent + 2
    rest = [" " * inner + _layout(y, inner) for y in x[head:]]
    if not rest:
        return first + ")"
    return first + "\n" + "\n".join(rest) + ")"


def _fill(words: list[str], indent: int) -> str:
    lines = ["(" + words[0]]
    for word in words[1:]:
        if len(lines) == 1 and indent + len(lines[0]) + len(word) + 1 <= WIDTH \
                or len(lines) > 1 and len(lines[-1]) + len(word) + 1 <= WIDTH:
            lines[-1] += " " + word
        else:
            lines.append(" " * (indent + 2) + word)
    return "\n".join(lines) + ")"
