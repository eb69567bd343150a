"""BT.CPP 4's script language: what scripts compute and which ones parse, by hand and
against BehaviorTree.CPP itself (random scripts run by a `Script` node in both)."""

from __future__ import annotations

import random
from xml.sax.saxutils import quoteattr

import pytest

from bt_runtime import blackboard as bb
from bt_runtime import script


def run(code: str) -> dict[str, object]:
    """The blackboard after `code`, each value as BT.CPP stores it."""
    board = bb.Blackboard()
    script.run(script.parse(code), script.Environment(board, {"RED": 2}))
    return {key: board.storage[key].value.value for key in board.keys()}


@pytest.mark.parametrize("code, expected", [
    ("a := 1; b := 2.5; c := a + b", {"a": 1, "b": 2.5, "c": 3.5}),
    ("a := 7 / 2; b := 7 & 3; c := ~5", {"a": 3.5, "b": 3.0, "c": -6.0}),
    ("a := 1 || 0 && 0", {"a": 0.0}),  # one level, left to right
    ("a := 3 > 2 > 1", {"a": 1.0}),  # chained: 3 > 2 and 2 > 1
    ("a := 1 ? 'yes' : 'no'; b := 'x' .. 1", {"a": "yes", "b": "x1"}),
    ("a := 1; a += 2; a *= 2", {"a": 6}),  # the entry keeps its type (an integer)
    ("s := 'a'; s += 'b'", {"s": "ab"}),
    ("c := RED; d := 'true' == 1", {"c": 2.0, "d": 1.0}),  # enums, and strings vs numbers
    ("a := 0x1F; b := +3; c := 1e3", {"a": 31, "b": 3, "c": 1000.0}),
    ("@g := 1; h := @g", {"g": 1, "h": 1}),
])
def test_scripts_compute_as_btcpp(code: str, expected: dict[str, object]) -> None:
    assert run(code) == expected


@pytest.mark.parametrize("code, message, column", [
    ("a := 1 + 2 & 3", "operator cannot be mixed with previous operators", 12),
    ("a := b := 2", "operator cannot be chained", 8),
    ("a := 1 ? 2", "expected ':'", 11),
    ("a := 1;", "unexpected trailing separator", 7),
    ("a := 12abc", "invalid suffix on integer literal", 8),
    ("a := (1", "expected ')'", 8),
    ("a := truex", "expected ';'", 10),  # `true` is a literal even in a longer word
    ("   ", "Empty Script", 4),
])
def test_scripts_that_do_not_parse_say_where(code: str, message: str, column: int) -> None:
    with pytest.raises(script.ScriptError) as caught:
        script.parse(code)
    assert (caught.value.message, caught.value.column) == (message, column)


@pytest.mark.parametrize("code, message", [
    ("a := x", "Variable not found: x"),
    ("a = 1", "The blackboard entry [a] doesn't exist, yet."),
    ("a := 1; a := 2.5", "Error assigning a value to entry [a] with type [long]."),
    ("a := 1 + 'b'", "Operation not permitted"),
    ("a := 1 && 2", "Logic operators are not allowed"),
])
def test_scripts_that_fail_give_btcpp_s_message(code: str, message: str) -> None:
    with pytest.raises(script.Failure, match=message.replace("[", r"\[").replace("]", r"\]")):
        run(code)


def chain(op: str, terms: int) -> str:
    return op.join(["1"] * terms)


@pytest.mark.parametrize("code, expected", [
    ("x := " + chain("+", 256), 256.0),  # 256 operators with the assignment: BT.CPP's most
    ("x := " + chain("-", 256), -254.0),
    ("x := " + chain("*", 128) + "+" + chain("*", 128), 2.0),
    ("x := " + "-" * 254 + "7", 7.0),
    ("x := " + "!" * 255 + "0", 1.0),
    ("x := " + chain("||", 256), 1.0),
    ("x := " + "(" * script.MAX_NESTING + "3" + ")" * script.MAX_NESTING, 3),
    ("x := " + "1 ? " * script.MAX_NESTING + "4" + " : 0" * script.MAX_NESTING, 4),
    ("x := " + "(1 + " * script.MAX_NESTING + chain("+", 200) + ")" * script.MAX_NESTING,
     script.MAX_NESTING + 200.0),
])
def test_long_scripts_within_btcpp_s_limits_compute(code: str, expected: object) -> None:
    assert run(code)["x"] == expected


def test_long_chains_run_in_a_loop_not_a_recursion() -> None:
    """Evaluation takes no stack per term: a chain far longer than the parser allows, built
    by hand, still runs under a recursion limit that a recursive evaluation would pass."""
    import sys

    node: script.Expression = script.Literal(bb.of(1, "long"))
    for _ in range(100_000):
        node = script.Binary("+", node, script.Literal(bb.of(1, "long")))
    negated: script.Expression = script.Literal(bb.of(1, "long"))
    for _ in range(100_001):
        negated = script.Unary("-", negated)
    env = script.Environment(bb.Blackboard())
    assert sys.getrecursionlimit() < 100_000
    assert script.evaluate(node, env).value == 100_001.0
    assert script.evaluate(negated, env).value == -1.0


