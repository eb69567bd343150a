"""The policy optimal for the worst case over a fit's intervals (DESIGN.md §11, issue 23).

`btsynth fit --report R.json` gives every branch of every `probabilistic` a 95 % credible
interval [low, high].  The set of models whose numbers all lie in their intervals is an
*interval MDP* (Givan, Leach & Dean 2000; Nilim & El Ghaoui 2005; Wiesemann, Kuhn & Rustem
2013; Storm's interval models); the robust value is

    V(s) = max_a  min_{q ∈ Q(s,a)}  Σ_k q_k (r_k + γ V(t_k)),

the adversary (nature) choosing, at every visit of a state and action, a distribution q
over the action's outcomes k (successor t_k, reward r_k) from the set Q(s, a).

**The uncertainty set.**  An outcome of a ground action takes one branch of each
`probabilistic` it passes (`model_numbers.Outcome.choices`), and its probability is the
product of theirs.  Q(s, a) bounds each outcome's probability by the products of its
branches' bounds, [Π low, Π high], sums the bounds of outcomes that reach the same successor
with the same reward, and asks the result to sum to 1: the (s, a)-rectangular relaxation.
Where an action's outcomes come from one `probabilistic`, Q(s, a) is exactly the set its
intervals allow (summing a box ∩ simplex by groups gives the box ∩ simplex of the sums).
Where they come from several independent ones (or nested ones), Q(s, a) also holds
distributions no product of branch distributions gives: it is larger, so the robust value
is sound and more conservative.  Each node's intervals are first tightened to what the
others leave (low_i ≥ 1 − Σ_{j≠i} high_j, high_i ≤ 1 − Σ_{j≠i} low_j), which changes no
node's own set and narrows the products.  Rectangularity also lets nature pick anew at each
visit, so the set holds every fixed model with its numbers in their intervals (and every
model whose numbers change between visits within them): **the tree's value under every such
model is at least its worst-case value**, which the compile report states beside the point
model's value of the same tree.

A `probabilistic` the data never informed has no interval in the report (fit keeps its
numbers, and writes [null, null]): it gets **the prior's interval**, as `fit` gives a node
the data fix not at all.  Under the report's symmetric Dirichlet(α) over a node's K
categories (its branches, and "no change" where they sum below 1) each category's marginal
is Beta(α, (K − 1)α), and its central 95 % interval is the one `fit` computes for observed
nodes (`fit._node_fit`, the same quantile function) with no counts.  So an action no data
tried is worth its worst case under ignorance, not its written guess: the robust tree does
not move to what was never tried merely because what was tried did worse than written
(optimism under missing data, docs/gobot_loop/report.md).  `from_intervals` (explicit
intervals, the tests' and the API's) and `points` still take a node without intervals as
written.  A branch that sums to 1 with its siblings has no "no change": its bound is 0.

**The solver.**  The inner minimum is exact by sorting: start every outcome at its low,
then give the remaining mass 1 − Σ low to the outcomes in increasing order of
r_k + γ V(t_k), each up to its high (Nilim & El Ghaoui 2005 §6; Givan et al. 2000).
Robust policy iteration (Iyengar 2005 §4; Kaufman & Schaefer 2013) from the point model's
policy: evaluate the policy's worst case exactly — the adversary's own policy iteration:
its sorted distributions for the current values, then a linear solve, until no
distribution lowers a value by more than the tolerance — then improve where an action's
robust Q is better by more than the tolerance.  Both loops improve strictly over finitely
many vertices, so they end; at the end V is the robust Bellman operator's fixed point to
rounding, and the optimal action sets (every action within `solve.TIE_TOLERANCE` of the
best robust Q) feed the same synthesis and verification as every tree.  A discount of 1
is refused: the worst case may never end where the point model always does.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from bt_synth.errors import ModelError, SolverError
from bt_synth.mdp import MDP
from bt_synth.model_numbers import Catalogue, Node
from bt_synth.options import discount_text
from bt_synth.solve import TIE_TOLERANCE, Solution, evaluate_policy
from btsynth.errors import BtsynthError

MAX_STEPS = 1000
"""Improvement steps of either loop beyond which the solver gives up (never reached)."""
SLACK = 1e-9
"""How far the bounds of a node may miss summing around 1 (rounding of the report)."""


class ReportError(BtsynthError):
    """A fit report `--robust` cannot read, or one of another model; the message names the
    report and the entry."""


@dataclass(frozen=True)
class Report:
    """A fit report as read (parsed JSON), and where it was read, for `pipeline.run`."""

    data: object
    source: str


@dataclass(frozen=True)
class Bounds:
    """The interval of every category of one node (its branches, then "no change"), and
    whether the data gave them (`observed`), the prior did (`prior`: its α, where the report
    had no data for the node), or the numbers are taken as written (neither)."""

    node: Node
    low: tuple[float, ...]
    high: tuple[float, ...]
    observed: bool
    prior: float | None = None


@dataclass(frozen=True)
class Uncertainty:
    """The intervals of every node of a model, in the catalogue's order; `source` names
    where they were read."""

    bounds: tuple[Bounds, ...]
    source: str

    @property
    def observed(self) -> int:
        return sum(b.observed for b in self.bounds)

    @property
    def from_prior(self) -> int:
        """Nodes without data given the prior's interval."""
        return sum(b.prior is not None for b in self.bounds)

    @property
    def as_written(self) -> int:
        return len(self.bounds) - self.observed - self.from_prior

    def as_json(self) -> list[dict[str, object]]:
        return [{"where": f"{b.node.path}:{b.node.span.line}:{b.node.span.column}",
                 "action": b.node.action, "observed": b.observed,
                 "interval": "data" if b.observed else
                 "written" if b.prior is None else f"prior Dirichlet({b.prior:g})",
                 "intervals": [[lo, hi] for lo, hi in zip(b.low, b.high)]}
                for b in self.bounds]


