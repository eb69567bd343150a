"""BehaviorTree.CPP 4's script language: a parser and an evaluator over a blackboard.

The language is what BT.CPP 4.8 parses with lexy (documentation, "Introduction to
Scripting"; `scripting/operators.hpp`, `any_types.hpp`), statements separated by `;`:

    assignment   x := e   x = e   x += e   x -= e   x *= e   x /= e   (not chained)
    conditional  c ? e : f   (not chained; `e` is a whole expression)
    logical      || &&      (one level, left to right: `a || b && c` is `(a || b) && c`)
    comparison   == != < > <= >=   (chained: `a < b < c` is `a < b and b < c`)
    math         + - * /  and a prefix -          } one family per expression:
    bits         & | ^  and prefix ~ !            } mixing two needs parentheses
    text         ..  (concatenation)              }
    atoms        (e)  true  false  'text' "text"  12  0x1F  +3  1.5  2e-3  name  @name

Numbers are int64 literals and doubles; every arithmetic result is a double, comparisons
and logic give 1.0 or 0.0; `true` and `false` are the integers 1 and 0.  A name is an enum
the world registered, else a blackboard entry (`@name`: the root blackboard's).  Values
and their conversions are `bt_runtime.blackboard`'s, so that a script computes, fails and
leaves the blackboard exactly as BT.CPP's does.  A script that does not parse raises
`ScriptError` with the column where it stopped.

Two bounds keep a hostile script from exhausting Python's stack.  One expression holds at
most `MAX_OPERATORS` operators, as in BT.CPP (lexy's operator nesting limit; a comparison
chain counts once), and its left-to-right chains are evaluated in a loop, not a recursion.
Parentheses and a conditional's middle nest at most `MAX_NESTING` deep: BT.CPP reads 1024,
but each level costs the parser ten to twelve Python frames, and a script may be parsed
while a tree nested `bt_runtime.spec.MAX_DEPTH` deep is being ticked (a code port read from
the blackboard), with about 800 frames in use.  The command line raises Python's limit to
`FRAMES` for that (3.11's Python-to-Python calls take no C stack); a program that keeps
Python's default 1000 gets a located error where the stack would run out.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping
from dataclasses import dataclass, field

from bt_runtime.blackboard import (
    ANY_TYPE,
    DOUBLE,
    STRING,
    Any,
    Blackboard,
    Conversion,
    TypeInfo,
    of,
)
from bt_runtime.spec import TreeError


class ScriptError(TreeError):
    """A script that does not parse: the message and the column (from 1) where it failed."""

    def __init__(self, message: str, column: int) -> None:
        super().__init__(message)
        self.column = column


class Failure(Exception):
    """A script that fails while it runs; `str()` is BT.CPP's message."""


# ---------------------------------------------------------------- the syntax tree


@dataclass(frozen=True, slots=True)
class Literal:
    value: Any


@dataclass(frozen=True, slots=True)
class Name:
    name: str


@dataclass(frozen=True, slots=True)
class Unary:
    op: str  # - ~ !
    operand: Expression


@dataclass(frozen=True, slots=True)
class Binary:
    op: str  # + - * / .. & | ^ && ||
    left: Expression
    right: Expression


@dataclass(frozen=True, slots=True)
class Comparison:
    ops: tuple[str, ...]
    operands: tuple[Expression, ...]


@dataclass(frozen=True, slots=True)
class If:
    condition: Expression
    then: Expression
    otherwise: Expression


@dataclass(frozen=True, slots=True)
class Assignment:
    op: str  # := = += -= *= /=
    target: Expression
    value: Expression


Expression = Literal | Name | Unary | Binary | Comparison | If | Assignment


@dataclass(frozen=True, slots=True)
class Script:
    """A parsed script: its statements, run in order; the value is the last one's."""

    text: str
    statements: tuple[Expression, ...] = field(compare=False)


# ---------------------------------------------------------------- parsing

