"""The runtime nodes: every built-in control, decorator and leaf of BehaviorTree.CPP 4.8.

A runtime node is a `spec.Node` bound to an engine, with a status, its ports (BT.CPP's
`NodeConfig`: the blackboard it sees, its input and output remappings) and, for some, a
memory; runtime nodes are the only mutable objects of the project.  `execute()` is
BT.CPP's `TreeNode::executeTick()`: the pre-conditions (`_failureIf`, `_successIf`,
`_skipIf`, `_while`) may decide the status without ticking; a finished node runs its
post-conditions (`_onSuccess` / `_onFailure`, then `_post`); a SKIPPED node stays IDLE.
`halt_node()` is `haltNode()`: halt, then `_onHalted`.  Halting is BT.CPP's: a parent
halts a child only while it is RUNNING, and halting a control halts its RUNNING
descendants in tick order.  Each class cites the behaviour it reproduces; the
differential tests check them against BT.CPP itself.  References: BehaviorTree.CPP 4.8,
`tree_node.cpp`, `controls/*.cpp`, `decorators/*`, `actions/*`; its documentation's
"Pre and post conditions", "Scripting" and node reference pages.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

from bt_runtime import blackboard as bb
from bt_runtime import script
from bt_runtime.blackboard import ANY, ANY_TYPE, DOUBLE, STATUS, STRING, Blackboard, Conversion
from bt_runtime.spec import FAILURE, IDLE, RUNNING, SKIPPED, SUCCESS, Status, TreeError
from bt_runtime.spec import Node as Spec

if TYPE_CHECKING:
    from bt_runtime.engine import Engine


class LoadError(TreeError):
    """A tree that cannot be run: an unbound leaf, an unsupported node, a bad port, a
    script that does not parse (BT.CPP refuses to create the tree)."""


class TickError(TreeError):
    """A node broke BT.CPP's rules while ticking (BT.CPP throws there)."""


# ---------------------------------------------------------------- ports


@dataclass(frozen=True, slots=True)
class PortSpec:
    """A port a node type provides (BT.CPP's `providedPorts()`): direction, C++ type and
    default (as a string, as BT.CPP stores it)."""

    name: str
    direction: str = "input"  # input | output | inout
    type: str = ANY_TYPE
    default: str | None = None


def input_port(name: str, type: str = ANY_TYPE, default: str | None = None) -> PortSpec:
    return PortSpec(name, "input", type, default)


def output_port(name: str, type: str = ANY_TYPE) -> PortSpec:
    return PortSpec(name, "output", type)


def inout_port(name: str, type: str = ANY_TYPE) -> PortSpec:
    return PortSpec(name, "inout", type)


class PortError(Exception):
    """A port that cannot be read or written; `str()` is BT.CPP's message."""


def blackboard_key(text: str) -> str | None:
    """The key of a blackboard pointer `{key}` (spaces around it ignored), else None
    (BT.CPP's `isBlackboardPointer`)."""
    stripped = text.strip(" ")
    if len(stripped) >= 3 and stripped[0] == "{" and stripped[-1] == "}":
        return stripped[1:-1]
    return None


def remapped_key(port: str, text: str) -> str | None:
    """BT.CPP's `getRemappedKey`: `{=}` or `=` is the port's own name."""
    if text in ("{=}", "="):
        return port
    return blackboard_key(text)


def status_of(code: object) -> Status:
    """A NodeStatus read from a port (its number: IDLE 0 … SKIPPED 4)."""
    statuses = list(Status)
    if not isinstance(code, int) or not 0 <= code < len(statuses):
        raise PortError(f"{code} is not a NodeStatus")
    return statuses[code]


# ---------------------------------------------------------------- the base node

# A trace entry: (node uid, the status it returned), or (node uid, None) for a halt.
Event = tuple[int, Status | None]


