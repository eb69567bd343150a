"""The numbers a model is written with, and ground outcomes labelled by where they come from.

`fit` and `sensitivity` (DESIGN.md §11) both ask, of a ground action taken in a state,
which branch of which `probabilistic` each of its outcomes took and which reward updates
it paid.  `Catalogue` answers from the grounding: every syntactic `probabilistic` of the
domain is a `Node` (one occurrence in the file, however many ground actions and `when`
contexts instantiate it), every probability and reward written as a plain number is a
`Number` with its source span, and `outcomes(a, s)` lists the outcomes of ground action
`a` in state `s` *unmerged*, each with its branch choices (`Outcome.choices`), so that the
probability of an outcome is the product of the probabilities of its choices under any
values of the numbers.  The semantics are `ground.outcomes`' (DESIGN.md §3): `when` reads
the pre-state, conjunctions are independent, a `probabilistic` whose explicit branches sum
below 1 has a last category, "no change" (`Node.rest`).
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from fractions import Fraction

from bt_synth.errors import ModelError
from bt_synth.ground import (
    Add,
    Both,
    Chance,
    Del,
    Gain,
    GroundEffect,
    Grounding,
    If,
    holds,
)
from bt_synth.packed import read_mask
from bt_synth.transitions import Transitions
from ppddl.ast import (
    Conjunction,
    Domain,
    Effect,
    FluentValue,
    ForallEffect,
    Probabilistic,
    Problem,
    Span,
    Update,
    When,
)
from ppddl.printer import number as canonical

MAX_OUTCOMES = 200_000
"""Unmerged outcomes of one ground action in one state beyond which the model is refused."""

GOAL = -2
"""The gain index of the goal reward, paid on entering a terminal goal state."""


@dataclass(frozen=True)
class Node:
    """One `probabilistic` effect written in the domain.

    Its categories are its branches in order and a last one, no change, whose probability
    is what the branches leave below 1; `rest` says whether they leave any (when they sum to
    1, no change is not a category `fit` estimates, but `sensitivity` still moves mass to
    it when a lone branch falls below 1).  `oneof` marks one read from FOND's `oneof`,
    which has no numbers written to rewrite.
    """

    index: int
    source: Probabilistic
    path: str
    action: str  # the name of the action schema it is written in
    probabilities: tuple[Fraction, ...]
    rest: bool
    oneof: bool = False

    @property
    def span(self) -> Span:
        assert self.source.span is not None  # every parsed node has one
        return self.source.span

    @property
    def categories(self) -> int:
        """The branches and no change."""
        return len(self.probabilities) + 1

    def values(self) -> tuple[float, ...]:
        """The probability of every category as written, no change last."""
        explicit = tuple(float(p) for p in self.probabilities)
        return explicit + (float(1 - sum(self.probabilities)),)


@dataclass(frozen=True)
class Number:
    """A probability or reward written as a plain number, with where it is written.

    A probability is branch `branch` of node `node`; a reward is paid with `sign` (−1 for
    `decrease (reward)` and `increase (total-cost)`), or is the problem's `:goal-reward`
    (`goal`).
    """

    index: int
    kind: str  # "probability" | "reward"
    path: str
    span: Span
    written: str
    value: Fraction
    node: int | None = None
    branch: int | None = None
    sign: int = 1
    goal: bool = False

    @property
    def line(self) -> int:
        return self.span.line

    @property
    def col(self) -> int:
        return self.span.column

    @property
    def where(self) -> str:
        return f"{self.path or '<model>'}:{self.span.line}:{self.span.column}"


@dataclass(frozen=True, slots=True)
class Outcome:
    """One unmerged outcome: its branch choices `(node, category)` in the order taken, its
    add and delete masks (the delete mask clears the other members of a group an add
    makes true, as `Transitions.compile` does), and its gains `(number, amount)` with
    number −1 for an amount not written as a plain number, `GOAL` for the goal reward.
    `instances` says, for each choice, which ground instance of its node made it (one node
    has several in a `forall`): the same number in every outcome of one action and state.
    """

    choices: tuple[tuple[int, int], ...]
    add: int
    delete: int
    gains: tuple[tuple[int, float], ...]
    instances: tuple[int, ...] = ()

    def successor(self, state: int) -> int:
        return (state & ~self.delete) | self.add

    def reward(self) -> float:
        return sum(amount for _, amount in self.gains)


_Choice = tuple[int, int, int]  # node, category, instance
_Raw = tuple[tuple[_Choice, ...], int, int, tuple[tuple[int, float], ...]]
_NONE: tuple[_Raw, ...] = (((), 0, 0, ()),)


class Catalogue:
    """The nodes and numbers of a grounded model, and its labelled outcomes.

    `texts` maps a file's path to its text, so that a number is shown as it is written;
    without it the number is shown in canonical form (`ppddl.printer.number`).
    """

    def __init__(self, grounding: Grounding, texts: Mapping[str, str] | None = None) -> None:
        if grounding.semantics.summed_rewards or grounding.semantics.unavailable_self_loops:
            raise ModelError(f"fit and sensitivity read the model with btsynth's semantics, "
                             f"not {grounding.semantics.name}'s")
        self.grounding = grounding
        self.transitions = Transitions(grounding)
        self._texts = texts or {}
        self.nodes: tuple[Node, ...] = ()
        self.numbers: tuple[Number, ...] = ()
        self._node_at: dict[int, int] = {}  # span start of a probabilistic → node
        self._reward_at: dict[int, int] = {}  # span start of an update → number
        self.computed: list[Update] = []  # reward amounts not written as a plain number
        self._collect(grounding.domain, grounding.problem)
        # The category probabilities of every node as written.
        self.values: tuple[tuple[float, ...], ...] = tuple(map(Node.values, self.nodes))
        self._cache: dict[tuple[int, int], tuple[Outcome, ...]] = {}
        self._numbering: dict[int, dict[int, int]] = {}  # action → id of a Chance → instance
        self._reads: dict[int, int] = {}  # action → the variables its `when`s read

    # -- what is written

    def _collect(self, domain: Domain, problem: Problem | None) -> None:
        nodes: list[Node] = []
        numbers: list[Number] = []
        for action in domain.actions:
            if action.effect is not None:
                for item in _walk(action.effect):
                    if isinstance(item, Probabilistic) and item.span is not None:
                        probabilities = tuple(b.probability for b in item.branches)
                        node = Node(len(nodes), item, domain.path, action.name, probabilities,
                                    sum(probabilities) < 1, item.oneof)
                        self._node_at[item.span.start] = node.index
                        nodes.append(node)
                        if item.oneof:
                            continue  # no number is written
                        for i, b in enumerate(item.branches):
                            if b.span is not None:
                                numbers.append(Number(0, "probability", domain.path, b.span,
                                                      self._written(domain.path, b.span,
                                                                    b.probability),
                                                      b.probability, node.index, i))
                    elif isinstance(item, Update) and item.span is not None \
                            and item.fluent.name in ("reward", "total-cost") and (
                                item.value_span is None or not isinstance(item.value, Fraction)):
                        self.computed.append(item)
                    elif isinstance(item, Update) and item.value_span is not None \
                            and item.span is not None and isinstance(item.value, Fraction) \
                            and item.fluent.name in ("reward", "total-cost"):
                        negative = (item.op == "decrease") != (item.fluent.name == "total-cost")
                        self._reward_at[item.span.start] = len(numbers)
                        numbers.append(Number(0, "reward", domain.path, item.value_span,
                                              self._written(domain.path, item.value_span,
                                                            item.value),
                                              item.value, sign=-1 if negative else 1))
        if problem is not None and problem.goal_reward is not None \
                and problem.goal_reward_span is not None:
            numbers.append(Number(0, "reward", problem.path, problem.goal_reward_span,
                                  self._written(problem.path, problem.goal_reward_span,
                                                problem.goal_reward),
                                  problem.goal_reward, goal=True))
        # Numbers in source order, each knowing its own index.
        order = sorted(range(len(numbers)),
                       key=lambda i: (numbers[i].path != domain.path, numbers[i].span.start))
        renumber = {old: new for new, old in enumerate(order)}
        self._reward_at = {start: renumber[i] for start, i in self._reward_at.items()}
        self.numbers = tuple(_with_index(numbers[old], new) for new, old in enumerate(order))
        self.nodes = tuple(nodes)
        self._branches: dict[tuple[int, int], Number] = {}
        for n in self.numbers:  # the first number of each branch, as a scan would find it
            if n.node is not None and n.branch is not None:
                self._branches.setdefault((n.node, n.branch), n)

    def _written(self, path: str, span: Span, value: Fraction) -> str:
        text = self._texts.get(path)
        if text is not None and 0 <= span.start < span.end <= len(text):
            return text[span.start:span.end]
        return canonical(value)

    def branch_number(self, node: int, branch: int) -> Number | None:
        """The number written for a branch (None for "no change" and `oneof`)."""
        return self._branches.get((node, branch))

    # -- outcomes

    def reads(self, a: int) -> int:
        """The variables ground action `a`'s `when` conditions read (a mask): its outcomes
        are the same in every state that agrees on them."""
        reads = self._reads.get(a)
        if reads is None:
            reads = self._reads[a] = read_mask(self.grounding.actions[a].effect)
        return reads

    def outcomes(self, a: int, state: int) -> tuple[Outcome, ...]:
        """The unmerged, labelled outcomes of ground action `a` in `state`.  They depend on
        the state only through the atoms the action's `when` conditions read, so they are
        labelled once per context (the values of those atoms), not once per state."""
        key = (a, state & self.reads(a))
        found = self._cache.get(key)
        if found is None:
            action = self.grounding.actions[a]
            numbering = self._numbering.get(a)
            if numbering is None:
                numbering = self._numbering[a] = _number_chances(action.effect)
            raw = self._labelled(action.effect, state, numbering)
            compiled = self.transitions.compile(action, tuple((1.0, add, delete, 0.0)
                                                              for _, add, delete, _ in raw))
            found = tuple(Outcome(tuple((k, c) for k, c, _ in choices), add, delete_clear,
                                  gains, tuple(i for _, _, i in choices))
                          for (choices, add, _, gains), (_, _, delete_clear, _, _)
                          in zip(raw, compiled))
            if len(self._cache) < 1_000_000:
                self._cache[key] = found
        return found

    def _labelled(self, effect: GroundEffect, state: int, numbering: Mapping[int, int]
                  ) -> tuple[_Raw, ...]:
        match effect:
            case Add(var):
                return (((), 1 << var, 0, ()),)
            case Del(var):
                return (((), 0, 1 << var, ()),)
            case Gain(amount, source):
                start = source.span.start if source is not None and source.span else -1
                return (((), 0, 0, ((self._reward_at.get(start, -1), amount),)),)
            case Both(effects):
                result = _NONE
                for part in effects:
                    result = _product(result, self._labelled(part, state, numbering))
                return result
            case If(cond, inner):
                return self._labelled(inner, state, numbering) if holds(cond, state) else _NONE
            case Chance(_, source, every):
                if source is None or source.span is None \
                        or source.span.start not in self._node_at:
                    raise ModelError("a probabilistic effect without its source (an init "
                                     "effect?) cannot be labelled")
                node = self.nodes[self._node_at[source.span.start]]
                instance = numbering[id(effect)]
                mixed: list[_Raw] = []
                for i, inner in enumerate(every):
                    for choices, add, delete, gains in self._labelled(inner, state, numbering):
                        mixed.append((((node.index, i, instance), *choices), add, delete, gains))
                mixed.append((((node.index, len(every), instance),), 0, 0, ()))  # no change
                if len(mixed) > MAX_OUTCOMES:
                    raise ModelError(_too_many(node))
                return tuple(mixed)
        raise TypeError(effect)

    def probability(self, outcome: Outcome, values: Mapping[int, tuple[float, ...]] | None = None
                    ) -> float:
        """The probability of `outcome` with the nodes' `values` (default: as written)."""
        p = 1.0
        for node, category in outcome.choices:
            row = values.get(node) if values is not None else None
            p *= (row if row is not None else self.values[node])[category]
        return p


