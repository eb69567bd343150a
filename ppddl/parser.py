"""Parse PPDDL text into the AST of `ppddl.ast`.

The grammar (`grammar.lark`) is LALR(1); the transformer runs inside the parser, so no
parse tree is built.  Lark analyses the grammar; `ppddl.lalr` runs its tables (cached in
the user's cache folder) without importing Lark, and refuses a text as Lark's exception
would (the parser's state, the token, what was expected).  Every error is a `PPDDLError`
with a location: refusals are translated here, with the common mistakes named (examples
that fail in the same state on the same token, as Lark's `match_examples`) and an unclosed
`(` reported where it was opened rather than at the end of the file.

Numbers are read exactly, and one that a float cannot hold (the later stages compute with
floats) is an error where it is written.  `Dialect(oneof="uniform")` reads FOND's `oneof`
as a uniform `probabilistic`; otherwise it stays a `OneOf` that the checker refuses.
"""

from __future__ import annotations

import bisect
import gc
import os
import re
import sys
from collections.abc import Callable, Iterable, Iterator
from contextlib import contextmanager
from contextvars import ContextVar
from dataclasses import replace
from fractions import Fraction
from functools import cache
from typing import TYPE_CHECKING, Any, NamedTuple

import ppddl.lalr as lalr
from ppddl.ast import (
    Action, And, Arithmetic, AtMostOnce, Atom, Branch, Comparison, Conjunction, Constant,
    ConstraintAnd, ConstraintForall, Definition, Delete, Domain, Effect, Equals, Exists,
    FluentValue, Forall, ForallEffect, Function, FunctionTerm, Imply, Metric, Not, OneOf, Or,
    PLACE_BITS, PLACE_MASK, Predicate, Probabilistic, Problem, Span, Typed, Unsupported,
    Update, Variable, When,
)
from ppddl.dialect import STRICT, Dialect
from ppddl.errors import PPDDLError
from ppddl.lalr import Token
from ppddl.text import BOM
from ppddl.text import decode as decode

if TYPE_CHECKING:
    from lark import Lark
    from lark.exceptions import UnexpectedInput

MAX_DEPTH = 200
"""Deepest parenthesis nesting accepted; real files stay below 30."""

MAX_DIGITS = 400
"""Longest number accepted; real files stay below 25 characters."""

MAX_EXPONENT = 1000
"""Largest exponent looked at (`1e1000`); past it a number cannot be a float's, or is 0."""



def parse(text: str, path: str = "<string>", dialect: Dialect = STRICT
          ) -> tuple[Definition, ...]:
    """Parse every `(define …)` in `text`; raise `PPDDLError` with its location on error.

    A byte-order mark at the start is skipped; `dialect.oneof` says how to read `oneof`.
    """
    text = text.removeprefix(BOM)
    total = _TOTAL.set(len(text))
    # The parse makes no reference cycles, and while it runs the cyclic collector would only
    # walk the growing AST again and again: 40 % of a large file's parse time.
    collecting = gc.isenabled()
    gc.disable()
    try:
        _check_nesting(text)
        definitions = _parse(text)
    except PPDDLError as error:
        raise error.located(path, text) from None
    finally:
        _TOTAL.reset(total)
        _TRANSFORMER.empty()
        if collecting:
            gc.enable()
    if not definitions:
        raise PPDDLError("no (define …) in this file", Span(1, 1, 1, 1), path, text)
    if dialect.oneof == "uniform":
        definitions = tuple(_uniform_oneof(d) for d in definitions)
    return tuple(replace(d, path=path) for d in definitions)




def _uniform_oneof(definition: Definition) -> Definition:
    """Read every `(oneof e1 … en)` of a domain's actions as `(probabilistic 1/n e1 …)`."""
    if not isinstance(definition, Domain):
        return definition
    return replace(definition, actions=tuple(
        replace(a, effect=_uniform(a.effect)) if a.effect is not None else a
        for a in definition.actions))


def _uniform(e: Effect) -> Effect:
    match e:
        case OneOf(effects):
            share = Fraction(1, len(effects))
            return Probabilistic(tuple(Branch(share, _uniform(x), e.span) for x in effects),
                                 e.span, oneof=True)
        case Conjunction(effects):
            return Conjunction(tuple(_uniform(x) if not isinstance(x, FluentValue) else x
                                     for x in effects), e.span)
        case When(condition, effect):
            return When(condition, _uniform(effect), e.span)
        case ForallEffect(parameters, effect):
            return ForallEffect(parameters, _uniform(effect), e.span)
        case Probabilistic(branches):
            return replace(e, branches=tuple(
                replace(b, effect=_uniform(b.effect)) if not isinstance(b.effect, FluentValue)
                else b for b in branches))
    return e