class Node:
    """A runtime node: a `spec.Node` with a status, its ports and, for some, a memory."""

    __slots__ = ("blackboard", "children", "depth", "engine", "inputs", "manifest",
                 "outputs", "path", "post", "pre", "spec", "status", "uid")
    PORTS: tuple[PortSpec, ...] = ()

    def __init__(self, spec: Spec, uid: int, depth: int, engine: Engine,
                 children: list[Node], board: Blackboard) -> None:
        self.spec, self.uid, self.depth, self.engine = spec, uid, depth, engine
        self.status = IDLE
        self.children = children
        self.blackboard = board
        self.inputs: dict[str, str] = {}
        self.outputs: dict[str, str] = {}
        self.manifest: dict[str, PortSpec] | None = {p.name: p for p in self.PORTS}
        self.pre: tuple[tuple[str, script.Script], ...] = ()
        self.post: dict[str, script.Script] = {}
        self.path = spec.label

    def setup(self) -> None:
        """What BT.CPP's constructor does once the ports are set (subclasses)."""

    @property
    def name(self) -> str:
        return self.spec.name

    # -- ticking

    def execute(self) -> Status:
        """BT.CPP's `executeTick()`, traced in tick order (a node's entry before its
        children's)."""
        events = self.engine.events
        if events is None:
            return self._execute()
        slot = len(events)
        events.append((self.uid, RUNNING))
        status = self._execute()
        events[slot] = (self.uid, status)
        return status

    def _execute(self) -> Status:
        status = self._pre_conditions() if self.pre else None
        if status is None:
            status = self.tick()
        if status is IDLE:
            raise self._error("Node [" + self.spec.label + "]: you are not allowed to set "
                              "manually the status to IDLE")
        if (status is SUCCESS or status is FAILURE) and self.post:
            self._post_conditions(status)
        if status is not SKIPPED:
            self.status = status
        return status

    def tick(self) -> Status:
        raise NotImplementedError

    def _pre_conditions(self) -> Status | None:
        """BT.CPP's `checkPreConditions`, in its order (failure, success, skip, while)."""
        for attribute, code in self.pre:
            if self.status is IDLE:
                holds = self._condition(attribute, code)
                if holds:
                    if attribute == "_failureIf":
                        return FAILURE
                    if attribute == "_successIf":
                        return SUCCESS
                    if attribute == "_skipIf":
                        return SKIPPED
                elif attribute == "_while":
                    return SKIPPED
            elif self.status is RUNNING and attribute == "_while":
                if not self._condition(attribute, code):
                    self.halt_node()
                    return SKIPPED
        return None

    def _post_conditions(self, status: Status) -> None:
        if status is SUCCESS and "_onSuccess" in self.post:
            self.run_script("_onSuccess", self.post["_onSuccess"])
        elif status is FAILURE and "_onFailure" in self.post:
            self.run_script("_onFailure", self.post["_onFailure"])
        if "_post" in self.post:
            self.run_script("_post", self.post["_post"])

    def run_script(self, where: str, code: script.Script) -> bb.Any:
        """Run a script against this node's blackboard; a failure is a `TickError`."""
        try:
            return script.run(code, script.Environment(self.blackboard, self.engine.enums))
        except (script.Failure, Conversion, bb.BlackboardError) as error:
            raise self._error(f"{where} '{code.text}': {error}") from None

    def _condition(self, where: str, code: script.Script) -> bool:
        value = self.run_script(where, code)
        try:
            return script.truth(value)
        except Conversion as error:
            raise self._error(f"{where} '{code.text}': {error}") from None

    # -- halting

    def halt(self) -> None:
        """BT.CPP's `halt()`: stop, and become IDLE (subclasses halt their children)."""
        self.status = IDLE

    def halt_node(self) -> None:
        """BT.CPP's `haltNode()`: `halt()`, then the `_onHalted` script."""
        self.halt()
        if "_onHalted" in self.post:
            self.run_script("_onHalted", self.post["_onHalted"])

    # -- ports

    def get_input(self, port: str, type: str = STRING) -> object:
        """BT.CPP's `getInput<T>(port)` with T = `type` (a C++ type name): the value, or
        `PortError` with BT.CPP's message."""
        text = self.inputs.get(port)
        if text is None:
            declared = self.manifest.get(port) if self.manifest is not None else None
            if self.manifest is not None and declared is None:
                raise PortError(f"getInput() of node '{self.path}' failed because the "
                                f"manifest doesn't contain the key: [{port}]")
            if declared is None or declared.default is None:
                raise PortError(f"getInput() of node '{self.path}' failed because nor the "
                                f"manifest or the XML contain the key: [{port}]")
            text = declared.default
        key = remapped_key(port, text)
        try:
            if key is None:
                return bb.from_string(text, type)
            entry = self.blackboard.entry(key)
            if entry is not None and not entry.value.empty:
                value = entry.value
                if type not in (STRING, ANY) and value.is_string:
                    return bb.from_string(str(value.value), type)
                return value if type == ANY else value.cast(type)
        except Conversion as error:
            raise PortError(str(error)) from None
        raise PortError(f"getInput() failed because it was unable to find the key [{port}] "
                        f"remapped to [{key}]")

    def set_output(self, port: str, value: bb.Any, type: str) -> None:
        """BT.CPP's `setOutput<T>(port, value)`; raises `PortError`."""
        text = self.outputs.get(port)
        if text is None:
            raise PortError("setOutput() failed: NodeConfig::output_ports does not contain "
                            f"the key: [{port}]")
        key = remapped_key(port, text)
        if key is None:
            raise PortError("setOutput requires a blackboard pointer. Use {}")
        try:
            self.blackboard.set(key, value, type)
        except (bb.BlackboardError, Conversion) as error:
            raise PortError(str(error)) from None

    def read(self, port: str, type: str) -> object:
        """`get_input`, a failure being a `TickError` that names this node."""
        try:
            return self.get_input(port, type)
        except PortError as error:
            raise self._error(str(error)) from None

    def _error(self, message: str) -> TickError:
        return TickError(f"{self.spec.tag} '{self.spec.label}': {message}",
                         self.engine.path, self.spec.line)



def halt_child(child: Node) -> None:
    """BT.CPP's `haltChild` / `resetChild`: halt the child if RUNNING, then make it IDLE."""
    if child.status is RUNNING:
        events = child.engine.events
        if events is not None:
            events.append((child.uid, None))
        child.halt_node()
    child.status = IDLE


def _completed(status: Status) -> bool:
    return status is SUCCESS or status is FAILURE


# ---------------------------------------------------------------- controls


class Control(Node):
    __slots__ = ()

    def reset_children(self) -> None:
        for child in self.children:
            if child.status is not IDLE:
                halt_child(child)

    def halt(self) -> None:
        self.reset_children()
        self.status = IDLE