_GROUPS = {"-": "math", "*": "math", "/": "math", "+": "math", "..": "text", "~": "bits",
           "!": "bits", "&": "bits", "|": "bits", "^": "bits"}
_PRECEDENCE = {"*": 3, "/": 3, "+": 2, "-": 2, "..": 1, "&": 2, "|": 1, "^": 1}
_COMPARISONS = ("==", "!=", "<=", ">=", "<", ">")
_ASSIGNMENTS = (":=", "+=", "-=", "*=", "/=", "=")
_REAL = re.compile(r"[-+]?[0-9]+(?:\.[0-9]+(?:[eE][-+]?[0-9]+)?|[eE][-+]?[0-9]+)")
_INTEGER = re.compile(r"[-+]?[0-9]+")
_HEX = re.compile(r"0[xX]([0-9a-fA-F]+)")
INT64 = (-(1 << 63), (1 << 63) - 1)
MAX_OPERATORS = 256
"""Most operators in one expression (BT.CPP 4.8 refuses the 257th: "maximum operator nesting
level exceeded"); an assignment, a conditional's `?` and a whole comparison chain count one."""
MAX_NESTING = 32
"""Most levels of parentheses and conditionals' middles, one inside another (real scripts
use none or one or two)."""
FRAMES = 3000
"""The recursion limit the command line sets: the deepest tree (~800 frames) ticking a
script of `MAX_NESTING` levels (~400) with room to spare."""


def parse(text: str) -> Script:
    """Parse a script (BT.CPP's `ParseScript`); raises `ScriptError`."""
    parser = _Parser(text)
    try:
        return Script(text, parser.statements())
    except RecursionError:  # defensive: `MAX_NESTING` keeps the parser well within the stack
        raise ScriptError("the script nests too deeply to read here", parser.at + 1) from None


