"""From an optimal policy to a compact behavior tree, verified in every state (DESIGN §6).

The tree is the paper's decision list: a root Fallback whose children are tried in order;
each child is a Sequence of conditions (negative ones under an Inverter) ending in its
action, and the last child may be a bare action, the default.  Child `i` must hold in
every state still unclaimed where no later action is optimal, may hold where its action is
one of several optimal ones, and must not hold where its action is not optimal; everything
else (assignments outside the state space, states claimed by earlier children) is a
don't-care of its condition, which `simplify.minimize` turns into a minimum cover.

Where the task is over (terminal goal states and dead ends: the policy has no action) the
tree must not act (DESIGN §3).  Those states belong to one more child, `STOP`, a Sequence
of conditions with no action (or `AlwaysSuccess` when it comes last): there the tree returns
SUCCESS and ticks nothing.  `Terminal.DONT_CARE` makes them don't-cares instead, for a
smaller tree that may act there.

The order of the children (`STOP` among them) is searched to minimize the node count: over
subsets by dynamic programming when no state has a tie, over permutations for few actions,
by local search beyond, all within one budget of work, so the same input gives the same
tree on any machine.  The result is then evaluated in every state of the state space, as
BT.CPP ticks it, and must pick an optimal action wherever the policy acts and none where the
task is over.
"""

from __future__ import annotations

import itertools
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from bt_runtime.spec import (
    BUILTIN_LEAVES,
    RUNNING,
    Node,
    Tree,
    TreeError,
    control,
    leaf,
    model_id,
    select_all,
)
from bt_synth import packed
from bt_synth.errors import VerificationError
from bt_synth.mdp import MDP
from bt_synth.options import MAX_ORDERS, Terminal
from bt_synth.simplify import TRUE, Cube, Memo, minimize
from bt_synth.solve import Solution

EXHAUSTIVE_PERMUTATIONS = 6  # tie-aware orders are tried exhaustively up to this many actions
STOP = -1
"""The child of the root that holds where the task is over: conditions, and no action."""


@dataclass(frozen=True)
class Child:
    action: int
    cover: tuple[Cube, ...]


@dataclass(frozen=True)
class Synthesis:
    """A tree, the decision list it was built from, and how it was found."""

    tree: Tree
    children: tuple[Child, ...]
    nodes: int
    ties_used: tuple[int, ...]  # states whose action is not the solver's but another optimal
    orders_tried: int  # the search's work, in the units of its budget
    stop_states: int  # states where the task is over and the tree ticks no action
    seconds: dict[str, float] = field(default_factory=dict)


def synthesize(mdp: MDP, solution: Solution, ties: bool = True, reorder: bool = True,
               tree_id: str = "MainTree", budget: int = MAX_ORDERS,
               reactive: bool = False, terminal: Terminal = Terminal.NO_ACTION,
               progress: Callable[[int, int], None] | None = None,
               groups: bool = False) -> Synthesis:
    """The smallest tree found that implements an optimal policy of `mdp`; verified.

    `budget` bounds the search's work: decision lists evaluated in some order of the root's
    children, and, in the search over subsets, subsets extended (a count, not seconds, so
    the same input always gives the same tree).  `terminal` says what the tree does where
    the task is over: nothing (`NO_ACTION`), or whatever is smallest (`DONT_CARE`).

    `reactive` builds it of ReactiveFallback / ReactiveSequence, so that conditions are
    re-checked every tick and a RUNNING action that no longer applies is halted.

    `groups` writes groups of values the shorter way (`Complements`): beyond the paper's
    tree shape (DESIGN §6), so not by default."""
    started = time.perf_counter()
    search = _Search(mdp, solution, ties, budget, terminal, progress, groups)
    order, children = search.best_order(reorder)
    tree = to_tree(mdp, children, tree_id, reactive, search.complements)
    searched = time.perf_counter()
    chosen = verify(tree, mdp, solution, stop=terminal is Terminal.NO_ACTION)
    ties_used = tuple(s for s, a in enumerate(chosen)
                      if a is not None and a != int(solution.policy[s]))
    verified = time.perf_counter()
    return Synthesis(tree, children, tree.counts()["total"], ties_used, search.tried,
                     search.stops, {"search": searched - started, "verify": verified - searched})


