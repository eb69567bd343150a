"""Tick a behavior tree exactly as BehaviorTree.CPP 4.8 does.

`Engine(tree, registry)` turns a `spec.Tree` into runtime nodes — the only mutable objects
of the project — bound to Python callables, and `Engine.tick()` ticks the root once, as
BT.CPP's `Tree::tickOnce()` does (`exactly_once=True` is `tickExactlyOnce()`).  The memory
and reactive variants differ only in what they re-tick and what they halt:

- `Sequence` / `Fallback` remember the child that returned RUNNING and resume it on the next
  tick without re-ticking the children before it; they reset their children when they finish.
- `ReactiveSequence` / `ReactiveFallback` re-tick every child from the first on every tick,
  and halt every other child when one returns RUNNING.
- `SequenceWithMemory` also keeps its place when a child fails: the next tick retries that
  child, not the first.
- `Parallel` ticks the children that have not finished yet; `success_count` and
  `failure_count` may count from the end (-1 is "all").
- `ParallelAll` waits for every child and fails if `max_failures` of them failed.
- `IfThenElse` checks its first child once, then keeps ticking the branch it chose;
  `WhileDoElse` re-checks it every tick and halts the branch it leaves.
- `Repeat` and `RetryUntilSuccessful` return RUNNING after a cycle of a child that finished
  within one tick, and signal the tree to tick again at once (BT.CPP's wake-up signal);
  `KeepRunningUntilFailure` returns RUNNING while its child succeeds.

- `Timeout` halts its child when it has been RUNNING for `msec`, and fails; `Delay` waits
  `delay_msec` before it ticks its child at all; the `Sleep` action succeeds `msec` after it
  started.  Their timers run on the simulated clock (see `Engine.schedule`).

Halting is BT.CPP's: a node is halted only when it is RUNNING; halting a control node halts
its RUNNING descendants in tick order, and a stateful action's `on_halted` runs then.
Every tick is traced (the status each node returned, in call order, and each halt), and a
simulated clock advances by one period per tick (10 Hz by default, GoBot's sensing rate).
References: Colledanchise & Ögren, *Behavior Trees in Robotics and AI* (2018), ch. 1;
BehaviorTree.CPP 4.8 documentation, "Sequences" and "Fallbacks".
"""

from __future__ import annotations

import heapq
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field

from bt_runtime.spec import FAILURE as FAILURE
from bt_runtime.spec import IDLE as IDLE
from bt_runtime.spec import RUNNING as RUNNING
from bt_runtime.spec import SUCCESS as SUCCESS
from bt_runtime.spec import Node as Spec
from bt_runtime.spec import Status as Status
from bt_runtime.spec import Tree, TreeError


class LoadError(TreeError):
    """A tree that cannot be run: an unbound leaf, an unsupported node, a bad port."""


class TickError(TreeError):
    """A node broke BT.CPP's rules while ticking (BT.CPP throws a `LogicError` there)."""


# ---------------------------------------------------------------- leaf bindings


@dataclass(frozen=True, slots=True)
class Condition:
    """`check(leaf)` returns a bool or SUCCESS / FAILURE."""

    check: Callable[[Leaf], bool | Status]


@dataclass(frozen=True, slots=True)
class Action:
    """A synchronous action: `tick(leaf)` returns SUCCESS or FAILURE, never RUNNING."""

    tick: Callable[[Leaf], Status]


@dataclass(frozen=True, slots=True)
class StatefulAction:
    """BT.CPP's StatefulActionNode: `on_start` when ticked while IDLE, `on_running` while
    RUNNING, `on_halted` when halted while RUNNING."""

    on_start: Callable[[Leaf], Status]
    on_running: Callable[[Leaf], Status]
    on_halted: Callable[[Leaf], None] | None = None


Binding = Condition | Action | StatefulAction

BUILTINS: dict[str, Binding] = {
    "AlwaysSuccess": Action(lambda leaf: SUCCESS),
    "AlwaysFailure": Action(lambda leaf: FAILURE),
}