class Sequence(Control):
    """BT.CPP's `Sequence` (and `Fallback`): tick the children in order while they return
    `go_on`, resume a RUNNING one without re-ticking those before, step over SKIPPED ones,
    and reset the children when done; SKIPPED when every child was skipped."""

    __slots__ = ("index", "skipped")
    go_on, stop = SUCCESS, FAILURE

    def setup(self) -> None:
        self.index = self.skipped = 0

    def tick(self) -> Status:
        if self.status is IDLE:
            self.skipped = 0
        self.status = RUNNING
        children, go_on, stop = self.children, self.go_on, self.stop
        while self.index < len(children):
            status = children[self.index].execute()
            if status is RUNNING:
                return RUNNING
            if status is stop:
                self.reset_children()
                self.index = 0
                return stop
            self.index += 1
            if status is SKIPPED:
                self.skipped += 1
        skipped = self.skipped == len(children)
        self.reset_children()
        self.index = self.skipped = 0
        return SKIPPED if skipped else go_on

    def halt(self) -> None:
        self.index = self.skipped = 0
        super().halt()


class Fallback(Sequence):
    __slots__ = ()
    go_on, stop = FAILURE, SUCCESS


class SequenceWithMemory(Sequence):
    """BT.CPP's `SequenceWithMemory`: also keeps its place when a child fails (halting it
    and those after), and across a halt; one child per tick, asking to be woken up."""

    __slots__ = ()

    def tick(self) -> Status:
        if self.status is IDLE:
            self.skipped = 0
        self.status = RUNNING
        children = self.children
        while self.index < len(children):
            child = children[self.index]
            before = child.status
            status = child.execute()
            if status is RUNNING:
                return RUNNING
            if status is FAILURE:
                for rest in children[self.index:]:
                    halt_child(rest)
                return FAILURE
            if status is SUCCESS:
                self.index += 1
                if before is IDLE and self.index < len(children):
                    self.engine.wake_up = True  # BT.CPP returns and asks for a re-tick
                    return RUNNING
            else:  # SKIPPED
                self.index += 1
                self.skipped += 1
        skipped = self.skipped == len(children)
        self.reset_children()
        self.index = self.skipped = 0
        return SKIPPED if skipped else SUCCESS

    def halt(self) -> None:
        Control.halt(self)  # BT.CPP keeps the index across a halt


class ReactiveSequence(Control):
    """BT.CPP's `ReactiveSequence` (and `ReactiveFallback`): tick every child from the
    first, every tick; when one is RUNNING, halt the others; reset a SKIPPED one."""

    __slots__ = ()
    go_on, stop = SUCCESS, FAILURE

    def tick(self) -> Status:
        all_skipped = True
        self.status = RUNNING
        children, go_on, stop = self.children, self.go_on, self.stop
        for index, child in enumerate(children):
            status = child.execute()
            all_skipped = all_skipped and status is SKIPPED
            if status is RUNNING:
                for other in children:
                    if other is not child and other.status is not IDLE:
                        halt_child(other)
                return RUNNING
            if status is stop:
                self.reset_children()
                return stop
            if status is SKIPPED:
                halt_child(children[index])
        self.reset_children()
        return SKIPPED if all_skipped else go_on


class ReactiveFallback(ReactiveSequence):
    __slots__ = ()
    go_on, stop = FAILURE, SUCCESS


def _count(value: int, n: int) -> int:
    """A Parallel threshold as a count (negative ones count from the end, at least 0)."""
    return max(n + value + 1, 0) if value < 0 else value


class Parallel(Control):
    """BT.CPP's `Parallel`: tick the unfinished children; succeed after `success_count`
    successes (skipped children count when the threshold is relative), fail after
    `failure_count` failures or once success is out of reach."""

    __slots__ = ("done", "failures", "successes")
    PORTS: tuple[PortSpec, ...] = (input_port("success_count", "int", "-1"),
                                   input_port("failure_count", "int", "1"))

    def setup(self) -> None:
        self.done: set[int] = set()
        self.successes = self.failures = 0

    def tick(self) -> Status:
        success_port = self.read("success_count", "int")
        failure_port = self.read("failure_count", "int")
        assert isinstance(success_port, int) and isinstance(failure_port, int)
        children, n = self.children, len(self.children)
        needed, allowed = _count(success_port, n), _count(failure_port, n)
        if n < needed:
            raise self._error("Number of children is less than threshold. Can never succeed.")
        if n < allowed:
            raise self._error("Number of children is less than threshold. Can never fail.")
        self.status = RUNNING
        skipped = 0
        for index, child in enumerate(children):
            if index not in self.done:
                status = child.execute()
                if status is SKIPPED:
                    skipped += 1
                elif status is SUCCESS:
                    self.done.add(index)
                    self.successes += 1
                elif status is FAILURE:
                    self.done.add(index)
                    self.failures += 1
            if self.successes >= needed or (success_port < 0 and
                                            self.successes + skipped >= needed):
                self._clear()
                self.reset_children()
                return SUCCESS
            if n - self.failures < needed or self.failures == allowed:
                self._clear()
                self.reset_children()
                return FAILURE
        return SKIPPED if skipped == n else RUNNING

    def _clear(self) -> None:
        self.done.clear()
        self.successes = self.failures = 0

    def halt(self) -> None:
        self._clear()
        super().halt()