# ---------------------------------------------------------------- the order search


class _Search:
    def __init__(self, mdp: MDP, solution: Solution, ties: bool, budget: int,
                 terminal: Terminal, progress: Callable[[int, int], None] | None = None,
                 groups: bool = False) -> None:
        self.n = len(mdp.grounding.atoms)
        self.budget = budget
        self.progress = progress
        acting = [s for s in range(mdp.n_states) if solution.policy[s] >= 0]
        over = [s for s in range(mdp.n_states) if solution.policy[s] < 0] \
            if terminal is Terminal.NO_ACTION else []
        self.stops = len(over)
        self.states = [mdp.states[s] for s in acting + over]
        self.allowed: list[frozenset[int]] = [
            frozenset(solution.optimal[s]) if ties else frozenset({int(solution.policy[s])})
            for s in acting] + [frozenset({STOP})] * len(over)
        self.policy = [int(solution.policy[s]) for s in acting] + [STOP] * len(over)
        self._drop_irrelevant()
        self.actions = sorted({a for options in self.allowed for a in options}) if ties \
            else sorted(set(self.policy))
        self.ties = ties
        self.covers: dict[tuple[frozenset[int], frozenset[int]], tuple[Cube, ...]] = {}
        self.memo: Memo = {}
        self.tried = 0
        # The states as rows of 64-bit words, and which actions each may take, so that a
        # decision list is evaluated over all states at once.
        self.words = max(1, (self.n + 63) // 64)
        self.rows = packed.pack(self.states, self.words)
        self.column = {a: j for j, a in enumerate(self.actions)}
        self.may = np.zeros((len(self.states), len(self.actions)), dtype=bool)
        for k, options in enumerate(self.allowed):
            self.may[k, [self.column[a] for a in options if a in self.column]] = True
        self.lists: dict[bytes, frozenset[int]] = {}  # a mask's states, built once
        self.complements = Complements(mdp.states, self.n) if groups else None

    def _drop_irrelevant(self) -> None:
        """Merge each state with its twin across a variable the policy ignores.

        A variable qualifies when every state's twin (the state with that variable flipped)
        is in the space too and has the same optimal actions, as for a sensor reading that
        never changes what to do.  The conditions then never mention it, and each function
        has half as many states to minimize."""
        for v in range(self.n):
            bit = 1 << v
            index = {s: k for k, s in enumerate(self.states)}
            if not all(s ^ bit in index and self.allowed[index[s ^ bit]] == self.allowed[k]
                       for k, s in enumerate(self.states)):
                continue
            kept = [k for k, s in enumerate(self.states) if not s & bit]
            self.states = [self.states[k] for k in kept]
            self.allowed = [self.allowed[k] for k in kept]
            self.policy = [self.policy[k] for k in kept]

    def minimize(self, on: frozenset[int], off: frozenset[int]) -> tuple[Cube, ...]:
        key = (on, off)
        if key not in self.covers:
            self.covers[key] = minimize(sorted(on), sorted(off), self.n, memo=self.memo)
        return self.covers[key]

    def spend(self, work: int) -> None:
        self.tried += work
        if self.progress is not None:
            self.progress(self.tried, self.budget)

    def evaluate(self, order: Sequence[int]) -> tuple[int, tuple[Child, ...]] | None:
        """The node count of the decision list in this order (None if it cannot be done).

        Child i must hold where its action is the only one left (`on`), must not where its
        action is not allowed (`off`), and may where a later child could act too (`open`);
        what it leaves unclaimed goes on to the next child."""
        self.spend(1)
        remaining = np.ones(len(self.states), dtype=bool)
        children: list[Child] = []
        cost = 1  # the root Fallback
        for i, a in enumerate(order):
            here = self.may[:, self.column[a]]
            later = [self.column[b] for b in order[i + 1:] if b in self.column]
            elsewhere = self.may[:, later].any(axis=1) if later else np.zeros_like(here)
            off = remaining & ~here
            on = remaining & here & ~elsewhere
            if not on.any():
                continue  # nothing needs this action now; its optional states wait
            cover = self.minimize(self._states(on), self._states(off))
            children.append(Child(a, cover))
            cost += _child_nodes(cover, a, self.complements)
            remaining = off | (remaining & here & elsewhere & ~self._covered(cover))
        if remaining.any():
            return None
        return cost, tuple(children)

    def _states(self, mask: np.ndarray) -> frozenset[int]:
        key = np.packbits(mask).tobytes()
        found = self.lists.get(key)
        if found is None:
            found = self.lists[key] = frozenset(self.states[k] for k in np.flatnonzero(mask))
        return found

    def _covered(self, cover: tuple[Cube, ...]) -> np.ndarray:
        """(states,) bool: where some cube of `cover` holds."""
        covered = np.zeros(len(self.states), dtype=bool)
        for cube in cover:
            mask = packed.mask_words(cube.mask, self.words)
            value = packed.mask_words(cube.value, self.words)
            covered |= ((self.rows & mask) == value).all(axis=1)
        return covered

    def best_order(self, reorder: bool) -> tuple[tuple[int, ...], tuple[Child, ...]]:
        if not self.states:
            return (), ()
        if not reorder:
            order = tuple(sorted(self.actions))
            found = self.evaluate(order)
            if found is None:  # cannot happen: every state is required by its last option
                raise VerificationError("no decision list in action order")
            return order, found[1]
        candidates: list[tuple[int, tuple[int, ...], tuple[Child, ...]]] = []
        exact = 2 ** len(set(self.policy)) <= self.budget // 2  # half the budget at most
        base = self._subset_order(self.policy) if exact else self._greedy_order()
        orders = [base]
        if self.ties:
            extra = [a for a in self.actions if a not in base]
            orders.append(base + tuple(extra))
        for order in orders:
            found = self.evaluate(order)
            if found is not None:
                candidates.append((found[0], order, found[1]))
        if self.ties and len(self.actions) <= EXHAUSTIVE_PERMUTATIONS:
            for order in itertools.permutations(self.actions):
                if self.tried >= self.budget:
                    break
                found = self.evaluate(order)
                if found is not None:
                    candidates.append((found[0], order, found[1]))
        elif self.ties or not exact:
            candidates.append(self._local_search(min(candidates)))
        cost, order, children = min(candidates)
        return order, children

    def _subset_order(self, assignment: list[int]) -> tuple[int, ...]:
        """The best order for a fixed assignment, by dynamic programming over the set of
        actions already placed: then the unclaimed states are exactly those of the others."""
        actions = sorted(set(assignment))
        k = len(actions)
        index = {a: i for i, a in enumerate(actions)}
        owner = [index[a] for a in assignment]
        states_of = [frozenset(self.states[j] for j, o in enumerate(owner) if o == i)
                     for i in range(k)]
        full = (1 << k) - 1
        best: dict[int, tuple[int, tuple[int, ...]]] = {0: (1, ())}
        for placed in range(full + 1):  # supersets come later in numeric order
            if placed not in best:
                continue
            self.spend(1)
            cost, order = best[placed]
            for i in range(k):
                if placed >> i & 1:
                    continue
                after = placed | 1 << i
                if after == full:
                    nodes = 1  # the last child is the bare default
                else:
                    off = frozenset().union(*(states_of[j] for j in range(k)
                                              if not after >> j & 1))
                    nodes = _child_nodes(self.minimize(states_of[i], off), actions[i],
                                         self.complements)
                entry = (cost + nodes, order + (actions[i],))
                if after not in best or entry < best[after]:
                    best[after] = entry
        return best[full][1]

    def _greedy_order(self) -> tuple[int, ...]:
        """For many actions: the most frequent action last (the default), the rest by how
        many states they claim, rarest first."""
        counts: dict[int, int] = {}
        for a in self.policy:
            counts[a] = counts.get(a, 0) + 1
        return tuple(sorted(counts, key=lambda a: (counts[a], a)))

    def _local_search(self, start: tuple[int, tuple[int, ...], tuple[Child, ...]]
                      ) -> tuple[int, tuple[int, ...], tuple[Child, ...]]:
        """Move one action to another place while that shrinks the tree, within budget
        (orders evaluated in all, the search's other candidates included)."""
        best = start
        improved = True
        while improved and self.tried < self.budget:
            improved = False
            order = list(best[1])
            for i, j in itertools.permutations(range(len(order)), 2):
                if self.tried >= self.budget:
                    break
                trial = order[:i] + order[i + 1:]
                trial.insert(j, order[i])
                found = self.evaluate(trial)
                if found is not None and (found[0], tuple(trial)) < best[:2]:
                    best = (found[0], tuple(trial), found[1])
                    improved = True
                    break
        return best


# ---------------------------------------------------------------- the tree


class Complements:
    """Sets of atoms of which one holds exactly where none of another set does, over the
    state space: the groups of values a PPDDL model writes as several atoms (`(last sd)`,
    `(prompted happy)`, … of which exactly one holds).  A cube cover speaks in single
    atoms, so "any of seven values" is a Fallback of seven conditions and "neither of two"
    two Inverters; over the states of the model "NOT (either of the other two)" and "the
    third value" mean the same, in fewer nodes.  The tree is verified in every state after
    the rewrite, as before it (outside the state space the tree was already free: DESIGN
    §6's don't-cares)."""

    LIMIT = 20_000_000
    """States × atoms above which no complement is looked for (the table would not fit)."""

    def __init__(self, states: Sequence[int], n: int) -> None:
        self.memo: dict[frozenset[int], tuple[int, ...] | None] = {}
        self.bits: np.ndarray | None = None
        if not states or not n or len(states) * n > self.LIMIT:
            return
        rows = packed.pack(states, max(1, (n + 63) // 64))
        columns = []
        for w in range(rows.shape[1]):
            width = min(64, n - 64 * w)
            shifts = np.arange(width, dtype=np.uint64)
            columns.append((rows[:, w:w + 1] >> shifts) & np.uint64(1) == 1)
        self.bits = np.ascontiguousarray(np.hstack(columns))

    def of(self, atoms: frozenset[int]) -> tuple[int, ...] | None:
        """Atoms C, none of `atoms`, such that in every state some atom of `atoms` holds
        exactly when no atom of C does; greedily few (the atom that settles most states
        first, the lowest on a tie); None when there are none."""
        if atoms in self.memo:
            return self.memo[atoms]
        found: tuple[int, ...] | None = None
        if self.bits is not None:
            some = np.asarray(self.bits[:, sorted(atoms)].any(axis=1), dtype=bool)
            left = ~some
            clash = (self.bits & some[:, None]).any(axis=0)
            candidates = [a for a in range(self.bits.shape[1])
                          if a not in atoms and not clash[a]]
            chosen: list[int] = []
            while left.any() and candidates:
                gains = self.bits[left][:, candidates].sum(axis=0)
                k = int(np.argmax(gains))  # the first of the best: the lowest atom
                if gains[k] == 0:
                    break
                chosen.append(candidates.pop(k))
                left &= ~self.bits[:, chosen[-1]]
            if chosen and not left.any():
                found = tuple(sorted(chosen))
        self.memo[atoms] = found
        return found


def _some_nodes(count: int) -> int:
    """Nodes of "some of `count` atoms": the condition, or a Fallback of them."""
    return 1 if count == 1 else 1 + count


def _child_nodes(cover: tuple[Cube, ...], action: int,
                 complements: Complements | None = None) -> int:
    placeholder = Node("c", "Condition")
    node = None if action == STOP else Node("a", "Action")
    return sum(1 for _ in _child(cover, node, lambda v: placeholder,
                                 complements=complements).walk())


def to_tree(mdp: MDP, children: Sequence[Child], tree_id: str = "MainTree",
            reactive: bool = False, complements: Complements | None = None) -> Tree:
    """The root Fallback over the children, with BT.CPP model IDs and PPDDL names; with
    `reactive`, the root and the Sequences that end in an action are the Reactive kinds
    (the Fallbacks and Sequences of conditions alone behave alike either way).  With
    `complements`, groups of values are written the shorter way where that is smaller."""
    g = mdp.grounding
    taken: dict[str, str] = {}
    atoms = ["(" + " ".join(a) + ")" for a in g.atoms]
    conditions = {v: leaf("Condition", model_id(text, taken), text)
                  for v, text in enumerate(atoms)}
    actions = {a.text: leaf("Action", model_id(a.text, taken), a.text) for a in g.actions}
    sequence = "ReactiveSequence" if reactive else "Sequence"
    nodes = [_child(c.cover, None if c.action == STOP else actions[g.actions[c.action].text],
                    conditions.__getitem__, sequence, complements) for c in children]
    if not nodes:  # the policy acts nowhere: a valid tree that does nothing
        nodes = [leaf("Action", "AlwaysFailure", "")]
    root = control("ReactiveFallback" if reactive else "Fallback", *nodes)
    used = sorted({(n.tag, n.kind) for n in root.walk() if n.is_leaf
                   and n.tag not in BUILTIN_LEAVES})
    return Tree(((tree_id, root),), tree_id, tuple(used))


def _child(cover: tuple[Cube, ...], action: Node | None, condition: Callable[[int], Node],
           sequence: str = "Sequence", complements: Complements | None = None) -> Node:
    """One child of the root: conditions, then the action (none for `STOP`); common
    literals factored.  A lone condition needs no Sequence around it.  With `complements`,
    the head's negative literals ("neither a nor b") become "some of C", and alternatives
    that are single positive literals ("any of X") become "NOT (some of C)", where C is
    their complement over the state space and that is smaller."""

    def literal(variable: int, positive: bool) -> Node:
        node = condition(variable)
        return node if positive else control("Inverter", node)

    def some(atoms: Sequence[int]) -> Node:
        nodes = [condition(v) for v in atoms]
        return nodes[0] if len(nodes) == 1 else control("Fallback", *nodes)

    tail = [] if action is None else [action]
    if cover == (TRUE,):
        return action if action is not None else leaf("Action", "AlwaysSuccess", "")
    literal_sets = [set(c.literals()) for c in cover]
    common = sorted(set.intersection(*literal_sets))
    head = [literal(v, p) for v, p in common]
    negatives = [v for v, p in common if not p]
    if complements is not None and len(negatives) >= 2:
        other = complements.of(frozenset(negatives))
        if other is not None and _some_nodes(len(other)) < 2 * len(negatives):
            first = common.index((negatives[0], False))
            head = [literal(v, p) for v, p in common[:first] if p] + [some(other)] + \
                [literal(v, p) for v, p in common[first:] if p]
    if len(cover) > 1:
        rests = [sorted(literals - set(common)) for literals in literal_sets]
        other = None
        if complements is not None and all(len(r) == 1 and r[0][1] for r in rests):
            other = complements.of(frozenset(r[0][0] for r in rests))
            if other is not None and 1 + _some_nodes(len(other)) >= 1 + len(rests):
                other = None
        if other is not None:
            head.append(control("Inverter", some(other)))
        else:
            options = [literal(*rest[0]) if len(rest) == 1
                       else control("Sequence", *(literal(v, p) for v, p in rest))
                       for rest in rests]
            head.append(control("Fallback", *options))
    parts = head + tail
    return parts[0] if len(parts) == 1 else control(sequence, *parts)


# ---------------------------------------------------------------- verification


def verify(tree: Tree, mdp: MDP, solution: Solution, stop: bool = True) -> list[int | None]:
    """Tick the tree in every state; return the action it selects in each.

    Raise `VerificationError` where the tree selects no action, an unknown one, or one that
    is not optimal, in a state where the policy acts, and (with `stop`) where it selects an
    action in a state where the policy has none: the task is over there (the first such
    state by index).  All states are ticked at once (`select_all`), exactly as
    `spec.select` ticks one."""
    g = mdp.grounding
    S = mdp.n_states
    variable = {"(" + " ".join(a) + ")": v for v, a in enumerate(g.atoms)}
    static = {"(" + " ".join(a) + ")" for a in g.static}
    action_index = {a.text: i for i, a in enumerate(g.actions)}
    if len(g.atoms) <= 64:
        packed = np.array(mdp.states, dtype=np.uint64)

        def bit(v: int) -> np.ndarray:
            result: np.ndarray = (packed >> np.uint64(v)) & np.uint64(1) == 1
            return result
    else:
        def bit(v: int) -> np.ndarray:
            return np.fromiter((s >> v & 1 for s in mdp.states), dtype=bool, count=S)

    def truth(node: Node) -> np.ndarray:
        v = variable.get(node.name)
        return np.full(S, node.name in static) if v is None else bit(v)

    try:
        status, action = select_all(tree.root, truth, lambda n: action_index.get(n.name, -1), S)
    except TreeError as error:
        raise VerificationError(f"cannot verify: {error.message}") from None
    chosen: list[int | None] = [int(a) if a >= 0 else None for a in action]
    acting = ~(mdp.terminal | mdp.dead_end) & (solution.policy >= 0)
    run = RUNNING.code
    over = solution.policy < 0
    if stop:
        acted = np.flatnonzero(over & ((status == run) | (action >= 0)))
        if acted.size:
            s = int(acted[0])
            where = " ".join(mdp.true_atoms(s)) or "(nothing true)"
            what = g.actions[action[s]].text if action[s] >= 0 else "an action"
            raise VerificationError(f"the tree selects {what} in state {where}, where the "
                                    "task is over")
    suspect = acting & ((status != run) | (action < 0) | (action != solution.policy))
    for s in map(int, np.flatnonzero(suspect)):
        a = chosen[s]
        where = " ".join(mdp.true_atoms(s)) or "(nothing true)"
        if status[s] != run or a is None:
            raise VerificationError(f"the tree selects no action in state {where}")
        if a not in solution.optimal[s]:
            optimal = ", ".join(g.actions[x].text for x in solution.optimal[s])
            raise VerificationError(f"the tree selects {g.actions[a].text} in state {where}, "
                                    f"which is not optimal there (optimal: {optimal})")
    return chosen


def describe(mdp: MDP, synthesis: Synthesis) -> str:
    """The decision list as canonical text (`--stop-after simplify`): each child's action
    and the cubes of its condition, in PPDDL form."""
    g = mdp.grounding
    atoms = ["(" + " ".join(a) + ")" for a in g.atoms]
    lines = [f"; decision list of domain {g.domain.name}: {len(synthesis.children)} children, "
             f"{synthesis.nodes} nodes"]
    for i, child in enumerate(synthesis.children, 1):
        cubes = []
        for cube in child.cover:
            literals = [atoms[v] if positive else f"(not {atoms[v]})"
                        for v, positive in cube.literals()]
            cubes.append("(and " + " ".join(literals) + ")" if len(literals) > 1
                         else literals[0] if literals else "(and)")
        condition = cubes[0] if len(cubes) == 1 else "(or " + " ".join(cubes) + ")"
        what = "stop (the task is over)" if child.action == STOP else \
            g.actions[child.action].text
        lines.append(f"{i}. {what} when {condition}")
    return "\n".join(lines) + "\n"