@dataclass
class Registry:
    """Leaf model IDs bound to callables; BT.CPP's AlwaysSuccess and AlwaysFailure built in."""

    bindings: dict[str, Binding] = field(default_factory=dict)

    def condition(self, model_id: str, check: Callable[[Leaf], bool | Status]) -> Registry:
        self.bindings[model_id] = Condition(check)
        return self

    def action(self, model_id: str, tick: Callable[[Leaf], Status]) -> Registry:
        self.bindings[model_id] = Action(tick)
        return self

    def stateful_action(self, model_id: str, on_start: Callable[[Leaf], Status],
                        on_running: Callable[[Leaf], Status],
                        on_halted: Callable[[Leaf], None] | None = None) -> Registry:
        self.bindings[model_id] = StatefulAction(on_start, on_running, on_halted)
        return self

    def get(self, model_id: str) -> Binding | None:
        return self.bindings.get(model_id) or BUILTINS.get(model_id)


# ---------------------------------------------------------------- runtime nodes

# A trace entry: (node uid, the status it returned), or (node uid, None) for a halt.
Event = tuple[int, Status | None]


class Node:
    """A runtime node: a `spec.Node` with a status and, for some, a memory."""

    __slots__ = ("spec", "uid", "depth", "status", "engine", "children")

    def __init__(self, spec: Spec, uid: int, depth: int, engine: Engine,
                 children: list[Node]) -> None:
        self.spec, self.uid, self.depth, self.engine = spec, uid, depth, engine
        self.status = IDLE
        self.children = children
        self.setup()

    def setup(self) -> None:
        """Read ports and set up memory (subclasses)."""

    @property
    def name(self) -> str:
        return self.spec.name

    def execute(self) -> Status:
        """BT.CPP's `executeTick()`: tick, remember the status, trace it (in tick order:
        a node's entry comes before its children's)."""
        events = self.engine.events
        if events is None:
            status = self.status = self.tick()
            return status
        slot = len(events)
        events.append((self.uid, RUNNING))
        status = self.status = self.tick()
        events[slot] = (self.uid, status)
        return status

    def tick(self) -> Status:
        raise NotImplementedError

    def halt(self) -> None:
        """BT.CPP's `haltNode()`, called on a RUNNING node: stop, and become IDLE."""
        self.status = IDLE

    def _error(self, message: str) -> TickError:
        return TickError(f"{self.spec.tag} '{self.spec.label}': {message}",
                         self.engine.path, self.spec.line)


def _halt_child(child: Node) -> None:
    """BT.CPP's `haltChild` / `resetChild`: halt the child if RUNNING, then make it IDLE."""
    if child.status is RUNNING:
        events = child.engine.events
        if events is not None:
            events.append((child.uid, None))
        child.halt()
    child.status = IDLE


class Control(Node):
    __slots__ = ()

    def reset_children(self) -> None:
        for child in self.children:
            if child.status is not IDLE:
                _halt_child(child)

    def halt(self) -> None:
        self.reset_children()
        self.status = IDLE

    def _idle(self, child: Node) -> TickError:
        return self._error(f"child '{child.spec.label}' returned IDLE")


class Sequence(Control):
    """Tick the children in order while they return `go_on`; resume a RUNNING one."""

    __slots__ = ("index",)
    go_on, stop = SUCCESS, FAILURE

    def setup(self) -> None:
        self.index = 0

    def tick(self) -> Status:
        self.status = RUNNING
        children, go_on, stop = self.children, self.go_on, self.stop
        while self.index < len(children):
            status = children[self.index].execute()
            if status is go_on:
                self.index += 1
            elif status is stop:
                break
            elif status is RUNNING:
                return RUNNING
            else:
                raise self._idle(children[self.index])
        else:
            status = go_on
        self.reset_children()
        self.index = 0
        return status

    def halt(self) -> None:
        self.index = 0
        super().halt()


class Fallback(Sequence):
    __slots__ = ()
    go_on, stop = FAILURE, SUCCESS