class ParallelAll(Parallel):
    """BT.CPP's `ParallelAll`: tick the unfinished children until every one has finished
    (or was skipped); fail if `max_failures` of them failed (negative: from the end)."""

    __slots__ = ()
    PORTS = (input_port("max_failures", "int", "1"),)

    def tick(self) -> Status:
        port = self.read("max_failures", "int")
        assert isinstance(port, int)
        children, n = self.children, len(self.children)
        allowed = _count(port, n)
        if n < allowed:
            raise self._error("Number of children is less than threshold. Can never fail.")
        self.status = RUNNING
        skipped = 0
        for index, child in enumerate(children):
            if index in self.done:
                continue
            status = child.execute()
            if status is SUCCESS:
                self.done.add(index)
            elif status is FAILURE:
                self.done.add(index)
                self.failures += 1
            elif status is SKIPPED:
                skipped += 1
        if skipped == n:
            return SKIPPED
        if skipped + len(self.done) >= n:
            for child in children:
                halt_child(child)
            self.done.clear()
            status = FAILURE if self.failures >= allowed else SUCCESS
            self.failures = 0
            return status
        return RUNNING


class IfThenElse(Control):
    """BT.CPP's `IfThenElse`: tick the first child; on SUCCESS the second, on FAILURE the
    third (or fail), and keep ticking that branch while it is RUNNING, without re-checking
    the first."""

    __slots__ = ("branch",)

    def setup(self) -> None:
        self.branch = 0

    def tick(self) -> Status:
        children = self.children
        if len(children) not in (2, 3):
            raise self._error("IfThenElseNode must have either 2 or 3 children")
        self.status = RUNNING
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
        if self.branch == 0:
            raise self._error("Something unexpected happened in IfThenElseNode")
        status = children[self.branch].execute()
        if status is RUNNING:
            return RUNNING
        self.reset_children()
        self.branch = 0
        return status

    def halt(self) -> None:
        self.branch = 0
        super().halt()


class WhileDoElse(Control):
    """BT.CPP's `WhileDoElse`: tick the first child every tick; while it succeeds tick
    the second (halting the third), else the third (halting the second) or fail."""

    __slots__ = ()

    def tick(self) -> Status:
        children = self.children
        if len(children) not in (2, 3):
            raise self._error("WhileDoElseNode must have either 2 or 3 children")
        self.status = RUNNING
        condition = children[0].execute()
        if condition is RUNNING:
            return RUNNING
        status = IDLE
        if condition is SUCCESS:
            if len(children) == 3:
                halt_child(children[2])
            status = children[1].execute()
        elif condition is FAILURE and len(children) == 3:
            halt_child(children[1])
            status = children[2].execute()
        elif condition is FAILURE:
            status = FAILURE
        if status is RUNNING:
            return RUNNING
        self.reset_children()
        return status


class Switch(Control):
    """BT.CPP's `SwitchN`: tick the child whose `case_K` equals `variable` (as strings,
    then as integers, then as reals; enums by value), else the last (default) child;
    halt a RUNNING child the choice moves away from."""

    __slots__ = ("running",)
    cases = 0

    def setup(self) -> None:
        self.running = -1

    def tick(self) -> Status:
        if len(self.children) != self.cases + 1:
            raise self._error("Wrong number of children in SwitchNode; must be (num_cases + "
                              "default)")
        match = self.cases
        try:
            variable = str(self.get_input("variable", STRING))
        except PortError:
            variable = None
        if variable is not None:
            for index in range(self.cases):
                try:
                    value = str(self.get_input(f"case_{index + 1}", STRING))
                except PortError:
                    continue
                if _same(variable, value, self.engine.enums):
                    match = index
                    break
        if self.running != -1 and self.running != match:
            halt_child(self.children[self.running])
        status = self.children[match].execute()
        if status is SKIPPED:
            self.running = -1
            return SKIPPED
        if status is RUNNING:
            self.running = match
        else:
            self.reset_children()
            self.running = -1
        return status

    def halt(self) -> None:
        self.running = -1
        super().halt()


def _same(left: str, right: str, enums: dict[str, int]) -> bool:
    """BT.CPP's `CheckStringEquality` (as built with `std::stoi` and `std::stod`)."""
    if left == right:
        return True
    a = enums[left] if left in enums else bb.stoi(left)
    b = enums[right] if right in enums else bb.stoi(right)
    if a is not None and b is not None and a == b:
        return True
    x, y = bb.stod(left), bb.stod(right)
    return x is not None and y is not None and abs(x - y) <= 1.1920928955078125e-07


def _switch(cases: int) -> type[Switch]:
    ports = (input_port("variable", STRING),) + tuple(
        input_port(f"case_{k}", STRING) for k in range(1, cases + 1))
    return type(f"Switch{cases}", (Switch,), {"__slots__": (), "cases": cases,
                                              "PORTS": ports})


# ---------------------------------------------------------------- decorators


class Decorator(Node):
    __slots__ = ()

    def _execute(self) -> Status:
        status = super()._execute()
        child = self.children[0]
        if _completed(child.status):  # BT.CPP's DecoratorNode::executeTick
            child.status = IDLE
        return status

    def halt(self) -> None:
        self.reset_child()
        self.status = IDLE

    def reset_child(self) -> None:
        halt_child(self.children[0])


