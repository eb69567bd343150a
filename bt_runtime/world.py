"""The world protocol: what a world provides, the loop that ticks a tree in it, the record.

A *world* is what the engine ticks a tree in (DESIGN.md §9): GoBot's room, NAO's session,
the model's MDP, a table of scripted states, or a user's own robot.  It is a subclass of
`World` that provides, as BehaviorTree.CPP's `BehaviorTreeFactory` and gymnasium's `Env` do:

- `registration()`: the leaves it binds, by what they stand for, as conditions or as
  actions (a `Registration`, the world's factory).  A leaf matches a registered name by its
  `name` attribute (a PPDDL form such as `(infant-activity moving-toward)`) or by its model
  ID (`InfantActivity_MovingToward`, or the registered name itself).  A condition is a
  callable `check(leaf) -> bool`; an action is BT.CPP's StatefulActionNode: `on_start(leaf)`
  when ticked while idle, `on_running(leaf)` while RUNNING, `on_halted(leaf)` when halted
  (the world sees the halt).
- `observe()`: the atoms true now (PPDDL form, sorted), as the robot's sensing reports them.
- `advance(period)`: move on by one tick of `period` seconds (the engine's simulated
  clock); False once the world is over.
- `state()`: the world's continuous state this tick, JSON-ready (positions, what acts),
  recorded with each step; `header()`: the world's parameters, for the log's header.
- `bound(names)`: told, before the first tick, which registered names the tree uses.

`bind(tree, registration)` resolves every leaf of a tree: its kind from the tree's
`<TreeNodesModel>` where the file declares it, otherwise from the registration (a leaf that
neither knows is an error naming it and its line, as BT.CPP refuses an unregistered node;
never silently an action).  `simulate(tree, world)` binds and ticks until the world is over,
one `Step` per tick.  This module knows no world: `bt_runtime.mocks` holds the bundled ones.
All randomness of a world comes from the one `numpy.random.Generator` it was given.

A world of one's own needs nothing else of btsynth: this module exports the statuses an
action returns (`SUCCESS`, `FAILURE`, `RUNNING`), `Leaf` (what a callable is given), and
`Parameters` (what its constructor is given); docs/examples/turn_taking is one, whole.
"""

from __future__ import annotations

import re
from abc import ABC, abstractmethod
from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import ClassVar

import numpy as np

from bt_runtime.engine import (
    BUILTINS,
    IDLE,
    Action,
    Engine,
    LoadError,
    Registry,
    StatefulAction,
    TickRecord,
)
from bt_runtime.engine import FAILURE as FAILURE
from bt_runtime.engine import RUNNING as RUNNING
from bt_runtime.engine import SUCCESS as SUCCESS
from bt_runtime.engine import Leaf as Leaf
from bt_runtime.engine import Status as Status
from bt_runtime.limits import LIMITS as LIMITS
from bt_runtime.limits import MAX_KEPT_STEPS as MAX_KEPT_STEPS
from bt_runtime.limits import Limits as Limits
from bt_runtime.parameters import Parameters as Parameters
from bt_runtime.spec import Node, Tree, model_id


Check = Callable[[Leaf], bool]
Start = Callable[[Leaf], Status]
Halted = Callable[[Leaf], None]


def name_key(text: str) -> str:
    """How leaf names are compared: case-folded words, parentheses and spacing ignored."""
    return " ".join(re.sub(r"[()]", " ", text).split()).casefold()


@dataclass(frozen=True, slots=True)
class Bound:
    """What one registered name is: a condition or an action, and its callables."""

    name: str  # as registered (the PPDDL form, or a model ID)
    check: Check | None = None
    action: Action | StatefulAction | None = None

    @property
    def kind(self) -> str:
        return "Condition" if self.check is not None else "Action"