class SequenceWithMemory(Sequence):
    __slots__ = ()

    def tick(self) -> Status:
        self.status = RUNNING
        children = self.children
        while self.index < len(children):
            child = children[self.index]
            before = child.status
            status = child.execute()
            if status is SUCCESS:
                self.index += 1
                if before is IDLE and self.index < len(children):
                    # One child per tick: BT.CPP returns and asks for an immediate re-tick.
                    self.engine.wake_up = True
                    return RUNNING
            elif status is FAILURE:
                for child in children[self.index:]:  # keep the place, forget the rest
                    _halt_child(child)
                return FAILURE
            elif status is RUNNING:
                return RUNNING
            else:
                raise self._idle(children[self.index])
        self.reset_children()
        self.index = 0
        return SUCCESS

    def halt(self) -> None:
        Control.halt(self)  # BT.CPP keeps the index across a halt


class ReactiveSequence(Control):
    """Tick every child from the first, every tick, while they return `go_on`; when one
    is RUNNING, halt the others."""

    __slots__ = ()
    go_on, stop = SUCCESS, FAILURE

    def tick(self) -> Status:
        self.status = RUNNING
        children, go_on, stop = self.children, self.go_on, self.stop
        for child in children:
            status = child.execute()
            if status is RUNNING:
                for other in children:
                    if other is not child and other.status is not IDLE:
                        _halt_child(other)
                return RUNNING
            if status is stop:
                break
            if status is not go_on:
                raise self._idle(child)
        else:
            status = go_on
        self.reset_children()
        return status


class ReactiveFallback(ReactiveSequence):
    __slots__ = ()
    go_on, stop = FAILURE, SUCCESS


class Parallel(Control):
    """Tick the unfinished children; succeed after `success_count` successes, fail after
    `failure_count` failures or once success is out of reach."""

    __slots__ = ("success_count", "failure_count", "done", "successes", "failures")

    def setup(self) -> None:
        ports = dict(self.spec.attributes)
        n = len(self.children)
        self.success_count = _threshold(self, ports, "success_count", -1, n)
        self.failure_count = _threshold(self, ports, "failure_count", 1, n)
        self.done: set[int] = set()
        self.successes = self.failures = 0

    def tick(self) -> Status:
        self.status = RUNNING
        children, n = self.children, len(self.children)
        for index, child in enumerate(children):
            if index not in self.done:
                status = child.execute()
                if status is SUCCESS:
                    self.done.add(index)
                    self.successes += 1
                elif status is FAILURE:
                    self.done.add(index)
                    self.failures += 1
                elif status is not RUNNING:
                    raise self._idle(child)
            if self.successes >= self.success_count:
                self._clear()
                self.reset_children()
                return SUCCESS
            if n - self.failures < self.success_count or self.failures == self.failure_count:
                self._clear()
                self.reset_children()
                return FAILURE
        return RUNNING

    def _clear(self) -> None:
        self.done.clear()
        self.successes = self.failures = 0

    def halt(self) -> None:
        self._clear()
        super().halt()


class ParallelAll(Parallel):
    """Tick the unfinished children until every one has finished; fail if `max_failures`
    of them failed (negative: counted from the end), else succeed."""

    __slots__ = ()

    def setup(self) -> None:
        ports = dict(self.spec.attributes)
        self.failure_count = _threshold(self, ports, "max_failures", 1, len(self.children))
        self.success_count = 0
        self.done = set()
        self.successes = self.failures = 0

    def tick(self) -> Status:
        self.status = RUNNING
        for index, child in enumerate(self.children):
            if index in self.done:
                continue
            status = child.execute()
            if status is SUCCESS:
                self.done.add(index)
            elif status is FAILURE:
                self.done.add(index)
                self.failures += 1
            elif status is not RUNNING:
                raise self._idle(child)
        if len(self.done) < len(self.children):
            return RUNNING
        status = FAILURE if self.failures >= self.failure_count else SUCCESS
        self.reset_children()
        self._clear()
        return status


def _threshold(node: Node, ports: dict[str, str], port: str, default: int, n: int) -> int:
    """A Parallel threshold as a count of children (negative ones count from the end)."""
    value = _integer_port(node, ports, port, default)
    count = n + value + 1 if value < 0 else value
    if count > n or count < 0:
        raise LoadError(f"{node.spec.tag} {port}=\"{value}\" with {n} children: it can never "
                        f"be reached", node.engine.path, node.spec.line)
    return count