class _Parser:
    """A recursive-descent reading of BT.CPP's lexy grammar (one instance per script)."""

    def __init__(self, text: str) -> None:
        self.text, self.at = text, 0
        self.nested = 0  # > 0 inside parentheses or a conditional's middle: any space goes
        self.group: str | None = None  # the operator family of the current expression
        self.operators = 0  # the operators of the current expression so far

    def fail(self, message: str, at: int | None = None) -> ScriptError:
        return ScriptError(message, (self.at if at is None else at) + 1)

    def space(self) -> None:
        text, n = self.text, len(self.text)
        spaces = " \t\n\r\f\v" if self.nested else " \t\n"
        while self.at < n:
            if text[self.at] in spaces:
                self.at += 1
            elif text.startswith("\r\n", self.at):
                self.at += 2
            elif text.startswith("\\\n", self.at):
                self.at += 2
            elif text.startswith("\\\r\n", self.at):
                self.at += 3
            else:
                break

    def peek(self, token: str, not_followed_by: str = "") -> bool:
        if not self.text.startswith(token, self.at):
            return False
        after = self.text[self.at + len(token):self.at + len(token) + 1]
        return not (not_followed_by and after and after in not_followed_by)

    def statements(self) -> tuple[Expression, ...]:
        self.space()
        if self.at == len(self.text):
            raise self.fail("Empty Script")
        found = [self.expression()]
        while True:
            self.space()
            if self.at == len(self.text):
                return tuple(found)
            if not self.peek(";"):
                raise self.fail("expected ';'")
            self.at += 1
            self.space()
            if self.at == len(self.text):
                raise self.fail("unexpected trailing separator", self.at - 1)
            found.append(self.expression())

    def expression(self) -> Expression:
        """One lexy `Expression`: its own operator family and count of operators."""
        outer, self.group, counted, self.operators = self.group, None, self.operators, 0
        try:
            return self.assignment()
        finally:
            self.group, self.operators = outer, counted

    def nested_expression(self) -> Expression:
        """The expression inside `(` or after `?` (the character just read)."""
        if self.nested >= MAX_NESTING:
            raise self.fail(f"parentheses and conditionals nest more than {MAX_NESTING} "
                            "levels deep", self.at - 1)
        self.nested += 1
        try:
            self.space()
            found = self.expression()
            self.space()
            return found
        finally:
            self.nested -= 1

    def tally(self, at: int) -> None:
        """Count one more operator of the current expression, which starts at `at`."""
        self.operators += 1
        if self.operators > MAX_OPERATORS:
            raise self.fail("maximum operator nesting level exceeded", at)

    def assignment(self) -> Expression:
        target = self.conditional()
        self.space()
        at = self.at
        op = self.operator(_ASSIGNMENTS)
        if op is None:
            return target
        self.tally(at)
        value = self.conditional()
        if self.operator(_ASSIGNMENTS, consume=False) is not None:
            raise self.fail("operator cannot be chained")
        return Assignment(op, target, value)

    def operator(self, ops: tuple[str, ...], consume: bool = True) -> str | None:
        self.space()
        for op in ops:
            if op == "=" and not self.peek("=", "="):
                continue
            if self.peek(op):
                if consume:
                    self.at += len(op)
                    self.space()
                return op
        return None

    def conditional(self) -> Expression:
        condition = self.logical()
        self.space()
        if not self.peek("?"):
            return condition
        self.tally(self.at)
        self.at += 1
        then = self.nested_expression()
        if not self.peek(":"):
            raise self.fail("expected ':'")
        self.at += 1
        self.space()
        otherwise = self.logical()
        self.space()
        if self.peek("?"):
            raise self.fail("operator cannot be chained")
        return If(condition, then, otherwise)

    def logical(self) -> Expression:
        left = self.comparison()
        while True:
            self.space()
            at = self.at
            op = self.operator(("||", "&&"))
            if op is None:
                return left
            self.tally(at)
            left = Binary(op, left, self.comparison())

    def comparison(self) -> Expression:
        operands = [self.family(0)]
        ops: list[str] = []
        while True:
            self.space()
            at = self.at
            op = self.operator(_COMPARISONS)
            if op is None:
                break
            if not ops:
                self.tally(at)
            ops.append(op)
            operands.append(self.family(0))
        return operands[0] if not ops else Comparison(tuple(ops), tuple(operands))

    def infix(self) -> str | None:
        """The infix operator of a family at the cursor, if any (not consumed)."""
        self.space()
        text, at = self.text, self.at
        if text.startswith("..", at):
            return ".."
        char = text[at:at + 1]
        if char in ("*", "/", "+", "-"):
            return None if text[at + 1:at + 2] == "=" else char
        if char == "&":
            return None if text[at + 1:at + 2] == "&" else char
        if char == "|":
            return None if text[at + 1:at + 2] == "|" else char
        return "^" if char == "^" else None

    def join(self, op: str, at: int) -> None:
        family = _GROUPS[op]
        if self.group is None:
            self.group = family
        elif self.group != family:
            raise self.fail("operator cannot be mixed with previous operators", at)
        self.tally(at)

    def family(self, least: int) -> Expression:
        """Operators of one family by precedence climbing (all left-associative)."""
        left = self.prefix()
        while True:
            op = self.infix()
            if op is None or _PRECEDENCE[op] <= least:
                return left
            self.join(op, self.at)
            self.at += len(op)
            self.space()
            left = Binary(op, left, self.family(_PRECEDENCE[op]))

    def prefix(self) -> Expression:
        """An atom after any run of prefix operators (read in a loop: `------1` is long)."""
        ops: list[str] = []
        while True:
            self.space()
            if not (self.peek("-") or self.peek("~") or self.peek("!", "=")):
                break
            ops.append(self.text[self.at])
            self.join(ops[-1], self.at)
            self.at += 1
        found = self.atom()
        for op in reversed(ops):
            found = Unary(op, found)
        return found

    def atom(self) -> Expression:
        self.space()
        text, at = self.text, self.at
        if self.peek("("):
            self.at += 1
            inner = self.nested_expression()
            if not self.peek(")"):
                raise self.fail("expected ')'")
            self.at += 1
            return inner
        for word, value in (("true", 1), ("false", 0)):
            if self.peek(word):
                self.at += len(word)
                return Literal(of(value, "int"))
        char = text[at:at + 1]
        if char and (char in "_@" or (char.isidentifier() and not char.isdigit())):
            end = at + 1
            while end < len(text) and (text[end] == "_" or ("a" + text[end]).isidentifier()):
                end += 1
            self.at = end
            return Name(text[at:end])
        if char in ("'", '"'):
            end = text.find(char, at + 1)
            if end < 0:
                raise self.fail(f"missing closing {char}")
            body = text[at + 1:end]
            if not body.isascii():
                raise self.fail("expected ASCII character",
                                at + 1 + next(i for i, c in enumerate(body) if ord(c) > 127))
            self.at = end + 1
            return Literal(of(body))
        return self.number()

    def number(self) -> Expression:
        text, at = self.text, self.at
        real = _REAL.match(text, at)
        if real is not None:
            self.at = real.end()
            self.suffix("double")
            return Literal(of(float(real.group()), DOUBLE))
        hexadecimal = _HEX.match(text, at)
        if hexadecimal is not None:
            value = int(hexadecimal.group(1), 16)
        else:
            integer = _INTEGER.match(text, at)
            if integer is None:
                raise self.fail("expected operand")
            value = int(integer.group())
            hexadecimal = integer
        if not INT64[0] <= value <= INT64[1]:
            raise self.fail("integer overflow")
        self.at = hexadecimal.end()
        self.suffix("integer")
        return Literal(of(value, "long"))

    def suffix(self, what: str) -> None:
        char = self.text[self.at:self.at + 1]
        if char and (char == "." or char == "_" or char.isascii() and char.isalpha()):
            raise self.fail(f"invalid suffix on {what} literal")