def _parse(text: str) -> tuple[Definition, ...]:
    """The definitions of `text`, by `lalr`'s tables, else (where it cannot reproduce
    Lark's parser) by Lark; either's refusal becomes a `PPDDLError` (both call the same
    transformer, and say the same of a text neither reads)."""
    try:
        return _run(text)  # type: ignore[no-any-return]
    except lalr.Refused as refusal:
        raise _translate(refusal, text) from None


def _run(text: str) -> Any:
    """What the transformer makes of `text`; `lalr.Refused` where it is not PPDDL."""
    tables = _tables()
    if tables is not None:
        return tables.parse(text)
    from lark.exceptions import UnexpectedInput, VisitError
    try:
        return _parser().parse(text)
    except UnexpectedInput as error:
        raise _refusal(error) from None
    except VisitError as error:  # defensive: the inline transformer does not wrap
        if isinstance(error.orig_exc, PPDDLError):
            raise error.orig_exc from None
        raise


def _refusal(error: UnexpectedInput) -> lalr.Refused:
    """Lark's exception as `lalr` says it."""
    from lark.exceptions import UnexpectedCharacters, UnexpectedToken
    if isinstance(error, UnexpectedCharacters):
        return lalr.Refused("character", error.pos_in_stream or 0,
                            state=getattr(error.state, "position", -1))
    if not isinstance(error, UnexpectedToken) or error.token.type == "$END":
        return lalr.Refused("end", 0)
    stack = error.state.value_stack
    return lalr.Refused("token", error.token.start_pos or 0, error.token,
                        error.state.position, stack[-1] if stack else None,
                        frozenset(error.expected))


@cache
def _tables() -> lalr.Tables | None:
    """The grammar's tables for `lalr`: from the cache when it holds them for this
    grammar, this Lark and this Python, else taken from Lark's analysis (and cached);
    None where `lalr` cannot reproduce Lark's parser (then Lark parses)."""
    grammar = _grammar()
    key = (lalr.FORMAT, grammar, _lark_stamp(), sys.version)
    folder = _cache_folder()
    path = os.path.join(folder, _tables_name(key)) if folder else None
    data = lalr.read(path, key) if path else None
    try:
        if data is None:
            data = lalr.build(_parser())
            if path:
                lalr.write(path, key, data)
        return lalr.Tables(data, _TRANSFORMER)
    except ValueError:
        return None


def _tables_name(key: tuple[object, ...]) -> str:
    """The cache file of the tables for `key`: one a grammar, Lark and Python, so that two
    installs (a checkout's and a clone's) do not rebuild each other's."""
    import zlib

    return f"ppddl-grammar-{zlib.crc32(repr(key).encode()):08x}.tables"


def _lark_stamp() -> tuple[str, int, int]:
    """Which Lark is installed, without importing it: its package file's path, size and
    time (a new Lark may analyse the grammar otherwise)."""
    import importlib.util

    spec = importlib.util.find_spec("lark")
    origin = spec.origin if spec is not None and spec.origin else ""
    try:
        stat = os.stat(origin)
    except OSError:
        return origin, -1, -1
    return origin, stat.st_size, stat.st_mtime_ns


def _grammar() -> str:
    # Beside this module in a checkout and in any install (package data); not through
    # importlib.resources, whose imports (tempfile, zipfile, …) cost 5-8 ms a start-up.
    with open(os.path.join(os.path.dirname(__file__), "grammar.lark"), encoding="utf-8"
              ) as source:
        return source.read()


@cache
def _parser() -> Lark:
    """Lark's parser of the grammar, with the transformer inline: for the tables, for the
    texts `lalr` refuses, and for the examples of mistakes."""
    from lark import Lark

    path = _cache_folder()
    cache: str | bool = False
    if path:
        import lark
        cache = os.path.join(path, f"ppddl-grammar-lark-{lark.__version__}.cache")
    return Lark(_grammar(), parser="lalr", lexer="contextual", transformer=_TRANSFORMER,
                maybe_placeholders=False, cache=cache)


def _cache_folder() -> str | None:
    """Where the analysed grammar is kept between runs (65 ms of every command's start):
    the user's cache folder, never a shared temporary one (Lark's file is a pickle).  Each
    file says what it was made from and is rebuilt when that changed or it is unreadable;
    without a writable folder, no cache."""
    home = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    folder = os.path.join(home, "btsynth")
    try:
        os.makedirs(folder, mode=0o700, exist_ok=True)
    except OSError:
        return None
    if not os.access(folder, os.W_OK):
        return None
    return folder


# ---------------------------------------------------------------- transformer


_PROGRESS: ContextVar[Callable[[int, int], None] | None] = ContextVar("ppddl_progress",
                                                                     default=None)
_TOTAL: ContextVar[int] = ContextVar("ppddl_total", default=0)
PROGRESS_EVERY = 4096
"""Atoms parsed between two progress reports."""