class Inverter(Decorator):
    __slots__ = ()

    def tick(self) -> Status:
        self.status = RUNNING
        status = self.children[0].execute()
        if _completed(status):
            self.reset_child()
            return FAILURE if status is SUCCESS else SUCCESS
        return status  # RUNNING or SKIPPED


class ForceSuccess(Decorator):
    __slots__ = ()
    forced = SUCCESS

    def tick(self) -> Status:
        self.status = RUNNING
        status = self.children[0].execute()
        if _completed(status):
            self.reset_child()
            return self.forced
        return status


class ForceFailure(ForceSuccess):
    __slots__ = ()
    forced = FAILURE


class Repeat(Decorator):
    """BT.CPP's `Repeat` (and `RetryUntilSuccessful`): tick the child until it has
    succeeded `num_cycles` times (-1: forever); one cycle per tick, asking to be woken up;
    SKIPPED when the child is."""

    __slots__ = ("count",)
    port, again, stop = "num_cycles", SUCCESS, FAILURE
    PORTS = (input_port("num_cycles", "int"),)

    def setup(self) -> None:
        self.count = 0

    def _limit(self) -> int:
        try:
            limit = self.get_input(self.port, "int")
        except PortError:
            raise self._error(f"Missing parameter [{self.port}] in "
                              f"{'RepeatNode' if self.again is SUCCESS else 'RetryNode'}"
                              ) from None
        assert isinstance(limit, int)
        return limit

    def tick(self) -> Status:
        limit = self._limit()
        looping = self.count < limit or limit == -1
        self.status = RUNNING
        child = self.children[0]
        while looping:
            before = child.status
            status = child.execute()
            if status is self.again:
                self.count += 1
                if self.again is FAILURE:  # BT.CPP's retry re-reads its port here
                    try:
                        limit = self._limit()
                    except TickError:
                        pass
                looping = self.count < limit or limit == -1
                self.reset_child()
                if before is IDLE and looping:
                    self.engine.wake_up = True
                    return RUNNING
            elif status is self.stop:
                self.count = 0
                self.reset_child()
                return self.stop
            elif status is RUNNING:
                return RUNNING
            else:  # SKIPPED: the counter is kept
                self.reset_child()
                return SKIPPED
        self.count = 0
        return self.again

    def halt(self) -> None:
        self.count = 0
        super().halt()


class RetryUntilSuccessful(Repeat):
    __slots__ = ()
    port, again, stop = "num_attempts", FAILURE, SUCCESS
    PORTS = (input_port("num_attempts", "int"),)


class KeepRunningUntilFailure(Decorator):
    __slots__ = ()

    def tick(self) -> Status:
        self.status = RUNNING
        status = self.children[0].execute()
        if _completed(status):
            self.reset_child()
            return RUNNING if status is SUCCESS else FAILURE
        return RUNNING  # RUNNING, and BT.CPP's `return status()` for anything else


class SubTree(Decorator):
    __slots__ = ()
    PORTS = (input_port("_autoremap", "bool", "false"),)

    def tick(self) -> Status:
        if self.status is IDLE:
            self.status = RUNNING
        status = self.children[0].execute()
        if _completed(status):
            self.reset_child()
        return status


class RunOnce(Decorator):
    """BT.CPP's `RunOnce`: tick the child until it finishes, once; then SKIPPED for ever
    (`then_skip`, the default) or its status again."""

    __slots__ = ("ran", "returned")
    PORTS = (input_port("then_skip", "bool", "true"),)

    def setup(self) -> None:
        self.ran, self.returned = False, IDLE

    def tick(self) -> Status:
        try:
            skip = bool(self.get_input("then_skip", "bool"))
        except PortError:
            skip = True
        if self.ran:
            return SKIPPED if skip else self.returned
        self.status = RUNNING
        status = self.children[0].execute()
        if _completed(status):
            self.ran, self.returned = True, status
            self.reset_child()
        return status


class Precondition(Decorator):
    """BT.CPP's `Precondition`: tick the child when the script `if` is true, else return
    `else` (FAILURE by default) without touching the child."""

    __slots__ = ("code",)
    PORTS = (input_port("if", STRING), input_port("else", STATUS, "FAILURE"))

    def setup(self) -> None:
        self.code = _load_script(self, "if", "Missing parameter [if] in Precondition", None)

    def tick(self) -> Status:
        self.code = _load_script(self, "if", "Missing parameter [if] in Precondition",
                                 self.code)
        try:
            otherwise = status_of(self.get_input("else", STATUS))
        except PortError:
            raise self._error("Missing parameter [else] in Precondition") from None
        if self.code is None:
            raise self._error("bad_function_call (empty code)")
        if self._condition("if", self.code):
            status = self.children[0].execute()
            if _completed(status):
                self.reset_child()
            return status
        return otherwise