class IfThenElse(Control):
    """Tick the first child; on SUCCESS the second, on FAILURE the third (or fail), and
    keep ticking that branch while it is RUNNING, without re-checking the first."""

    __slots__ = ("branch",)

    def setup(self) -> None:
        _two_or_three(self)
        self.branch = 0

    def tick(self) -> Status:
        self.status = RUNNING
        children = self.children
        if self.branch == 0:
            status = children[0].execute()
            if status is RUNNING:
                return RUNNING
            if status is SUCCESS:
                self.branch = 1
            elif status is FAILURE and len(children) == 3:
                self.branch = 2
            elif status is FAILURE:
                return FAILURE
            else:
                raise self._idle(children[0])
        status = children[self.branch].execute()
        if status is RUNNING:
            return RUNNING
        if status is IDLE:
            raise self._idle(children[self.branch])
        self.reset_children()
        self.branch = 0
        return status

    def halt(self) -> None:
        self.branch = 0
        super().halt()


class WhileDoElse(Control):
    """Tick the first child every tick; while it succeeds tick the second (halting the
    third), else the third (halting the second) or fail."""

    __slots__ = ()

    def setup(self) -> None:
        _two_or_three(self)

    def tick(self) -> Status:
        self.status = RUNNING
        children = self.children
        condition = children[0].execute()
        if condition is RUNNING:
            return RUNNING
        if condition is SUCCESS:
            if len(children) == 3:
                _halt_child(children[2])
            status = children[1].execute()
        elif condition is FAILURE and len(children) == 3:
            _halt_child(children[1])
            status = children[2].execute()
        elif condition is FAILURE:
            status = FAILURE
        else:
            raise self._idle(children[0])
        if status is RUNNING:
            return RUNNING
        if status is IDLE:
            raise self._idle(children[1 if condition is SUCCESS else 2])
        self.reset_children()
        return status


def _two_or_three(node: Node) -> None:
    if len(node.children) not in (2, 3):
        raise LoadError(f"{node.spec.tag} needs 2 or 3 children, not {len(node.children)}",
                        node.engine.path, node.spec.line)


def _integer_port(node: Node, ports: dict[str, str], port: str, default: int) -> int:
    text = ports.get(port)
    if text is None:
        return default
    try:
        return int(text)
    except ValueError:
        raise LoadError(f"{node.spec.tag} {port}=\"{text}\" is not an integer (blackboard "
                        f"entries are not supported here)", node.engine.path,
                        node.spec.line) from None


class Decorator(Node):
    __slots__ = ()

    def halt(self) -> None:
        child = self.children[0]
        if child.status is not IDLE:
            _halt_child(child)
        self.status = IDLE

    def reset_child(self) -> None:
        child = self.children[0]
        if child.status is not IDLE:
            _halt_child(child)


class Inverter(Decorator):
    __slots__ = ()

    def tick(self) -> Status:
        self.status = RUNNING
        status = self.children[0].execute()
        if status is SUCCESS:
            self.reset_child()
            return FAILURE
        if status is FAILURE:
            self.reset_child()
            return SUCCESS
        if status is RUNNING:
            return RUNNING
        raise self._error("its child returned IDLE")


class ForceSuccess(Decorator):
    __slots__ = ()
    forced = SUCCESS

    def tick(self) -> Status:
        self.status = RUNNING
        status = self.children[0].execute()
        if status is SUCCESS or status is FAILURE:
            self.reset_child()
            return self.forced
        if status is RUNNING:
            return RUNNING
        raise self._error("its child returned IDLE")


class ForceFailure(ForceSuccess):
    __slots__ = ()
    forced = FAILURE