# ---------------------------------------------------------------- evaluation


@dataclass(frozen=True, slots=True)
class Environment:
    """What a script runs against: a blackboard, and the enums a world registered."""

    blackboard: Blackboard
    enums: Mapping[str, int] = field(default_factory=dict)


def run(script: Script, env: Environment) -> Any:
    """Run every statement; the value of the last.  Raises `Failure` or `Conversion`."""
    value = of(0)
    try:
        for statement in script.statements:
            value = evaluate(statement, env)
    except RecursionError:  # defensive: parsing bounds the depth that evaluation recurses
        raise Failure("the script nests too deeply to run here") from None
    return value


_FALSE, _TRUE = of(0.0), of(1.0)
_EPSILON = 1.1920928955078125e-07  # std::numeric_limits<float>::epsilon()


def evaluate(node: Expression, env: Environment) -> Any:
    """One expression's value, as BT.CPP's `ExprBase::evaluate`."""
    match node:
        case Literal(value):
            return value
        case Name(name):
            if name in env.enums:
                return of(float(env.enums[name]))
            entry = env.blackboard.entry(name)
            if entry is None:
                raise Failure(f"Variable not found: {name}")
            return entry.value
        case Unary():
            return _prefixed(node, env)
        case Binary():
            return _chain(node, env)
        case Comparison(ops, operands):
            return _compare(ops, operands, env)
        case If(condition, then, otherwise):
            test = evaluate(condition, env).cast(DOUBLE)
            return evaluate(then if test != 0.0 else otherwise, env)
        case Assignment(op, target, value):
            return _assign(op, target, value, env)
    raise AssertionError(node)


def _prefixed(node: Unary, env: Environment) -> Any:
    """A run of prefix operators, innermost first, in a loop."""
    ops: list[str] = []
    inner: Expression = node
    while isinstance(inner, Unary):
        ops.append(inner.op)
        inner = inner.operand
    value = evaluate(inner, env)
    for op in reversed(ops):
        value = _unary(op, value)
    return value