@contextmanager
def reporting(progress: Callable[[int, int], None]) -> Iterator[None]:
    """While in this block, `parse` calls `progress(characters read, characters in all)`
    now and then (every `PROGRESS_EVERY` atoms): a large file takes seconds."""
    token = _PROGRESS.set(progress)
    try:
        yield
    finally:
        _PROGRESS.reset(token)


def _words(token: str) -> tuple[str, str]:
    """(the casefolded name, the spelling) of a token, as shared strings: a large file says
    the same few names over and over, and one string each is enough."""
    spelling = sys.intern(str(token))
    folded = spelling.casefold()
    return (spelling if folded == spelling else sys.intern(folded)), spelling


_At = tuple[Any, int, int, int]
"""A name or variable where it is written: (its shared term object, offset, line, column),
what the transformer makes of a NAME or VARIABLE token (which holds far more)."""


def _located(at: _At) -> Constant | Variable:
    """A term object of its own, with its span."""
    term = at[0]
    return type(term)(term.name, term.spelling, _span(at))  # type: ignore[no-any-return]


def _span(first: Token | Any, last: Token | Any | None = None) -> Span:
    """Span from the start of token, name or node `first` to the end of `last` (default:
    itself): one `Span` made, the commonest call of the parse.  (The lexer sets every
    position of a token; Lark types them as optional.)"""
    if isinstance(first, str):  # a token, `lalr`'s or Lark's (a str with the same fields)
        token: Token = first  # type: ignore[assignment]
        line, column, start = token.line or 0, token.column or 0, token.start_pos or 0
    elif isinstance(first, tuple):
        _, start, line, column = first
    else:
        span: Span = first.span
        line, column, start = span.line, span.column, span.start
    last = first if last is None else last
    if isinstance(last, str):
        token = last  # type: ignore[assignment]
        end_line, end_column, end = token.end_line or 0, token.end_column or 0, token.end_pos or 0
    elif isinstance(last, tuple):
        term, end, end_line, end_column = last
        end += len(term.spelling)
        end_column += len(term.spelling)
    else:
        span = last.span
        end_line, end_column, end = span.end_line, span.end_column, span.end
    return Span(line, column, end_line, end_column, start, end)


def _number(token: Token) -> Fraction:
    """Read `0.7`, `.7`, `-2`, `1/3`, `2.5E-3` exactly; refuse what a float cannot hold."""
    if len(token) > MAX_DIGITS:
        raise PPDDLError(f"the number {_show(token)} has too many digits", _span(token))
    numerator, _, denominator = str(token).partition("/")
    divisor = int(denominator) if denominator else 1
    if divisor == 0:
        raise PPDDLError(f"division by zero in the number '{token}'", _span(token))
    mantissa, _, exponent = numerator.casefold().partition("e")
    if exponent and abs(int(exponent)) > MAX_EXPONENT:  # 10**exponent would take long
        if Fraction(mantissa) == 0:
            return Fraction(0)
        raise _out_of_range(token, large=int(exponent) > 0)
    value = Fraction(numerator) / divisor
    try:
        close = float(value)
    except OverflowError:
        raise _out_of_range(token, large=True) from None
    if close == 0 and value != 0:
        raise _out_of_range(token, large=False)
    return value


def _out_of_range(token: Token, large: bool) -> PPDDLError:
    if large:
        return PPDDLError(f"the number {_show(token)} does not fit a float (the largest is "
                          "about 1.8e308)", _span(token))
    return PPDDLError(f"the number {_show(token)} is too close to 0 for a float (the smallest "
                      "is about 4.9e-324); write 0", _span(token))


class _Number(NamedTuple):
    """A number of a numeric expression with where it is written, until its node takes it."""

    value: Fraction
    span: Span


def _plain(e: Any) -> Any:
    """An expression without the `_Number` wrapper."""
    return e.value if isinstance(e, _Number) else e


class _Either(NamedTuple):
    names: tuple[_At, ...]


class _Dangling(NamedTuple):
    """A `- type` with no names before it, refused when its list is complete."""

    span: Span


class _Section(NamedTuple):
    keyword: str
    value: Any
    span: Span


def _merge_sections(items: list[_Section], what: str,
                    lists: Iterable[str]) -> dict[str, Any]:
    """Gather the sections of a domain, problem or action; a repeated one is an error."""
    seen: dict[str, Span] = {}
    merged: dict[str, Any] = {}
    for section in items:
        if section.keyword in seen and section.keyword not in lists:
            first = seen[section.keyword]
            raise PPDDLError(f"{what} has a second {section.keyword} "
                             f"(the first is at line {first.line})", section.span)
        seen.setdefault(section.keyword, section.span)
        if section.keyword in lists:
            merged[section.keyword] = merged.get(section.keyword, ()) + tuple(section.value)
        else:
            merged[section.keyword] = section.value
    return merged