@pytest.mark.parametrize("code, message, column", [
    ("x := " + chain("+", 257), "maximum operator nesting level exceeded", 517),  # BT.CPP's
    ("x := " + chain("+", 100_000), "maximum operator nesting level exceeded", 517),
    ("x := " + "-" * 256 + "1", "maximum operator nesting level exceeded", 261),
    ("x := " + "-" * 1000 + "1", "maximum operator nesting level exceeded", 261),
    ("x := " + chain("+", 256) + " < 1", "maximum operator nesting level exceeded", 518),
    ("x := " + "(" * 150 + "1" + ")" * 150,
     f"parentheses and conditionals nest more than {script.MAX_NESTING} levels deep",
     6 + script.MAX_NESTING),
    ("x := " + "1 ? " * 150 + "1" + " : 0" * 150,
     f"parentheses and conditionals nest more than {script.MAX_NESTING} levels deep",
     4 + 4 * (script.MAX_NESTING + 1)),
])
def test_scripts_beyond_the_limits_are_refused_where_they_pass(code: str, message: str,
                                                               column: int) -> None:
    with pytest.raises(script.ScriptError) as caught:
        script.parse(code)
    assert (caught.value.message, caught.value.column) == (message, column)


# ---------------------------------------------------------------- against BT.CPP

NAMES = ["a", "b", "c", "s", "t", "@g", "_p", "x", "n"]
SEED = "a := 1; b := 2.5; c := 'abc'; s := '12'; t := true; @g := -3; _p := 0x10"
LITERALS = ["0", "1", "2", "+3", "0x1F", "007", "3000000000", "1.5", "0.0", "2e3", "1e-3",
            "'abc'", "''", "'12'", "'true'", "' 3'", "'0x1f'", '"dq"', "'2.5'", "'-4'",
            "true", "false"]


def operand(rng: random.Random) -> str:
    return rng.choice(LITERALS) if rng.random() < 0.5 else rng.choice(NAMES)


def expression(rng: random.Random, depth: int = 0) -> str:
    if depth > 3 or rng.random() < 0.3:
        return operand(rng)
    k = rng.randrange(10)
    if k < 3:
        family = rng.choice([["+", "-", "*", "/"], ["&", "|", "^"], [".."]])
        return f"{expression(rng, depth + 1)} {rng.choice(family)} {operand(rng)}"
    if k == 3:
        return f"-{expression(rng, depth + 1)}"
    if k == 4:
        return f"{rng.choice(['!', '~'])}{operand(rng)}"
    if k == 5:
        return f"({expression(rng, depth + 1)})"
    if k == 6:
        ops = ["==", "!=", "<", ">", "<=", ">="]
        return " ".join([operand(rng)] + [f"{rng.choice(ops)} {operand(rng)}"
                                          for _ in range(rng.randint(1, 2))])
    if k == 7:
        return f"{expression(rng, depth + 1)} {rng.choice(['&&', '||'])} {operand(rng)}"
    if k == 8:
        return f"{operand(rng)} ? {expression(rng, depth + 1)} : {operand(rng)}"
    return expression(rng, depth + 1)


def program(rng: random.Random) -> str:
    statements = []
    for _ in range(rng.randint(1, 3)):
        k = rng.randrange(5)
        target = rng.choice(NAMES)
        statements.append(f"{target} := {expression(rng)}" if k < 3 else
                          f"{target} {rng.choice(['=', '+=', '-=', '*=', '/='])} "
                          f"{expression(rng)}" if k == 3 else expression(rng))
    text = "; ".join(statements)
    if rng.random() < 0.08:  # damage it
        at = rng.randrange(len(text) + 1)
        text = text[:at] + rng.choice([";", ")", "(", "?", ":", "=", ".", "5a", "'", "\n"]) \
            + text[at:]
    return text


def values(get: object) -> tuple[object, ...]:
    found = []
    for getter in get:  # type: ignore[attr-defined]
        try:
            value = getter()
        except Exception:
            value = "E"
        found.append("nan" if isinstance(value, float) and value != value else value)
    return tuple(found)


def with_btcpp(bt: object, code: str, condition: bool) -> tuple[object, ...]:
    leaf = ("ScriptCondition" if condition else "Script") + f" code={quoteattr(code)}"
    xml = (f'<root BTCPP_format="4"><BehaviorTree ID="M"><Sequence><Script code='
           f'{quoteattr(SEED)}/><{leaf}/></Sequence></BehaviorTree></root>')
    try:
        tree = bt.BehaviorTreeFactory().create_tree_from_text(xml)  # type: ignore[attr-defined]
    except Exception:
        return ("load",)
    try:
        status = str(tree.tick_once()).split(".")[-1]
    except Exception:
        status = "error"
    board = tree.root_blackboard()
    getters = ("get_int", "get_double", "get_string", "get_bool")
    return (status, tuple(sorted(
        (key, values([lambda g=g, key=key: getattr(board, g)(key) for g in getters]))
        for key in board.get_keys())))


def with_btsynth(code: str, condition: bool) -> tuple[object, ...]:
    try:
        seed, parsed = script.parse(SEED), script.parse(code)
    except script.ScriptError:
        return ("load",)
    board = bb.Blackboard()
    env = script.Environment(board)
    script.run(seed, env)
    try:
        value = script.run(parsed, env)
        status = "SUCCESS" if not condition or script.truth(value) else "FAILURE"
    except (script.Failure, bb.Conversion):
        status = "error"

    def cast(entry: bb.Entry, target: str) -> object:
        value = entry.value.cast(target)
        return bool(value) if target == "bool" else value

    return (status, tuple(sorted(
        (key, values([lambda t=t, key=key: cast(board.storage[key], t)
                      for t in ("int", "double", "std::string", "bool")]))
        for key in board.keys())))


def test_random_scripts_as_btcpp() -> None:
    bt = pytest.importorskip("behaviortreepy")
    rng = random.Random(2024)
    outcomes = set()
    for _ in range(1500):
        code, condition = program(rng), rng.random() < 0.3
        ours = with_btsynth(code, condition)
        assert ours == with_btcpp(bt, code, condition), code
        outcomes.add(ours[0])
    assert outcomes == {"load", "error", "SUCCESS", "FAILURE"}