class Repeat(Decorator):
    """Tick the child until it has succeeded `num_cycles` times (-1: forever)."""

    __slots__ = ("limit", "count")
    port, again, stop = "num_cycles", SUCCESS, FAILURE

    def setup(self) -> None:
        self.limit = _integer_port(self, dict(self.spec.attributes), self.port, -2)
        if self.limit == -2:
            raise LoadError(f"{self.spec.tag} needs {self.port}=\"N\"", self.engine.path,
                            self.spec.line)
        self.count = 0

    def tick(self) -> Status:
        looping = self.count < self.limit or self.limit == -1
        self.status = RUNNING
        child = self.children[0]
        while looping:
            before = child.status
            status = child.execute()
            if status is self.again:
                self.count += 1
                looping = self.count < self.limit or self.limit == -1
                self.reset_child()
                if before is IDLE and looping:
                    # One cycle per tick: BT.CPP returns and asks for an immediate re-tick.
                    self.engine.wake_up = True
                    return RUNNING
            elif status is self.stop:
                self.count = 0
                self.reset_child()
                return self.stop
            elif status is RUNNING:
                return RUNNING
            else:
                raise self._error("its child returned IDLE")
        self.count = 0
        return self.again

    def halt(self) -> None:
        self.count = 0
        super().halt()


class RetryUntilSuccessful(Repeat):
    """Tick the child until it succeeds, at most `num_attempts` times (-1: forever)."""

    __slots__ = ()
    port, again, stop = "num_attempts", FAILURE, SUCCESS


class KeepRunningUntilFailure(Decorator):
    """RUNNING while the child succeeds (ticking it afresh each time); FAILURE when it fails."""

    __slots__ = ()

    def tick(self) -> Status:
        self.status = RUNNING
        status = self.children[0].execute()
        if status is SUCCESS or status is FAILURE:
            self.reset_child()
            return RUNNING if status is SUCCESS else FAILURE
        if status is RUNNING:
            return RUNNING
        raise self._error("its child returned IDLE")


class SubTree(Decorator):
    __slots__ = ()

    def tick(self) -> Status:
        if self.status is IDLE:
            self.status = RUNNING
        status = self.children[0].execute()
        if status is SUCCESS or status is FAILURE:
            self.reset_child()
        return status


def _msec_port(node: Node, port: str) -> int:
    """A duration port in milliseconds (BT.CPP reads it as `unsigned`)."""
    ports = dict(node.spec.attributes)
    if port not in ports:
        raise LoadError(f"{node.spec.tag} needs {port}=\"N\" (milliseconds)", node.engine.path,
                        node.spec.line)
    value = _integer_port(node, ports, port, 0)
    if value < 0:
        raise LoadError(f"{node.spec.tag} {port}=\"{value}\": a duration cannot be negative",
                        node.engine.path, node.spec.line)
    return value


class Timeout(Decorator):
    """BT.CPP's `Timeout`: tick the child; if it is still RUNNING `msec` after this node
    started, halt it (when the timer fires, between ticks), wake the tree up, and return
    FAILURE on the next tick without ticking the child.  `msec="0"` never expires.  The
    timer is cancelled when the child finishes or this node is halted."""

    __slots__ = ("msec", "started", "child_halted", "timer")

    def setup(self) -> None:
        self.msec = _msec_port(self, "msec")
        self.started = self.child_halted = False
        self.timer: int | None = None

    def tick(self) -> Status:
        if not self.started:
            self.started, self.child_halted = True, False
            self.status = RUNNING
            if self.msec > 0:
                self.timer = self.engine.schedule(self.msec, self._expire)
        if self.child_halted:
            self.started = False
            return FAILURE
        status = self.children[0].execute()
        if status is SUCCESS or status is FAILURE:
            self.started = False
            self._cancel()
            self.reset_child()
        elif status is IDLE:
            raise self._error("its child returned IDLE")
        return status

    def _expire(self) -> None:
        self.timer = None
        child = self.children[0]
        if self.started and child.status is RUNNING:
            self.child_halted = True
            _halt_child(child)
            self.engine.wake_up = True

    def _cancel(self) -> None:
        if self.timer is not None:
            self.engine.cancel(self.timer)
            self.timer = None

    def halt(self) -> None:
        self.started = False
        self._cancel()
        super().halt()