class _ToAst:
    """Build AST nodes; each callback gets the children of one rule, tokens included.

    A name or variable becomes an `_At` (its shared term object and where it is), not a
    node: most are an atom's terms, which the atom keeps as shared objects and places
    (`Atom.places`), so a term object and a span for each would only be thrown away; and
    a Lark token held until its rule ends (a list of many thousands of objects) takes
    some 300 bytes.
    """

    atoms = 0  # atoms built, for the progress reports

    def __init__(self) -> None:
        # For the parse running (`parse` empties them at its end): one term object a
        # spelling, one tuple of variables (an atom's terms) a tuple of spellings, one
        # tuple of type names a value, one number a spelling.  (No attribute may have a
        # rule's name: Lark would call it for the rule.)
        self.term_of: dict[str, Constant | Variable] = {}
        self.variable_tuples: dict[tuple[str, ...], tuple[Variable, ...]] = {}
        self.type_tuples: dict[tuple[str, ...], tuple[str, ...]] = {}
        self.number_of: dict[str, Fraction] = {}  # a file writes the same few numbers

    def empty(self) -> None:
        """Forget the objects shared within the parse that ended."""
        self.term_of.clear()
        self.variable_tuples.clear()
        self.type_tuples.clear()
        self.number_of.clear()

    def _number(self, token: Token) -> Fraction:
        """The value of a NUMBER token (`_number`), one `Fraction` a spelling."""
        found = self.number_of.get(token)
        if found is None:
            found = self.number_of[str(token)] = _number(token)
        return found

    def _shared(self, token: Token) -> Constant | Variable:
        """The term object, without a span, of a NAME or VARIABLE token's spelling."""
        found = self.term_of.get(token)
        if found is None:
            name, spelling = _words(token)
            found = Variable(sys.intern(name[1:]), spelling) if token.type == "VARIABLE" \
                else Constant(name, spelling)
            self.term_of[spelling] = found
        return found

    def _group(self, c: list[Any]) -> tuple[Typed, ...] | _Dangling:
        """Names (or variables) followed by `- type`: each a `Typed` of that type."""
        if len(c) == 2:  # MINUS type, with nothing before
            return _Dangling(_span(c[0]))
        kind_of_type = c[-1]
        names = kind_of_type.names if isinstance(kind_of_type, _Either) else (kind_of_type,)
        types = tuple(n[0].name for n in names)
        types = self.type_tuples.setdefault(types, types)
        type_span = _span(names[0], names[-1])
        return tuple(Typed(at[0].name, types, at[0].spelling, _span(at), type_span)
                     for at in c[:-2])

    def _typed(self, c: list[Any], kind: str) -> tuple[Typed, ...]:
        """The groups of a typed list and the untyped names after them, in order."""
        result: list[Typed] = []
        for item in c:
            if isinstance(item, _Dangling):
                raise PPDDLError(f"'-' must follow the {kind} it gives a type to", item.span)
            if isinstance(item[0], Typed):  # a group
                result.extend(item)
            else:  # an untyped name after the last group
                result.append(Typed(item[0].name, (), item[0].spelling, _span(item)))
        return tuple(result)

    # -- names and typed lists

    def name(self, c: list[Token]) -> _At:
        token = c[0]
        return (self._shared(token), token.start_pos or 0, token.line or 0, token.column or 0)

    variable = name

    def either(self, c: list[Any]) -> _Either:
        return _Either(tuple(c[1:-1]))

    def name_group(self, c: list[Any]) -> tuple[Typed, ...] | _Dangling:
        return self._group(c)

    def variable_group(self, c: list[Any]) -> tuple[Typed, ...] | _Dangling:
        return self._group(c)

    def typed_names(self, c: list[Any]) -> tuple[Typed, ...]:
        return self._typed(c, "names")

    def typed_vars(self, c: list[Any]) -> tuple[Typed, ...]:
        return self._typed(c, "variables")

    # -- conditions

    def atom(self, c: list[Any]) -> Atom:
        self.atoms += 1
        if not self.atoms % PROGRESS_EVERY:
            progress = _PROGRESS.get()
            if progress is not None:
                progress(c[-1].end_pos or 0, _TOTAL.get())
        head, end, line, _ = c[1]
        opening = c[0]
        arguments = c[2:-1]
        before = end - opening.end_pos  # from the `(` to the predicate
        fits = line == opening.line and before <= PLACE_MASK
        places = 1 | before << 1
        shift = 1 + PLACE_BITS
        end += len(head.spelling)
        variables = True
        for term, start, term_line, _ in arguments:
            gap = start - end
            if term_line != line or gap > PLACE_MASK:
                fits = False
                break
            places |= ((gap - 1) & PLACE_MASK) << shift
            shift += PLACE_BITS
            end = start + len(term.spelling)
            variables = variables and isinstance(term, Variable)
        if not fits:  # a name on another line, or far away: each term keeps its own span
            return Atom(head.name, tuple(_located(t) for t in arguments), head.spelling,
                        _span(opening, c[-1]))
        terms = tuple(at[0] for at in arguments)
        if variables:  # an action's atoms say the same few (?a ?b) over and over
            # by spelling: terms are equal whatever their case, and `?X` is not `?x`
            terms = self.variable_tuples.setdefault(tuple(t.spelling for t in terms), terms)
        return Atom(head.name, terms, head.spelling, _span(opening, c[-1]), places)

    def bare_atom(self, c: list[Any]) -> Atom:  # MDPSim reads `a` as the 0-ary atom `(a)`
        head = c[0][0]
        return Atom(head.name, (), head.spelling, _span(c[0]))

    def empty_and(self, c: list[Any]) -> And:
        return And((), _span(c[0], c[-1]))

    def and_(self, c: list[Any]) -> And:
        return And(tuple(c[1:-1]), _span(c[0], c[-1]))

    def or_(self, c: list[Any]) -> Or:
        return Or(tuple(c[1:-1]), _span(c[0], c[-1]))

    def not_(self, c: list[Any]) -> Not:
        return Not(c[1], _span(c[0], c[-1]))

    def imply(self, c: list[Any]) -> Imply:
        return Imply(c[1], c[2], _span(c[0], c[-1]))

    def forall(self, c: list[Any]) -> Forall:
        return Forall(c[2], c[4], _span(c[0], c[-1]))

    def exists(self, c: list[Any]) -> Exists:
        return Exists(c[2], c[4], _span(c[0], c[-1]))

    def equals(self, c: list[Any]) -> Equals:
        return Equals(_located(c[2]), _located(c[3]), _span(c[0], c[-1]))

    def comparison(self, c: list[Any]) -> Comparison:
        return Comparison(str(c[1]), _plain(c[2]), _plain(c[3]), _span(c[0], c[-1]))

    # -- numeric expressions

    def number(self, c: list[Token]) -> _Number:
        return _Number(self._number(c[0]), _span(c[0]))

    def function_term(self, c: list[Any]) -> FunctionTerm:
        head = c[1][0]
        return FunctionTerm(head.name, tuple(_located(t) for t in c[2:-1]), head.spelling,
                            _span(c[0], c[-1]))

    def bare_function(self, c: list[Any]) -> FunctionTerm:
        head = c[0][0]
        return FunctionTerm(head.name, (), head.spelling, _span(c[0]))

    def arithmetic(self, c: list[Any]) -> Arithmetic:
        return Arithmetic(str(c[1]), tuple(_plain(x) for x in c[2:-1]), _span(c[0], c[-1]))

    # -- effects

    def empty_effect(self, c: list[Any]) -> Conjunction:
        return Conjunction((), _span(c[0], c[-1]))

    def conjunction(self, c: list[Any]) -> Conjunction:
        return Conjunction(tuple(c[1:-1]), _span(c[0], c[-1]))

    def delete(self, c: list[Any]) -> Delete:
        return Delete(c[1], _span(c[0], c[-1]))

    def when(self, c: list[Any]) -> When:
        return When(c[1], c[2], _span(c[0], c[-1]))

    def forall_effect(self, c: list[Any]) -> ForallEffect:
        return ForallEffect(c[2], c[4], _span(c[0], c[-1]))

    def branch(self, c: list[Any]) -> Branch:
        return Branch(self._number(c[0]), c[1], _span(c[0]))

    def probabilistic(self, c: list[Any]) -> Probabilistic:
        return Probabilistic(tuple(c[1:-1]), _span(c[0], c[-1]))

    def oneof(self, c: list[Any]) -> OneOf:
        return OneOf(tuple(c[1:-1]), _span(c[0], c[-1]))

    def update(self, c: list[Any]) -> Update:
        value_span = c[3].span if isinstance(c[3], _Number) else None
        return Update(c[1].casefold(), c[2], _plain(c[3]), _span(c[0], c[-1]), value_span)

    # -- constraints

    def constraint_and(self, c: list[Any]) -> ConstraintAnd:
        return ConstraintAnd(tuple(c[1:-1]), _span(c[0], c[-1]))

    def constraint_forall(self, c: list[Any]) -> ConstraintForall:
        return ConstraintForall(c[2], c[4], _span(c[0], c[-1]))

    def at_most_once(self, c: list[Any]) -> AtMostOnce:
        return AtMostOnce(tuple(c[1:-1]), _span(c[0], c[-1]))

    # -- domain sections

    def requirements(self, c: list[Any]) -> _Section:
        flags = tuple(str(t).casefold() for t in c[1:-1])
        return _Section(":requirements", flags, _span(c[0], c[-1]))

    def types(self, c: list[Any]) -> _Section:
        return _Section(":types", c[1], _span(c[0], c[-1]))

    def constants(self, c: list[Any]) -> _Section:
        return _Section(":constants", c[1], _span(c[0], c[-1]))

    def predicate_decl(self, c: list[Any]) -> Predicate:
        head = c[1][0]
        return Predicate(head.name, c[2], head.spelling, _span(c[0], c[-1]))

    def predicates(self, c: list[Any]) -> _Section:
        return _Section(":predicates", tuple(c[1:-1]), _span(c[0], c[-1]))

    def function_decl(self, c: list[Any]) -> Function:
        head = c[1][0]
        return Function(head.name, c[2], None, head.spelling, _span(c[0], c[-1]))

    def function_decls(self, c: list[Any]) -> tuple[Function, ...]:
        result: list[Function] = []
        pending: list[Function] = []
        items = iter(c)
        for item in items:
            if isinstance(item, str):  # MINUS type (a token)
                kind = next(items)
                if not pending:
                    raise PPDDLError("'-' must follow the functions it gives a type to",
                                     _span(item))
                type_name = (kind.names[0] if isinstance(kind, _Either) else kind)[0].name
                result.extend(replace(f, type=type_name) for f in pending)
                pending = []
            else:
                pending.append(item)
        return tuple(result + pending)

    def functions(self, c: list[Any]) -> _Section:
        return _Section(":functions", c[1], _span(c[0], c[-1]))

    def constraints(self, c: list[Any]) -> _Section:
        return _Section(":constraints", (c[1],), _span(c[0], c[-1]))

    def sexp_list(self, c: list[Any]) -> None:
        return None

    def unsupported(self, c: list[Any]) -> _Section:
        return _Section(":unsupported", (Unsupported(c[1].casefold(), _span(c[1])),),
                        _span(c[0], c[-1]))

    def parameters(self, c: list[Any]) -> _Section:
        return _Section(":parameters", c[2], _span(c[0], c[-1]))

    def precondition(self, c: list[Any]) -> _Section:
        return _Section(":precondition", c[1], _span(c[0], c[1]))

    def effect_part(self, c: list[Any]) -> _Section:
        return _Section(":effect", c[1], _span(c[0], c[1]))

    def action(self, c: list[Any]) -> _Section:
        head = c[1][0]
        what = f"action '{head.spelling}'"
        parts = _merge_sections(c[2:-1], what, ())
        action = Action(head.name, parts.get(":parameters", ()), parts.get(":precondition"),
                        parts.get(":effect"), head.spelling, _span(c[0], c[-1]))
        return _Section(":action", (action,), action.span)  # type: ignore[arg-type]

    def domain(self, c: list[Any]) -> Domain:
        name = c[2][0]
        lists = (":requirements", ":types", ":constants", ":predicates", ":functions",
                 ":constraints", ":action", ":unsupported")
        s = _merge_sections(c[4:-1], f"domain '{name.spelling}'", lists)
        return Domain(name.name, s.get(":requirements", ()), s.get(":types", ()),
                      s.get(":constants", ()), s.get(":predicates", ()),
                      s.get(":functions", ()), s.get(":constraints", ()),
                      s.get(":action", ()), s.get(":unsupported", ()),
                      name.spelling, _span(c[0], c[-1]))

    # -- problem sections

    def problem_domain(self, c: list[Any]) -> _Section:
        return _Section(":domain", _located(c[1]), _span(c[0], c[-1]))

    def objects(self, c: list[Any]) -> _Section:
        return _Section(":objects", c[1], _span(c[0], c[-1]))

    def fluent_value(self, c: list[Any]) -> FluentValue:
        return FluentValue(c[2], self._number(c[3]), _span(c[0], c[-1]))

    def init(self, c: list[Any]) -> _Section:
        return _Section(":init", tuple(c[1:-1]), _span(c[0], c[-1]))

    def goal(self, c: list[Any]) -> _Section:
        span = _span(c[0], c[-1])
        return _Section(":goal", c[1] if len(c) == 3 else And((), span), span)

    def goal_reward(self, c: list[Any]) -> _Section:
        return _Section(":goal-reward", _Number(self._number(c[1]), _span(c[1])),
                        _span(c[0], c[-1]))

    def metric(self, c: list[Any]) -> _Section:
        span = _span(c[0], c[-1])
        return _Section(":metric", Metric(c[1].casefold(), _plain(c[2]), span), span)

    def problem(self, c: list[Any]) -> Problem:
        name = c[2][0]
        s = _merge_sections(c[4:-1], f"problem '{name.spelling}'",
                            (":requirements", ":objects", ":init", ":constraints"))
        domain = s.get(":domain")
        reward: _Number | None = s.get(":goal-reward")
        return Problem(name.name, domain.name if domain else None, s.get(":requirements", ()),
                       s.get(":objects", ()), s.get(":init", ()), s.get(":goal"),
                       reward.value if reward else None, s.get(":metric"),
                       s.get(":constraints", ()), name.spelling, _span(c[0], c[-1]),
                       domain.span if domain else None,
                       goal_reward_span=reward.span if reward else None)

    def start(self, c: list[Definition]) -> tuple[Definition, ...]:
        return tuple(c)


