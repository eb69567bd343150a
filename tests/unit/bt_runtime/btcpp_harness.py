"""Run one scripted tree in btsynth's engine and in BehaviorTree.CPP, logging every call.

Leaves are scripted: a condition (model `C`) or a synchronous action (`A`) returns the
next status of its script each time it is ticked; a stateful action (`S`) does so from
`on_start` and `on_running`, and logs `on_halted`.  Scripts repeat when they run out.

With `boards=True`, each leaf call also records the blackboard the leaf sees (its keys,
and each value read as an int, a double, a string and a bool: what BT.CPP's getters give,
or an error), and each tick ends with a record of the root blackboard; a tree either
side refuses to build is a single "load" record.

Timers (`Timeout`, `Delay`, `Sleep`): BT.CPP runs them on threads against the wall clock,
the engine on its simulated clock.  With `period` set, BT.CPP is ticked in real time at
`t0 + k * period` (absolute times, so that no drift accumulates) and the engine at
`1 / period` Hz; a tree whose durations lie half-way between two ticks then sees each timer
fire between the same two ticks in both, as long as no tick (or timer thread) is late by
half a period.  A tick that began late is detected and reported as `Late`, so that the
caller can run again.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable
from dataclasses import dataclass

from bt_runtime.blackboard import Blackboard, Conversion
from bt_runtime.engine import Engine, Leaf, LoadError, Registry, Status, TickError
from bt_runtime.spec import Node, Tree, to_xml

MODELS = (("A", "Action"), ("C", "Condition"), ("S", "Action"))

Log = list[tuple[str, ...]]


Record = tuple[str, tuple[tuple[str, ...], ...]]
AFTER = 3  # ticks after the halt: what memory the halt left behind


@dataclass(frozen=True)
class Outcome:
    """Per tick, the root status (or "error") and the calls made; the halt's calls; then
    `AFTER` more ticks and a last halt, as records."""

    ticks: tuple[Record, ...]
    halt: tuple[tuple[str, ...], ...]
    after: tuple[Record, ...] = ()


def document(root: Node) -> Tree:
    """The tree as a BT.CPP document; a SubTree node written with its child inline becomes
    a reference to a BehaviorTree of its own."""
    trees: list[tuple[str, Node]] = []

    def extract(node: Node) -> Node:
        children = tuple(extract(c) for c in node.children)
        if node.kind == "SubTree" and children:
            ident = f"Sub{len(trees) + 1}"
            trees.append((ident, children[0]))
            return Node("SubTree", "SubTree", ident, (), node.attributes)
        return Node(node.tag, node.kind, node.name, children, node.attributes)

    main = extract(root)
    return Tree((("Main", main), *trees), "Main", MODELS)


BUDGET = 2_000  # leaf calls in one run: more means the tree loops within a tick


class Runaway(Exception):
    """A tick that never ends (a Repeat over a Sequence that yields, say)."""


def fingerprint(values: list[tuple[str, list[object]]]) -> str:
    """Keys and what each getter gave, as one string ("E" for an error)."""
    def shown(value: object) -> str:
        if isinstance(value, float) and value != value:
            return "nan"
        return repr(value)
    return " ".join(f"{key}=" + "|".join(shown(v) for v in got) for key, got in sorted(values))


GETTERS = ("int", "double", "std::string", "bool")


def our_board(board: Blackboard) -> str:
    values = []
    for key in board.keys():
        got: list[object] = []
        for target in GETTERS:
            try:
                value = board.storage[key].value.cast(target)
                got.append(bool(value) if target == "bool" else value)
            except Conversion:
                got.append("E")
        values.append((key, got))
    return fingerprint(values)


def btcpp_board(board: object) -> str:
    values = []
    for key in board.get_keys():  # type: ignore[attr-defined]
        got: list[object] = []
        for getter in ("get_int", "get_double", "get_string", "get_bool"):
            try:
                got.append(getattr(board, getter)(key))
            except Exception:
                got.append("E")
        values.append((key, got))
    return fingerprint(values)


class Scripts:
    def __init__(self, scripts: dict[str, list[str]]) -> None:
        self.scripts, self.calls = scripts, {name: 0 for name in scripts}
        self.log: Log = []
        self.total = 0

    def next(self, name: str, call: str, board: str | None = None) -> str:
        self.total += 1
        if self.total > BUDGET:
            raise Runaway(name)
        self.log.append((name, call) if board is None else (name, call, board))
        script = self.scripts[name]
        status = script[self.calls[name] % len(script)]
        self.calls[name] += 1
        return status


class Late(Exception):
    """A real-time tick began too late for the comparison to be meaningful."""


def run_engine(root: Node, scripts: dict[str, list[str]], ticks: int,
               exactly_once: bool, period: float | None = None, boards: bool = False,
               tree: Tree | None = None) -> Outcome:
    s = Scripts(scripts)

    def call(kind: str) -> Callable[[Leaf], Status]:
        return lambda leaf: Status(s.next(leaf.name, kind,
                                          our_board(leaf.blackboard) if boards else None))

    registry = Registry().condition("C", call("tick"), ports=()).action("A", call("tick"),
                                                                          ports=())
    registry.stateful_action("S", call("start"), call("running"),
                             lambda leaf: s.log.append((leaf.name, "halted")), ports=())
    try:
        engine = Engine(tree or document(root), registry, trace=False,
                        hz=10.0 if period is None else 1.0 / period)
    except LoadError:
        return Outcome((("load", ()),), ())

    def tick() -> str:
        try:
            status = str(engine.tick(exactly_once=exactly_once))
        except TickError:
            raise Stopped("error") from None
        except Runaway:
            raise Stopped("runaway") from None
        if boards:
            s.log.append(("<board>", our_board(engine.blackboard)))
        return status

    def halt() -> None:
        engine.halt()
        if boards:
            s.log.append(("<board>", our_board(engine.blackboard)))

    return drive(s, tick, halt, ticks)


def run_btcpp(bt: object, root: Node, scripts: dict[str, list[str]], ticks: int,
              exactly_once: bool, period: float | None = None, boards: bool = False,
              tree: Tree | None = None) -> Outcome:
    s = Scripts(scripts)
    status_of = {name: getattr(bt.NodeStatus, name)  # type: ignore[attr-defined]
                 for name in ("SUCCESS", "FAILURE", "RUNNING")}

    def call(kind: str) -> Callable[[object], object]:
        return lambda node: status_of[s.next(
            node.name(), kind,  # type: ignore[attr-defined]
            btcpp_board(node.config().blackboard) if boards else None)]  # type: ignore[attr-defined]

    factory = bt.BehaviorTreeFactory()  # type: ignore[attr-defined]
    factory.register_simple_condition("C", call("tick"))
    factory.register_simple_action("A", call("tick"))
    clock = _Clock(period)

    def halted(node: object) -> None:
        s.log.append((node.name(), "halted"))  # type: ignore[attr-defined]
        clock.off_thread()

    factory.register_simple_stateful_action("S", call("start"), call("running"), halted)
    try:
        built = factory.create_tree_from_text(to_xml(tree or document(root)))
    except Exception:  # BT.CPP refuses the tree
        return Outcome((("load", ()),), ())

    def tick() -> str:
        clock.wait()
        try:
            status = built.tick_exactly_once() if exactly_once else built.tick_once()
        except Exception as error:  # BT.CPP's LogicError, whatever the bindings make of it
            runaway = s.total > BUDGET or "Runaway" in str(error)
            s.total = -BUDGET * 1000  # let the tree's destructor halt it quietly
            raise Stopped("runaway" if runaway else "error") from None
        if s.total > BUDGET:  # the bindings report a callback's exception as FAILURE
            s.total = -BUDGET * 1000
            raise Stopped("runaway")
        if boards:
            s.log.append(("<board>", btcpp_board(built.root_blackboard())))
        return str(status.name)

    def halt() -> None:
        built.halt_tree()
        if boards:
            s.log.append(("<board>", btcpp_board(built.root_blackboard())))

    outcome = drive(s, tick, halt, ticks)
    s.log = []  # the tree's destructor may halt again; that is not part of the run
    clock.check()
    return outcome


class _Clock:
    """Ticks at absolute times `t0 + k * period`; remembers how late a tick began, and how
    near a tick a timer thread halted a leaf (a `Timeout` expiring)."""

    def __init__(self, period: float | None) -> None:
        self.period, self.k, self.late = period, 0, 0.0
        self.t0 = time.perf_counter()
        self.main = threading.get_ident()

    def off_thread(self) -> None:
        if self.period is None or threading.get_ident() == self.main:
            return
        phase = ((time.perf_counter() - self.t0) / self.period) % 1.0
        # The timer was due half-way between two ticks: 0.5 of a period after the last one.
        self.late = max(self.late, abs(phase - 0.5) * self.period)

    def wait(self) -> None:
        if self.period is None:
            return
        target = self.t0 + self.k * self.period
        self.k += 1
        delay = target - time.perf_counter()
        if delay > 0:
            time.sleep(delay)
        self.late = max(self.late, time.perf_counter() - target)

    def check(self) -> None:
        if self.period is not None and self.late > self.period / 4:
            raise Late(f"a tick began {self.late * 1000:.1f} ms late")


class Stopped(Exception):
    """A tick that ended in an error or ran away: the run stops there."""

    def __init__(self, kind: str) -> None:
        self.kind = kind


def drive(s: Scripts, tick: Callable[[], str], halt: Callable[[], None],
          ticks: int) -> Outcome:
    """Tick `ticks` times, halt, tick `AFTER` more times, halt; record every call."""

    def run(count: int) -> tuple[list[Record], bool]:
        results: list[Record] = []
        for _ in range(count):
            try:
                status = tick()
            except Stopped as stop:
                results.append((stop.kind, tuple(s.log)))
                return results, False
            results.append((status, tuple(s.log)))
            s.log.clear()
        return results, True

    results, ok = run(ticks)
    if not ok:
        return Outcome(tuple(results), ())
    halt()
    halted = tuple(s.log)
    s.log.clear()
    after, ok = run(AFTER)
    if ok:
        halt()
        after.append(("halt", tuple(s.log)))
    return Outcome(tuple(results), halted, tuple(after))