def _chain(node: Binary, env: Environment) -> Any:
    """A left-nested chain `a + b - c …` in a loop, in the recursion's order: each left
    side, then its right side, then the operator."""
    rights: list[tuple[str, Expression]] = []
    left: Expression = node
    while isinstance(left, Binary):
        rights.append((left.op, left.right))
        left = left.left
    value = evaluate(left, env)
    for op, right in reversed(rights):
        value = _binary(op, value, evaluate(right, env))
    return value


def _unary(op: str, value: Any) -> Any:
    if value.is_number:
        number = value.cast(DOUBLE)
        assert isinstance(number, float)
        if op == "-":
            return of(-number)
        if op == "~":
            if number > 2.0 ** 63 or number < -(2.0 ** 63):
                raise Failure("Number out of range for bitwise operation")
            return of(float(~_truncate(number)))
        return of(0.0 if number != 0.0 else 1.0)
    if value.is_string:
        raise Failure("Invalid operator for std::string")
    raise Failure("ExprUnaryArithmetic: undefined")


def _truncate(number: float) -> int:
    """C++'s static_cast<int64_t>(double): x86 gives INT64_MIN where it cannot."""
    if math.isnan(number) or number >= 2.0 ** 63 or number < -(2.0 ** 63):
        return INT64[0]
    return int(number)


def _not_initialized(side: str, op: str) -> Failure:
    return Failure(f"The {side} operand of the operator [{op}] is not initialized")


def _binary(op: str, left: Any, right: Any) -> Any:
    if left.empty:
        raise _not_initialized("left", op)
    if right.empty:
        raise _not_initialized("right", op)
    if left.is_number and right.is_number:
        lv, rv = left.cast(DOUBLE), right.cast(DOUBLE)
        assert isinstance(lv, float) and isinstance(rv, float)
        if op in ("+", "-", "*", "/"):
            return of(_arithmetic(op, lv, rv))
        if op in ("&", "|", "^"):
            try:
                li, ri = left.cast("long"), right.cast("long")
            except Conversion:
                raise Failure("Binary operators are not allowed if one of the operands is "
                              "not an integer") from None
            assert isinstance(li, int) and isinstance(ri, int)
            return of(float(li & ri if op == "&" else li | ri if op == "|" else li ^ ri))
        if op in ("&&", "||"):
            try:
                lb, rb = left.cast("bool"), right.cast("bool")
            except Conversion:
                raise Failure("Logic operators are not allowed if one of the operands is not "
                              "castable to bool") from None
            return of(float(bool(lb) and bool(rb) if op == "&&" else bool(lb) or bool(rb)))
        return Any(None, "nullptr")  # `..` of two numbers: BT.CPP returns an empty value
    if left.is_string and right.is_string and op == "+":
        return of(str(left.cast(STRING)) + str(right.cast(STRING)))
    if op == ".." and (left.is_string or right.is_string) and \
            (left.is_string or left.is_number) and (right.is_string or right.is_number):
        return of(str(left.cast(STRING)) + str(right.cast(STRING)))
    raise Failure("Operation not permitted")


def _arithmetic(op: str, lv: float, rv: float) -> float:
    if op == "+":
        return lv + rv
    if op == "-":
        return lv - rv
    if op == "*":
        return lv * rv
    if rv != 0.0:
        return lv / rv
    if lv == 0.0 or math.isnan(lv):
        return math.copysign(math.nan, -1.0)  # x86's default NaN has its sign bit set
    return math.copysign(math.inf, lv) * math.copysign(1.0, rv)


def _to_double(value: Any, env: Environment) -> float:
    """BT.CPP's `StringToDouble`: true, false and enums too."""
    text = str(value.cast(STRING))
    if text == "true":
        return 1.0
    if text == "false":
        return 0.0
    if text in env.enums:
        return float(env.enums[text])
    number = value.cast(DOUBLE)
    assert isinstance(number, float)
    return number