_TRANSFORMER = _ToAst()


# ---------------------------------------------------------------- errors

_PAREN = re.compile(r";[^\n]*|[()]")


def _check_nesting(text: str) -> None:
    """Refuse nesting deeper than `MAX_DEPTH` before it can exhaust the stack later."""
    depth = 0
    for match in _PAREN.finditer(text):
        char = match.group()
        if char == "(":
            depth += 1
            if depth > MAX_DEPTH:
                raise PPDDLError(f"parentheses nested more than {MAX_DEPTH} deep",
                                 _offset_span(text, match.start()))
        elif char == ")":
            depth = max(0, depth - 1)


def _offset_span(text: str, offset: int, length: int = 1) -> Span:
    line = text.count("\n", 0, offset) + 1
    column = offset - (text.rfind("\n", 0, offset) + 1) + 1
    return Span(line, column, line, column + length, offset, offset + length)


def _unclosed(text: str) -> Span | None:
    """Find the `(` that was never closed.

    The matching of a file with one missing `)` is shifted from the fault outwards, so the
    `(` left open at the end is usually the outermost one, far from the mistake.  Where the
    file is indented, a `)` that starts a line left of the line of the `(` it matched shows
    the shift: the innermost such `(` is the one whose `)` is missing.
    """
    lines = _Lines(text)
    stack: list[int] = []
    suspicious: list[int] = []
    for match in _PAREN.finditer(text):
        char = match.group()
        if char == "(":
            stack.append(match.start())
        elif char == ")" and stack:
            opened = stack.pop()
            closed = match.start()
            line = lines.number(closed)
            if lines.first[line] == closed and line > lines.number(opened) and \
                    lines.indent[line] < lines.indent[lines.number(opened)]:
                suspicious.append(opened)
    if not stack:
        return None
    blamed = max(suspicious) if suspicious and max(suspicious) > stack[0] else stack[-1]
    return _offset_span(text, blamed)