def _number_chances(effect: GroundEffect) -> dict[int, int]:
    """Number every `Chance` of a ground effect in preorder (by object: each ground
    instance of a node is its own object)."""
    numbering: dict[int, int] = {}

    def visit(e: GroundEffect) -> None:
        match e:
            case Both(effects):
                for part in effects:
                    visit(part)
            case If(_, inner):
                visit(inner)
            case Chance(_, _, every):
                numbering.setdefault(id(e), len(numbering))
                for inner in every:
                    visit(inner)

    visit(effect)
    return numbering


def _with_index(n: Number, index: int) -> Number:
    return Number(index, n.kind, n.path, n.span, n.written, n.value, n.node, n.branch,
                  n.sign, n.goal)


def _too_many(node: Node) -> str:
    return (f"{node.path}:{node.span.line}: the effects of action '{node.action}' have more "
            f"than {MAX_OUTCOMES:,} outcomes in one state")


def _product(a: tuple[_Raw, ...], b: tuple[_Raw, ...]) -> tuple[_Raw, ...]:
    if b == _NONE:
        return a
    if a == _NONE:
        return b
    if len(a) * len(b) > MAX_OUTCOMES:
        raise ModelError(f"an action has more than {MAX_OUTCOMES:,} outcomes in one state")
    return tuple((c1 + c2, add1 | add2, del1 | del2, g1 + g2)
                 for c1, add1, del1, g1 in a for c2, add2, del2, g2 in b)


def _walk(e: Effect | FluentValue) -> Iterator[Effect]:
    """Every probabilistic and update in `e`, in source order."""
    match e:
        case Conjunction(effects):
            for x in effects:
                yield from _walk(x)
        case When(_, inner) | ForallEffect(_, inner):
            yield from _walk(inner)
        case Probabilistic(branches):
            yield e
            for b in branches:
                yield from _walk(b.effect)
        case Update():
            yield e
