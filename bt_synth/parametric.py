"""A model's MDP as a function of one of its numbers, and a fixed policy's advantages.

`sensitivity` asks, for one number θ (a branch probability or a reward written in the
file, `model_numbers.Number`), where the advantage
A(s, a; θ) = R(s, a; θ) + γ P(s, a; θ)·V^π(θ) − V^π(s; θ) of an action over the solved
policy π's first turns positive.  `Analysis` holds the model's labelled outcomes once;
`Analysis.interval` builds, per number, a `Parametric`: the ground rows the number enters
(each outcome's probability as a product of its choices' categories, the number's node's
in θ; each outcome's reward, the number's own uses in θ), and the states whose value can
depend on it — those from which π reaches such a row through any outcome that may get
probability.  One evaluation at θ solves V^π on those states only and returns the
advantages of every pair that may move.

A reward enters R linearly: the advantages are affine, two evaluations give every
crossing exactly.  A probability enters P (and R through the outcome weights)
polynomially: the advantages are rational in θ, evaluated on `GRID` to bracket the first
crossing, which Brent's method (`scipy.optimize.brentq`) then finds to ~1e-13 (the
argument of parametric policy iteration; policy improvement: Howard 1960, Puterman 1994
§6.4).  Past each crossing the whole moved MDP is solved again (`solve.solve`, from π) to
name the states that really change (`Change`).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field, replace

import numpy as np
import scipy.sparse as sp

from bt_synth.errors import ModelError
from bt_synth.mdp import MDP
from bt_synth.model_numbers import Catalogue, Number
from bt_synth.solve import TIE_TOLERANCE, Solution, depths

GRID = (1e-9, 1e-7, 1e-5, 1e-3, 1e-2, *(k / 48 for k in range(1, 49)))
"""Where a probability's advantages are evaluated to bracket the first crossing, as shares
of the way from the written value to the end of its range; the first points catch a tie
that breaks as soon as the number moves."""
NOISE = 1e-12
PAIR_BLOCK = 1024
"""Pairs whose advantages at every grid value are computed at once (`largest_many`)."""
LEVELS_FROM = 200
"""States of D from which an acyclic system is solved by substitution (`Levels`)."""
"""Advantages below this (times max(1, |V|)) are rounding: not a crossing."""


@dataclass(frozen=True)
class Change:
    """The first action change at one end of an interval."""

    state: tuple[str, ...]  # its true atoms
    before: str  # π's action there, in PPDDL form
    after: str  # the action that becomes better
    states: int  # how many states change at that value (symmetric copies included)

    def as_json(self) -> dict[str, object]:
        return {"state": list(self.state), "from": self.before, "to": self.after,
                "states": self.states}


@dataclass(frozen=True)
class Interval:
    """Where one number may lie with the policy still optimal.

    `lower`/`upper` are None where the policy stays optimal up to the end of the number's
    range (`low_limit`/`high_limit`, None for a reward's infinite range).  `rows` counts
    the ground (action, state) pairs the number enters.  `verified` is None unless
    `verify` ran, then whether `pipeline.run` agreed at both ends.
    """

    number: Number
    lower: float | None
    upper: float | None
    at_lower: Change | None
    at_upper: Change | None
    low_limit: float | None
    high_limit: float | None
    rows: int
    verified: bool | None = None

    @property
    def relative_width(self) -> float:
        """(upper − lower) / |value| (an open side counts as infinite; |value| at least 1e-12)."""
        low = -math.inf if self.lower is None else self.lower
        high = math.inf if self.upper is None else self.upper
        return (high - low) / max(abs(float(self.number.value)), 1e-12)

    @property
    def relative_margin(self) -> float:
        """How far the nearer end lies, relative to |value| (infinite when neither is)."""
        value = float(self.number.value)
        near = min(math.inf if self.lower is None else value - self.lower,
                   math.inf if self.upper is None else self.upper - value)
        return near / max(abs(value), 1e-12)

    def as_json(self) -> dict[str, object]:
        n = self.number
        width = self.relative_width
        return {
            "path": n.path, "line": n.line, "col": n.col, "kind": n.kind,
            "written": n.written, "value": float(n.value),
            "lower": self.lower, "upper": self.upper,
            "at_lower": self.at_lower.as_json() if self.at_lower else None,
            "at_upper": self.at_upper.as_json() if self.at_upper else None,
            "range": [self.low_limit, self.high_limit],
            "relative_width": width if math.isfinite(width) else None,
            "rows": self.rows, "verified": self.verified,
        }


@dataclass
class Rows:
    """The parametric part of the model for one number.

    `rows` (F,) the stacked rows a·S + s the number enters; per outcome of those rows:
    `at` its row's position in `rows`, `target` its successor, `factor` the product of its
    other choices' probabilities, `powers` (n, C) how often it takes each category of the
    number's node, `reward` its reward without the number, `uses` how often it pays the
    number.  `pair` numbers the distinct (row, successor) entries, `entries` (E, 2) them.
    """

    rows: np.ndarray
    at: np.ndarray
    target: np.ndarray
    factor: np.ndarray
    powers: np.ndarray
    reward: np.ndarray
    uses: np.ndarray
    pair: np.ndarray
    entries: np.ndarray


@dataclass(frozen=True)
class OutcomeTable:
    """The labelled outcomes of all rows as arrays: per outcome its row and successor; per
    branch choice its outcome, node, category and probability; per gain its outcome, number
    and amount (each in the order the outcome lists them)."""

    row: np.ndarray
    target: np.ndarray
    choice_outcome: np.ndarray
    choice_node: np.ndarray
    choice_category: np.ndarray
    choice_value: np.ndarray
    gain_outcome: np.ndarray
    gain_number: np.ndarray
    gain_amount: np.ndarray


@dataclass
class Parametric:
    """What one number's evaluations share.

    D (`solve_states`) are the states whose value may change; their π rows give the system
    (I − γ P_π[D, D]) V_D = R_π[D] + γ P_π[D, ¬D] V₀[¬D].  The constant part of that system
    (the rows the number does not enter) is `system_*` (COO, D-local) and `rhs_base`; the
    number's entries add to it.  The monitored pairs (a state where π acts, another action
    whose Q or the state's value may move) read `pair_base` (their constant rows) and the
    number's entries.  `entry_row`/`entry_col` place each distinct entry of the number's
    rows: a row of D (`entry_row` < |D|) or of the pairs (`entry_row` − |D|).
    """

    number: Number
    param: Rows
    categories: Callable[[float], np.ndarray]  # θ → the node's category probabilities
    solve_states: np.ndarray  # D
    in_d: np.ndarray  # (S,) bool
    system_row: np.ndarray
    system_col: np.ndarray
    system_val: np.ndarray
    rhs_base: np.ndarray  # (|D|,) R_π[D] + γ P_π[D, ¬D] V₀[¬D] over the constant rows
    pair_base: sp.csr_matrix  # the pairs' constant rows (the number's rows emptied)
    pair_reward: np.ndarray  # their rewards (0 in the number's rows)
    pair_state: np.ndarray
    pair_action: np.ndarray
    row_place: np.ndarray  # per row of the number: its place, D rows first, then pairs
    entry_row: np.ndarray
    entry_col: np.ndarray
    d_local: np.ndarray  # (S,) the D-local index of a state of D, −1 elsewhere
    cache: dict[float, np.ndarray] = field(default_factory=dict)
    levels: Levels | None | bool = False  # False: not yet looked at; None: D has a cycle
    single: np.ndarray | None | bool = False  # per entry the one category it takes (C: none)
    gather: tuple[sp.csr_matrix, sp.csr_matrix] | None = None  # categories → entries, rows
    scatter: tuple[sp.csr_matrix, ...] | None = None  # the number's parts → D and pairs
    pairs: PairRows | None = None  # the monitored pairs' advantages as sparse products
    parts: SingleParts | None = None  # `largest_many`'s products where `single` holds
    folded: tuple[sp.csr_matrix, sp.csr_matrix, sp.csr_matrix, np.ndarray] | None = None

    def sibling(self, number: Number, moves: Callable[[float], np.ndarray]) -> Parametric:
        """The same rows for another branch of the same node: everything but the number,
        how it moves the categories and the evaluations already made is shared."""
        return replace(self, number=number, categories=moves, cache={})

    def keep(self, other: Parametric) -> None:
        """Keep what `other`, a sibling, built at its evaluations (the same for both)."""
        self.levels, self.single = other.levels, other.single
        self.gather, self.scatter, self.pairs = other.gather, other.scatter, other.pairs
        self.parts, self.folded = other.parts, other.folded


@dataclass(frozen=True)
class PairRows:
    """The monitored pairs' advantages A = γ P V + R − V(s) as sparse rows over V (one
    product for all the values of the number at once).  The pairs the number does not
    enter (`blocks` of PAIR_BLOCK: the rows γP − 1ₛ and R) are ordered by `reach`, the
    smallest change of the values that can make their advantage positive: A moves from
    its written value A₀ by at most ‖γP − 1ₛ‖₁ · max|V − V₀|, so a pair reaches 0 only once
    max|V − V₀| exceeds −A₀ / ‖γP − 1ₛ‖₁ (ties, A₀ ≥ 0, at −inf).  For the pairs it does
    enter (`touched`), the same rows with the number's rewards (`rewards`, over its rows)
    and entries (`entries`, over its entries into pairs) to add."""

    blocks: list[tuple[sp.csr_matrix, np.ndarray]]
    reach: np.ndarray
    touched: sp.csr_matrix
    touched_reward: np.ndarray
    rewards: sp.csr_matrix
    entries: sp.csr_matrix


@dataclass(frozen=True)
class SingleParts:
    """Where each outcome takes at most one of the node's categories, every entry's
    probability and every row's reward is a fixed combination of the categories'
    probabilities (K per value), so `largest_many` reads them as products with those:
    `needed` (entries, K) for the entries it reads one by one (into ¬D, into pairs, D's
    self-loops, in entry order), `by_row` (rows, K) the rows' rewards, `moved` (entries
    into D, K) for `Levels.solve_single`, `rhs` (|D|, K) what the number adds to D's right
    side (its rows' rewards, its entries into ¬D times γV₀), `loops` (D's moved self-loops,
    K); `to_pairs` picks the needed entries into pairs, `pair_cols` their successors."""

    needed: sp.csr_matrix
    by_row: sp.csr_matrix
    moved: sp.csr_matrix
    rhs: sp.csr_matrix
    loops: sp.csr_matrix
    to_pairs: np.ndarray
    pair_cols: np.ndarray


class Levels:
    """The D system solved by substitution, where π's graph on D has no cycle.

    In an episodic model (a trial that moves on, a counter that only rises) V_D of a state
    depends only on states after it: in the order of `depth` (the longest path to a state
    that depends on none) the system is triangular, and each depth is one vectorized step,
    V = (r + γ Σ P V) / (1 − γ P_ss), with the values of the depths below already known.
    Exact to rounding like the direct solve, and several times faster than SuperLU on the
    ABA trial (5,832 states of D, ~50 depths)."""

    def __init__(self, n: int, rows: np.ndarray, cols: np.ndarray, values: np.ndarray,
                 moved_rows: np.ndarray, moved_cols: np.ndarray, depth: np.ndarray,
                 gamma: float) -> None:
        self.n, self.gamma = n, gamma
        self.groups = [np.flatnonzero(depth == d) for d in range(int(depth.max()) + 1)]
        loop = rows == cols
        self.diagonal = np.ones(n)
        np.add.at(self.diagonal, rows[loop], -gamma * values[loop])
        self.fixed = self._by_depth(rows[~loop], cols[~loop], depth)
        self.fixed_values = [gamma * values[~loop][k] for k in self.fixed[2]]
        self.moved_loop = moved_rows == moved_cols
        self.moved = self._by_depth(moved_rows[~self.moved_loop], moved_cols[~self.moved_loop],
                                    depth)
        self.moved_loop_rows = moved_rows[self.moved_loop]
        self.depth = depth
        self.moved_free = (moved_rows[~self.moved_loop], moved_cols[~self.moved_loop])
        self.single: _Single | None = None  # `solve_single`'s rows, built at its first call
        # For `solve_many`: per depth, the entries sorted by row (the moved ones summed by
        # `reduceat`, the fixed ones as one CSR matrix: a sparse × dense product per depth).
        self.fixed_sorted = [_sorted_by_row(r, c) for r, c in zip(self.fixed[0],
                                                                  self.fixed[1])]
        self.moved_sorted = [_sorted_by_row(r, c) for r, c in zip(self.moved[0],
                                                                  self.moved[1])]
        self.fixed_rows: list[tuple[np.ndarray, sp.csr_matrix | None]] = [
            (targets, sp.csr_matrix((values[order], cols, np.append(starts, len(cols))),
                                    shape=(len(targets), n)) if len(targets) else None)
            for values, (targets, cols, order, starts) in zip(self.fixed_values,
                                                              self.fixed_sorted)]

    @staticmethod
    def _by_depth(rows: np.ndarray, cols: np.ndarray, depth: np.ndarray
                  ) -> tuple[list[np.ndarray], list[np.ndarray], list[np.ndarray]]:
        """Per depth: the entries' rows, columns and their indices among the given ones."""
        at = depth[rows]
        order = np.argsort(at, kind="stable")
        bounds = np.searchsorted(at[order], np.arange(int(depth.max()) + 2))
        pick = [order[bounds[d]:bounds[d + 1]] for d in range(len(bounds) - 1)]
        return [rows[k] for k in pick], [cols[k] for k in pick], pick

    def solve(self, moved_values: np.ndarray, rhs: np.ndarray) -> np.ndarray:
        diagonal = self.diagonal.copy()
        np.add.at(diagonal, self.moved_loop_rows,
                  -self.gamma * moved_values[self.moved_loop])
        values = self.gamma * moved_values[~self.moved_loop]
        V = np.zeros(self.n)
        total = rhs.copy()
        for d, group in enumerate(self.groups):
            if d:
                rows, cols = self.fixed[0][d], self.fixed[1][d]
                if len(rows):
                    np.add.at(total, rows, self.fixed_values[d] * V[cols])
                rows, cols, pick = self.moved[0][d], self.moved[1][d], self.moved[2][d]
                if len(rows):
                    np.add.at(total, rows, values[pick] * V[cols])
            V[group] = total[group] / diagonal[group]
        return V

    def solve_many(self, moved_values: np.ndarray, rhs: np.ndarray) -> np.ndarray:
        """`solve` for several values of the number at once: `moved_values` (m, T) and
        `rhs` (n, T), one column each; the same substitution, a depth at a time for all
        columns (for bracketing: the order of the sums may differ from `solve` in the
        last bits)."""
        T = rhs.shape[1]
        diagonal = np.repeat(self.diagonal[:, None], T, axis=1)
        np.add.at(diagonal, self.moved_loop_rows,
                  -self.gamma * moved_values[self.moved_loop])
        values = self.gamma * moved_values[~self.moved_loop]
        V = np.zeros((self.n, T))
        total = rhs.copy()
        for d, group in enumerate(self.groups):
            if d:
                targets, rows = self.fixed_rows[d]
                if rows is not None:
                    total[targets] += rows @ V
                targets, cols, order, starts = self.moved_sorted[d]
                if len(targets):
                    total[targets] += np.add.reduceat(
                        values[self.moved[2][d][order]] * V[cols], starts, axis=0)
            V[group] = total[group] / diagonal[group]
        return V

    def solve_single(self, weights: sp.csr_matrix, ext: np.ndarray, loop_values: np.ndarray,
                     rhs: np.ndarray) -> np.ndarray:
        """`solve_many` where each moved entry is a fixed combination of the node's
        categories: `weights` (moved entries, K) the combination, `ext` (T, K) the
        categories' probabilities at each value, `loop_values` (moved self-loops, T).  A moved entry into state j of category c
        reads c's probability times V(j), kept once per distinct (c, j) as each depth is
        solved, so a depth's moved sums are one sparse product too (for bracketing: the
        order of the sums differs from `solve` in the last bits)."""
        if self.single is None:
            self.single = _Single(self, weights)
        single = self.single
        T = rhs.shape[1]
        diagonal = np.repeat(self.diagonal[:, None], T, axis=1)
        np.add.at(diagonal, self.moved_loop_rows, -self.gamma * loop_values)
        V = np.zeros((self.n, T))
        read = np.zeros((len(single.category), T))  # per (c, j): p_c · V(j)
        by_category = np.ascontiguousarray(ext.T)
        total = rhs.copy()
        for d, group in enumerate(self.groups):
            if d:
                targets, rows = self.fixed_rows[d]
                if rows is not None:
                    total[targets] += rows @ V
                targets, rows = single.rows[d]
                if rows is not None:
                    total[targets] += rows @ read
            V[group] = total[group] / diagonal[group]
            u = single.ready[d]
            if len(u):
                read[u] = by_category[single.category[u]] * V[single.state[u]]
        return V