class _Lines:
    """Line starts, indentation and first non-blank offset of every line of a text."""

    def __init__(self, text: str) -> None:
        self.starts = [0] + [m.end() for m in re.finditer("\n", text)]
        self.first: list[int] = []
        self.indent: list[int] = []
        for start in self.starts:
            blank = _BLANK.match(text, start)
            end = blank.end() if blank else start
            self.first.append(end)
            self.indent.append(len(text[start:end].expandtabs(4)))

    def number(self, offset: int) -> int:
        """The 0-based line of `offset`."""
        return bisect.bisect_right(self.starts, offset) - 1


_BLANK = re.compile(r"[ \t\f\r]*")


_WORDS = {
    "LP": "'('", "RP": "')'", "NAME": "a name", "VARIABLE": "a variable", "NUMBER": "a number",
    "KEYWORD": "a requirement flag", "MINUS": "'-'", "EQUALS": "'='",
    "COMPARISON": "a comparison", "ARITH": "an arithmetic operator",
    "INCREASE": "increase", "DECREASE": "decrease", "ASSIGN": "assign",
    "SCALE_UP": "scale-up", "SCALE_DOWN": "scale-down", "MAXIMIZE": "maximize",
    "MINIMIZE": "minimize", "PLUS": "'+'", "TIMES": "'*'", "DIVIDE": "'/'",
    "PARAMETERS": ":parameters", "PRECONDITION": ":precondition", "EFFECT": ":effect",
    "_AT_MOST_ONCE": "at-most-once", "_GOAL_REWARD": ":goal-reward", "_DOMAIN_KW": ":domain",
}
_KEYWORD_TEXT = {
    "_DEFINE": "define", "_DOMAIN": "domain", "_PROBLEM": "problem",
    "_REQUIREMENTS": ":requirements", "_TYPES": ":types", "_CONSTANTS": ":constants",
    "_PREDICATES": ":predicates", "_FUNCTIONS": ":functions", "_CONSTRAINTS": ":constraints",
    "_ACTION": ":action", "_OBJECTS": ":objects", "_INIT": ":init", "_GOAL": ":goal",
    "_METRIC": ":metric", "_AND": "and", "_OR": "or", "_NOT": "not", "_IMPLY": "imply",
    "_FORALL": "forall", "_EXISTS": "exists", "_EITHER": "either", "_WHEN": "when",
    "_PROBABILISTIC": "probabilistic", "_ONEOF": "oneof",
}
_HIDDEN = {"DURATIVE_ACTION", "DERIVED", "PROCESS", "EVENT"}