def points(catalogue: Catalogue) -> Uncertainty:
    """Every number as written: the interval MDP that is the model itself."""
    return Uncertainty(tuple(Bounds(n, catalogue.values[n.index], catalogue.values[n.index],
                                    False) for n in catalogue.nodes), "the model")


def from_intervals(catalogue: Catalogue,
                   intervals: Mapping[int, Sequence[tuple[float, float]]],
                   source: str = "intervals") -> Uncertainty:
    """Intervals per node index (every category, "no change" last); other nodes as
    written.  The bounds are checked as a report's are."""
    bounds = []
    for node in catalogue.nodes:
        given = intervals.get(node.index)
        if given is None:
            values = catalogue.values[node.index]
            bounds.append(Bounds(node, values, values, False))
            continue
        if len(given) != node.categories:
            raise ReportError(f"{source}: {_where(node)} has {node.categories} categories "
                              f"(the branches and no change), not {len(given)}")
        bounds.append(_checked(node, [lo for lo, _ in given], [hi for _, hi in given],
                               f"{source}: {_where(node)}"))
    return Uncertainty(tuple(bounds), source)


def from_report(data: object, catalogue: Catalogue, source: str) -> Uncertainty:
    """The intervals of `btsynth fit --report FILE.json` (`fit.Fit.as_json`), read for the
    model of `catalogue`: the model the fit read (its numbers as written in the report) or
    the file fit wrote (its numbers as fitted).  A node without data gets the interval of
    the report's prior (`prior_bounds`).  A report of another model, a number the model
    lacks, an interval with low > high, one outside [0, 1], or a prior that is not a
    positive number is a `ReportError`."""
    if not isinstance(data, dict) or not isinstance(data.get("nodes"), list):
        raise ReportError(f"{source}: not a report of btsynth fit (no \"nodes\" list; "
                          "btsynth fit MODEL LOGS --report FILE.json writes one)")
    alpha = data.get("prior")
    if not isinstance(alpha, (int, float)) or isinstance(alpha, bool) or \
            not (math.isfinite(alpha) and alpha > 0):
        raise ReportError(f"{source}: \"prior\" is {_json_text(alpha)}, not the positive α "
                          "of the fit's Dirichlet prior (btsynth fit --report writes it): "
                          "a probabilistic without data gets the prior's interval")
    nodes: list[object] = data["nodes"]
    model = catalogue.nodes[0].path if catalogue.nodes else "the model"
    if len(nodes) < len(catalogue.nodes):
        missing = catalogue.nodes[len(nodes)]
        raise ReportError(f"{source}: the report names {len(nodes)} probabilistics, the "
                          f"model has {len(catalogue.nodes)} (not the one at "
                          f"{_where(missing)}): is it the report of another model?")
    bounds = []
    for i, entry in enumerate(nodes):
        at = f"{source}: nodes[{i}]"
        if not isinstance(entry, dict) or not isinstance(entry.get("branches"), list):
            raise ReportError(f"{at}: not a fitted probabilistic (no \"branches\" list)")
        where = f"{entry.get('line')}:{entry.get('col')} ({entry.get('action')})"
        if i >= len(catalogue.nodes):
            raise ReportError(f"{at}: the report names a probabilistic at {where} that "
                              f"{model} does not have (it has {len(catalogue.nodes)}): is "
                              "it the report of another model?")
        node = catalogue.nodes[i]
        if entry.get("line") != node.span.line or \
                str(entry.get("action", "")).casefold() != node.action.casefold():
            raise ReportError(f"{at}: the report's probabilistic at {where} is not the "
                              f"model's at {_where(node)} ({node.action}): is it the report "
                              "of another model?")
        bounds.append(_node_bounds(catalogue, node, entry["branches"], at, float(alpha)))
    return Uncertainty(tuple(bounds), source)