def _holds(op: str, lv: float | str, rv: float | str) -> bool:
    if op in ("==", "!="):
        same = abs(lv - rv) <= _EPSILON if isinstance(lv, float) and isinstance(rv, float) \
            else lv == rv
        return same if op == "==" else not same
    if op == "<":
        return lv < rv  # type: ignore[operator]
    if op == ">":
        return lv > rv  # type: ignore[operator]
    if op == "<=":
        return lv <= rv  # type: ignore[operator]
    return lv >= rv  # type: ignore[operator]


def _compare(ops: tuple[str, ...], operands: tuple[Expression, ...], env: Environment) -> Any:
    left = evaluate(operands[0], env)
    for op, operand in zip(ops, operands[1:]):
        right = evaluate(operand, env)
        if left.empty:
            raise _not_initialized("left", op)
        if right.empty:
            raise _not_initialized("right", op)
        lv: float | str
        rv: float | str
        if left.is_number and right.is_number:
            lv, rv = left.cast(DOUBLE), right.cast(DOUBLE)  # type: ignore[assignment]
        elif left.is_string and right.is_string:
            lv, rv = str(left.value), str(right.value)
        elif left.is_string and right.is_number:
            lv, rv = _to_double(left, env), right.cast(DOUBLE)  # type: ignore[assignment]
        elif left.is_number and right.is_string:
            lv, rv = left.cast(DOUBLE), _to_double(right, env)  # type: ignore[assignment]
        else:
            raise Failure(f"Can't mix different types in Comparison. Left operand "
                          f"[{left.type}] right operand [{right.type}]")
        if not _holds(op, lv, rv):
            return _FALSE
        left = right
    return _TRUE


def _assign(op: str, target: Expression, expression: Expression, env: Environment) -> Any:
    if not isinstance(target, Name):
        raise Failure("Assignment left operand not a blackboard entry")
    key, board = target.name, env.blackboard
    entry = board.entry(key)
    if entry is None:
        if op != ":=":
            raise Failure(f"The blackboard entry [{key}] doesn't exist, yet.\nIf you want to "
                          "create a new one, use the operator [:=] instead of [=]")
        board.create(key, TypeInfo())
        entry = board.entry(key)
        assert entry is not None
    value = evaluate(expression, env)
    destination = entry.value
    prefix = f"Error assigning a value to entry [{key}] with type [{destination.type}]. "
    if value.empty:
        raise _not_initialized("right", op)
    if op in (":=", "="):
        if destination.empty and entry.info.type == ANY_TYPE:
            entry.value = value
        elif value.is_string and not destination.is_string:
            converter = entry.info.converter()
            if converter is not None:
                entry.value = converter(str(value.value))
            elif destination.is_number:
                entry.value = of(_to_double(value, env))
            else:
                raise Failure(f"{prefix}\nThe right operand is a string, can't convert to "
                              f"{destination.type}")
        else:
            try:
                entry.value = value.copy_into(destination)
            except Conversion:
                raise Failure(f"{prefix}\nThe right operand has type [{value.type}] and can't "
                              f"be converted to [{destination.type}]") from None
        entry.sequence += 1
        return entry.value
    if destination.empty:
        raise _not_initialized("left", op)
    result = destination
    if value.is_number:
        if not destination.is_number:
            raise Failure("This Assignment operator can't be used with a non-numeric type")
        lv, rv = destination.cast(DOUBLE), value.cast(DOUBLE)
        assert isinstance(lv, float) and isinstance(rv, float)
        result = of(_arithmetic(op[0], lv, rv))
    elif value.is_string:
        if op != "+=":
            raise Failure("Operator not supported for strings")
        result = of(str(destination.cast(STRING)) + str(value.cast(STRING)))
    entry.value = result.copy_into(destination)
    entry.sequence += 1
    return entry.value


def truth(value: Any) -> bool:
    """A script's result as a condition (`cast<bool>()`)."""
    return bool(value.cast("bool"))