# Common mistakes, each named by examples that make the parser fail in the same LALR state
# on the same kind of token.  Lark's `match_examples` also compares the depth of the parser
# stack, so an example would only match mistakes at its own nesting depth; the table below
# keys on (state, token type) alone.  `True` marks mistakes best shown at the '(' before
# the unexpected token.
_EXAMPLES: dict[str, tuple[bool, list[str]]] = {
    "a list of effects needs 'and': write (and (…) (…))": (True, [
        "(define (domain d) (:action a :effect ((p))))",
    ]),
    "a list of conditions needs 'and': write (and (…) (…))": (True, [
        "(define (domain d) (:action a :precondition ((p))))",
    ]),
    "a probability must be a number such as 0.7, .7 or 2/5": (False, [
        "(define (domain d) (:action a :effect (probabilistic p (q))))",
        "(define (domain d) (:action a :effect (probabilistic 0.5 (q) (r))))",
        "(define (problem p) (:init (probabilistic p (q))))",
        "(define (problem p) (:init (probabilistic 0.5 (q) (r))))",
    ]),
    "an action needs a name: (:action name :parameters (…) …)": (False, [
        "(define (domain d) (:action :parameters ()))",
    ]),
    "a parameter must be a variable such as ?x": (False, [
        "(define (domain d) (:action a :parameters (x)))",
        "(define (domain d) (:predicates (p x)))",
    ]),
    "'not' takes one formula; for several write (not (and …))": (False, [
        "(define (domain d) (:action a :precondition (not (p) (q))))",
    ]),
    "a delete effect is (not (atom …)); 'not' takes one atom": (False, [
        "(define (domain d) (:action a :effect (not (p) (q))))",
        "(define (domain d) (:action a :effect (not (and (p)))))",
    ]),
}