def _node_bounds(catalogue: Catalogue, node: Node, branches: list[object], at: str,
                 alpha: float) -> Bounds:
    n = len(node.probabilities)
    explicit = [b for b in branches if isinstance(b, dict) and b.get("branch") != "no change"]
    rest = [b for b in branches if isinstance(b, dict) and b.get("branch") == "no change"]
    if len(explicit) + len(rest) != len(branches) or len(explicit) != n or len(rest) > 1:
        raise ReportError(f"{at}: {len(branches)} branches where the model's probabilistic "
                          f"at {_where(node)} has {n} (and no change): is it the report of "
                          "another model?")
    intervals = []
    for k, branch in enumerate(explicit + rest):
        assert isinstance(branch, dict)
        number = catalogue.branch_number(node.index, k) if k < n else None
        if number is not None:
            said = [branch.get("written"), branch.get("fitted")]
            if not any(_same(text, number.value) for text in said):
                raise ReportError(
                    f"{at}: {number.where} is {number.written}, where the report's branch "
                    f"at {branch.get('line')}:{branch.get('col')} was written "
                    f"{said[0]} and fitted {said[1]}: is it the report of another model?")
        interval = branch.get("interval")
        if not (isinstance(interval, list) and len(interval) == 2):
            raise ReportError(f"{at}: branch {k}: interval is [low, high] (or [null, null] "
                              "where the data said nothing)")
        intervals.append(interval)
    if all(lo is None and hi is None for lo, hi in intervals):
        return prior_bounds(node, alpha)  # no data: what the prior allows
    low, high = [], []
    for k, (lo, hi) in enumerate(intervals):
        if not all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in (lo, hi)):
            raise ReportError(f"{at}: branch {k}: the interval [{lo}, {hi}] is not two "
                              "numbers")
        low.append(float(lo))
        high.append(float(hi))
    if not rest:
        low.append(0.0)  # the branches sum to 1: no change cannot happen
        high.append(0.0)
    return _checked(node, low, high, f"{at} ({_where(node)})")


def prior_bounds(node: Node, alpha: float) -> Bounds:
    """The interval a symmetric Dirichlet(α) gives every category of `node` before any data:
    each of its K categories (the branches, and "no change" where they sum below 1) has the
    marginal Beta(α, (K − 1)α), and its central 95 % interval, as `fit` computes intervals
    (`fit.CREDIBLE`, the same Beta quantile); "no change" of a node whose branches sum to 1
    is 0.  K = 1 (one branch of probability 1) is the point 1."""
    from scipy.special import betaincinv

    from bt_synth.fit import CREDIBLE
    K = len(node.probabilities) + (1 if node.rest else 0)
    if K == 1:
        low = high = 1.0
    else:
        low = float(betaincinv(alpha, (K - 1) * alpha, (1 - CREDIBLE) / 2))
        high = float(betaincinv(alpha, (K - 1) * alpha, 1 - (1 - CREDIBLE) / 2))
    lows, highs = [low] * K, [high] * K
    if not node.rest:
        lows.append(0.0)
        highs.append(0.0)
    found = _checked(node, lows, highs, _where(node))
    return Bounds(node, found.low, found.high, False, alpha)


