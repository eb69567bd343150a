"""Compare two behavior trees: their structure, and what they do under a model.

Structure: node counts by kind, and the ordered tree edit distance of Zhang & Shasha
(1989) with unit costs, with the mapping it implies (matched, relabelled, inserted,
deleted nodes).  Behaviour: in every state of the model, the action each tree ticks,
whether it is available there and optimal, and its loss in Q against the best action;
and the expected discounted value of each tree's policy.  A state where a tree selects no
action, an action the model lacks, or one not available there counts as the robot stopping
(value 0 from there on), and is reported.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field, replace

import numpy as np

from bt_runtime.spec import (BUILTIN_LEAVES, LEAF, Node, Tree, TreeError, expanded,
                             model_id, select)
from bt_synth.errors import BudgetError
from bt_synth.mdp import MDP
from bt_synth.options import MAX_EDIT_WORK
from bt_synth.solve import Solution, evaluate_policy

# ---------------------------------------------------------------- structure


@dataclass(frozen=True)
class Edit:
    kind: str  # match | relabel | insert | delete
    a: int | None  # node number (depth first, root 0) in A
    b: int | None  # node number in B
    a_label: str | None
    b_label: str | None


def label(node: Node) -> str:
    """What must agree for two nodes to match: a leaf's kind and name, a control's tag, a
    SubTree's ID, and their ports and pre/post conditions (in any order).  A leaf whose
    kind the file does not say ("Leaf") matches a leaf of either kind (`same`)."""
    text = f"{node.kind}:{node.name or node.tag}" if node.is_leaf else \
        f"SubTree:{node.name}" if node.kind == "SubTree" else node.tag
    ports = " ".join(f"{k}={v}" for k, v in sorted(node.attributes))
    return f"{text} [{ports}]" if ports else text


def same(a: str, b: str) -> bool:
    """Whether two labels match: equal, or equal but for an undeclared leaf kind."""
    if a == b:
        return True
    a_kind, _, a_rest = a.partition(":")
    b_kind, _, b_rest = b.partition(":")
    return a_rest == b_rest and LEAF in (a_kind, b_kind) and \
        {a_kind, b_kind} <= {LEAF, "Action", "Condition"}


def edit_work(a: Node, b: Node) -> int:
    """The steps Zhang–Shasha takes on `a` and `b`: the product of the two trees' sums of
    keyroot subtree sizes (Zhang & Shasha 1989, §3), counted before any table is made."""
    return _Postorder(a).work * _Postorder(b).work


def check_edit_work(a: Node, b: Node, limit: int = MAX_EDIT_WORK) -> None:
    """Refuse, before any work, a pair of trees whose edit distance takes more than
    `limit` steps (its time and its tables grow with the work)."""
    A, B = _Postorder(a), _Postorder(b)
    work = A.work * B.work
    if work > limit:
        raise BudgetError("the tree edit distance", f"{len(A.nodes):,} × {len(B.nodes):,} "
                          f"nodes take {work:,} steps (about {work * 7e-7:,.0f} s, and "
                          f"{len(A.nodes) * len(B.nodes) * 60 / 1e6:,.0f} MB for its table)",
                          "--max-edit-work", limit,
                          "trees this large are compared best by their behaviour: "
                          "--domain with a model")


def edit_distance(a: Node, b: Node, max_work: int | None = None) -> tuple[int, list[Edit]]:
    """Zhang–Shasha ordered tree edit distance, unit costs, and an optimal edit mapping
    (`max_work`: refuse, before any work, more steps than that; `check_edit_work`)."""
    if max_work is not None:
        check_edit_work(a, b, max_work)
    A, B = _Postorder(a), _Postorder(b)
    n, m = len(A.nodes), len(B.nodes)
    # Python lists, not numpy: the loop reads one cell at a time, 5 times faster in lists.
    # Only `tree` is kept; a forest table is made again where the backtrace needs it.
    tree = [[0] * (m + 1) for _ in range(n + 1)]
    la, lb = A.leftmost, B.leftmost
    names_a, names_b = sorted(set(A.labels)), sorted(set(B.labels))
    index_a = {x: k for k, x in enumerate(names_a)}
    index_b = {x: k for k, x in enumerate(names_b)}
    class_a, class_b = [index_a[x] for x in A.labels], [index_b[x] for x in B.labels]
    costs = [[0 if same(x, y) else 1 for y in names_b] for x in names_a]

    def forest(i: int, j: int) -> list[list[int]]:
        """Forest distances between A[l(i)..x] and B[l(j)..y], filling `tree` as it goes."""
        li, lj = la[i], lb[j]
        rows, cols = i - li + 2, j - lj + 2
        fd = [[dx] + [0] * (cols - 1) for dx in range(rows)]
        fd[0] = list(range(cols))
        for x in range(li, i + 1):
            dx = x - li + 1
            here, above, through = fd[dx], fd[dx - 1], fd[la[x] - li]
            tx, row_cost = tree[x], costs[class_a[x]]
            whole = la[x] == li
            for y in range(lj, j + 1):  # conditionals, not min(): this loop is the cost
                dy = y - lj + 1
                best = min(above[dy], here[dy - 1]) + 1
                if whole and lb[y] == lj:
                    diagonal = above[dy - 1] + row_cost[class_b[y]]
                    here[dy] = tx[y] = diagonal if diagonal < best else best  # noqa: FURB136
                else:
                    jump = through[lb[y] - lj] + tx[y]
                    here[dy] = jump if jump < best else best  # noqa: FURB136
        return fd

    for i in A.keyroots:
        for j in B.keyroots:
            forest(i, j)
    edits: list[Edit] = []

    def backtrace(i: int, j: int) -> None:
        fd = forest(i, j)
        li, lj = A.leftmost[i], B.leftmost[j]
        x, y = i, j
        while x >= li or y >= lj:
            dx, dy = x - li + 1, y - lj + 1
            if x >= li and (y < lj or fd[dx][dy] == fd[dx - 1][dy] + 1):
                edits.append(Edit("delete", A.number[x], None, A.labels[x], None))
                x -= 1
            elif y >= lj and (x < li or fd[dx][dy] == fd[dx][dy - 1] + 1):
                edits.append(Edit("insert", None, B.number[y], None, B.labels[y]))
                y -= 1
            elif A.leftmost[x] == li and B.leftmost[y] == lj:
                matched = same(A.labels[x], B.labels[y])
                edits.append(Edit("match" if matched else "relabel", A.number[x], B.number[y],
                                  A.labels[x], B.labels[y]))
                x, y = x - 1, y - 1
            else:
                backtrace(x, y)
                x, y = A.leftmost[x] - 1, B.leftmost[y] - 1

    backtrace(n - 1, m - 1)
    edits.sort(key=lambda e: (e.a if e.a is not None else -1, e.b if e.b is not None else -1))
    return tree[n - 1][m - 1], edits


class _Postorder:
    """A tree in postorder: labels, leftmost leaf descendants, keyroots, and the
    depth-first (preorder) number of each node, which the rest of btsynth uses."""

    def __init__(self, root: Node) -> None:
        self.nodes: list[Node] = []
        self.labels: list[str] = []
        self.leftmost: list[int] = []
        self.number: list[int] = []
        counter = [0]

        def visit(node: Node) -> int:
            preorder = counter[0]
            counter[0] += 1
            first = None
            for child in node.children:
                index = visit(child)
                if first is None:
                    first = self.leftmost[index]
            self.nodes.append(node)
            self.labels.append(label(node))
            position = len(self.nodes) - 1
            self.leftmost.append(position if first is None else first)
            self.number.append(preorder)
            return position

        visit(root)
        seen: dict[int, int] = {}
        for k in range(len(self.nodes)):
            seen[self.leftmost[k]] = k  # the highest node with each leftmost leaf
        self.keyroots = sorted(seen.values())
        self.work = sum(k - self.leftmost[k] + 1 for k in self.keyroots)


# ---------------------------------------------------------------- behaviour


@dataclass(frozen=True)
class Choice:
    """What one tree does in one state: the action it ticks (None: none), whether the
    model allows it there and whether it is optimal (doing nothing is, where the task is
    over), and what it loses against the optimum (None where nothing is lost or it is not
    available)."""

    action: str | None
    available: bool
    optimal: bool
    loss: float | None

    def as_json(self, side: str) -> dict[str, object]:
        return {side: self.action, f"{side}_available": self.available,
                f"{side}_optimal": self.optimal, f"{side}_loss": self.loss}


@dataclass(frozen=True)
class StateBehaviour:
    """One state of `Behaviour`: its true atoms, whether the task is over there, what tree
    A and tree B do, and the model's optimal actions."""

    true_atoms: tuple[str, ...]
    over: bool
    a: Choice
    b: Choice
    optimal_actions: tuple[str, ...]

    def as_json(self) -> dict[str, object]:
        return {"true_atoms": list(self.true_atoms), "over": self.over,
                **self.a.as_json("a"), **self.b.as_json("b"),
                "optimal_actions": list(self.optimal_actions)}


