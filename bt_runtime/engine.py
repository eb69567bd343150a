"""Tick a behavior tree exactly as BehaviorTree.CPP 4.8 does.

`Engine(tree, registry)` builds the runtime nodes of `bt_runtime.nodes` from a
`spec.Tree`, as BT.CPP's `BehaviorTreeFactory::createTree` does: every node type checked
(BT.CPP's built-ins, the leaves bound in `registry`), every port checked against what the
node provides and its literal converted, the blackboard entries its `{key}` ports name
created with their types, each SubTree given a blackboard of its own (remapped ports,
`_autoremap`, literals), and every script parsed.  `Engine.tick()` ticks the root once,
as BT.CPP's `Tree::tickOnce()` does (`exactly_once=True` is `tickExactlyOnce()`).

Timers (`Timeout`, `Delay`, `Sleep`) run on a simulated clock that advances by one
period per tick (10 Hz by default, GoBot's sensing rate); see `Engine.schedule`.  Every
tick is traced: the status each node returned, in call order, and each halt.
References: Colledanchise & Ögren, *Behavior Trees in Robotics and AI* (2018), ch. 1;
BehaviorTree.CPP 4.8, `xml_parsing.cpp` and `bt_factory.cpp`, its documentation's
"Sequences", "Fallbacks", "Blackboard and ports" and "Remapping ports".
"""

from __future__ import annotations

import heapq
import sys
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field, replace

from bt_runtime import blackboard as bb
from bt_runtime import script
from bt_runtime.blackboard import ANY_TYPE, Blackboard, BlackboardError, Conversion, TypeInfo
from bt_runtime.controls import CONTROLS, Control
from bt_runtime.decorators import DECORATORS, Decorator, SubTree
from bt_runtime.leaves import BUILTIN_LEAVES, LEAVES
from bt_runtime.leaves import Action as Action
from bt_runtime.leaves import ActionLeaf as ActionLeaf
from bt_runtime.leaves import Binding as Binding
from bt_runtime.leaves import Condition as Condition
from bt_runtime.leaves import Leaf as Leaf
from bt_runtime.leaves import StatefulAction as StatefulAction
from bt_runtime.leaves import StatefulLeaf as StatefulLeaf
from bt_runtime.nodes import Event as Event
from bt_runtime.nodes import LoadError as LoadError
from bt_runtime.nodes import Node, blackboard_key, remapped_key
from bt_runtime.nodes import PortSpec as PortSpec
from bt_runtime.nodes import TickError as TickError
from bt_runtime.spec import FAILURE as FAILURE
from bt_runtime.spec import IDLE as IDLE
from bt_runtime.limits import MAX_NODES, MAX_TICKS_PER_TICK
from bt_runtime.spec import (MAX_DEPTH, POST_CONDITIONS, PRE_CONDITIONS, Element, Port, Tree,
                             entry_ports)
from bt_runtime.spec import RUNNING as RUNNING
from bt_runtime.spec import SKIPPED as SKIPPED
from bt_runtime.spec import SUCCESS as SUCCESS
from bt_runtime.spec import Node as Spec
from bt_runtime.spec import Status as Status

BUILTINS = frozenset(BUILTIN_LEAVES)
NODES = {**CONTROLS, **DECORATORS}
"""The leaves BT.CPP 4.8 has built in (a world does not bind them)."""
_RESERVED = frozenset({"name", "ID", "_autoremap", *PRE_CONDITIONS, *POST_CONDITIONS})
# C++ types a TreeNodesModel may name, and how btsynth reads them
_TYPES = {"int": "int", "unsigned": "unsigned int", "unsigned int": "unsigned int",
          "long": "long", "int64_t": "long", "double": bb.DOUBLE, "float": bb.DOUBLE,
          "bool": "bool", "std::string": bb.STRING, "string": bb.STRING,
          "BT::NodeStatus": bb.STATUS, "NodeStatus": bb.STATUS}