def _json_text(x: object) -> str:
    return "missing" if x is None else repr(x)


def _checked(node: Node, low: Sequence[float], high: Sequence[float], at: str) -> Bounds:
    """The bounds, checked and tightened to what the others leave."""
    for k, (lo, hi) in enumerate(zip(low, high)):
        if not (math.isfinite(lo) and math.isfinite(hi) and 0 <= lo <= 1 and 0 <= hi <= 1):
            raise ReportError(f"{at}: branch {k}: the interval [{lo:g}, {hi:g}] is not "
                              "within [0, 1]")
        if lo > hi:
            raise ReportError(f"{at}: branch {k}: the interval [{lo:g}, {hi:g}] has low > "
                              "high")
    total_low, total_high = sum(low), sum(high)
    if total_low > 1 + SLACK or total_high < 1 - SLACK:
        raise ReportError(f"{at}: no distribution fits the intervals (their lows sum to "
                          f"{total_low:g}, their highs to {total_high:g})")
    tight_low = tuple(max(lo, 1 - (total_high - hi)) for lo, hi in zip(low, high))
    tight_high = tuple(min(hi, 1 - (total_low - lo)) for lo, hi in zip(low, high))
    return Bounds(node, tuple(min(a, b) for a, b in zip(tight_low, tight_high)),
                  tuple(max(a, b) for a, b in zip(tight_low, tight_high)), True)


def _same(text: object, value: Fraction) -> bool:
    if not isinstance(text, str):
        return False
    try:
        return Fraction(text) == value
    except (ValueError, ZeroDivisionError):
        return False


def _where(node: Node) -> str:
    return f"{node.path}:{node.span.line}:{node.span.column}"


# ---------------------------------------------------------------- the interval MDP


@dataclass(frozen=True)
class IntervalMDP:
    """The rows nature chooses in, one per selectable (action, state) pair off absorbing
    states, ordered by state and then action.

    Pairs: `pair_action`, `pair_state` (P,) int64; `start` (P + 1,) the first item of each.
    Items (one per successor and reward of a pair, K of them, by pair): `target` (K,) int64,
    `reward` (K,) float64 (the outcome's reward, the goal reward on entering a terminal goal
    included), `low`, `high` (K,) float64 the bounds of its probability.
    """

    mdp: MDP
    pair_action: np.ndarray
    pair_state: np.ndarray
    start: np.ndarray
    target: np.ndarray
    reward: np.ndarray
    low: np.ndarray
    high: np.ndarray

    @property
    def item_pair(self) -> np.ndarray:
        return np.repeat(np.arange(len(self.pair_action)), np.diff(self.start))

    def worst(self, V: np.ndarray, gamma: float) -> tuple[np.ndarray, np.ndarray]:
        """Nature's distribution for every pair against V (K,), and each pair's worst Q (P,):
        every item at its low, the rest of the mass to the lowest-valued items first (ties
        by item order), each up to its high."""
        value = self.reward + gamma * V[self.target]
        pair = self.item_pair
        order = np.lexsort((value, pair))
        width = (self.high - self.low)[order]
        spare = 1.0 - np.add.reduceat(self.low, self.start[:-1]) if len(pair) else \
            np.zeros(0)
        before = np.cumsum(width) - width  # the width of the items sorted before, in all pairs
        before -= before[self.start[:-1]][pair]  # … in the item's own pair
        q = np.empty_like(width)
        q[order] = self.low[order] + np.clip(spare[pair] - before, 0.0, width)
        return q, np.add.reduceat(q * value, self.start[:-1]) if len(pair) else np.zeros(0)


