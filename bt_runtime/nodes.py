"""The runtime node: what every control, decorator and leaf of BehaviorTree.CPP 4.8 shares
(`bt_runtime.controls`, `decorators` and `leaves` hold them).

A runtime node is a `spec.Node` bound to an engine, with a status, its ports (BT.CPP's
`NodeConfig`: the blackboard it sees, its input and output remappings) and, for some, a
memory; runtime nodes are the only mutable objects of the project.  `execute()` is
BT.CPP's `TreeNode::executeTick()`: the pre-conditions (`_failureIf`, `_successIf`,
`_skipIf`, `_while`) may decide the status without ticking; a finished node runs its
post-conditions (`_onSuccess` / `_onFailure`, then `_post`); a SKIPPED node stays IDLE.
`halt_node()` is `haltNode()`: halt, then `_onHalted`.  Halting is BT.CPP's: a parent
halts a child only while it is RUNNING, and halting a control halts its RUNNING
descendants in tick order.  Ports are read and written as BT.CPP's `getInput` and
`setOutput` do, with its messages.  References: BehaviorTree.CPP 4.8, `tree_node.cpp`,
`tree_node.h`; its documentation's "Pre and post conditions" and "Blackboard and ports".
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Protocol

from bt_runtime import blackboard as bb
from bt_runtime import script
from bt_runtime.blackboard import ANY, ANY_TYPE, STRING, Blackboard, Conversion
from bt_runtime.spec import FAILURE, IDLE, RUNNING, SKIPPED, SUCCESS, Status, TreeError
from bt_runtime.spec import Node as Spec


class LoadError(TreeError):
    """A tree that cannot be run: an unbound leaf, an unsupported node, a bad port, a
    script that does not parse (BT.CPP refuses to create the tree)."""


class TickError(TreeError):
    """A node broke BT.CPP's rules while ticking (BT.CPP throws there)."""


class Engine(Protocol):
    """What a node needs of the engine that ticks it (`bt_runtime.engine.Engine`)."""

    events: list[tuple[int, Status | None]] | None
    wake_up: bool
    budget: int  # node ticks left in this tick
    max_ticks_per_tick: int
    enums: dict[str, int]
    path: str

    @property
    def now(self) -> float: ...

    def schedule(self, msec: int, fire: Callable[[], None]) -> int: ...

    def cancel(self, timer: int) -> None: ...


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

    def verify(self) -> None:
        """Refuse, as a `LoadError`, what every tick of this node would refuse whatever
        its children return (a wrong number of them, a literal threshold out of reach):
        BT.CPP throws it at the node's first tick, a check of the file says it at once
        (`bt_runtime.engine.check`; subclasses)."""

    def literal(self, port: str, type: str) -> object | None:
        """The value of `port` when the XML (or its default) writes it as a literal, else
        None (a blackboard entry, known only when the tree runs)."""
        text = self.inputs.get(port)
        if text is None:
            declared = self.manifest.get(port) if self.manifest is not None else None
            text = None if declared is None else declared.default
        if text is None or remapped_key(port, text) is not None:
            return None
        try:
            return bb.from_string(text, type)
        except Conversion:
            return None  # refused when the ports are configured

    @property
    def name(self) -> str:
        return self.spec.name

    # -- ticking

    def execute(self) -> Status:
        """BT.CPP's `executeTick()`, traced in tick order (a node's entry before its
        children's); a tick that passes the engine's budget of node ticks (a loop that
        never yields) is refused."""
        engine = self.engine
        engine.budget -= 1
        if engine.budget < 0:
            raise self._error(f"one tick of the tree ticked its nodes more than "
                              f"{engine.max_ticks_per_tick:,} times ({self.spec.label} "
                              "again and again: a loop that never returns RUNNING, such as "
                              "Repeat num_cycles=\"-1\" around a child that succeeds at "
                              "once); give the loop a count, or a child that runs "
                              "(--max-ticks-per-tick lifts the limit)")
        events = engine.events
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


def completed(status: Status) -> bool:
    return status is SUCCESS or status is FAILURE


def milliseconds(node: Node, port: str, what: str) -> int:
    try:
        value = node.get_input(port, "unsigned int")
    except PortError:
        raise node._error(f"Missing parameter [{port}] in {what}") from None
    assert isinstance(value, int)
    return value


def entry_key(node: Node) -> str:
    """The blackboard key of `node`'s `entry` port (`WasEntryUpdated`, `SkipUnlessUpdated`,
    `WaitValueUpdate`): the `{key}` it names, else its text; a missing port is a load error."""
    text = node.inputs.get("entry", "")
    if not text:
        raise load_error(node, f"Missing port 'entry' in {node.spec.label}")
    return blackboard_key(text) or text


def load_error(node: Node, message: str) -> LoadError:
    return LoadError(f"{node.spec.tag} '{node.spec.label}': {message}", node.engine.path,
                     node.spec.line)


def load_script(node: Node, port: str, missing: str, loaded: script.Script | None
                 ) -> script.Script | None:
    """BT.CPP's `loadExecutor()`: read the code port; parse it when it changed (a load
    error at construction, a tick error later)."""
    try:
        text = str(node.get_input(port, STRING))
    except PortError:
        if loaded is None:
            raise load_error(node, missing) from None
        raise node._error(missing) from None
    if (loaded.text if loaded is not None else "") == text:
        return loaded
    shown = text if len(text) <= 80 else text[:77] + "…"  # a script may be pages long
    try:
        return script.parse(text)
    except (script.ScriptError, RecursionError) as error:
        message = (f"the script '{shown}' does not parse: {error.message} (column "
                   f"{error.column})" if isinstance(error, script.ScriptError) else
                   f"the script '{shown}' nests too deeply to parse")
        if loaded is None:
            raise load_error(node, message) from None
        raise node._error(message) from None