class Delay(Decorator):
    """BT.CPP's `Delay`: RUNNING, without ticking the child, until `delay_msec` after this
    node started (the timer wakes the tree up); from then on tick the child like a plain
    decorator until it finishes."""

    __slots__ = ("msec", "started", "complete", "timer")

    def setup(self) -> None:
        self.msec = _msec_port(self, "delay_msec")
        self.started = self.complete = False
        self.timer: int | None = None

    def tick(self) -> Status:
        if not self.started:
            self.started, self.complete = True, False
            self.status = RUNNING
            self.timer = self.engine.schedule(self.msec, self._elapse)
        if not self.complete:
            return RUNNING
        status = self.children[0].execute()
        if status is SUCCESS or status is FAILURE:
            self.started = False
            self.reset_child()
        elif status is IDLE:
            raise self._error("its child returned IDLE")
        return status

    def _elapse(self) -> None:
        self.timer = None
        self.complete = True
        self.engine.wake_up = True

    def halt(self) -> None:
        self.started = False
        if self.timer is not None:
            self.engine.cancel(self.timer)
            self.timer = None
        super().halt()


class Leaf(Node):
    """A condition or action leaf; the callables bound to it receive it."""

    __slots__ = ("binding",)

    def __init__(self, spec: Spec, uid: int, depth: int, engine: Engine,
                 binding: Binding) -> None:
        super().__init__(spec, uid, depth, engine, [])
        self.binding = binding

    @property
    def model_id(self) -> str:
        return self.spec.tag

    @property
    def ports(self) -> dict[str, str]:
        return dict(self.spec.attributes)

    @property
    def now(self) -> float:
        """The simulated time of the current tick, in seconds."""
        return self.engine.now


class ConditionLeaf(Leaf):
    __slots__ = ()

    def tick(self) -> Status:
        result = self.binding.check(self)  # type: ignore[union-attr]
        if result is True or result is SUCCESS:
            return SUCCESS
        if result is False or result is FAILURE:
            return FAILURE
        if result is None or isinstance(result, Status):
            raise self._error(f"a condition returns True/False or SUCCESS/FAILURE, not "
                              f"{result}")
        return SUCCESS if result else FAILURE


class ActionLeaf(Leaf):
    __slots__ = ()

    def tick(self) -> Status:
        result = self.binding.tick(self)  # type: ignore[union-attr]
        if result is SUCCESS or result is FAILURE:
            return result
        raise self._error(f"a synchronous action returns SUCCESS or FAILURE, not {result} "
                          "(bind it as a stateful action to return RUNNING)")


class StatefulLeaf(Leaf):
    __slots__ = ()

    def tick(self) -> Status:
        binding: StatefulAction = self.binding  # type: ignore[assignment]
        if self.status is IDLE:
            result, hook = binding.on_start(self), "on_start"
        elif self.status is RUNNING:
            result, hook = binding.on_running(self), "on_running"
        else:
            return self.status
        if result is RUNNING or result is SUCCESS or result is FAILURE:
            return result
        raise self._error(f"{hook} returned {result}, not RUNNING, SUCCESS or FAILURE")

    def halt(self) -> None:
        on_halted = self.binding.on_halted  # type: ignore[union-attr]
        if on_halted is not None:
            on_halted(self)
        self.status = IDLE


class SleepLeaf(StatefulLeaf):
    """BT.CPP's built-in `Sleep` action: SUCCESS at once when `msec` is 0, else RUNNING
    until its timer fires `msec` after it started (waking the tree up), then SUCCESS; a
    halt cancels the timer."""

    __slots__ = ("msec", "waiting", "timer")

    def __init__(self, spec: Spec, uid: int, depth: int, engine: Engine) -> None:
        super().__init__(spec, uid, depth, engine,
                         StatefulAction(self._start, self._running, self._halted))

    def setup(self) -> None:
        self.msec = _msec_port(self, "msec")
        self.waiting = False
        self.timer: int | None = None

    def _start(self, leaf: Leaf) -> Status:
        if self.msec == 0:
            return SUCCESS
        self.waiting = True
        self.timer = self.engine.schedule(self.msec, self._elapse)
        return RUNNING

    def _running(self, leaf: Leaf) -> Status:
        return RUNNING if self.waiting else SUCCESS

    def _halted(self, leaf: Leaf) -> None:
        self.waiting = False
        if self.timer is not None:
            self.engine.cancel(self.timer)
            self.timer = None

    def _elapse(self) -> None:
        self.timer = None
        self.waiting = False
        self.engine.wake_up = True