@dataclass
class Behaviour:
    states: list[StateBehaviour] = field(default_factory=list)
    value_a: float = 0.0
    value_b: float = 0.0
    value_optimal: float = 0.0
    initial_a: float | None = None
    initial_b: float | None = None
    initial_optimal: float | None = None
    unknown: dict[str, list[str]] = field(default_factory=dict)  # tree → names

    def as_json(self) -> dict[str, object]:
        """The `behaviour` part of `btsynth diff --json`."""
        return {"states": [s.as_json() for s in self.states], "value_a": self.value_a, "value_b": self.value_b,
                "value_optimal": self.value_optimal, "percent_a": self.percent_a,
                "percent_b": self.percent_b, "initial_value_a": self.initial_a,
                "initial_value_b": self.initial_b,
                "initial_value_optimal": self.initial_optimal, "unknown_leaves": self.unknown}

    @property
    def percent_a(self) -> float | None:
        return _percent(self.value_a, self.value_optimal)

    @property
    def percent_b(self) -> float | None:
        return _percent(self.value_b, self.value_optimal)


def _percent(value: float, optimal: float) -> float | None:
    return 100.0 * value / optimal if optimal > 0 else None


def _key(text: str) -> str:
    """How leaf names and PPDDL forms are compared: case-folded, single spaces."""
    return "(" + " ".join(re.sub(r"[()]", " ", text).split()).casefold() + ")"