@dataclass
class Registry:
    """Leaf model IDs bound to callables, and the enums scripts may name (a world's
    `registerScriptingEnum`); BT.CPP's built-in leaves need no binding."""

    bindings: dict[str, Binding] = field(default_factory=dict)
    enums: dict[str, int] = field(default_factory=dict)

    def condition(self, model_id: str, check: Callable[[Leaf], bool | Status], *,
                  ports: tuple[PortSpec, ...] | None = None) -> Registry:
        self.bindings[model_id] = Condition(check, ports)
        return self

    def action(self, model_id: str, tick: Callable[[Leaf], Status], *,
               ports: tuple[PortSpec, ...] | None = None) -> Registry:
        self.bindings[model_id] = Action(tick, ports)
        return self

    def stateful_action(self, model_id: str, on_start: Callable[[Leaf], Status],
                        on_running: Callable[[Leaf], Status],
                        on_halted: Callable[[Leaf], None] | None = None, *,
                        ports: tuple[PortSpec, ...] | None = None) -> Registry:
        self.bindings[model_id] = StatefulAction(on_start, on_running, on_halted, ports)
        return self

    def enum(self, name: str, value: int) -> Registry:
        self.enums[name] = value
        return self

    def get(self, model_id: str) -> Binding | None:
        return self.bindings.get(model_id)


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
                 path: str = "", trace: bool = True, max_nodes: int = MAX_NODES,
                 max_ticks_per_tick: int = MAX_TICKS_PER_TICK) -> None:
        if not 0 < hz < float("inf"):
            raise LoadError(f"the tick rate must be a finite number above 0, not {hz}", path)
        self.max_nodes, self.max_ticks_per_tick = max_nodes, max_ticks_per_tick
        self.budget = max_ticks_per_tick  # node ticks left in this tick (Node.execute)
        self.path, self.period = path, 1.0 / hz
        self.ticks = 0
        self.last: Status = IDLE  # the root's status at the last tick
        self.wake_up = False
        self._timers: dict[int, Callable[[], None]] = {}  # pending timers by id
        self._deadlines: list[tuple[float, int]] = []  # a heap of (deadline, id)
        self._timer_ids = 0
        self.events: list[Event] | None = [] if trace else None
        self.nodes: list[Node] = []
        self.enums = dict(registry.enums)
        self.blackboard = Blackboard()
        self._tree = tree
        self._trees = dict(tree.trees)
        self._entries: dict[str, Element] | None = None
        self._registry = registry
        self.root = self._build(self._trees[tree.main], 0, (tree.main,), self.blackboard)

    @property
    def now(self) -> float:
        return self.ticks * self.period

    def tick(self, *, exactly_once: bool = False) -> Status:
        """Tick the root once (again at once while a node asks to be woken up, unless
        `exactly_once`), advance the clock, and return the root's status."""
        if self.events is not None:
            self.events.clear()
        self.budget = self.max_ticks_per_tick
        self._fire_timers()
        status = self.root.execute()
        while not exactly_once and status is RUNNING and self.wake_up:
            self.wake_up = False
            status = self.root.execute()
        if status is SUCCESS or status is FAILURE:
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
        """Halt the whole tree, as BT.CPP's `Tree::haltTree()`: the root, then every node
        in tick order (each `_onHalted` runs), then the root made IDLE."""
        if self.events is not None:
            self.events.clear()
        for node in [self.root, *self.nodes]:
            if node.status is RUNNING and self.events is not None:
                self.events.append((node.uid, None))
            node.halt_node()
        self.root.status = IDLE

    def ticked_actions(self) -> list[Leaf]:
        """The action leaves ticked during the last tick, in order."""
        nodes = self.nodes
        return [node for uid, status in self.events or () if status is not None
                for node in (nodes[uid],) if isinstance(node, (ActionLeaf, StatefulLeaf))]

    # ------------------------------------------------------------ building

    def _error(self, spec: Spec, message: str) -> LoadError:
        return LoadError(message, self.path, spec.line)

    def _build(self, spec: Spec, depth: int, stack: tuple[str, ...], board: Blackboard
               ) -> Node:
        uid = len(self.nodes)
        if uid >= self.max_nodes:
            raise self._error(spec, f"the tree has more than {self.max_nodes:,} nodes with "
                              "its SubTrees expanded (each SubTree is a copy of its tree; "
                              "--max-nodes lifts the limit); SubTrees that each use another "
                              "twice double the tree at every level: use each fewer times, "
                              "or write the repeated part once")
        if depth > MAX_DEPTH:
            raise self._error(spec, f"the tree nests more than {MAX_DEPTH} levels deep with "
                              f"its SubTrees expanded (through {' → '.join(stack[:3])}"
                              f"{' → …' if len(stack) > 3 else ''} → {stack[-1]}, "
                              f"{len(stack) - 1:,} SubTrees deep)")
        self.nodes.append(None)  # type: ignore[arg-type]  # reserve the depth-first number
        if spec.kind == "SubTree":
            node: Node = self._subtree(spec, uid, depth, stack, board)
            self.nodes[uid] = node
            return node
        if spec.is_leaf:
            node = self._leaf(spec, uid, depth, board)
        else:
            node = self._inner(spec, uid, depth, board)
        self._configure(node, spec)
        self.nodes[uid] = node
        node.setup()
        node.children.extend(self._build(c, depth + 1, stack, board) for c in spec.children)
        return node

    def _ports(self, ident: str) -> tuple[Port, ...] | None:
        """The ports the file's TreeNodesModel declares for `ident` (None: no entry), from
        an index made once: a file may define thousands of trees."""
        if self._entries is None:
            self._entries = self._tree.entries()
        entry = self._entries.get(ident)
        return None if entry is None else entry_ports(entry)

    def _inner(self, spec: Spec, uid: int, depth: int, board: Blackboard) -> Node:
        """A control or decorator node: one of BT.CPP's built-ins, with its children."""
        kind = NODES.get(spec.tag)
        if kind is None:
            raise self._error(spec, f"{spec.tag} is not a registered node (this runtime "
                              f"runs BT.CPP's built-ins: {', '.join(sorted(NODES))}, "
                              "SubTree, and the leaves a world binds)")
        _count_children(self, spec, issubclass(kind, Decorator))
        return kind(spec, uid, depth, self, [], board)

    def _leaf(self, spec: Spec, uid: int, depth: int, board: Blackboard) -> Node:
        builtin = BUILTIN_LEAVES.get(spec.tag)
        if builtin is not None:
            return builtin(spec, uid, depth, self, [], board)
        binding = self._registry.get(spec.tag)
        if binding is None:
            named = f" ('{spec.name}')" if spec.name else ""
            raise self._error(spec, f"leaf '{spec.tag}'{named} is not registered: bind it to "
                              "a callable")
        if spec.kind in ("Action", "Condition") and \
                isinstance(binding, Condition) != (spec.kind == "Condition"):
            declared = "an Action" if spec.kind == "Action" else "a Condition"
            bound = "a condition" if isinstance(binding, Condition) else "an action"
            raise self._error(spec, f"leaf '{spec.tag}' is {declared}, but it is bound to "
                              f"{bound}")
        leaf = LEAVES[type(binding)](spec, uid, depth, self, [], board, binding)
        model = self._ports(spec.tag)
        provided = binding.ports if model is None else tuple(
            PortSpec(p.name, p.direction, _TYPES.get(p.type, ANY_TYPE), p.default)
            for p in model)
        leaf.manifest = None if provided is None else {p.name: p for p in provided}
        return leaf

    def _configure(self, node: Node, spec: Spec) -> None:
        """BT.CPP's `createNodeFromXML`: ports checked and remapped, entries created,
        defaults filled in, pre- and post-condition scripts parsed."""
        manifest, board = node.manifest, node.blackboard
        for name, text in spec.attributes:
            if not _port_name(name):
                continue
            port = manifest.get(name) if manifest is not None else PortSpec(name, "inout")
            if port is None:
                raise self._error(spec, f"a port with name [{name}] is found in the XML "
                                  f"(<{spec.tag}>, line {spec.line}) but not in the "
                                  "providedPorts() of its registered node type.")
            if TypeInfo(port.type).converter() is not None and not _braced(text):
                try:
                    bb.from_string(text, port.type)
                except Conversion:
                    raise self._error(spec, f'The port with name "{name}" and value "{text}" '
                                      f"can not be converted to {port.type}") from None
            key = remapped_key(name, text)
            if key is not None:
                self._entry(spec, board, key, port)
            if port.direction != "output":
                node.inputs[name] = text
            if port.direction != "input":
                node.outputs[name] = text
        for port in (manifest or {}).values():
            if port.default is None or port.default == "":
                continue
            if port.direction != "output" and port.name not in node.inputs:
                node.inputs[port.name] = port.default
            if port.direction != "input" and port.name not in node.outputs and \
                    blackboard_key(port.default) is not None:
                node.outputs[port.name] = port.default
        attributes = dict(spec.attributes)
        node.pre = tuple((name, self._script(spec, name, attributes[name]))
                         for name in PRE_CONDITIONS if name in attributes)
        node.post = {name: self._script(spec, name, attributes[name])
                     for name in POST_CONDITIONS if name in attributes}

    def _entry(self, spec: Spec, board: Blackboard, key: str, port: PortSpec) -> None:
        """Create the entry a port names, with its type; refuse a clash of types."""
        existing = board.entry(key)
        try:
            if existing is None:
                board.create(key, TypeInfo(port.type))
            elif existing.info.strongly_typed and TypeInfo(port.type).strongly_typed and \
                    existing.info.type != port.type and existing.info.type != bb.STRING:
                raise self._error(spec, "The creation of the tree failed because the port "
                                  f"[{key}] was initially created with type "
                                  f"[{existing.info.type}] and, later type [{port.type}] was "
                                  "used somewhere else.")
        except BlackboardError as error:
            raise self._error(spec, str(error)) from None

    def _script(self, spec: Spec, where: str, text: str) -> script.Script:
        shown = text if len(text) <= 80 else text[:77] + "…"  # a script may be pages long
        try:
            return script.parse(text)
        except script.ScriptError as error:
            raise self._error(spec, f"{spec.tag} '{spec.label}': the script {where}=\"{shown}\" "
                              f"does not parse: {error.message} (column {error.column})"
                              ) from None
        except RecursionError:  # a parser that recurses per parenthesis, on thousands
            raise self._error(spec, f"{spec.tag} '{spec.label}': the script {where}="
                              f"\"{shown}\" nests too deeply to parse") from None

    def _subtree(self, spec: Spec, uid: int, depth: int, stack: tuple[str, ...],
                 board: Blackboard) -> Node:
        """A SubTree node, and its tree on a blackboard of its own (BT.CPP's
        `recursivelyCreateSubtree`): ports remapped to the parent's entries, literals set,
        the TreeNodesModel's defaults and mandatory ports, `_autoremap`."""
        ident = spec.name
        if ident not in self._trees:
            raise self._error(spec, f"SubTree '{ident}' is not defined in this file or the "
                              "files it includes")
        if ident in stack:
            raise self._error(spec, f"SubTree '{ident}' contains itself "
                              f"({' → '.join(stack + (ident,))})")
        if spec.children:
            raise self._error(spec, "<SubTree> should not have any child")
        node = SubTree(spec, uid, depth, self, [], board)
        attributes = dict(spec.attributes)
        node.inputs = {k: v for k, v in attributes.items() if _port_name(k)}
        node.pre = tuple((name, self._script(spec, name, attributes[name]))
                         for name in PRE_CONDITIONS if name in attributes)
        node.post = {name: self._script(spec, name, attributes[name])
                     for name in POST_CONDITIONS if name in attributes}
        child = Blackboard(parent=board)
        try:
            autoremap = bool(bb.from_string(attributes.get("_autoremap", "false"), "bool"))
        except Conversion:
            raise self._error(spec, f"_autoremap=\"{attributes['_autoremap']}\" is not a "
                              "boolean") from None
        child.autoremap = autoremap
        remapping = dict(node.inputs)
        for port in self._ports(ident) or ():
            if port.name not in remapping and not autoremap:
                if not port.default:
                    raise self._error(spec, f"In the <TreeNodesModel> the <Subtree ID=\"{ident}"
                                      f"\"> is defining a mandatory port called [{port.name}], "
                                      "but you are not remapping it")
                remapping[port.name] = port.default
        for name, text in remapping.items():
            key = blackboard_key(text)
            if key is not None:
                child.remapping[name] = key
            else:
                child.autoremap = False  # BT.CPP: a literal is never autoremapped
                child.set(name, bb.of(text), bb.STRING)
                child.autoremap = autoremap
        self.nodes[uid] = node
        node.setup()
        node.children.append(self._expand(ident, depth, stack, child))
        return node

    def _expand(self, ident: str, depth: int, stack: tuple[str, ...], board: Blackboard
                ) -> Node:
        """The tree a SubTree names, built on the SubTree's blackboard `board`."""
        return self._build(self._trees[ident], depth + 1, stack + (ident,), board)