@dataclass
class Registration:
    """The leaves a world binds, by name, as BT.CPP's factory registers node types.

    `condition(name, check)` and `action(name, on_start, on_running, on_halted)` register
    one name.  A world that replays recorded states (the table world) may also bind leaves
    it has no name for: `any_condition(check, predicates)` binds a leaf the tree declares a
    condition, or whose name reads as an atom of one of `predicates`; `any_action(...)`
    binds every other leaf as an action.
    """

    _by_key: dict[str, Bound] = field(default_factory=dict)
    _by_id: dict[str, Bound] = field(default_factory=dict)
    _any_check: Check | None = None
    _predicates: frozenset[str] = frozenset()
    _any_action: StatefulAction | None = None

    def condition(self, name: str, check: Check) -> Registration:
        return self._add(Bound(name, check=check))

    def action(self, name: str, on_start: Start, on_running: Start,
               on_halted: Halted | None = None) -> Registration:
        return self._add(Bound(name, action=StatefulAction(on_start, on_running, on_halted)))

    def sync_action(self, name: str, tick: Start) -> Registration:
        """An action that finishes within its tick (BT.CPP's SyncActionNode): `tick(leaf)`
        returns SUCCESS or FAILURE, never RUNNING."""
        return self._add(Bound(name, action=Action(tick)))

    def any_condition(self, check: Check, predicates: Iterable[str] = ()) -> Registration:
        self._any_check = check
        self._predicates = frozenset(name_key(p) for p in predicates)
        return self

    def any_action(self, on_start: Start, on_running: Start,
                   on_halted: Halted | None = None) -> Registration:
        self._any_action = StatefulAction(on_start, on_running, on_halted)
        return self

    def _add(self, bound: Bound) -> Registration:
        key = name_key(bound.name)
        if key in self._by_key:
            raise LoadError(f"the world registers '{bound.name}' twice")
        self._by_key[key] = bound
        self._by_id.setdefault(model_id(bound.name), bound)
        return self

    def conditions(self) -> tuple[str, ...]:
        """The names registered as conditions, in registration order."""
        return tuple(b.name for b in self._by_key.values() if b.check is not None)

    def actions(self) -> tuple[str, ...]:
        """The names registered as actions, in registration order."""
        return tuple(b.name for b in self._by_key.values() if b.action is not None)

    def find(self, name: str, tag: str) -> Bound | None:
        """The registered name a leaf matches: by its name, else by its model ID."""
        for text in (name, tag):
            if text:
                found = self._by_key.get(name_key(text))
                if found is not None:
                    return found
        return self._by_id.get(tag)

    def fallback(self, name: str, tag: str, declared: str | None) -> Bound | None:
        """What binds a leaf no registered name matches (None: nothing does)."""
        reads_as_atom = name_key(name or tag).split(" ", 1)[0] in self._predicates
        if self._any_check is not None and (declared == "Condition" or
                                            declared is None and reads_as_atom):
            return Bound("", check=self._any_check)
        if self._any_action is not None and declared in (None, "Action"):
            return Bound("", action=self._any_action)
        return None


class World(ABC):
    """A world a tree runs in (see the module docstring for the protocol).

    A world of one's own that `btsynth simulate` and `btsynth study` build by name
    (`package.module:Name`, or a `btsynth.worlds` entry point) also has:

    - `defaults`: the TOML text of its documented parameters (every number with its
      source); a user's `--world FILE` is merged over it (`bt_runtime.parameters`);
    - a constructor `Name(parameters, rng, person)`: the world of one run, its randomness
      all from `rng`, with `person` the simulated person in it (None: drawn from `rng`);
    - `draw_person(parameters, rng)`: a person of the world's population (a study's
      participant), JSON-ready, drawn from `rng` alone;
    - `measures(steps)`: what a study measures in a run (by name, numbers), from the run's
      steps and the world's own state.
    """

    defaults: ClassVar[str] = ""

    @classmethod
    def draw_person(cls, parameters: Parameters, rng: np.random.Generator
                    ) -> Mapping[str, object]:
        """A person of this world's population (none by default)."""
        return {}

    def measures(self, steps: Sequence[Step]) -> Mapping[str, float]:
        """The measures of a run of this world (none by default)."""
        return {}

    @abstractmethod
    def registration(self) -> Registration:
        """The leaves this world binds, as conditions and actions."""

    @abstractmethod
    def observe(self) -> tuple[str, ...]:
        """The atoms true now, in PPDDL form, sorted."""

    @abstractmethod
    def advance(self, period: float) -> bool:
        """Move on by one tick of `period` seconds; False when the world is over."""

    def state(self) -> Mapping[str, object] | None:
        """This tick's continuous state, JSON-ready; None for a world that has none."""
        return None

    def header(self) -> Mapping[str, object]:
        """The world's parameters, as the log's header records them."""
        return {}

    def bound(self, names: frozenset[str]) -> None:
        """Told which registered names the tree uses, before the first tick."""


@dataclass(frozen=True, slots=True)
class Step:
    """One tick of a tree in a world: what was true, what the robot did, what came of it."""

    tick: int
    time: float
    true_atoms: tuple[str, ...]
    actions: tuple[str, ...]  # the action leaves ticked, by name (model ID when unnamed)
    status: Status
    record: TickRecord
    state: Mapping[str, object] | None = None  # the world's `state()` this tick

    def as_json(self) -> dict[str, object]:
        data: dict[str, object] = {
            "tick": self.tick, "time": round(self.time, 6), "true_atoms": list(self.true_atoms),
            "actions": list(self.actions), "status": str(self.status)}
        if self.state is not None:
            data.update(self.state)
        return data