class Loop(Decorator):
    """BT.CPP's `LoopInt` / `LoopDouble` / `LoopString` / `LoopBool`: pop the front of the
    `queue` into `value` and tick the child, RUNNING while the queue has elements; FAILURE
    when the child fails; `if_empty` (SUCCESS) when nothing is left."""

    __slots__ = ("child_running", "current", "static")
    element = STRING

    def setup(self) -> None:
        self.child_running = False
        self.current: list[object] | None = None
        raw = self.inputs.get("queue", self.outputs.get("queue"))
        if raw is None:
            raise _load_error(self, "[queue] not found")
        self.static: list[object] | None = None
        if blackboard_key(raw) is None:
            try:
                self.static = list(bb.from_string(raw, bb.queue_type(self.element)))  # type: ignore[call-overload]
            except Conversion as error:
                raise _load_error(self, str(error)) from None

    def tick(self) -> Status:
        popped = False
        if self.status is IDLE:
            self.child_running = False
            if self.static is not None:
                self.current = list(self.static)
        if not self.child_running:
            if self.static is None:
                key = remapped_key("queue", self.inputs.get("queue", ""))
                entry = self.blackboard.entry(key) if key is not None else None
                if entry is not None:
                    try:
                        queue = entry.value.cast(bb.queue_type(self.element))
                    except Conversion as error:
                        raise self._error(str(error)) from None
                    assert isinstance(queue, list)
                    self.current = queue
            if self.current:
                value = self.current.pop(0)
                popped = True
                try:
                    self.set_output("value", bb.of(value, self.element), self.element)
                except PortError:
                    pass  # BT.CPP ignores what setOutput returns here
        if not popped and not self.child_running:
            try:
                return status_of(self.get_input("if_empty", STATUS))
            except PortError as error:
                raise self._error(str(error)) from None
        if self.status is IDLE:
            self.status = RUNNING
        status = self.children[0].execute()
        self.child_running = status is RUNNING
        if _completed(status):
            self.reset_child()
        return FAILURE if status is FAILURE else RUNNING


def _loop(element: str, name: str) -> type[Loop]:
    ports = (inout_port("queue", bb.queue_type(element)),
             input_port("if_empty", STATUS, "SUCCESS"), output_port("value", element))
    return type(name, (Loop,), {"__slots__": (), "element": element, "PORTS": ports})


class EntryUpdated(Decorator):
    """BT.CPP's `SkipUnlessUpdated` (SKIPPED) and `WaitValueUpdate` (RUNNING): tick the
    child only when the blackboard `entry` was written since this node last looked, and
    keep ticking it while it runs.  (BT.CPP's halt of this node leaves its child alone.)"""

    __slots__ = ("key", "running", "sequence")
    if_not_updated = SKIPPED
    PORTS = (input_port("entry", ANY),)

    def setup(self) -> None:
        text = self.inputs.get("entry", "")
        if not text:
            raise _load_error(self, f"Missing port 'entry' in {self.spec.label}")
        self.key = blackboard_key(text) or text
        self.running, self.sequence = False, 0

    def tick(self) -> Status:
        if self.running:
            status = self.children[0].execute()
            self.running = status is RUNNING
            return status
        entry = self.blackboard.entry(self.key)
        if entry is None:
            return self.if_not_updated
        previous, self.sequence = self.sequence, entry.sequence
        if previous == entry.sequence:
            return self.if_not_updated
        status = self.children[0].execute()
        self.running = status is RUNNING
        return status

    def halt(self) -> None:
        self.running = False


class WaitValueUpdate(EntryUpdated):
    __slots__ = ()
    if_not_updated = RUNNING


# ---------------------------------------------------------------- timers


def _milliseconds(node: Node, port: str, what: str) -> int:
    try:
        value = node.get_input(port, "unsigned int")
    except PortError:
        raise node._error(f"Missing parameter [{port}] in {what}") from None
    assert isinstance(value, int)
    return value


