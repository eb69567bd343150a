"""The model mock: a world that samples its successors and rewards from an MDP (DESIGN §9).

A tree compiled from a model, or any tree over its atoms and actions, runs here in the world
the model describes: each tick the tree reads the atoms of the current state, the action it
ticks is taken, and the world draws the next state from that action's distribution with
the one `numpy.random.Generator` it is given.  An episode ends in a state where the task is
over (terminal, dead end), after `horizon` steps, or when the robot stops — ticks no action,
or one that is not available in that state (the robot cannot do it: it does nothing, as
`btsynth diff` values a stopped tree); then the next episode starts from the same state.

The MDP comes as plain arrays and names (`Model`): this package knows no compiler.
"""

from __future__ import annotations

import bisect
from collections.abc import Callable, Iterable
import math
import re
from dataclasses import dataclass, field
from functools import cache

import numpy as np

from bt_runtime.engine import FAILURE, SUCCESS, Leaf, LoadError, Status
from bt_runtime.world import Registration, World


@dataclass(frozen=True)
class Model:
    """An MDP over S states and A actions, as the world needs it.

    `true_atoms[s]`: the atoms true in state s (PPDDL form, static ones included);
    `P[a]`: (indptr (S+1,), indices (nnz,), probabilities (nnz,)) of action a's CSR rows;
    `R` (A, S) float64 expected rewards; `available` (A, S) bool; `over` (S,) bool: the task
    is over (terminal goal state or dead end); `discount` in (0, 1]."""

    atoms: tuple[str, ...]
    actions: tuple[str, ...]
    true_atoms: tuple[tuple[str, ...], ...]
    P: tuple[tuple[np.ndarray, np.ndarray, np.ndarray], ...]
    R: np.ndarray
    available: np.ndarray
    over: np.ndarray
    discount: float


def horizon_for(discount: float, tolerance: float = 1e-6) -> int | None:
    """Steps after which γ^t < `tolerance`: a discounted return cut there misses at most
    `tolerance` × the largest value.  None for a discount of 1 (episodes end by
    themselves on a proper model)."""
    if discount >= 1:
        return None
    return math.ceil(math.log(tolerance) / math.log(discount))


def registration_of(atoms: Iterable[str], actions: Iterable[str],
                    holds: Callable[[Leaf], bool] | None = None,
                    take: Callable[[Leaf], Status] | None = None) -> Registration:
    """A model's leaves as a world registers them: its atoms as conditions, its actions as
    actions (the callables are the world's; without them, a registration that only tells
    kinds, as `btsynth diff --domain` reads a hand-written tree)."""
    check = holds or (lambda leaf: False)
    act = take or (lambda leaf: SUCCESS)
    registration = Registration()
    for atom in atoms:
        registration.condition(atom, check)
    for action in actions:
        registration.action(action, act, act)
    return registration


@cache
def _key(text: str) -> str:
    return "(" + " ".join(re.sub(r"[()]", " ", text).split()).casefold() + ")"


