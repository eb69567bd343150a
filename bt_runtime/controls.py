"""BT.CPP 4.8's built-in control nodes: the sequences and fallbacks (with memory and
reactive), Parallel and ParallelAll with their thresholds, IfThenElse, WhileDoElse and
Switch2…6, each with BT.CPP's handling of SKIPPED children and of halting.  References:
BehaviorTree.CPP 4.8, `src/controls/*.cpp`, `controls/switch_node.h`; its documentation's
"Sequences", "Fallbacks" and node reference pages.
"""

from __future__ import annotations

from bt_runtime import blackboard as bb
from bt_runtime.blackboard import STRING
from bt_runtime.nodes import Node, PortError, PortSpec, halt_child, input_port, load_error
from bt_runtime.spec import FAILURE, IDLE, RUNNING, SKIPPED, SUCCESS, Status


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

    def verify(self) -> None:
        for port, never in (("success_count", "succeed"), ("failure_count", "fail")):
            _within(self, port, never)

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


def _within(node: Node, port: str, never: str) -> None:
    """Refuse a literal threshold `port` of a Parallel above its number of children."""
    value, n = node.literal(port, "int"), len(node.children)
    if isinstance(value, int) and n < _count(value, n):
        raise load_error(node, f'{port}="{value}" with {n} '
                         f"{'child' if n == 1 else 'children'}: it can never {never} "
                         "(BT.CPP: Number of children is less than threshold)")


class ParallelAll(Parallel):
    """BT.CPP's `ParallelAll`: tick the unfinished children until every one has finished
    (or was skipped); fail if `max_failures` of them failed (negative: from the end)."""

    __slots__ = ()
    PORTS = (input_port("max_failures", "int", "1"),)

    def verify(self) -> None:
        _within(self, "max_failures", "fail")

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

    def verify(self) -> None:
        _two_or_three(self)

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

    def verify(self) -> None:
        _two_or_three(self)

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

    def verify(self) -> None:
        if len(self.children) != self.cases + 1:
            raise load_error(self, f"{self.cases} cases and the default need "
                             f"{self.cases + 1} children, not {len(self.children)} (BT.CPP: "
                             "Wrong number of children in SwitchNode; must be (num_cases + "
                             "default))")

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


def _two_or_three(node: Node) -> None:
    if len(node.children) not in (2, 3):
        raise load_error(node, f"must have either 2 or 3 children, not {len(node.children)} "
                         "(a condition, then, and optionally else)")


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


CONTROLS: dict[str, type[Node]] = {
    "Sequence": Sequence, "Fallback": Fallback, "SequenceWithMemory": SequenceWithMemory,
    "ReactiveSequence": ReactiveSequence, "ReactiveFallback": ReactiveFallback,
    "Parallel": Parallel, "ParallelAll": ParallelAll, "IfThenElse": IfThenElse,
    "WhileDoElse": WhileDoElse, **{f"Switch{k}": _switch(k) for k in range(2, 7)},
}
"""BT.CPP 4.8's built-in controls, by tag."""