CONTROLS: dict[str, type[Node]] = {
    "Sequence": Sequence, "Fallback": Fallback, "SequenceWithMemory": SequenceWithMemory,
    "ReactiveSequence": ReactiveSequence, "ReactiveFallback": ReactiveFallback,
    "Parallel": Parallel, "Inverter": Inverter, "ForceSuccess": ForceSuccess,
    "ForceFailure": ForceFailure, "Repeat": Repeat,
    "RetryUntilSuccessful": RetryUntilSuccessful, "ParallelAll": ParallelAll,
    "IfThenElse": IfThenElse, "WhileDoElse": WhileDoElse,
    "KeepRunningUntilFailure": KeepRunningUntilFailure, "Timeout": Timeout, "Delay": Delay,
}
LEAVES: dict[type, type[Leaf]] = {Condition: ConditionLeaf, Action: ActionLeaf,
                                  StatefulAction: StatefulLeaf}


# ---------------------------------------------------------------- the engine


@dataclass(frozen=True, slots=True)
class TickRecord:
    """One tick: its number, simulated time, the root's status and the trace."""

    tick: int
    time: float
    status: Status
    events: tuple[Event, ...]


class Engine:
    """A tree bound to a registry, ticked on a simulated clock."""

    def __init__(self, tree: Tree, registry: Registry, *, hz: float = 10.0,
                 path: str = "", trace: bool = True) -> None:
        if not hz > 0:
            raise LoadError(f"the tick rate must be positive, not {hz}", path)
        self.path, self.period = path, 1.0 / hz
        self.ticks = 0
        self.last: Status = IDLE  # the root's status at the last tick
        self.wake_up = False
        self._timers: dict[int, Callable[[], None]] = {}  # pending timers by id
        self._deadlines: list[tuple[float, int]] = []  # a heap of (deadline, id)
        self._timer_ids = 0
        self.events: list[Event] | None = [] if trace else None
        self.nodes: list[Node] = []
        self._trees = dict(tree.trees)
        self._registry = registry
        self.root = self._build(self._trees[tree.main], 0, (tree.main,))

    @property
    def now(self) -> float:
        return self.ticks * self.period

    def tick(self, *, exactly_once: bool = False) -> Status:
        """Tick the root once (again at once while a node asks to be woken up, unless
        `exactly_once`), advance the clock, and return the root's status."""
        if self.events is not None:
            self.events.clear()
        self._fire_timers()
        status = self.root.execute()
        while not exactly_once and status is RUNNING and self.wake_up:
            self.wake_up = False
            status = self.root.execute()
        if status is not RUNNING:
            self.root.status = IDLE
        self.ticks += 1
        self.last = status
        return status

    def schedule(self, msec: int, fire: Callable[[], None]) -> int:
        """Start a timer of `msec` milliseconds on the simulated clock and return its id.

        BT.CPP runs timers on a thread of their own: a timer fires at its deadline, between
        two ticks, and a node's handler typically halts a child and wakes the tree up.  On
        the simulated clock, `fire` runs at the start of the first tick whose time is at or
        after the deadline, before the root is ticked (so a 3.5 s timeout started at tick
        `k` of a 10 Hz clock fires as tick `k + 35` begins); timers due at the same tick
        fire in deadline order, then in the order they were started.
        """
        self._timer_ids += 1
        ident = self._timer_ids
        self._timers[ident] = fire
        heapq.heappush(self._deadlines, (self.now + msec / 1000.0, ident))
        return ident

    def cancel(self, timer: int) -> None:
        """Cancel a pending timer (a timer that fired or was cancelled is ignored)."""
        self._timers.pop(timer, None)

    def _fire_timers(self) -> None:
        due = self.now + 1e-9  # deadlines are sums of periods: forgive rounding
        deadlines, timers = self._deadlines, self._timers
        while deadlines and deadlines[0][0] <= due:
            _, ident = heapq.heappop(deadlines)
            fire = timers.pop(ident, None)
            if fire is not None:
                fire()

    def record(self, status: Status) -> TickRecord:
        """The last tick as a record (its events copied)."""
        return TickRecord(self.ticks - 1, (self.ticks - 1) * self.period, status,
                          tuple(self.events or ()))

    def run(self, ticks: int, *, exactly_once: bool = False) -> list[TickRecord]:
        """Tick `ticks` times and return their records."""
        return [self.record(self.tick(exactly_once=exactly_once)) for _ in range(ticks)]

    def halt(self) -> None:
        """Halt the whole tree, as BT.CPP's `Tree::haltTree()`."""
        if self.events is not None:
            self.events.clear()
        if self.root.status is RUNNING:
            _halt_child(self.root)
        for node in self.nodes:  # BT.CPP then halts every node, to be sure: memory resets
            if not isinstance(node, Leaf):
                node.halt()
            node.status = IDLE

    def ticked_actions(self) -> list[Leaf]:
        """The action leaves ticked during the last tick, in order."""
        nodes = self.nodes
        return [node for uid, status in self.events or () if status is not None
                for node in (nodes[uid],) if isinstance(node, (ActionLeaf, StatefulLeaf))]

    def _build(self, spec: Spec, depth: int, stack: tuple[str, ...]) -> Node:
        uid = len(self.nodes)
        self.nodes.append(None)  # type: ignore[arg-type]  # reserve the depth-first number
        node: Node
        if spec.kind == "SubTree":
            ident = spec.name
            if ident not in self._trees:
                raise LoadError(f"SubTree '{ident}' is not defined in this file", self.path,
                                spec.line)
            if ident in stack:
                raise LoadError(f"SubTree '{ident}' contains itself "
                                f"({' → '.join(stack + (ident,))})", self.path, spec.line)
            node = SubTree(spec, uid, depth, self, [])
            node.children.append(self._build(self._trees[ident], depth + 1, stack + (ident,)))
        elif spec.is_leaf and spec.tag == "Sleep":
            node = SleepLeaf(spec, uid, depth, self)  # built in, as in BT.CPP
        elif spec.is_leaf:
            binding = self._registry.get(spec.tag)
            if binding is None:
                raise LoadError(f"leaf '{spec.tag}'{_named(spec)} is not registered: bind "
                                f"it to a callable", self.path, spec.line)
            if isinstance(binding, Condition) != (spec.kind == "Condition") and \
                    spec.tag not in BUILTINS:
                declared = "an Action" if spec.kind == "Action" else "a Condition"
                bound = "a condition" if isinstance(binding, Condition) else "an action"
                raise LoadError(f"leaf '{spec.tag}' is {declared}, but it is bound to {bound}",
                                self.path, spec.line)
            node = LEAVES[type(binding)](spec, uid, depth, self, binding)
        else:
            kind = CONTROLS.get(spec.tag)
            if kind is None:
                raise LoadError(f"{spec.tag} is not supported by this runtime (it runs "
                                f"{', '.join(sorted(CONTROLS))})", self.path, spec.line)
            children = [self._build(c, depth + 1, stack) for c in spec.children]
            if not children:
                raise LoadError(f"{spec.tag} has no children", self.path, spec.line)
            node = kind(spec, uid, depth, self, children)
        self.nodes[uid] = node
        return node


def _named(spec: Spec) -> str:
    return f" ('{spec.name}')" if spec.name else ""


def describe(record: TickRecord, nodes: Iterable[Node]) -> list[str]:
    """The trace of one tick, one line per event, indented by depth."""
    by_uid = {node.uid: node for node in nodes}
    lines = []
    for uid, status in record.events:
        node = by_uid[uid]
        what = "halted" if status is None else str(status)
        lines.append(f"{'  ' * node.depth}{node.spec.label}: {what}")
    return lines