def interval_mdp(catalogue: Catalogue, mdp: MDP, uncertainty: Uncertainty) -> IntervalMDP:
    """The interval MDP of `mdp` (built from `catalogue`'s grounding) over `uncertainty`."""
    index = {s: i for i, s in enumerate(mdp.states)}
    goal = mdp.grounding.goal_reward if mdp.grounding.terminal_goal else 0.0
    low_of = [b.low for b in uncertainty.bounds]
    high_of = [b.high for b in uncertainty.bounds]
    absorbing = mdp.terminal | mdp.dead_end
    actions, states = np.nonzero(mdp.selectable & ~absorbing[None, :])
    order = np.lexsort((actions, states))
    pair_action, pair_state = actions[order].astype(np.int64), states[order].astype(np.int64)
    start = [0]
    target: list[int] = []
    reward: list[float] = []
    low: list[float] = []
    high: list[float] = []
    for a, i in zip(pair_action.tolist(), pair_state.tolist()):
        state = mdp.states[i]
        items: dict[tuple[int, float], list[float]] = {}
        for o in catalogue.outcomes(a, state):
            lo = hi = 1.0
            for node, category in o.choices:
                lo *= low_of[node][category]
                hi *= high_of[node][category]
            j = index.get(o.successor(state))
            if j is None:
                if lo > 0:
                    raise ModelError(f"an outcome of {mdp.grounding.actions[a].text} in "
                                     f"state {' '.join(mdp.true_atoms(i)) or '(none)'} "
                                     "leaves the state space with probability at least "
                                     f"{lo:g} in {uncertainty.source} (--states valid?)")
                continue
            r = o.reward() + (goal if mdp.terminal[j] else 0.0)
            bound = items.setdefault((j, r), [0.0, 0.0])
            bound[0] += lo
            bound[1] += hi
        for (j, r), (lo, hi) in sorted(items.items()):
            target.append(j)
            reward.append(r)
            low.append(min(lo, 1.0))
            high.append(min(hi, 1.0))
        start.append(len(target))
    return IntervalMDP(mdp, pair_action, pair_state, np.asarray(start, dtype=np.int64),
                       np.asarray(target, dtype=np.int64), np.asarray(reward),
                       np.asarray(low), np.asarray(high))


# ---------------------------------------------------------------- robust policy iteration


@dataclass(frozen=True)
class Robust:
    """The robust solution (`solution`: values, Q and optimal sets of the worst case), and
    the adversary's distribution against the optimal values (`worst`, per item)."""

    solution: Solution
    model: IntervalMDP
    worst: np.ndarray
    evaluations: int  # linear solves of both loops


def solve(model: IntervalMDP, discount: float, start: np.ndarray | None = None) -> Robust:
    """The policy optimal for the worst case over `model`, by robust policy iteration
    from `start` (the point model's policy, or the first selectable action)."""
    mdp = model.mdp
    if not 0 < discount < 1:
        raise SolverError(f"--robust needs a discount below 1 (not {discount_text(discount)}): the "
                          "worst case over the intervals may never end")
    S, A = mdp.n_states, mdp.n_actions
    P = len(model.pair_action)
    # Each state's pairs, for the max over actions.
    state_start = np.flatnonzero(np.r_[True, model.pair_state[1:] != model.pair_state[:-1]]) \
        if P else np.zeros(0, dtype=np.int64)
    owners = model.pair_state[state_start]
    pair_of = np.full((A, S), -1, dtype=np.int64)
    pair_of[model.pair_action, model.pair_state] = np.arange(P)
    policy = np.full(S, -1, dtype=np.int64)
    policy[owners] = model.pair_action[state_start]
    if start is not None:
        usable = (start >= 0) & (pair_of[np.maximum(start, 0), np.arange(S)] >= 0)
        policy = np.where(usable, start, policy)
    evaluations = 0
    V = np.zeros(S)
    for _ in range(MAX_STEPS):
        V, steps = _evaluate(model, policy, pair_of, discount, V)
        evaluations += steps
        tolerance = TIE_TOLERANCE * max(1.0, float(np.abs(V).max(initial=0.0)))
        _, q = model.worst(V, discount)
        best, greedy = _best(q, state_start, model.pair_action)
        current = np.full(S, -np.inf)
        acting = policy >= 0
        current[acting] = q[pair_of[policy[acting], np.flatnonzero(acting)]]
        better = np.zeros(S, dtype=bool)
        better[owners] = best > current[owners] + tolerance
        if not better.any():
            break
        policy[owners[better[owners]]] = greedy[better[owners]]
    else:
        raise SolverError("robust policy iteration did not settle in "
                          f"{MAX_STEPS} steps")
    worst, q_pairs = model.worst(V, discount)
    Q = np.full((A, S), -np.inf)
    Q[model.pair_action, model.pair_state] = q_pairs
    best_q = np.zeros(S)
    if P:
        best_q[owners] = np.maximum.reduceat(q_pairs, state_start)
    tolerance = TIE_TOLERANCE * max(1.0, float(np.abs(V).max(initial=0.0)))
    within = Q >= best_q[None, :] - tolerance
    optimal = tuple(tuple(int(a) for a in np.flatnonzero(within[:, s])) if policy[s] >= 0
                    else () for s in range(S))
    lowest = np.array([o[0] if o else -1 for o in optimal], dtype=np.int64)
    values, steps = _evaluate(model, lowest, pair_of, discount, V)
    solution = Solution(lowest, values, V, Q, optimal, discount, 0.0,
                        "robust policy iteration (interval MDP)", evaluations + steps,
                        0.0)
    return Robust(solution, model, worst, evaluations + steps)