def bind(tree: Tree, registration: Registration, path: str = "") -> tuple[Tree, Registry,
                                                                          frozenset[str]]:
    """Resolve every leaf of `tree` against a world's registration.

    Returns the tree with each leaf's kind as BT.CPP would know it (declared in the file's
    `<TreeNodesModel>`, else registered by the world), the engine's bindings by model ID,
    and the registered names the tree uses.  A leaf the world does not know, or whose
    declared kind differs from the registered one, is a `LoadError` naming it and its line.
    """
    guessed = set(tree.guessed)
    per_tag: dict[str, dict[str, Bound]] = {}
    kinds: dict[str, str] = {}
    used: set[str] = set()
    for _, root in tree.trees:
        for node in root.walk():
            if not node.is_leaf or node.tag in BUILTINS or node.tag == "Sleep":
                continue
            undeclared = node.tag in guessed or node.kind not in ("Action", "Condition")
            declared = None if undeclared else node.kind
            found = registration.find(node.name, node.tag)
            bound = found or registration.fallback(node.name, node.tag, declared)
            if bound is None:
                raise LoadError(_unknown(node, registration, declared), path, node.line)
            if declared is not None and declared != bound.kind:
                raise LoadError(
                    f"leaf '{node.tag}'{_named(node)} is declared {_a(declared)} in the "
                    f"tree's TreeNodesModel, but the world binds {bound.name} as "
                    f"{_a(bound.kind)}", path, node.line)
            if kinds.setdefault(node.tag, bound.kind) != bound.kind:
                raise LoadError(f"leaves '{node.tag}' stand for both a condition and an "
                                "action: give them different model IDs", path, node.line)
            per_tag.setdefault(node.tag, {})[node.name] = bound
            if found is not None:
                used.add(found.name)
    registry = Registry()
    for tag, by_name in per_tag.items():
        if kinds[tag] == "Condition":
            registry.condition(tag, _dispatch_check(by_name))
        else:
            registry.bindings[tag] = _dispatch_action(by_name)
    return _with_kinds(tree, kinds), registry, frozenset(used)


def _dispatch_check(by_name: Mapping[str, Bound]) -> Check:
    checks = {name: b.check for name, b in by_name.items() if b.check is not None}
    if len(set(map(id, checks.values()))) == 1:
        return next(iter(checks.values()))
    return lambda leaf: checks[leaf.spec.name](leaf)


def _dispatch_action(by_name: Mapping[str, Bound]) -> Action | StatefulAction:
    bindings = {name: b.action for name, b in by_name.items() if b.action is not None}
    if len(set(map(id, bindings.values()))) == 1:
        return next(iter(bindings.values()))
    if any(isinstance(a, Action) for a in bindings.values()):
        raise LoadError(f"leaves of one model ID stand for different actions "
                        f"({', '.join(sorted(bindings))}): give them model IDs of their own")
    actions = {name: a for name, a in bindings.items() if isinstance(a, StatefulAction)}

    def halted(leaf: Leaf) -> None:
        on_halted = actions[leaf.spec.name].on_halted
        if on_halted is not None:
            on_halted(leaf)

    return StatefulAction(lambda leaf: actions[leaf.spec.name].on_start(leaf),
                          lambda leaf: actions[leaf.spec.name].on_running(leaf), halted)


def _with_kinds(tree: Tree, kinds: Mapping[str, str]) -> Tree:
    if not tree.guessed:
        return tree

    def fixed(node: Node) -> Node:
        kind = kinds.get(node.tag, node.kind) if node.is_leaf else node.kind
        return replace(node, kind=kind, children=tuple(fixed(c) for c in node.children))

    models = tuple(sorted({(tag, kinds.get(tag, kind)) for tag, kind in tree.models}))
    return replace(tree, trees=tuple((i, fixed(n)) for i, n in tree.trees), models=models,
                   guessed=())


def _unknown(node: Node, registration: Registration, declared: str | None) -> str:
    def listed(names: Iterable[str]) -> str:
        names = list(names)
        return ", ".join(names[:12]) + (f" and {len(names) - 12} more" if len(names) > 12
                                        else "") if names else "none"
    said = f"{_a(declared)} " if declared else ""
    return (f"{said}leaf '{node.tag}'{_named(node)} is not registered by this world: it binds "
            f"the conditions {listed(registration.conditions())} and the actions "
            f"{listed(registration.actions())} (by name or model ID; map other names "
            "with --labels)")


def _named(node: Node) -> str:
    return f" ('{node.name}')" if node.name else ""


def _a(kind: str) -> str:
    return "an Action" if kind == "Action" else "a Condition"