@cache
def _mistakes() -> dict[tuple[int, str], tuple[str, bool]]:
    table: dict[tuple[int, str], tuple[str, bool]] = {}
    for label, (at_previous, examples) in _EXAMPLES.items():
        for example in examples:
            try:
                _run(example)
            except lalr.Refused as refusal:
                if refusal.kind == "token" and refusal.token is not None:
                    table.setdefault((refusal.state, refusal.token.type), (label, at_previous))
            finally:
                _TRANSFORMER.empty()
    return table


def _translate(refusal: lalr.Refused, text: str) -> PPDDLError:
    """Turn a refusal of the parser into a located `PPDDLError` with a readable message."""
    if refusal.kind == "character":
        offset = refusal.pos
        char = text[offset] if offset < len(text) else ""
        return PPDDLError(f"unexpected character {char!r}", _offset_span(text, offset))
    if refusal.kind == "end" or refusal.token is None:
        unclosed = _unclosed(text)
        if unclosed is not None:
            return PPDDLError("this '(' is never closed", unclosed)
        end = max(0, len(text.rstrip()) - 1)
        return PPDDLError("unexpected end of file", _offset_span(text, end))
    token = refusal.token
    span = _span(token)
    if token.type == "RP" and _unmatched_close(text, token.start_pos):
        return PPDDLError("this ')' closes nothing (one ')' too many)", span)
    mistake = _mistakes().get((refusal.state, token.type))
    if mistake is not None:
        label, at_previous = mistake
        if at_previous and isinstance(refusal.previous, str):  # a token
            span = _span(refusal.previous)
        return PPDDLError(label, span)
    expected = sorted({_describe(t) for t in refusal.expected if t not in _HIDDEN})
    message = f"unexpected {_show(token)}; expected {_join(expected)}"
    suggestion = _suggest(str(token), [_describe(t) for t in refusal.expected
                                       if t not in _HIDDEN])
    if suggestion:
        message += f" (did you mean '{suggestion}'?)"
    return PPDDLError(message, span)


def _unmatched_close(text: str, offset: int) -> bool:
    depth = 0
    for match in _PAREN.finditer(text, 0, offset + 1):
        char = match.group()
        if char == "(":
            depth += 1
        elif char == ")":
            depth -= 1
            if depth < 0:
                return True
    return False


def _describe(terminal: str) -> str:
    if terminal in _KEYWORD_TEXT:
        return _KEYWORD_TEXT[terminal]
    return _WORDS.get(terminal, terminal.lower())


def _show(token: Token) -> str:
    text = str(token)
    if len(text) > 40:
        text = text[:37] + "..."
    return f"'{text}'"


def _join(words: list[str]) -> str:
    if len(words) == 1:
        return words[0]
    if len(words) <= 3:
        return ", ".join(words[:-1]) + " or " + words[-1]
    return "one of " + ", ".join(words)


def _suggest(word: str, expected: list[str]) -> str | None:
    """A keyword close to a misspelled `word`: `:efect` → `:effect`, `action` → `:action`."""
    candidates = [e for e in expected if e[:1] == ":" or e.isalpha()]
    import difflib  # for an error only: a good model's parse starts without it
    close = difflib.get_close_matches(word.casefold(), candidates, n=1, cutoff=0.75)
    return close[0] if close else None