def _best(q: np.ndarray, state_start: np.ndarray, pair_action: np.ndarray
          ) -> tuple[np.ndarray, np.ndarray]:
    """Per state with pairs: the best Q and the lowest action reaching it."""
    if not len(q):
        return np.zeros(0), np.zeros(0, dtype=np.int64)
    best = np.maximum.reduceat(q, state_start)
    owner = np.repeat(np.arange(len(state_start)), np.diff(np.r_[state_start, len(q)]))
    at_best = np.flatnonzero(q == best[owner])
    first = at_best[np.r_[True, owner[at_best][1:] != owner[at_best][:-1]]]
    return best, pair_action[first]


def _evaluate(model: IntervalMDP, policy: np.ndarray, pair_of: np.ndarray, discount: float,
              V: np.ndarray) -> tuple[np.ndarray, int]:
    """The worst-case value of `policy` (S,), exact to rounding: nature's policy iteration
    from its distributions against `V`; and how many linear solves it took."""
    S = model.mdp.n_states
    acting = np.flatnonzero(policy >= 0)
    pairs = pair_of[policy[acting], acting]
    if (pairs < 0).any():
        raise SolverError("internal error: a robust policy picks an action it cannot take")
    first, last = model.start[pairs], model.start[pairs + 1]
    counts = last - first
    items = np.repeat(first - np.r_[0, np.cumsum(counts)[:-1]], counts) + np.arange(counts.sum())
    rows = np.repeat(acting, counts)
    cols = model.target[items]
    previous: np.ndarray | None = None
    for step in range(1, MAX_STEPS + 1):
        q, _ = model.worst(V, discount)
        if previous is not None:
            values = model.reward[items] + discount * V[cols]
            tolerance = TIE_TOLERANCE * max(1.0, float(np.abs(V).max(initial=0.0)))
            lower = np.bincount(rows, weights=q[items] * values, minlength=S)
            kept = np.bincount(rows, weights=previous * values, minlength=S)
            if not (lower < kept - tolerance).any():
                return V, step - 1
        previous = q[items]
        V = _linear(S, rows, cols, previous, model.reward[items], discount)
    raise SolverError(f"the worst case of a policy did not settle in {MAX_STEPS} steps")


def _linear(S: int, rows: np.ndarray, cols: np.ndarray, probabilities: np.ndarray,
            rewards: np.ndarray, discount: float) -> np.ndarray:
    """Solve V = r + γ P V for the fixed distributions (rows without items: V = 0)."""
    r = np.bincount(rows, weights=probabilities * rewards, minlength=S)
    if S <= 512:
        matrix = np.identity(S)
        np.add.at(matrix, (rows, cols), -discount * probabilities)
        result: np.ndarray = np.linalg.solve(matrix, r)
        return result
    import scipy.sparse as sp
    import scipy.sparse.linalg as spla
    system = sp.identity(S, format="csc") - discount * sp.csc_matrix(
        (probabilities, (rows, cols)), shape=(S, S))
    return np.asarray(spla.spsolve(system, r), dtype=np.float64).reshape(S)