def _count_children(engine: Engine, spec: Spec, decorator: bool) -> None:
    """BT.CPP's check of a control's or decorator's children, when it loads the file."""
    n = len(spec.children)
    if decorator and n != 1:
        raise engine._error(spec, f"The node '{spec.tag}' must have exactly 1 child")
    if n == 0:
        raise engine._error(spec, f"The node '{spec.tag}' must have 1 or more children")


def check(tree: Tree, path: str = "") -> tuple[tuple[str, int | None], ...]:
    """Refuse, as a located `LoadError`, a tree that BT.CPP's factory would refuse to
    build or that fails at its first tick whatever its leaves do, without a world: a
    control or decorator with the wrong number of children, a port its built-in node
    lacks or whose literal does not convert, a script that does not parse, a SubTree that
    contains itself.  What only a world knows is left to it: a leaf of the user's own
    (any kind, any port) and a custom control or decorator are accepted.

    Every BehaviorTree of the file is checked, each once (a SubTree's tree is not copied
    again: a file whose SubTrees double is checked in its own size).  Returns the SubTrees
    that name a tree the file does not define, with their lines: BT.CPP builds those
    when another file registered with the same factory defines them."""
    return _Structure(tree, path).undefined


class _Structure(Engine):
    """The engine's building, for `check`: leaves bound to stand-ins, each tree built on
    its own (a SubTree's tree stands in as one leaf, after the SubTrees were checked for
    loops), and the nodes' own checks of what their first tick refuses (`Node.verify`)."""

    def __init__(self, tree: Tree, path: str) -> None:
        trees = dict(tree.trees)
        self.undefined = tuple(dict.fromkeys(
            (n.name, n.line) for _, root in tree.trees for n in root.walk()
            if n.kind == "SubTree" and n.name not in trees))
        _refuse_loops(tree, path)
        # An undefined tree stands in as a leaf too, so that its SubTree's ports are checked.
        tree = replace(tree, trees=(*tree.trees, *((i, _STAND_IN) for i in
                                                   dict.fromkeys(i for i, _ in self.undefined))))
        registry = Registry()
        for _, root in tree.trees:
            for spec in root.walk():
                if spec.is_leaf and spec.tag not in BUILTINS:
                    if spec.kind == "Condition":
                        registry.condition(spec.tag, lambda leaf: False)
                    elif spec.tag not in registry.bindings:
                        registry.action(spec.tag, lambda leaf: FAILURE)
        super().__init__(tree, registry, path=path, trace=False, max_nodes=sys.maxsize)
        for ident, definition in tree.trees:
            if ident != tree.main:
                self._build(definition, 0, (ident,), Blackboard())
        for node in self.nodes:
            node.verify()

    def _inner(self, spec: Spec, uid: int, depth: int, board: Blackboard) -> Node:
        if spec.tag in NODES:
            return super()._inner(spec, uid, depth, board)
        decorator = spec.kind == "Decorator"
        _count_children(self, spec, decorator)
        node = (Decorator if decorator else Control)(spec, uid, depth, self, [], board)
        node.manifest = None  # a node of the user's own: its ports are its own
        return node

    def _expand(self, ident: str, depth: int, stack: tuple[str, ...], board: Blackboard
                ) -> Node:
        return self._build(_STAND_IN, depth + 1, stack, board)


