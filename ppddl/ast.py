"""The PPDDL abstract syntax tree.

Every node is a frozen, slotted dataclass; sequences are tuples.  Names are casefolded
(PPDDL is case-insensitive); the original spelling and the source span of a node are kept
for messages and excluded from equality, so a hand-built fixture equals the parsed node.
Numbers are exact `Fraction`s: `0.7`, `.7` and `7/10` are the same probability.
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields
from fractions import Fraction
from typing import Any, TypeAlias, TypeVar


class Span(int):
    """A region of the source: the 1-based `line` and `column` where it starts, the
    `end_line` and `end_column` just past its end, and the offsets of its first character
    (`start`) and just past its last (`end`).

    The six numbers are packed into one integer: a large file's AST is mostly spans, and
    one integer takes less memory than an object with six.  A span of a file below 256 MB
    (start below 2**28, fewer than 2**27 characters long, its lines below 2**22 and fewer
    than 2**14 of them, columns below 2**14) takes 120 bits, four digits of a Python
    integer (48 bytes as the plain integer a node keeps, `_SpanSlot`); any other takes 40
    bits a number.  The lowest bit says which.  Equal when the six numbers are; never 0
    (lines start at 1)."""

    __slots__ = ()

    def __new__(cls, line: int, column: int, end_line: int, end_column: int,
                start: int = 0, end: int = 0) -> Span:
        length, lines = end - start, end_line - line
        if 0 <= start < 1 << 28 and 0 <= length < 1 << 27 and 0 <= line < 1 << 22 \
                and 0 <= lines < 1 << 14 and 0 <= column < 1 << 14 \
                and 0 <= end_column < 1 << 14:
            return super().__new__(cls, (((((end_column << 14 | lines) << 14 | column) << 22
                                            | line) << 27 | length) << 28 | start) << 1)
        packed = 0
        for part in (line, column, end_line, end_column, start, end):
            packed = packed << _BITS | part
        return super().__new__(cls, packed << 1 | 1)

    def _wide(self, k: int) -> int:
        return int(self) >> (_BITS * (5 - k) + 1) & _MASK

    @property
    def line(self) -> int:
        if self & 1:
            return self._wide(0)
        return int(self) >> 56 & 0x3FFFFF

    @property
    def column(self) -> int:
        if self & 1:
            return self._wide(1)
        return int(self) >> 78 & 0x3FFF

    @property
    def end_line(self) -> int:
        if self & 1:
            return self._wide(2)
        return (int(self) >> 56 & 0x3FFFFF) + (int(self) >> 92 & 0x3FFF)

    @property
    def end_column(self) -> int:
        if self & 1:
            return self._wide(3)
        return int(self) >> 106

    @property
    def start(self) -> int:
        if self & 1:
            return self._wide(4)
        return int(self) >> 1 & 0xFFFFFFF

    @property
    def end(self) -> int:
        if self & 1:
            return self._wide(5)
        return (int(self) >> 1 & 0xFFFFFFF) + (int(self) >> 29 & 0x7FFFFFF)

    def __repr__(self) -> str:
        return (f"Span({self.line}, {self.column}, {self.end_line}, {self.end_column}, "
                f"{self.start}, {self.end})")

    def to(self, other: Span) -> Span:
        """Return the span from the start of this one to the end of `other`."""
        return Span(self.line, self.column, other.end_line, other.end_column,
                    self.start, other.end)


_BITS = 40
_MASK = (1 << _BITS) - 1


_new_int = int.__new__


class _SpanSlot:
    """A node's span field: its slot holds the span as a plain `int`, which the cyclic
    collector does not track (16 bytes less than a `Span`, and a large file has a span a
    node), and reading the field gives the `Span`."""

    __slots__ = ("slot",)

    def __init__(self, slot: Any) -> None:
        self.slot = slot

    def __get__(self, node: object, owner: type | None = None) -> Any:
        if node is None:
            return self
        value = self.slot.__get__(node, owner)
        return None if value is None else _new_int(Span, value)

    def __set__(self, node: object, value: Span | None) -> None:
        self.slot.__set__(node, None if value is None else int(value))


_Node = TypeVar("_Node", bound=type)


def _spans_as_integers(cls: _Node) -> _Node:
    """Keep the span fields of a slotted dataclass as `_SpanSlot`s."""
    for f in fields(cls):
        if f.name.endswith("span"):
            setattr(cls, f.name, _SpanSlot(cls.__dict__[f.name]))
    return cls


def _span() -> Span | None:
    return field(default=None, compare=False, repr=False)


def _spelling() -> str:
    return field(default="", compare=False, repr=False)


# ---------------------------------------------------------------- terms and typed lists


@_spans_as_integers
@dataclass(frozen=True, slots=True)
class Variable:
    """A variable such as `?x`; `name` is casefolded and has no `?`."""

    name: str
    spelling: str = _spelling()
    span: Span | None = _span()


@_spans_as_integers
@dataclass(frozen=True, slots=True)
class Constant:
    """An object or constant named in a formula."""

    name: str
    spelling: str = _spelling()
    span: Span | None = _span()


Term: TypeAlias = Variable | Constant


@_spans_as_integers
@dataclass(frozen=True, slots=True)
class Typed:
    """A declared name with its types: `x - t`, `?x - (either t u)`, or untyped `x`.

    `types` is empty for an untyped name (which PDDL reads as `object`).  For a variable,
    `name` is the variable's name without `?`.
    """

    name: str
    types: tuple[str, ...] = ()
    spelling: str = _spelling()
    span: Span | None = _span()
    type_span: Span | None = _span()


# ---------------------------------------------------------------- numeric expressions


@_spans_as_integers
@dataclass(frozen=True, slots=True)
class FunctionTerm:
    """A numeric fluent such as `(reward)`, `(total-cost)` or `(price ?g ?m)`."""

    name: str
    terms: tuple[Term, ...] = ()
    spelling: str = _spelling()
    span: Span | None = _span()


@_spans_as_integers
@dataclass(frozen=True, slots=True)
class Arithmetic:
    """An arithmetic expression `(op e1 … en)`: `+`, `-` (also unary), `*`, `/`."""

    op: str
    args: tuple[Expression, ...]
    span: Span | None = _span()


Expression: TypeAlias = Fraction | FunctionTerm | Arithmetic


# ---------------------------------------------------------------- conditions


@_spans_as_integers
@dataclass(frozen=True, slots=True)
class Atom:
    """An atomic formula `(p t1 … tn)`; also the add effect of `p`.

    Where each term is written is `term_span(i)`.  A hand-built atom's terms carry their
    own spans (`places` is 0).  The parser shares one term object (without a span)
    between all the atoms that spell it the same way, and when the predicate and every
    term are on the line of the atom's `(` it keeps in `places` where they are: above a
    lowest bit of 1, 12 bits for the characters between the `(` and the predicate, then
    12 bits a term for those between it and the name before it, less one (modulo 2**12),
    so that `(p a b)` has `places == 1`, an integer Python never allocates.  A large
    file's `:init` is mostly atoms, and a term object and a span for each of their
    arguments was half of its memory.  (An atom made from a parsed one with other terms
    says `places=0`: the places are those of the parsed terms.)
    """

    predicate: str
    terms: tuple[Term, ...] = ()
    spelling: str = _spelling()
    span: Span | None = _span()
    places: int = field(default=0, compare=False, repr=False)

    def term_span(self, i: int) -> Span | None:
        """Where the `i`-th term is written."""
        term = self.terms[i]
        if not self.places or self.span is None:
            return term.span
        rest = self.places >> 1
        offset = 1 + (rest & PLACE_MASK) + len(self.spelling)  # the predicate's end
        for before in self.terms[:i]:
            rest >>= PLACE_BITS
            offset += (((rest & PLACE_MASK) + 1) & PLACE_MASK) + len(before.spelling)
        offset += ((rest >> PLACE_BITS & PLACE_MASK) + 1) & PLACE_MASK
        span = self.span
        column, start, length = span.column + offset, span.start + offset, len(term.spelling)
        return Span(span.line, column, span.line, column + length, start, start + length)


PLACE_BITS = 12
"""Bits of a distance in `Atom.places`."""
PLACE_MASK = (1 << PLACE_BITS) - 1


@_spans_as_integers
@dataclass(frozen=True, slots=True)
class Equals:
    """`(= t1 t2)` between terms."""

    left: Term
    right: Term
    span: Span | None = _span()


@_spans_as_integers
@dataclass(frozen=True, slots=True)
class Not:
    arg: Formula
    span: Span | None = _span()


@_spans_as_integers
@dataclass(frozen=True, slots=True)
class And:
    """A conjunction; `And(())` is the empty condition `()` / `(and)`, always true."""

    args: tuple[Formula, ...]
    span: Span | None = _span()


@_spans_as_integers
@dataclass(frozen=True, slots=True)
class Or:
    args: tuple[Formula, ...]
    span: Span | None = _span()


@_spans_as_integers
@dataclass(frozen=True, slots=True)
class Imply:
    antecedent: Formula
    consequent: Formula
    span: Span | None = _span()


@_spans_as_integers
@dataclass(frozen=True, slots=True)
class Forall:
    parameters: tuple[Typed, ...]
    body: Formula
    span: Span | None = _span()


@_spans_as_integers
@dataclass(frozen=True, slots=True)
class Exists:
    parameters: tuple[Typed, ...]
    body: Formula
    span: Span | None = _span()


@_spans_as_integers
@dataclass(frozen=True, slots=True)
class Comparison:
    """A numeric comparison `(< e1 e2)`; read so it can be reported as unsupported."""

    op: str
    left: Expression
    right: Expression
    span: Span | None = _span()


Formula: TypeAlias = Atom | Equals | Not | And | Or | Imply | Forall | Exists | Comparison


# ---------------------------------------------------------------- effects


@_spans_as_integers
@dataclass(frozen=True, slots=True)
class Delete:
    """The delete effect `(not (p …))`."""

    atom: Atom
    span: Span | None = _span()


@_spans_as_integers
@dataclass(frozen=True, slots=True)
class Conjunction:
    """`(and e1 … en)`; `Conjunction(())` is the empty effect.

    In `:init` (inside `probabilistic`, or wrongly at the top) it holds init elements, so a
    `FluentValue` may appear there; in an action it never does.
    """

    effects: tuple[Effect | FluentValue, ...]
    span: Span | None = _span()


@_spans_as_integers
@dataclass(frozen=True, slots=True)
class When:
    condition: Formula
    effect: Effect
    span: Span | None = _span()


@_spans_as_integers
@dataclass(frozen=True, slots=True)
class ForallEffect:
    parameters: tuple[Typed, ...]
    effect: Effect
    span: Span | None = _span()


@_spans_as_integers
@dataclass(frozen=True, slots=True)
class Branch:
    """One outcome of a probabilistic effect; `span` is that of its probability."""

    probability: Fraction
    effect: Effect | FluentValue  # a FluentValue only in `:init`
    span: Span | None = _span()


@_spans_as_integers
@dataclass(frozen=True, slots=True)
class Probabilistic:
    """`(probabilistic p1 e1 … pn en)`; mass missing from 1 means "no change".

    `oneof` marks one the parser read from FOND's `(oneof e1 … en)` as uniform
    (`Dialect(oneof="uniform")`), so that the checker can say so; it prints as
    `probabilistic`, which is what btsynth reads.
    """

    branches: tuple[Branch, ...]
    span: Span | None = _span()
    oneof: bool = field(default=False, compare=False, repr=False)


@_spans_as_integers
@dataclass(frozen=True, slots=True)
class OneOf:
    """FOND's non-deterministic `(oneof e1 … en)`: read so that the checker refuses it by
    name; `Dialect(oneof="uniform")` has the parser read it as a `Probabilistic` instead."""

    effects: tuple[Effect, ...]
    span: Span | None = _span()


@_spans_as_integers
@dataclass(frozen=True, slots=True)
class Update:
    """A numeric update: `(increase (reward) 2)`, `(decrease (total-cost) 1)`, …"""

    op: str  # increase | decrease | assign | scale-up | scale-down
    fluent: FunctionTerm
    value: Expression
    span: Span | None = _span()
    value_span: Span | None = _span()  # where `value` is written, when it is a plain number


Effect: TypeAlias = (Atom | Delete | Conjunction | When | ForallEffect | Probabilistic | OneOf
                      | Update)


# ---------------------------------------------------------------- constraints


@_spans_as_integers
@dataclass(frozen=True, slots=True)
class AtMostOnce:
    """`(at-most-once a1 … an)`: a functional group (DESIGN.md §2)."""

    args: tuple[Formula, ...]
    span: Span | None = _span()


@_spans_as_integers
@dataclass(frozen=True, slots=True)
class ConstraintAnd:
    args: tuple[Constraint, ...]
    span: Span | None = _span()


@_spans_as_integers
@dataclass(frozen=True, slots=True)
class ConstraintForall:
    parameters: tuple[Typed, ...]
    body: Constraint
    span: Span | None = _span()


Constraint: TypeAlias = AtMostOnce | ConstraintAnd | ConstraintForall


# ---------------------------------------------------------------- domains


@_spans_as_integers
@dataclass(frozen=True, slots=True)
class Predicate:
    name: str
    parameters: tuple[Typed, ...] = ()
    spelling: str = _spelling()
    span: Span | None = _span()


@_spans_as_integers
@dataclass(frozen=True, slots=True)
class Function:
    """A declared numeric function; `type` is its declared value type (`number`) if any."""

    name: str
    parameters: tuple[Typed, ...] = ()
    type: str | None = None
    spelling: str = _spelling()
    span: Span | None = _span()


@_spans_as_integers
@dataclass(frozen=True, slots=True)
class Action:
    name: str
    parameters: tuple[Typed, ...] = ()
    precondition: Formula | None = None
    effect: Effect | None = None
    spelling: str = _spelling()
    span: Span | None = _span()


@_spans_as_integers
@dataclass(frozen=True, slots=True)
class Unsupported:
    """A section btsynth reads but cannot use, such as `(:durative-action …)`."""

    construct: str  # the keyword, casefolded
    span: Span | None = _span()


@_spans_as_integers
@dataclass(frozen=True, slots=True)
class Domain:
    name: str
    requirements: tuple[str, ...] = ()  # casefolded, with their colon: ":typing"
    types: tuple[Typed, ...] = ()
    constants: tuple[Typed, ...] = ()
    predicates: tuple[Predicate, ...] = ()
    functions: tuple[Function, ...] = ()
    constraints: tuple[Constraint, ...] = ()
    actions: tuple[Action, ...] = ()
    unsupported: tuple[Unsupported, ...] = ()
    spelling: str = _spelling()
    span: Span | None = _span()
    path: str = field(default="", compare=False, repr=False)


# ---------------------------------------------------------------- problems


@_spans_as_integers
@dataclass(frozen=True, slots=True)
class FluentValue:
    """An initial numeric value `(= (f …) v)` in `:init`."""

    fluent: FunctionTerm
    value: Fraction
    span: Span | None = _span()


InitElement: TypeAlias = Atom | Delete | FluentValue | Probabilistic | Conjunction


@_spans_as_integers
@dataclass(frozen=True, slots=True)
class Metric:
    direction: str  # maximize | minimize
    expression: Expression
    span: Span | None = _span()


@_spans_as_integers
@dataclass(frozen=True, slots=True)
class Problem:
    name: str
    domain: str | None = None
    requirements: tuple[str, ...] = ()
    objects: tuple[Typed, ...] = ()
    init: tuple[InitElement, ...] = ()
    goal: Formula | None = None
    goal_reward: Fraction | None = None
    metric: Metric | None = None
    constraints: tuple[Constraint, ...] = ()
    spelling: str = _spelling()
    span: Span | None = _span()
    domain_span: Span | None = _span()
    path: str = field(default="", compare=False, repr=False)
    goal_reward_span: Span | None = _span()  # where the :goal-reward number is written


Definition: TypeAlias = Domain | Problem
