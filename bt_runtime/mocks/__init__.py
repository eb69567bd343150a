"""Worlds a tree runs in, and the loop that runs it there.

A mock binds the tree's leaves (its `registry`), says what is true now (`observe`), and
moves on by one tick (`advance`, False once it is over).  `simulate` ticks the tree once
per step on the engine's clock and records, per step, the true atoms, the actions ticked
and the root's status.  The table mock replays scripted world states; the kinematic mocks
(GoBot, NAO) plug into the same interface, and a mock with continuous state also has a
`state()`, recorded with each step (after the tree's tick, before the world moves on).
"""

from __future__ import annotations

from typing import Protocol

from bt_runtime.engine import BUILTINS, Engine, Registry
from bt_runtime.spec import Tree
from bt_runtime.world import Step


class Mock(Protocol):
    def registry(self, tree: Tree) -> Registry:
        """Bindings for every leaf of `tree`."""
        ...

    def observe(self) -> tuple[str, ...]:
        """The atoms true now, in PPDDL form, sorted."""
        ...

    def advance(self, period: float) -> bool:
        """Move the world on by one tick of `period` seconds; False when it is over."""
        ...


class ContinuousMock(Mock, Protocol):
    def state(self) -> dict[str, object]:
        """The world's continuous state this tick, JSON-ready (positions, what acts)."""
        ...


def simulate(tree: Tree, mock: Mock, *, hz: float = 10.0, max_ticks: int | None = None,
             path: str = "") -> tuple[list[Step], Engine]:
    """Tick `tree` in `mock` until the mock is over (or `max_ticks`), then halt it."""
    engine = Engine(tree, mock.registry(tree), hz=hz, path=path)
    return run(engine, mock, max_ticks), engine


def run(engine: Engine, mock: Mock, max_ticks: int | None = None) -> list[Step]:
    """Tick an engine bound to `mock` (by `mock.registry`) until the mock is over."""
    steps: list[Step] = []
    state = getattr(mock, "state", None)
    running = True
    while running and (max_ticks is None or len(steps) < max_ticks):
        atoms = mock.observe()
        status = engine.tick()
        actions = tuple(dict.fromkeys(leaf.name or leaf.model_id  # what the robot did:
                                      for leaf in engine.ticked_actions()  # not BT.CPP's
                                      if leaf.model_id not in BUILTINS))  # AlwaysSuccess
        steps.append(Step(engine.ticks - 1, engine.now - engine.period, atoms, actions,
                          status, engine.record(status), state() if state else None))
        running = mock.advance(engine.period)
    engine.halt()
    return steps