def simulate(tree: Tree, world: World, *, hz: float = 10.0, max_ticks: int | None = None,
             until_done: bool = False, record: bool = True, path: str = "",
             registration: Registration | None = None, limits: Limits = LIMITS
             ) -> tuple[list[Step], Engine]:
    """Bind `tree` in `world`, tick it until the world is over (or `max_ticks`, or with
    `until_done` until the tree finishes), then halt it.  Without `record` no step is kept
    and no trace is made (a study's lean run).  `registration` replaces the world's own
    (a robot with leaves of its own besides the world's: the world's, extended)."""
    engine = start(tree, world, hz=hz, path=path, trace=record, registration=registration,
                   limits=limits)
    return run(engine, world, max_ticks=max_ticks, until_done=until_done,
               record=record, limits=limits), engine


def start(tree: Tree, world: World, *, hz: float = 10.0, path: str = "",
          trace: bool = True, registration: Registration | None = None,
          limits: Limits = LIMITS) -> Engine:
    """An engine running `tree`, bound to `world`'s registration (not yet ticked), within
    `limits`' nodes and node ticks per tick."""
    resolved, registry, used = bind(tree, registration or world.registration(), path)
    world.bound(used)
    return Engine(resolved, registry, hz=hz, path=path, trace=trace, max_nodes=limits.nodes,
                  max_ticks_per_tick=limits.ticks_per_tick)


def idle(world: World, hz: float = 10.0, max_ticks: int | None = None) -> list[Step]:
    """Run `world` with no tree (a robot present and inactive: a study's control) until it
    is over, one `Step` per tick with no action and the status IDLE."""
    steps: list[Step] = []
    period, running = 1.0 / hz, True
    while running and (max_ticks is None or len(steps) < max_ticks):
        atoms, tick = world.observe(), len(steps)
        steps.append(Step(tick, tick * period, atoms, (), IDLE,
                          TickRecord(tick, tick * period, IDLE, ()), world.state()))
        running = world.advance(period)
    return steps


def run(engine: Engine, world: World, *, max_ticks: int | None = None,
        until_done: bool = False, record: bool = True, limits: Limits = LIMITS
        ) -> list[Step]:
    """Tick an engine bound to `world` (by `start`) until the world is over, as
    `simulate` does; the engine's `last` is the root's status at the last tick.  More
    than `limits.steps` recorded steps is refused (`steps` streams them instead)."""
    kept: list[Step] = []
    for step in steps(engine, world, max_ticks=max_ticks, until_done=until_done,
                      record=record):
        if record:
            if len(kept) >= limits.steps:
                raise LoadError(f"the run passed {limits.steps:,} ticks, the most a run keeps "
                                "in memory (about 1-4 KB each; --max-steps lifts the limit); "
                                "run a shorter one (its duration, --hz, episodes or "
                                "horizon)", engine.path)
            kept.append(step)
    return kept


def steps(engine: Engine, world: World, *, max_ticks: int | None = None,
          until_done: bool = False, record: bool = True) -> Iterator[Step]:
    """`run`, one step at a time, none kept: a run of any length in bounded memory (the
    table world's `simulate` writes its log as the steps come).  Without `record` the
    steps carry no atoms, actions or trace.  The tree is halted at the end."""
    ticks = 0
    try:
        while max_ticks is None or ticks < max_ticks:
            atoms = world.observe() if record else ()
            status = engine.tick()
            ticks += 1
            if record:
                actions = tuple(dict.fromkeys(leaf.name or leaf.model_id  # what the robot
                                              for leaf in engine.ticked_actions()  # did: not
                                              if leaf.model_id not in BUILTINS))  # BT.CPP's
                yield Step(engine.ticks - 1, engine.now - engine.period, atoms, actions,
                           status, engine.record(status), world.state())
            else:
                yield Step(engine.ticks - 1, 0.0, (), (), status, _NO_RECORD)
            if until_done and status is not RUNNING or not world.advance(engine.period):
                break
    finally:
        engine.halt()


_NO_RECORD = TickRecord(0, 0.0, IDLE, ())


def planned_ticks(seconds: float, hz: float, what: str = "the run",
                  limit: int = MAX_KEPT_STEPS) -> int:
    """The ticks of a run of `seconds` at `hz`, refused before it starts when a run would
    keep more than `limit` steps in memory."""
    ticks = seconds * hz
    if not ticks <= limit:  # nan too
        raise LoadError(f"{what} of {seconds:g} s at {hz:g} Hz is {ticks:,.0f} ticks, more "
                        f"than the {limit:,} a run keeps in memory (about 1-4 KB each; "
                        "--max-steps lifts the limit); run a shorter one, or at a lower "
                        "--hz")
    return max(1, round(ticks))