@dataclass
class ModelWorld(World):
    """The world of `model`, from state `start`, for `episodes` episodes of at most
    `horizon` steps (None: until the task is over; `max_steps` guards against a tree that
    never ends it)."""

    model: Model
    start: int
    rng: np.random.Generator
    episodes: int = 1
    horizon: int | None = None
    max_steps: int = 100_000
    progress: Callable[[int, int], None] | None = None  # (episodes done, of all), now and then
    current: int = field(init=False)  # the state now
    episode: int = field(default=0, init=False)
    step: int = field(default=0, init=False)
    returns: list[float] = field(default_factory=list, init=False)
    lengths: list[int] = field(default_factory=list, init=False)
    stopped: int = field(default=0, init=False)  # episodes the robot ended by stopping
    unavailable: int = field(default=0, init=False)  # actions ticked it cannot take there
    _return: float = field(default=0.0, init=False)
    _taken: int | None = field(default=None, init=False)
    _ending: bool = field(default=False, init=False)  # this step shows an episode's end
    _reward: float = field(default=0.0, init=False)
    _keys: list[frozenset[str]] = field(default_factory=list, init=False)
    _actions: dict[str, int] = field(default_factory=dict, init=False)
    _rows: dict[tuple[int, int], tuple[list[int], list[float]]] = field(
        default_factory=dict, init=False)  # (action, state) → successors, cumulative p

    def __post_init__(self) -> None:
        if not 0 <= self.start < len(self.model.true_atoms):
            raise LoadError(f"no state {self.start} in this model")
        self.current = self.start
        self._keys = [frozenset(_key(a) for a in atoms) for atoms in self.model.true_atoms]
        self._actions = {_key(a): i for i, a in enumerate(self.model.actions)}

    # -- the world protocol

    def registration(self) -> Registration:
        """Every atom of the model as a condition, every action as an action (by PPDDL
        form: a leaf's name, else its model ID)."""
        atoms = dict.fromkeys(self.model.atoms)
        atoms.update(dict.fromkeys(a for state in self.model.true_atoms for a in state))
        return registration_of(atoms, self.model.actions, self._holds, self._take)

    def observe(self) -> tuple[str, ...]:
        return tuple(sorted(self.model.true_atoms[self.current]))

    def advance(self, period: float) -> bool:
        """Move to the successor the tree's action drew; end the episode where it ends.

        An episode's last state is logged once more, as a step marked `end` where the world
        takes no action, so that its last transition is in the log (and `fit` joins no two
        episodes); then the next episode starts."""
        if self._ending:
            self._ending, self._taken = False, None
            self.episode += 1
            if self.progress is not None:
                self.progress(self.episode, self.episodes)
            self.current, self.step, self._return = self.start, 0, 0.0
            return self.episode < self.episodes
        taken = self._taken
        self._taken = None
        ended = True
        if taken is not None:
            self._return += self.model.discount ** self.step * self._reward
            self.current = self._successor(taken)
            self.step += 1
            if self.progress is not None and self.step % 10_000 == 0:
                self.progress(self.episode, self.episodes)  # a long episode
            ended = bool(self.model.over[self.current]) or self.step == self.horizon \
                or self.step >= self.max_steps
        elif not self.model.over[self.current]:
            self.stopped += 1  # the robot did nothing where the task goes on
        if ended:
            self.returns.append(self._return)
            self.lengths.append(self.step)
            self._ending = True
        return True

    def state(self) -> dict[str, object]:
        """This tick, for the log: the episode, its step, and the expected reward R(s, a)
        of the action taken (the model's probability-weighted reward, not a sample)."""
        data: dict[str, object] = {
            "episode": self.episode, "step": self.step,
            "expected_reward": self._reward if self._taken is not None else 0.0}
        if self._ending:
            data["end"] = True
        return data

    # -- bindings

    def _holds(self, leaf: Leaf) -> bool:
        return _key(leaf.spec.name or leaf.model_id) in self._keys[self.current]

    def _take(self, leaf: Leaf) -> Status:
        if self._ending:  # between two episodes: nothing the robot does counts
            return SUCCESS
        if self._taken is not None:  # a second action in one tick: the world takes one
            return FAILURE
        a = self._actions[_key(leaf.spec.name or leaf.model_id)]
        if not self.model.available[a, self.current]:
            self.unavailable += 1
            return FAILURE  # the robot cannot do it here: nothing happens
        self._taken = a
        self._reward = float(self.model.R[a, self.current])
        return SUCCESS

    def _successor(self, a: int) -> int:
        """Draw the next state: one uniform number per step, inverted through the row's
        cumulative distribution (the row's successors in the order the MDP stores them)."""
        row = self._rows.get((a, self.current))
        if row is None:
            indptr, indices, probabilities = self.model.P[a]
            start, end = int(indptr[self.current]), int(indptr[self.current + 1])
            row = (indices[start:end].tolist(), np.cumsum(probabilities[start:end]).tolist())
            self._rows[(a, self.current)] = row
        targets, cumulative = row
        k = bisect.bisect_right(cumulative, self.rng.random() * cumulative[-1])
        return targets[min(k, len(targets) - 1)]