class _Single:
    """`Levels.solve_single`'s structure: the distinct (category, state) pairs the moved
    entries read, per depth the moved sums as a sparse matrix over them, and per depth
    the pairs whose state it solves."""

    def __init__(self, levels: Levels, weights: sp.csr_matrix) -> None:
        n = levels.n
        free = np.flatnonzero(~levels.moved_loop)
        rows, cols = levels.moved_free
        found = weights[free].tocoo()
        entry, category, value = found.row, found.col.astype(np.int64), found.data
        keys, read = np.unique(category * n + cols[entry], return_inverse=True)
        self.category, self.state = np.divmod(keys, n)
        at = levels.depth[rows[entry]]
        self.rows: list[tuple[np.ndarray, sp.csr_matrix | None]] = []
        self.ready: list[np.ndarray] = []
        state_depth = levels.depth[self.state]
        for d in range(len(levels.groups)):
            here = np.flatnonzero(at == d)
            targets, local = np.unique(rows[entry[here]], return_inverse=True)
            self.rows.append((targets, sp.csr_matrix(
                (levels.gamma * value[here], (local, read[here])),
                shape=(len(targets), len(keys))) if len(here) else None))
            self.ready.append(np.flatnonzero(state_depth == d))


def _sorted_by_row(rows: np.ndarray, cols: np.ndarray
                   ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(distinct rows, columns in row order, that order, where each row's run starts)."""
    order = np.argsort(rows, kind="stable")
    r = rows[order]
    starts = np.flatnonzero(np.r_[True, r[1:] != r[:-1]]) if len(r) else np.zeros(0, int)
    return r[starts], cols[order], order, starts


class Analysis:
    def __init__(self, catalogue: Catalogue, mdp: MDP, solution: Solution) -> None:
        self.catalogue, self.mdp, self.solution = catalogue, mdp, solution
        self.S, self.A = mdp.n_states, mdp.n_actions
        self.gamma = solution.discount
        self.policy = solution.policy
        self.V0 = solution.values
        self.scale = max(1.0, float(np.abs(self.V0).max(initial=0.0)))
        self.P = sp.vstack(mdp.P, format="csr") if self.A else sp.csr_matrix((0, self.S))
        self.R = mdp.R.reshape(-1)
        self.notes: list[str] = []
        self._coo: sp.coo_matrix | None = None
        self._table: OutcomeTable | None = None  # built below
        self._shared: dict[int | None, Parametric] = {}  # the last node's problem
        self.index = {s: i for i, s in enumerate(mdp.states)}
        goal = mdp.grounding.goal_reward if mdp.grounding.terminal_goal else 0.0
        self.goal_reward = goal
        # Every selectable row's labelled outcomes, flat (`OutcomeTable`), in row order.
        actions, states = np.nonzero(mdp.selectable & ~mdp.terminal)
        table = _outcome_table if len(mdp.grounding.atoms) <= 62 else _outcome_table_by_state
        t = self._table = table(catalogue, mdp, actions, states)
        # Which rows each number enters (ascending).
        self.of_node = _rows_by(t.row[t.choice_outcome], t.choice_node)
        written = t.gain_number >= 0
        self.of_reward = _rows_by(t.row[t.gain_outcome[written]], t.gain_number[written])
        self.to_goal: list[int] = np.unique(t.row[mdp.terminal[t.target]]).tolist()
        self._check_rows(actions.astype(np.int64) * self.S + states)

    def _check_rows(self, rows: np.ndarray) -> None:
        """The labelled outcomes must rebuild the MDP's `rows`: they are what is moved."""
        t = self._outcome_table()
        q = np.ones(len(t.row))
        np.multiply.at(q, t.choice_outcome, t.choice_value)  # in each outcome's order
        gain = np.zeros(len(t.row))
        np.add.at(gain, t.gain_outcome, t.gain_amount)
        gain += np.where(self.mdp.terminal[t.target], self.goal_reward, 0.0)
        shape = (self.A * self.S, self.S)
        rebuilt = sp.csr_matrix((q, (t.row, t.target)), shape=shape)  # duplicates add
        kept = np.zeros(self.A * self.S)
        kept[rows] = 1.0
        wrong = abs(rebuilt - sp.diags(kept) @ self.P).tocsr()
        bad = np.zeros(self.A * self.S, dtype=bool)
        bad[np.repeat(np.arange(self.A * self.S), np.diff(wrong.indptr))[wrong.data > 1e-9]] \
            = True
        reward = np.bincount(t.row, weights=q * gain, minlength=self.A * self.S)[rows]
        bad[rows[np.abs(reward - self.R[rows]) > 1e-9 * np.maximum(1.0, np.abs(reward))]] \
            = True
        if bad.any():
            a, i = divmod(int(np.flatnonzero(bad)[0]), self.S)
            raise ModelError(f"internal error: the labelled outcomes of "
                             f"{self.mdp.grounding.actions[a].text} in state "
                             f"{' '.join(self.mdp.true_atoms(i))} do not rebuild the MDP")

    # -- one number

    def interval(self, number: Number) -> Interval:
        """Where π stops being optimal as `number` moves down and up, and how."""
        low_limit, high_limit = limits(self.catalogue, number)
        rows = self._rows_of(number)
        if not rows:
            return Interval(number, None, None, None, None, low_limit, high_limit, 0)
        theta = float(number.value)
        if number.kind == "reward":
            problem = self._problem(number, rows)
            (lower, at_lower), (upper, at_upper) = self._affine(problem, theta)
        else:
            assert low_limit is not None and high_limit is not None
            # The branches of one node enter the same rows: their problem is built once.
            shared = self._shared.get(number.node) if not number.goal else None
            if shared is None:
                problem = self._problem(number, rows)
                if not number.goal:
                    self._shared = {number.node: problem}
            else:
                problem = shared.sibling(number, categories(self.catalogue, number))
            # Both sides' grids in one pass (each value's column is computed alone).
            grids = [self._grid(theta, limit) for limit in (low_limit, high_limit)]
            seen = self.largest_many(problem, grids[0] + grids[1]) \
                if grids[0] or grids[1] else np.zeros(0)
            lower, at_lower = self._scan(problem, theta, low_limit, grids[0],
                                         seen[:len(grids[0])])
            upper, at_upper = self._scan(problem, theta, high_limit, grids[1],
                                         seen[len(grids[0]):])
            if shared is not None:
                shared.keep(problem)
        return Interval(number, lower, upper, at_lower, at_upper, low_limit, high_limit,
                        len(rows))

    def _rows_of(self, number: Number) -> list[int]:
        if number.goal:
            return self.to_goal
        if number.kind == "reward":
            return self.of_reward.get(number.index, [])
        assert number.node is not None
        return self.of_node.get(number.node, [])

    def _param(self, number: Number, rows: list[int]) -> Rows:
        """The number's rows, from the table of every labelled outcome (`_outcome_table`):
        per outcome of those rows, its factor (the product of its other choices, in their
        order), how often it takes each category of the number's node, its reward without
        the number (in the order of its gains), and how often it pays the number."""
        t = self._outcome_table()
        node = self.catalogue.nodes[number.node] if number.node is not None else None
        C = node.categories if node is not None else 0
        wanted = np.asarray(rows, dtype=np.int64)
        chosen = np.flatnonzero(np.isin(t.row, wanted))  # in the table's (row) order
        n = len(chosen)
        local = np.full(len(t.row), -1, dtype=np.int64)
        local[chosen] = np.arange(n)
        at = np.searchsorted(wanted, t.row[chosen])
        target = t.target[chosen]
        mine = local[t.choice_outcome] >= 0
        on_node = mine & (t.choice_node == node.index) if node is not None \
            else np.zeros_like(mine)
        factor = np.ones(n)
        others = mine & ~on_node
        np.multiply.at(factor, local[t.choice_outcome[others]], t.choice_value[others])
        powers = np.zeros((n, C))
        if C:
            np.add.at(powers, (local[t.choice_outcome[on_node]], t.choice_category[on_node]),
                      1.0)
        paid_here = local[t.gain_outcome] >= 0
        own = paid_here & (t.gain_number == number.index) & (number.kind == "reward")
        reward = np.zeros(n)
        kept = paid_here & ~own
        np.add.at(reward, local[t.gain_outcome[kept]], t.gain_amount[kept])
        uses = np.zeros(n)
        goal = self.mdp.terminal[target]
        if number.goal:
            uses = goal.astype(np.float64)
        else:
            if number.kind == "reward":
                np.add.at(uses, local[t.gain_outcome[own]], 1.0)
            reward = np.where(goal, reward + self.goal_reward, reward)
        keys = at * self.S + target
        entries_keys, pair = np.unique(keys, return_inverse=True)
        entries = np.stack(np.divmod(entries_keys, self.S), axis=1)
        return Rows(wanted, at, target, factor, powers, reward, uses, pair, entries)

    def _outcome_table(self) -> OutcomeTable:
        """Every labelled outcome of every selectable row, flat, in row order."""
        assert self._table is not None
        return self._table

    def _problem(self, number: Number, rows: list[int]) -> Parametric:
        param = self._param(number, rows)
        S, policy = self.S, self.policy
        acts = policy >= 0
        pi_row = np.where(acts, np.maximum(policy, 0) * S + np.arange(S), -1)
        # The π graph, with every successor a moved row may get.
        pattern = self.P[np.where(acts, pi_row, 0)].tocsr()
        pattern.data = np.ones_like(pattern.data)
        pattern = pattern.multiply(acts[:, None]).tocsr()
        state_of_row = np.full(self.A * S, -1, dtype=np.int64)
        state_of_row[pi_row[acts]] = np.flatnonzero(acts)
        seeds = np.zeros(S, dtype=bool)
        seeds[state_of_row[param.rows][state_of_row[param.rows] >= 0]] = True
        entry_state = state_of_row[param.rows[param.at]]  # per outcome: π's state, or −1
        extra = entry_state >= 0
        if extra.any():
            pattern = (pattern + sp.csr_matrix(
                (np.ones(int(extra.sum())), (entry_state[extra], param.target[extra])),
                shape=(S, S))).tocsr()
        solve_states = _ancestors(pattern, seeds)
        in_d = np.zeros(S, dtype=bool)
        in_d[solve_states] = True
        moved = np.zeros(self.A * S, dtype=bool)
        moved[param.rows] = True
        # Monitored pairs: π acts, the action is another selectable one, and its Q or the
        # state's value may move.
        selectable = self.mdp.selectable & ~self.mdp.terminal
        reads_d = np.asarray(self.P.astype(bool) @ in_d.astype(np.float64)).ravel() > 0
        reads_d[param.rows[param.at[in_d[param.target]]]] = True
        candidate = (moved | reads_d).reshape(self.A, S) | in_d[None, :]
        candidate &= selectable & acts[None, :]
        candidate[np.maximum(policy, 0)[acts], np.flatnonzero(acts)] = False
        pair_action, pair_state = np.nonzero(candidate)
        pair_rows = pair_action * S + pair_state
        d_rows = pi_row[solve_states]
        nd = len(d_rows)
        place = np.full(self.A * S, -1, dtype=np.int64)
        place[d_rows] = np.arange(nd)
        place[pair_rows] = nd + np.arange(len(pair_rows))
        row_place = place[param.rows]
        constant = np.ones(self.A * S)
        constant[param.rows] = 0.0
        d_local = np.full(S, -1, dtype=np.int64)
        d_local[solve_states] = np.arange(nd)
        block = (sp.diags(constant[d_rows]) @ self.P[d_rows]).tocoo()
        inside = in_d[block.col]
        rhs_base = constant[d_rows] * self.R[d_rows]
        np.add.at(rhs_base, block.row[~inside],
                  self.gamma * block.data[~inside] * self.V0[block.col[~inside]])
        pair_base = (sp.diags(constant[pair_rows]) @ self.P[pair_rows]).tocsr()
        return Parametric(number, param, categories(self.catalogue, number), solve_states,
                        in_d, block.row[inside], d_local[block.col[inside]],
                        block.data[inside], rhs_base, pair_base,
                        constant[pair_rows] * self.R[pair_rows], pair_state, pair_action,
                        row_place, row_place[param.entries[:, 0]], param.entries[:, 1],
                        d_local)

    def _moved(self, problem: Parametric, theta: float) -> tuple[np.ndarray, np.ndarray]:
        """The number's rows at θ: each distinct entry's probability, each row's reward."""
        param, number = problem.param, problem.number
        q = problem.categories(theta)
        if problem.single is False:  # does each outcome take at most one of the node's choices?
            counts = param.powers
            simple = counts.size == 0 or (np.isin(counts, (0.0, 1.0)).all()
                                          and (counts.sum(axis=1) <= 1).all())
            problem.single = np.where(counts.any(axis=1), counts.argmax(axis=1),
                                      counts.shape[1]) if simple and counts.shape[1] else None
        if isinstance(problem.single, np.ndarray):
            weights = param.factor * np.append(q, 1.0)[problem.single]
        else:
            weights = param.factor * np.prod(q[None, :] ** param.powers, axis=1)
        rewards = param.reward + param.uses * number.sign * theta if number.kind == "reward" \
            else param.reward
        entry_p = np.bincount(param.pair, weights=weights, minlength=len(param.entries))
        row_r = np.bincount(param.at, weights=weights * rewards, minlength=len(param.rows))
        return entry_p, row_r

    def _moved_many(self, problem: Parametric, thetas: list[float]
                    ) -> tuple[np.ndarray, np.ndarray]:
        """`_moved` of a probability at several values: (entries, T) and (rows, T).

        Where each outcome takes at most one of the node's categories (`single`), an
        entry's probability is a fixed combination of the categories' probabilities, so
        all values at once are two small products."""
        self._moved(problem, thetas[0])  # settles `problem.single`
        param = problem.param
        q = np.stack([problem.categories(theta) for theta in thetas])  # (T, C)
        outcomes = len(param.at)
        if isinstance(problem.single, np.ndarray):
            ext = np.hstack([q, np.ones((len(thetas), 1))])  # (T, C + 1): "none" is 1
            if problem.gather is None:
                columns = ext.shape[1]
                problem.gather = (  # sparse: dense BLAS products run threads for little
                    sp.csr_matrix((param.factor, (param.pair, problem.single)),
                                  shape=(len(param.entries), columns)),
                    sp.csr_matrix((param.factor * param.reward, (param.at, problem.single)),
                                  shape=(len(param.rows), columns)))
            by_entry, by_row = problem.gather
            return by_entry @ ext.T, by_row @ ext.T
        weights = param.factor[None, :] * np.prod(
            q[:, None, :] ** param.powers[None, :, :], axis=2)
        ones = np.ones(outcomes)
        to_entries = sp.csr_matrix((ones, (param.pair, np.arange(outcomes))),
                                   shape=(len(param.entries), outcomes))
        to_rows = sp.csr_matrix((ones, (param.at, np.arange(outcomes))),
                                shape=(len(param.rows), outcomes))
        return to_entries @ weights.T, to_rows @ (weights * param.reward[None, :]).T

    def model_at(self, problem: Parametric, theta: float) -> MDP:
        """The whole MDP with the number at θ (to solve it afresh beyond a bound)."""
        entry_p, row_r = self._moved(problem, theta)
        param = problem.param
        if self._coo is None:
            self._coo = self.P.tocoo()
        coo = self._coo
        moved = np.zeros(self.A * self.S, dtype=bool)
        moved[param.rows] = True
        keep = ~moved[coo.row]
        stacked = sp.csr_matrix(
            (np.concatenate([coo.data[keep], entry_p]),
             (np.concatenate([coo.row[keep], param.rows[param.entries[:, 0]]]),
              np.concatenate([coo.col[keep], param.entries[:, 1]]))),
            shape=self.P.shape)
        R = self.R.copy()
        R[param.rows] = row_r
        S = self.S
        return replace(self.mdp, P=tuple(stacked[a * S:(a + 1) * S] for a in range(self.A)),
                       R=R.reshape(self.A, S))

    def advantages(self, problem: Parametric, theta: float) -> np.ndarray:
        """A(s, a; θ) of every monitored pair of `problem`."""
        cached = problem.cache.get(theta)
        if cached is not None:
            return cached
        entry_p, row_r = self._moved(problem, theta)
        nd = len(problem.solve_states)
        V = self.V0.copy()
        if nd:
            rhs = problem.rhs_base.copy()
            d_rows = problem.row_place < nd
            np.add.at(rhs, problem.row_place[d_rows], row_r[d_rows])
            to_d = problem.entry_row < nd
            cols = problem.entry_col[to_d]
            inside = problem.in_d[cols]
            rows = problem.entry_row[to_d]
            values = entry_p[to_d]
            np.add.at(rhs, rows[~inside], self.gamma * values[~inside] * self.V0[cols[~inside]])
            levels = self._levels(problem)
            if levels is not None:
                V[problem.solve_states] = levels.solve(values[inside], rhs)
            else:
                V[problem.solve_states] = _solve(
                    nd, np.concatenate([problem.system_row, rows[inside]]),
                    np.concatenate([problem.system_col, problem.d_local[cols[inside]]]),
                    np.concatenate([problem.system_val, values[inside]]), self.gamma, rhs)
        n_pairs = len(problem.pair_state)
        PV = problem.pair_base @ V
        R = problem.pair_reward.copy()
        to_pairs = problem.entry_row >= nd
        np.add.at(PV, problem.entry_row[to_pairs] - nd,
                  entry_p[to_pairs] * V[problem.entry_col[to_pairs]])
        pair_rows = problem.row_place >= nd
        np.add.at(R, problem.row_place[pair_rows] - nd, row_r[pair_rows])
        result: np.ndarray = R + self.gamma * PV - V[problem.pair_state] if n_pairs \
            else np.zeros(0)
        if len(problem.cache) < 4096:
            problem.cache[theta] = result
        return result

    def largest_many(self, problem: Parametric, thetas: list[float]) -> np.ndarray:
        """(T,): the largest advantage over π at each value, for bracketing crossings on
        a grid: one substitution for all values where D has no cycle (`Levels.solve_many`,
        `solve_single`; none where D is empty), else one evaluation each.  Equal to
        `advantages(…).max()` but for the order of sums (last bits) wherever an advantage
        can exceed 0; elsewhere it may be lower (−inf), never above 0: a pair that the
        values' change cannot bring to 0 is not evaluated (`PairRows.reach`), which is all
        `_scan` asks (is any advantage above the noise?).  The pairs are taken a block at
        a time, so that no temporary array is large (a fresh large array costs a page
        fault per page)."""
        levels = self._levels(problem) if len(problem.solve_states) else None
        n_pairs = len(problem.pair_state)
        if (levels is None and len(problem.solve_states)) or problem.number.kind == "reward" \
                or not n_pairs:
            return np.array([float(self.advantages(problem, theta).max(initial=-np.inf))
                             for theta in thetas])
        nd, T = len(problem.solve_states), len(thetas)
        to_d = problem.entry_row < nd
        inside = to_d & problem.in_d[problem.entry_col]
        if problem.scatter is None:
            problem.scatter = self._scatter(problem, nd, inside)
        if problem.single is False:
            self._moved(problem, thetas[0])  # settles `problem.single`
        V = np.repeat(self.V0[:, None], T, axis=1)
        parts: SingleParts | None = None
        ext: np.ndarray | None = None
        into_pairs: np.ndarray | None = None  # `single`: folded with the touched pairs
        if isinstance(problem.single, np.ndarray):
            ext = np.hstack([np.stack([problem.categories(theta) for theta in thetas]),
                             np.ones((T, 1))])  # (T, C + 1): "none" is 1
            if problem.parts is None:
                self._moved_many(problem, thetas[:1])  # settles `problem.gather`
                problem.parts = self._single_parts(problem, nd, inside)
            parts = problem.parts
            if levels is not None:  # else no value moves: V₀ throughout
                rhs = problem.rhs_base[:, None] + parts.rhs @ ext.T
                V[problem.solve_states] = levels.solve_single(parts.moved, ext,
                                                              parts.loops @ ext.T, rhs)
        else:
            entry_p, row_r = self._moved_many(problem, thetas)  # (entries, T), (rows, T)
            rows_to_d, entries_to_d, _, _ = problem.scatter
            rhs = problem.rhs_base[:, None] + rows_to_d @ row_r + entries_to_d @ entry_p
            if levels is not None:
                V[problem.solve_states] = levels.solve_many(entry_p[inside], rhs)
            into_pairs = entry_p[~to_d] * V[problem.entry_col[~to_d]]
        pairs = problem.pairs if problem.pairs is not None else self._pair_rows(problem)
        problem.pairs = pairs
        largest = np.full(T, -np.inf)
        # The plain pairs that can reach 0 at each value (`PairRows`): a prefix of them,
        # longer where the values moved more; the values are taken in groups of similar
        # prefixes, a block of pairs at a time.
        moved = np.abs(V[problem.solve_states] - self.V0[problem.solve_states, None]) \
            .max(axis=0, initial=0.0)
        needed = np.searchsorted(pairs.reach, moved, side="left")
        order = np.argsort(-needed, kind="stable")
        start = 0
        while start < T and needed[order[start]] > 0:
            longest = int(needed[order[start]])
            end = start
            while end < T and 2 * needed[order[end]] > longest:
                end += 1
            columns = np.sort(order[start:end])
            values = V[:, columns]
            for k in range(0, longest, PAIR_BLOCK):
                rows, reward = pairs.blocks[k // PAIR_BLOCK]
                if k + PAIR_BLOCK > longest:  # the last block, in part
                    rows, reward = rows[:longest - k], reward[:longest - k]
                A = rows @ values
                A += reward[:, None]
                largest[columns] = np.maximum(largest[columns], A.max(axis=0))
            start = end
        if pairs.touched.shape[0]:
            if into_pairs is None:  # `single`: what does not move with V is linear in ext
                assert parts is not None and ext is not None
                if problem.folded is None:
                    problem.folded = self._folded(problem, parts, pairs)
                fixed, moving, weights, cols = problem.folded
                A = fixed @ ext.T
                A += pairs.touched @ V if nd else (pairs.touched @ self.V0)[:, None]
                if len(cols):
                    A += self.gamma * (moving @ ((weights @ ext.T) * V[cols]))
            else:
                A = pairs.touched @ V
                A += self.gamma * (pairs.entries @ into_pairs)
                A += pairs.rewards @ row_r
            A += pairs.touched_reward[:, None]
            np.maximum(largest, A.max(axis=0), out=largest)
        return largest

    def _folded(self, problem: Parametric, parts: SingleParts, pairs: PairRows
                ) -> tuple[sp.csr_matrix, sp.csr_matrix, sp.csr_matrix, np.ndarray]:
        """The touched pairs' terms in the number where each outcome takes one category
        (`single`): the rewards and the entries into states whose value does not move
        (outside D: V₀ there) are fixed combinations of the categories' probabilities, one
        (pairs, K) matrix; the entries into D stay (`moving`, over those entries, their
        `weights` (entries, K) and their successors `cols`)."""
        assert problem.gather is not None
        into_d = problem.in_d[parts.pair_cols]
        still, moves = np.flatnonzero(~into_d), np.flatnonzero(into_d)
        weights = sp.diags(self.gamma * self.V0[parts.pair_cols[still]])
        fixed = pairs.entries[:, still] @ weights @ parts.needed[parts.to_pairs[still]] \
            + pairs.rewards @ parts.by_row
        return (sp.csr_matrix(fixed), pairs.entries[:, moves].tocsr(),
                parts.needed[parts.to_pairs[moves]], parts.pair_cols[moves])

    def _single_parts(self, problem: Parametric, nd: int, inside: np.ndarray
                      ) -> SingleParts:
        """`SingleParts` of a problem whose `single` and `gather` are settled."""
        assert problem.gather is not None and problem.scatter is not None
        by_entry, by_row = problem.gather
        rows_to_d, entries_to_d, _, _ = problem.scatter
        loop = inside & (problem.entry_row == problem.d_local[problem.entry_col])
        needed = np.flatnonzero(~inside | loop)
        place = np.full(len(problem.entry_row), -1, dtype=np.int64)
        place[needed] = np.arange(len(needed))
        into_pairs = np.flatnonzero(problem.entry_row >= nd)
        weights = by_entry[needed]
        rhs = (entries_to_d[:, needed] @ weights + rows_to_d @ by_row).tocsr()
        return SingleParts(weights, by_row, by_entry[np.flatnonzero(inside)], rhs,
                           weights[place[np.flatnonzero(loop)]], place[into_pairs],
                           problem.entry_col[into_pairs])

    def _pair_rows(self, problem: Parametric) -> PairRows:
        """The monitored pairs' rows as `PairRows` (after `_scatter`)."""
        assert problem.scatter is not None
        _, _, rows_to_pairs, entries_to_pairs = problem.scatter
        n_pairs = len(problem.pair_state)
        step = sp.csr_matrix((np.ones(n_pairs), (np.arange(n_pairs), problem.pair_state)),
                             shape=problem.pair_base.shape)
        rows = (self.gamma * problem.pair_base - step).tocsr()
        touched = (np.diff(rows_to_pairs.indptr) > 0) | (np.diff(entries_to_pairs.indptr) > 0)
        plain, hit = np.flatnonzero(~touched), np.flatnonzero(touched)
        written = self.advantages(problem, float(problem.number.value))[plain]
        size = np.asarray(abs(rows[plain]).sum(axis=1)).ravel()
        reach = np.full(len(plain), np.inf)
        reach[written >= 0] = -np.inf
        spread = (written < 0) & (size > 0)
        reach[spread] = -written[spread] / size[spread]
        order = np.argsort(reach, kind="stable")
        plain = plain[order]
        blocks = [(rows[plain[k:k + PAIR_BLOCK]], problem.pair_reward[plain[k:k + PAIR_BLOCK]])
                  for k in range(0, len(plain), PAIR_BLOCK)]
        return PairRows(blocks, reach[order], rows[hit], problem.pair_reward[hit],
                        rows_to_pairs[hit], entries_to_pairs[hit])

    def _scatter(self, problem: Parametric, nd: int, inside: np.ndarray
                 ) -> tuple[sp.csr_matrix, ...]:
        """Where the number's rows and entries add, as matrices: its rows' rewards and its
        entries into ¬D (times γV₀) into the D system's right side; its rows' rewards and
        its entries into the pairs' rewards and products."""
        n_pairs = len(problem.pair_state)
        rows = len(problem.row_place)
        entries = len(problem.entry_row)
        d_rows = np.flatnonzero(problem.row_place < nd)
        outside = np.flatnonzero((problem.entry_row < nd) & ~inside)
        pair_rows = np.flatnonzero(problem.row_place >= nd)
        pair_entries = np.flatnonzero(problem.entry_row >= nd)
        return (
            sp.csr_matrix((np.ones(len(d_rows)), (problem.row_place[d_rows], d_rows)),
                          shape=(nd, rows)),
            sp.csr_matrix((self.gamma * self.V0[problem.entry_col[outside]],
                           (problem.entry_row[outside], outside)), shape=(nd, entries)),
            sp.csr_matrix((np.ones(len(pair_rows)),
                           (problem.row_place[pair_rows] - nd, pair_rows)),
                          shape=(n_pairs, rows)),
            sp.csr_matrix((np.ones(len(pair_entries)),
                           (problem.entry_row[pair_entries] - nd,
                            np.arange(len(pair_entries)))),
                          shape=(n_pairs, len(pair_entries))))

    def _levels(self, problem: Parametric) -> Levels | None:
        """The problem's `Levels` (built at its first evaluation), or None where D is small
        or π's graph on it, the number's entries included, has a cycle."""
        if problem.levels is False:
            problem.levels = None
            nd = len(problem.solve_states)
            if nd > LEVELS_FROM:
                to_d = problem.entry_row < nd
                cols = problem.entry_col[to_d]
                inside = problem.in_d[cols]
                moved_rows = problem.entry_row[to_d][inside]
                moved_cols = problem.d_local[cols[inside]]
                depth = depths(nd, np.concatenate([problem.system_row, moved_rows]),
                                np.concatenate([problem.system_col, moved_cols]))
                if depth is not None:
                    problem.levels = Levels(nd, problem.system_row, problem.system_col,
                                            problem.system_val, moved_rows, moved_cols,
                                            depth, self.gamma)
        return problem.levels if isinstance(problem.levels, Levels) else None

    # -- rewards: the advantages are affine

    def _affine(self, problem: Parametric, theta: float
                ) -> tuple[tuple[float | None, Change | None], tuple[float | None, Change | None]]:
        step = max(1.0, abs(theta))
        A0 = self.advantages(problem, theta)
        slope = (self.advantages(problem, theta + step) - A0) / step
        self._check_optimal(problem, A0)
        flat = np.abs(slope) * step <= NOISE * self.scale
        A0 = np.minimum(A0, 0.0)  # ties: exactly at the bound
        ends: list[tuple[float | None, Change | None]] = []
        for direction in (-1.0, 1.0):
            crossing = ~flat & (slope * direction > 0)
            if not crossing.any():
                ends.append((None, None))
                continue
            roots = theta - A0[crossing] / slope[crossing]
            best = roots.max() if direction < 0 else roots.min()
            close = np.abs(roots - best) <= 1e-9 * max(1.0, abs(best))
            chosen = np.flatnonzero(crossing)[close]
            change = self._beyond(problem, float(best), direction * max(1.0, abs(best)), None) \
                or self._change(problem, chosen, slope[chosen] * direction)
            ends.append((float(best), change))
        return ends[0], ends[1]

    # -- probabilities: bracket on a grid, then Brent

    @staticmethod
    def _grid(theta: float, limit: float) -> list[float]:
        """Where a side's advantages are bracketed (none when θ is at the limit)."""
        return [] if limit == theta else [theta + share * (limit - theta) for share in GRID]

    def _scan(self, problem: Parametric, theta: float, limit: float, points: list[float],
              largest: np.ndarray) -> tuple[float | None, Change | None]:
        """The first crossing from θ toward `limit`: `largest` is `largest_many` at the
        grid `points` (`_grid`), then Brent's method within the first bracket."""
        if limit == theta:
            return None, None
        noise = NOISE * self.scale
        A0 = self.advantages(problem, theta)
        self._check_optimal(problem, A0)
        previous = theta
        for point, seen in zip(points, largest, strict=True):
            if not seen > noise:
                previous = point
                continue
            positive = self.advantages(problem, point) > noise  # as evaluated one by one
            if not positive.any():
                previous = point
                continue
            candidates = np.flatnonzero(positive)

            def margin(x: float) -> float:
                return float(self.advantages(problem, x)[candidates].max())

            root = previous
            if margin(previous) < 0:
                from scipy.optimize import brentq
                root = float(brentq(margin, min(previous, point), max(previous, point),
                                    xtol=1e-13, rtol=4 * np.finfo(float).eps, maxiter=200))
            # Which pairs cross there: positive just past the root.
            past = root + 1e-9 * (limit - theta)
            after = self.advantages(problem, past)[candidates]
            crossing = candidates[after > noise] if (after > noise).any() \
                else candidates[[int(np.argmax(after))]]
            change = self._beyond(problem, root, limit - theta, limit) \
                or self._change(problem, crossing, self.advantages(problem, past)[crossing])
            return root, change
        return None, None

    def _beyond(self, problem: Parametric, bound: float, scale: float, limit: float | None
                ) -> Change | None:
        """Solve the model just past `bound` (`scale` gives the side and the size): the
        states where π's action is no longer optimal there, the first with its new action.

        Past a bound several advantages over π's values may be positive where only some
        states really change (an improvement elsewhere can make a tie there): the new
        optimum says which.  None when no step shows it (within the solver's tolerance).
        """
        from bt_synth.solve import solve
        for step in (1e-6, 1e-5, 1e-4):
            theta = bound + step * scale
            if limit is not None and (theta - limit) * scale > 0:
                theta = limit
            model = self.model_at(problem, theta)
            # Warm-started from π (the same optimal sets); where the first changed state
            # has several optimal actions, which one the solver settles on depends on where
            # it starts, so that state's new action is taken from a solve from scratch.
            solution = solve(model, self.gamma, self.solution.epsilon, start=self.policy)
            changed = [i for i in range(self.S) if self.policy[i] >= 0
                       and int(self.policy[i]) not in solution.optimal[i]]
            if changed and len(solution.optimal[changed[0]]) > 1:
                solution = solve(model, self.gamma, self.solution.epsilon)
                changed = [i for i in range(self.S) if self.policy[i] >= 0
                           and int(self.policy[i]) not in solution.optimal[i]]
            if changed:
                first = changed[0]
                actions = self.mdp.grounding.actions
                return Change(tuple(self.mdp.true_atoms(first)),
                              actions[int(self.policy[first])].text,
                              actions[int(solution.policy[first])].text, len(changed))
            if theta == limit:
                break
        return None

    def _check_optimal(self, problem: Parametric, A0: np.ndarray) -> None:
        tolerance = TIE_TOLERANCE * self.scale
        if len(A0) and A0.max() > tolerance * 10:
            k = int(np.argmax(A0))
            raise ModelError(f"internal error: the policy is not optimal at the written "
                             f"value of {problem.number.where} (state "
                             f"{' '.join(self.mdp.true_atoms(int(problem.pair_state[k])))})")

    def _change(self, problem: Parametric, pairs: np.ndarray, strength: np.ndarray) -> Change:
        """The first state (lowest index) among `pairs`, with its strongest new action."""
        states = problem.pair_state[pairs]
        first = int(states.min())
        here = np.flatnonzero(states == first)
        best = here[int(np.argmax(strength[here]))]
        a = int(problem.pair_action[pairs[best]])
        actions = self.mdp.grounding.actions
        return Change(tuple(self.mdp.true_atoms(first)), actions[int(self.policy[first])].text,
                      actions[a].text, len(set(states.tolist())))


def _outcome_table(catalogue: Catalogue, mdp: MDP, actions: np.ndarray, states: np.ndarray
                   ) -> OutcomeTable:
    """The `OutcomeTable` of the (action, state) pairs given (in row order), as
    `_outcome_table_by_state` makes it, from the outcomes of each context (`Catalogue.
    reads`) expanded over its pairs with numpy: for models of at most 62 variables, whose
    states fit an int64.  An outcome whose successor leaves the state space (a zero-
    probability branch) is left out."""
    ints = np.int64
    S = mdp.n_states
    if not len(actions):
        none, nothing = np.zeros(0, dtype=ints), np.zeros(0)
        return OutcomeTable(none, none, none, none, none, nothing, none, none, nothing)
    state_bits = np.array(mdp.states, dtype=ints)
    reads = np.array([catalogue.reads(a) for a in range(mdp.n_actions)], dtype=ints)
    key = np.stack([actions, state_bits[states] & reads[actions]], axis=1)
    contexts, first, context_of = np.unique(key, axis=0, return_index=True,
                                            return_inverse=True)
    context_of = context_of.reshape(-1)
    # Per context: its outcomes (templates), each with its masks, choices and gains.
    n_out: list[int] = []
    add: list[int] = []
    delete: list[int] = []
    ch_start: list[int] = []
    ch_node: list[int] = []
    ch_cat: list[int] = []
    ch_val: list[float] = []
    ch_count: list[int] = []
    g_start: list[int] = []
    g_num: list[int] = []
    g_amt: list[float] = []
    g_count: list[int] = []
    values = catalogue.values
    for c, p in enumerate(first):
        found = catalogue.outcomes(int(contexts[c, 0]), mdp.states[int(states[p])])
        n_out.append(len(found))
        for o in found:
            add.append(o.add)
            delete.append(o.delete)
            ch_start.append(len(ch_node))
            ch_count.append(len(o.choices))
            for node, category in o.choices:
                ch_node.append(node)
                ch_cat.append(category)
                ch_val.append(values[node][category])
            g_start.append(len(g_num))
            g_count.append(len(o.gains))
            for number, amount in o.gains:
                g_num.append(number)
                g_amt.append(amount)
    counts = np.asarray(n_out, dtype=ints)
    starts = np.concatenate([[0], np.cumsum(counts)[:-1]]).astype(ints)
    per_pair = counts[context_of]
    pair = np.repeat(np.arange(len(actions), dtype=ints), per_pair)
    local = np.arange(len(pair), dtype=ints) - np.repeat(np.cumsum(per_pair) - per_pair,
                                                         per_pair)
    template = starts[context_of][pair] + local
    successor = (state_bits[states][pair] & ~np.asarray(delete, dtype=ints)[template]) \
        | np.asarray(add, dtype=ints)[template]
    order = np.argsort(state_bits, kind="stable")
    place = np.minimum(np.searchsorted(state_bits[order], successor), max(S - 1, 0))
    kept = (state_bits[order][place] == successor) if S else np.zeros(0, dtype=bool)
    pair, template, target = pair[kept], template[kept], order[place][kept]
    outcome = np.arange(len(pair), dtype=ints)

    def spread(start: list[int], count: list[int]) -> tuple[np.ndarray, np.ndarray]:
        """(outcome, entry) of each choice or gain of the kept outcomes, in order."""
        n = np.asarray(count, dtype=ints)[template]
        first_entry = np.asarray(start, dtype=ints)[template]
        at = np.arange(int(n.sum()), dtype=ints) - np.repeat(np.cumsum(n) - n, n)
        return np.repeat(outcome, n), np.repeat(first_entry, n) + at

    c_out, c_entry = spread(ch_start, ch_count)
    g_out, g_entry = spread(g_start, g_count)
    rows = actions.astype(ints) * S + states.astype(ints)
    return OutcomeTable(rows[pair], target.astype(ints), c_out,
                        np.asarray(ch_node, dtype=ints)[c_entry],
                        np.asarray(ch_cat, dtype=ints)[c_entry],
                        np.asarray(ch_val, dtype=np.float64)[c_entry], g_out,
                        np.asarray(g_num, dtype=ints)[g_entry],
                        np.asarray(g_amt, dtype=np.float64)[g_entry])


def _outcome_table_by_state(catalogue: Catalogue, mdp: MDP, actions: np.ndarray,
                            states: np.ndarray) -> OutcomeTable:
    """`_outcome_table`, one (action, state) pair at a time: for models of any size."""
    row_of, target = [], []
    c_out, c_node, c_cat, c_val = [], [], [], []
    g_out, g_num, g_amt = [], [], []
    values = catalogue.values
    index = {s: i for i, s in enumerate(mdp.states)}
    k = 0
    for a, i in zip(actions.tolist(), states.tolist()):
        row = a * mdp.n_states + i
        state = mdp.states[i]
        for o in catalogue.outcomes(a, state):
            j = index.get(o.successor(state))
            if j is None:
                continue  # a zero-probability branch that leaves the state space
            row_of.append(row)
            target.append(j)
            for node, category in o.choices:
                c_out.append(k)
                c_node.append(node)
                c_cat.append(category)
                c_val.append(values[node][category])
            for number, amount in o.gains:
                g_out.append(k)
                g_num.append(number)
                g_amt.append(amount)
            k += 1
    ints = np.int64
    return OutcomeTable(
        np.asarray(row_of, dtype=ints), np.asarray(target, dtype=ints),
        np.asarray(c_out, dtype=ints), np.asarray(c_node, dtype=ints),
        np.asarray(c_cat, dtype=ints), np.asarray(c_val, dtype=np.float64),
        np.asarray(g_out, dtype=ints), np.asarray(g_num, dtype=ints),
        np.asarray(g_amt, dtype=np.float64))


def _rows_by(rows: np.ndarray, keys: np.ndarray) -> dict[int, list[int]]:
    """key → the distinct `rows` (non-negative) listed with it, ascending."""
    if not len(rows):
        return {}
    span = int(rows.max()) + 1
    pairs = np.unique(keys * span + rows)
    key, row = np.divmod(pairs, span)
    bounds = np.flatnonzero(np.r_[True, key[1:] != key[:-1]]).tolist()
    ends = [*bounds[1:], len(pairs)]
    return {int(key[b]): row[b:e].tolist() for b, e in zip(bounds, ends)}


def _solve(n: int, rows: np.ndarray, cols: np.ndarray, values: np.ndarray, gamma: float,
           rhs: np.ndarray) -> np.ndarray:
    """Solve (I − γ P) x = rhs for P given as COO entries (duplicates add)."""
    if n <= 40:
        matrix = np.zeros((n, n))
        np.add.at(matrix, (rows, cols), -gamma * values)
        matrix[np.arange(n), np.arange(n)] += 1.0
        return np.asarray(np.linalg.solve(matrix, rhs), dtype=np.float64)
    import scipy.sparse.linalg as spla
    system = sp.csc_matrix((np.concatenate([-gamma * values, np.ones(n)]),
                            (np.concatenate([rows, np.arange(n)]),
                             np.concatenate([cols, np.arange(n)]))), shape=(n, n))
    return np.asarray(spla.spsolve(system, rhs), dtype=np.float64).reshape(-1)


def _ancestors(pattern: sp.csr_matrix, seeds: np.ndarray) -> np.ndarray:
    """The states from which `pattern`'s edges reach a seed (the seeds included)."""
    reached = seeds.copy()
    frontier = seeds.astype(np.float64)
    while frontier.any():
        before = np.asarray(pattern @ frontier).ravel() > 0
        new = before & ~reached
        reached |= new
        frontier = new.astype(np.float64)
    return np.flatnonzero(reached)


def limits(catalogue: Catalogue, number: Number) -> tuple[float | None, float | None]:
    """The range a number may take: a reward any real; a probability [0, T] or [0, 1]."""
    if number.kind == "reward":
        return None, None
    assert number.node is not None and number.branch is not None
    p = catalogue.nodes[number.node].probabilities
    total, others = sum(p), sum(p) - p[number.branch]
    return 0.0, float(total) if others > 0 else float(1 - others)


def categories(catalogue: Catalogue, number: Number) -> Callable[[float], np.ndarray]:
    """θ → the category probabilities of the number's node, as DESIGN.md §11 moves them."""
    if number.node is None or number.branch is None:
        return lambda theta: np.zeros(0)
    node = catalogue.nodes[number.node]
    p = np.array([float(x) for x in node.probabilities])
    i = number.branch
    total = float(sum(node.probabilities))
    others = float(sum(node.probabilities) - node.probabilities[i])

    def scaled(theta: float) -> np.ndarray:
        q = p * ((total - theta) / others)
        q[i] = theta
        return np.append(q, 1.0 - total)

    def traded(theta: float) -> np.ndarray:
        q = p.copy()
        q[i] = theta
        return np.append(q, max(0.0, 1.0 - others - theta))

    return scaled if others > 0 else traded