def bind(tree: Tree, mdp: MDP) -> tuple[Tree, list[str]]:
    """The tree with each leaf named by the PPDDL form it stands for, and the leaves the
    model lacks.

    A leaf matches by its `name` (`(infant-activity moving-away)`), else by its model ID
    against the IDs btsynth gives the model's atoms and actions (`InfantActivity_MovingAway`),
    case and spacing aside; label maps are applied before (`labels.rename_leaves`).  Where
    the file did not say whether a leaf is a Condition or an Action (no TreeNodesModel), the
    model does."""
    g = mdp.grounding
    atoms = ["(" + " ".join(x) + ")" for x in g.atoms] + \
        ["(" + " ".join(x) + ")" for x in sorted(g.static)]
    actions = [x.text for x in g.actions]
    kinds = {_key(t): (t, "Condition") for t in atoms} | \
        {_key(t): (t, "Action") for t in actions}
    taken: dict[str, str] = {}
    by_id = {model_id(t, taken): kinds[_key(t)] for t in atoms + actions}
    guessed = set(tree.guessed)
    unknown: set[str] = set()

    def rebind(node: Node) -> Node:
        children = tuple(rebind(c) for c in node.children)
        if not node.is_leaf or node.tag in BUILTIN_LEAVES:
            return replace(node, children=children)
        found = kinds.get(_key(node.name)) if node.name else None
        found = found or by_id.get(node.tag) or kinds.get(_key(node.tag))
        if found is None:
            unknown.add(node.name or node.tag)
            return node
        form, kind = found
        return replace(node, name=form, kind=kind if node.tag in guessed else node.kind)

    trees = tuple((i, rebind(root)) for i, root in tree.trees)
    models = {(n.tag, n.kind) for _, root in trees for n in root.walk() if n.is_leaf}
    return replace(tree, trees=trees, models=tuple(sorted(models)), guessed=()), \
        sorted(unknown)