class Timeout(Decorator):
    """BT.CPP's `Timeout`: tick the child; if it is still RUNNING `msec` after this node
    started, halt it (when the timer fires, between ticks), wake the tree up, and return
    FAILURE on the next tick without ticking the child.  `msec="0"` never expires."""

    __slots__ = ("child_halted", "started", "timer")
    PORTS = (input_port("msec", "unsigned int"),)

    def setup(self) -> None:
        self.started = self.child_halted = False
        self.timer: int | None = None

    def tick(self) -> Status:
        msec = _milliseconds(self, "msec", "TimeoutNode")
        if not self.started:
            self.started, self.child_halted = True, False
            self.status = RUNNING
            if msec > 0:
                self.timer = self.engine.schedule(msec, self._expire)
        if self.child_halted:
            self.started = False
            return FAILURE
        status = self.children[0].execute()
        if _completed(status):
            self.started = False
            self._cancel()
            self.reset_child()
        return status

    def _expire(self) -> None:
        self.timer = None
        child = self.children[0]
        if child.status is RUNNING:
            self.child_halted = True
            halt_child(child)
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
    node started (the timer wakes the tree up); then tick the child until it finishes."""

    __slots__ = ("complete", "started", "timer")
    PORTS = (input_port("delay_msec", "unsigned int"),)

    def setup(self) -> None:
        self.started = self.complete = False
        self.timer: int | None = None

    def tick(self) -> Status:
        msec = _milliseconds(self, "delay_msec", "DelayNode")
        if not self.started:
            self.started, self.complete = True, False
            self.status = RUNNING
            self.timer = self.engine.schedule(msec, self._elapse)
        if not self.complete:
            return RUNNING
        status = self.children[0].execute()
        if _completed(status):
            self.started = False
            self.reset_child()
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


# ---------------------------------------------------------------- leaves


# A leaf's `ports` are what it provides, as BT.CPP's `providedPorts()` (None: any port,
# for a leaf registered without saying); a file's TreeNodesModel, where it declares the
# leaf, says instead.


@dataclass(frozen=True, slots=True)
class Condition:
    """`check(leaf)` returns a bool or SUCCESS / FAILURE."""

    check: Callable[[Leaf], bool | Status]
    ports: tuple[PortSpec, ...] | None = None


@dataclass(frozen=True, slots=True)
class Action:
    """A synchronous action: `tick(leaf)` returns SUCCESS or FAILURE, never RUNNING."""

    tick: Callable[[Leaf], Status]
    ports: tuple[PortSpec, ...] | None = None


@dataclass(frozen=True, slots=True)
class StatefulAction:
    """BT.CPP's StatefulActionNode: `on_start` when ticked while IDLE, `on_running` while
    RUNNING, `on_halted` when halted while RUNNING."""

    on_start: Callable[[Leaf], Status]
    on_running: Callable[[Leaf], Status]
    on_halted: Callable[[Leaf], None] | None = None
    ports: tuple[PortSpec, ...] | None = None


Binding = Condition | Action | StatefulAction


class Leaf(Node):
    """A leaf; the callables bound to it receive it, and read and write its ports."""

    __slots__ = ("binding",)

    def __init__(self, spec: Spec, uid: int, depth: int, engine: Engine,
                 children: list[Node], board: Blackboard, binding: Binding | None = None
                 ) -> None:
        super().__init__(spec, uid, depth, engine, children, board)
        self.binding = binding

    @property
    def model_id(self) -> str:
        return self.spec.tag

    @property
    def ports(self) -> dict[str, str]:
        """The port attributes as written (`{key}` or a literal)."""
        return dict(self.spec.ports)

    @property
    def now(self) -> float:
        """The simulated time of the current tick, in seconds."""
        return self.engine.now

    def input(self, port: str, type: str = STRING) -> object:
        """The value of an input port, as a `type` (C++ name: "int", "double", "bool",
        "std::string", ...): a literal converted, or the blackboard entry it names.
        Raises `TickError` with BT.CPP's message when it cannot be read."""
        value = self.read(port, type)
        return bool(value) if type == "bool" else value

    def output(self, port: str, value: object) -> None:
        """Write an output port: the blackboard entry it names gets `value` (bool, int,
        float or str)."""
        written = bb.of(value)
        try:
            self.set_output(port, written, written.type)
        except PortError as error:
            raise self._error(str(error)) from None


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
        if self.status is RUNNING:
            on_halted = self.binding.on_halted  # type: ignore[union-attr]
            if on_halted is not None:
                on_halted(self)
        self.status = IDLE


class AlwaysSuccess(Leaf):
    __slots__ = ()
    result = SUCCESS

    def tick(self) -> Status:
        return self.result


class AlwaysFailure(AlwaysSuccess):
    __slots__ = ()
    result = FAILURE


class Sleep(Leaf):
    """BT.CPP's `Sleep`: SUCCESS at once when `msec` is 0, else RUNNING until its timer
    fires `msec` after it started (waking the tree up), then SUCCESS; a halt cancels it."""

    __slots__ = ("timer", "waiting")
    PORTS = (input_port("msec", "unsigned int"),)

    def setup(self) -> None:
        self.waiting = False
        self.timer: int | None = None

    def tick(self) -> Status:
        if self.status is IDLE:
            msec = _milliseconds(self, "msec", "SleepNode")
            if msec == 0:
                return SUCCESS
            self.status = RUNNING
            self.waiting = True
            self.timer = self.engine.schedule(msec, self._elapse)
            return RUNNING
        if self.status is RUNNING:
            return RUNNING if self.waiting else SUCCESS
        return self.status

    def _elapse(self) -> None:
        self.timer = None
        self.waiting = False
        self.engine.wake_up = True

    def halt(self) -> None:
        if self.status is RUNNING:
            self.waiting = False
            if self.timer is not None:
                self.engine.cancel(self.timer)
                self.timer = None
        self.status = IDLE


def _load_error(node: Node, message: str) -> LoadError:
    return LoadError(f"{node.spec.tag} '{node.spec.label}': {message}", node.engine.path,
                     node.spec.line)


def _load_script(node: Node, port: str, missing: str, loaded: script.Script | None
                 ) -> script.Script | None:
    """BT.CPP's `loadExecutor()`: read the code port; parse it when it changed (a load
    error at construction, a tick error later)."""
    try:
        text = str(node.get_input(port, STRING))
    except PortError:
        if loaded is None:
            raise _load_error(node, missing) from None
        raise node._error(missing) from None
    if (loaded.text if loaded is not None else "") == text:
        return loaded
    try:
        return script.parse(text)
    except script.ScriptError as error:
        message = f"the script '{text}' does not parse: {error.message} (column {error.column})"
        if loaded is None:
            raise _load_error(node, message) from None
        raise node._error(message) from None


class Script(Leaf):
    """BT.CPP's `Script`: run `code` against the blackboard; SUCCESS (a script that fails
    is an error).  Empty code does nothing."""

    __slots__ = ("code",)
    PORTS = (input_port("code", STRING),)

    def setup(self) -> None:
        self.code = _load_script(self, "code", "Missing port [code] in Script", None)

    def tick(self) -> Status:
        self.code = _load_script(self, "code", "Missing port [code] in Script", self.code)
        if self.code is not None:
            self.run_script("code", self.code)
        return SUCCESS