_STAND_IN = Spec("AlwaysSuccess", "Action")


def _refuse_loops(tree: Tree, path: str) -> None:
    """Refuse a SubTree that contains itself, through any chain of SubTrees (a depth-first
    search without recursion: a chain may be thousands of SubTrees long)."""
    uses = {ident: [(n.name, n.line) for n in root.walk() if n.kind == "SubTree"]
            for ident, root in tree.trees}
    done: set[str] = set()
    for start in dict.fromkeys((tree.main, *uses)):
        if start in done:
            continue
        chain, todo = [start], [iter(uses[start])]
        while todo:
            step = next(todo[-1], None)
            if step is None:
                done.add(chain.pop())
                todo.pop()
                continue
            name, line = step
            if name in chain:
                names = (*chain[chain.index(name):], name)
                if len(names) > 8:  # a loop through thousands of SubTrees: its ends
                    names = (*names[:3], f"… {len(names) - 5:,} more …", *names[-2:])
                loop = " → ".join(names)
                raise LoadError(f"SubTree '{name}' contains itself ({loop})", path, line)
            if name in uses and name not in done:
                chain.append(name)
                todo.append(iter(uses[name]))


def _port_name(name: str) -> bool:
    """BT.CPP's `IsAllowedPortName`: starts with a letter, and is not reserved."""
    return bool(name) and name[0].isascii() and name[0].isalpha() and name not in _RESERVED


def _braced(text: str) -> bool:
    """BT.CPP's own test, when it checks a port's literal at load: `{…}`, unstripped."""
    return len(text) >= 3 and text[0] == "{" and text[-1] == "}"


def describe(record: TickRecord, nodes: Iterable[Node]) -> list[str]:
    """The trace of one tick, one line per event, indented by depth."""
    by_uid = {node.uid: node for node in nodes}
    lines = []
    for uid, status in record.events:
        node = by_uid[uid]
        what = "halted" if status is None else str(status)
        lines.append(f"{'  ' * node.depth}{node.spec.label}: {what}")
    return lines