def policy(tree: Tree, mdp: MDP, path: str = ""
           ) -> tuple[np.ndarray, list[str | None], list[str]]:
    """What `tree` does in every state of `mdp`: (S,) int64 the action it ticks where that
    action is available there (−1 elsewhere: the robot stops), the name of the leaf it
    ticks in each state (None: none), and the leaves the model lacks (`bind`).  A node
    one tick cannot evaluate is a `TreeError` located in `path`, the tree's file."""
    g = mdp.grounding
    variable = {"(" + " ".join(x) + ")": v for v, x in enumerate(g.atoms)}
    static = {"(" + " ".join(x) + ")" for x in g.static}
    actions = {x.text: i for i, x in enumerate(g.actions)}
    bound, unknown = bind(tree, mdp)
    root = expanded(bound, path)  # its SubTrees inlined, as BT.CPP builds it
    chosen = np.full(mdp.n_states, -1, dtype=np.int64)
    picked: list[str | None] = []
    for s in range(mdp.n_states):
        state = mdp.states[s]

        def holds(node: Node) -> bool:
            v = variable.get(node.name)
            return node.name in static if v is None else bool(state >> v & 1)

        try:
            _, running, _ = select(root, holds)
        except TreeError as error:  # a node without a one-tick meaning, at its line
            raise TreeError(error.message, path, error.line) from None
        picked.append((running.name or running.tag) if running is not None else None)
        index = actions.get(running.name) if running is not None else None
        if index is not None and mdp.available[index, s]:
            chosen[s] = index
    return chosen, picked, unknown


def behaviour(a: Tree, b: Tree, mdp: MDP, solution: Solution,
              paths: tuple[str, str] = ("", "")) -> Behaviour:
    """What each tree does in every state of `mdp`, and what it is worth.  Where the task
    is over (the policy has no action), the right thing is to do nothing.  `paths` are
    the trees' files, which an error about a tree names."""
    g = mdp.grounding
    actions = {x.text: i for i, x in enumerate(g.actions)}
    result = Behaviour()
    policies = []
    for name, given, path in (("a", a, paths[0]), ("b", b, paths[1])):
        taken, picked, unknown = policy(given, mdp, path)
        if unknown:
            result.unknown[name] = unknown
        policies.append((taken, picked))
    values = [evaluate_policy(mdp, solution.discount, p) for p, _ in policies]
    best = solution.q.max(axis=0, initial=-np.inf) if mdp.n_actions else np.zeros(0)
    over = solution.policy < 0
    for s in range(mdp.n_states):
        choices = []
        for _, picked in policies:
            chosen = picked[s]
            index = actions.get(chosen) if chosen is not None else None
            available = bool(index is not None and mdp.available[index, s])
            loss = None
            if not over[s] and index is not None and available:
                loss = float(best[s] - solution.q[index, s])
            choices.append(Choice(chosen, available,
                                  bool(index is not None and index in solution.optimal[s])
                                  or bool(over[s] and chosen is None), loss))
        result.states.append(StateBehaviour(
            tuple(mdp.true_atoms(s)), bool(over[s]), choices[0], choices[1],
            tuple(g.actions[x].text for x in solution.optimal[s])))
    result.value_a = float(values[0].mean()) if mdp.n_states else 0.0
    result.value_b = float(values[1].mean()) if mdp.n_states else 0.0
    result.value_optimal = float(solution.optimal_values.mean()) if mdp.n_states else 0.0
    if mdp.initial is not None:
        result.initial_a = float(values[0][mdp.initial])
        result.initial_b = float(values[1][mdp.initial])
        result.initial_optimal = float(solution.optimal_values[mdp.initial])
    return result


def edited(edits: list[Edit]) -> tuple[dict[int, str], dict[int, str]]:
    """The edit kind of each changed node of A and of B, by depth-first number."""
    return ({e.a: e.kind for e in edits if e.a is not None and e.kind != "match"},
            {e.b: e.kind for e in edits if e.b is not None and e.kind != "match"})