# ---------------------------------------------------------------- what the tree guarantees


@dataclass(frozen=True)
class Guarantee:
    """At the initial state: the robust optimum, the tree's own worst case (its policy's
    exact robust value), the tree's value in the point model, and the point optimum; and
    where the robust tree leaves the point model's optimal sets."""

    robust_value: float
    tree_worst_case: float
    tree_point_value: float
    point_optimal: float
    moved: tuple[int, ...]  # states whose tree action is not optimal in the point model
    outside: int  # numbers written outside their intervals (the data disagree)

    def as_json(self, mdp: MDP, uncertainty: Uncertainty, tree: Sequence[int | None]
                ) -> dict[str, object]:
        names = [a.text for a in mdp.grounding.actions]
        return {
            "source": uncertainty.source,
            "uncertainty_set": "(s,a)-rectangular: each outcome's probability within the "
                               "product of its branches' intervals, outcomes to one "
                               "successor summed, summing to 1 (bt_synth/robust.py)",
            "guarantee": (f"under every model whose probabilities lie in their intervals, "
                          f"the tree's expected discounted reward from the initial state is "
                          f"at least {self.tree_worst_case:.6g} (its worst case; the robust "
                          f"optimum is {self.robust_value:.6g}); in the point model (the "
                          f"numbers of the file compiled) the same tree earns "
                          f"{self.tree_point_value:.6g}, the point optimum is "
                          f"{self.point_optimal:.6g}"),
            "robust_value": self.robust_value, "tree_worst_case": self.tree_worst_case,
            "tree_point_value": self.tree_point_value, "point_optimal": self.point_optimal,
            "observed": uncertainty.observed,
            "prior_interval": uncertainty.from_prior,
            "taken_as_written": uncertainty.as_written,
            "written_outside_interval": self.outside,
            "moved": [{"state": mdp.true_atoms(s), "action": names[a]}
                      for s in self.moved if (a := tree[s]) is not None],
            "intervals": uncertainty.as_json(),
        }


def guarantee(robust: Robust, point: Solution, tree: Sequence[int | None],
              catalogue: Catalogue, uncertainty: Uncertainty) -> Guarantee:
    """What the tree, which picks `tree[s]` in each state, is worth at the initial state in
    the worst case and in the point model (both evaluated exactly)."""
    model, mdp = robust.model, robust.model.mdp
    S = mdp.n_states
    policy = np.array([-1 if a is None else a for a in tree], dtype=np.int64)
    pair_of = np.full((mdp.n_actions, S), -1, dtype=np.int64)
    pair_of[model.pair_action, model.pair_state] = np.arange(len(model.pair_action))
    worst, _ = _evaluate(model, policy, pair_of, robust.solution.discount,
                         robust.solution.optimal_values)
    in_point = evaluate_policy(mdp, robust.solution.discount, policy)
    i = mdp.initial if mdp.initial is not None else 0
    moved = tuple(s for s in range(S) if tree[s] is not None and tree[s] not in point.optimal[s])
    outside = sum(1 for b in uncertainty.bounds if b.observed
                  for v, lo, hi in zip(catalogue.values[b.node.index], b.low, b.high)
                  if not lo - SLACK <= v <= hi + SLACK)
    return Guarantee(float(robust.solution.optimal_values[i]), float(worst[i]),
                     float(in_point[i]), float(point.optimal_values[i]), moved, outside)


def worst_case(catalogue: Catalogue, mdp: MDP, uncertainty: Uncertainty, discount: float,
               tree: Sequence[int | None]) -> float:
    """The worst case over `uncertainty` of the tree that picks `tree[s]` in each state
    (any tree: the written model's, a point refit's), at the initial state, exactly."""
    model = interval_mdp(catalogue, mdp, uncertainty)
    S = mdp.n_states
    policy = np.array([-1 if a is None else a for a in tree], dtype=np.int64)
    pair_of = np.full((mdp.n_actions, S), -1, dtype=np.int64)
    pair_of[model.pair_action, model.pair_state] = np.arange(len(model.pair_action))
    values, _ = _evaluate(model, policy, pair_of, discount, np.zeros(S))
    return float(values[mdp.initial if mdp.initial is not None else 0])