class ScriptCondition(Leaf):
    """BT.CPP's `ScriptCondition`: SUCCESS when `code` is true, else FAILURE."""

    __slots__ = ("code",)
    PORTS = (input_port("code"),)

    def setup(self) -> None:
        self.code = _load_script(self, "code", "Missing port [code] in ScriptCondition", None)

    def tick(self) -> Status:
        self.code = _load_script(self, "code", "Missing port [code] in ScriptCondition",
                                 self.code)
        if self.code is None:
            raise self._error("bad_function_call (empty code)")
        return SUCCESS if self._condition("code", self.code) else FAILURE


class SetBlackboard(Leaf):
    """BT.CPP's `SetBlackboard`: write `value` (a string, or a copy of the entry `{key}`)
    into the entry `output_key`, converting a string to that entry's declared type."""

    __slots__ = ()
    PORTS = (input_port("value"), inout_port("output_key"))

    def tick(self) -> Status:
        try:
            key = str(self.get_input("output_key", STRING))
        except PortError:
            raise self._error("missing port [output_key]") from None
        text = self.inputs.get("value")
        if text is None:
            raise self._error("[value] not found")
        board = self.blackboard
        destination = board.entry(key)
        source_key = blackboard_key(text)
        try:
            if source_key is not None:
                source = board.entry(source_key)
                if source is None:
                    raise self._error("Can't find the port referred by [value]")
                if destination is None:
                    board.create(key, source.info)
                    destination = board.entry(key)
                value = source.value
            else:
                value = bb.of(text)
            if value.empty:
                return FAILURE
            if destination is not None and destination.info.type != STRING and \
                    value.is_string:
                converter = destination.info.converter()
                if converter is None:
                    value = bb.empty()
                else:
                    try:
                        value = converter(str(value.value))
                    except Conversion as error:
                        raise self._error(f"Can't convert string [{value.value}] to type "
                                          f"[{destination.info.type}]: {error}") from None
            board.set(key, value, ANY)
        except (bb.BlackboardError, Conversion) as error:
            raise self._error(str(error)) from None
        return SUCCESS


class UnsetBlackboard(Leaf):
    __slots__ = ()
    PORTS = (input_port("key", STRING),)

    def tick(self) -> Status:
        try:
            key = str(self.get_input("key", STRING))
        except PortError:
            raise self._error("missing input port [key]") from None
        self.blackboard.unset(key)
        return SUCCESS


class WasEntryUpdated(Leaf):
    """BT.CPP's `WasEntryUpdated`: SUCCESS when `entry` was written since last ticked."""

    __slots__ = ("key", "sequence")
    PORTS = (input_port("entry", ANY),)

    def setup(self) -> None:
        text = self.inputs.get("entry", "")
        if not text:
            raise _load_error(self, f"Missing port 'entry' in {self.spec.label}")
        self.key = blackboard_key(text) or text
        self.sequence = 0

    def tick(self) -> Status:
        entry = self.blackboard.entry(self.key)
        if entry is None:
            return FAILURE
        previous, self.sequence = self.sequence, entry.sequence
        return SUCCESS if previous != entry.sequence else FAILURE


CONTROLS: dict[str, type[Node]] = {
    "Sequence": Sequence, "Fallback": Fallback, "SequenceWithMemory": SequenceWithMemory,
    "ReactiveSequence": ReactiveSequence, "ReactiveFallback": ReactiveFallback,
    "Parallel": Parallel, "ParallelAll": ParallelAll, "IfThenElse": IfThenElse,
    "WhileDoElse": WhileDoElse, **{f"Switch{k}": _switch(k) for k in range(2, 7)},
    "Inverter": Inverter, "ForceSuccess": ForceSuccess, "ForceFailure": ForceFailure,
    "Repeat": Repeat, "RetryUntilSuccessful": RetryUntilSuccessful,
    "KeepRunningUntilFailure": KeepRunningUntilFailure, "Timeout": Timeout, "Delay": Delay,
    "RunOnce": RunOnce, "Precondition": Precondition, "LoopInt": _loop("int", "LoopInt"),
    "LoopDouble": _loop(DOUBLE, "LoopDouble"), "LoopString": _loop(STRING, "LoopString"),
    "LoopBool": _loop("bool", "LoopBool"), "SkipUnlessUpdated": EntryUpdated,
    "WaitValueUpdate": WaitValueUpdate,
}
"""Every built-in control and decorator of BT.CPP 4.8 (SubTree aside), by tag."""
BUILTIN_LEAVES: dict[str, type[Leaf]] = {
    "AlwaysSuccess": AlwaysSuccess, "AlwaysFailure": AlwaysFailure, "Sleep": Sleep,
    "Script": Script, "ScriptCondition": ScriptCondition, "SetBlackboard": SetBlackboard,
    "UnsetBlackboard": UnsetBlackboard, "WasEntryUpdated": WasEntryUpdated,
}
LEAVES: dict[type, type[Leaf]] = {Condition: ConditionLeaf, Action: ActionLeaf,
                                  StatefulAction: StatefulLeaf}
