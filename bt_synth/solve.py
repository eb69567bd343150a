"""Solve an MDP exactly: the optimal value, and every optimal action of every state.

The default solver is value iteration accelerated by partial policy evaluation (modified
policy iteration, Puterman 1994 §6.5) over the stacked sparse matrices — all A·S rows, or
only the selectable (action, state) pairs when most are not — one sparse product per
Bellman backup.  It stops when ‖TV − V‖∞ < ε(1−γ)/2γ, which guarantees that the greedy
policy is ε-optimal (Puterman Thm 6.3.1; the bound holds for any V, not only VI iterates).
An exact polish follows: the policy is evaluated by a sparse linear solve and improved until
no action is better by more than the tolerance (policy iteration, Howard 1960), so the
reported values and optimal action sets are exact to rounding.

`Solver.VI` is plain value iteration, `Solver.PI` policy iteration from scratch, and
`Solver.MDPTOOLBOX` pymdptoolbox's ValueIteration on the exported matrices.  With
`Semantics.toolbox_policy` (the reference's) the policy is pymdptoolbox's, run as the
reference runs it (ε = 0.01, V₀ = 0).
"""

from __future__ import annotations

import contextlib
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from bt_synth.errors import SolverError
from bt_synth.mdp import MDP
from bt_synth.options import DISCOUNT, EPSILON, Solver, discount_text

if TYPE_CHECKING:
    import scipy.sparse as sp

DENSE_MAX_STATES = 512
"""Models up to this many states (and 2^22 entries of (A, S, S)) are solved with dense
arrays and an LU solve (LAPACK), exact like the sparse path, without importing scipy."""
TIE_TOLERANCE = 1e-9
"""Actions whose Q is within this (times max(1, |V|)) of the best are all optimal."""
EVALUATION_SHARE = 0.01
"""Partial evaluation stops once the next residual is bounded by this share of the last."""

MAX_SWEEPS = 1_000_000
"""Most sweeps plain value iteration (`--solver vi`) may need: its residual shrinks by γ a
sweep, so near γ = 1 it needs about ln(r₀/threshold)/(1 − γ) of them (30 million at
γ = 1 − 10⁻⁶): refused at the first sweep, pointing to the solvers that take such a
discount."""


@dataclass(frozen=True)
class Solution:
    """A policy with its exact value, and the exact optimal action sets.

    `policy` (S,) int64: the chosen action, −1 in absorbing states and dead ends.
    `values` (S,) float64: the value of `policy`; `optimal_values` (S,): the optimal value.
    `q` (A, S) float64: Q of the optimal value, −inf where an action cannot be chosen.
    `optimal[s]`: the actions within the tie tolerance of the best Q in `s`.
    """

    policy: np.ndarray
    values: np.ndarray
    optimal_values: np.ndarray
    q: np.ndarray
    optimal: tuple[tuple[int, ...], ...]
    discount: float
    epsilon: float
    solver: str
    iterations: int
    residual: float
    times: dict[str, float] = field(default_factory=dict)

    @property
    def ties(self) -> list[int]:
        """States with more than one optimal action."""
        return [s for s, actions in enumerate(self.optimal) if len(actions) > 1]


def solve(mdp: MDP, discount: float = DISCOUNT, epsilon: float = EPSILON,
          solver: Solver = Solver.MPI,
          progress: Callable[[int, float], None] | None = None,
          start: np.ndarray | None = None) -> Solution:
    """Solve `mdp`; `epsilon` bounds the sup-norm loss of the policy before the polish.

    A discount of 1 is the expected total reward, defined when every policy ends
    (`proper`); it is solved by policy iteration, exactly, whatever `solver` says.
    `start` (S,) int64, a policy believed near optimal (−1 where it does not act), warm-
    starts the solve: policy iteration from it instead of from value iteration's policy
    (or, at a discount of 1, from the lowest action).  Policy iteration ends at the optimum
    from any start, so the values and optimal sets are the same but for rounding; the
    policy is one of the optimal ones (from `start` where it is optimal).  Not with the
    reference's pymdptoolbox policy."""
    if not 0 < discount <= 1:
        raise SolverError(f"the discount must be in (0, 1], not {discount}")
    total = discount == 1
    if total:
        _check_proper(mdp)
        if solver is Solver.MDPTOOLBOX:
            raise SolverError("pymdptoolbox's ValueIteration needs a discount below 1; "
                              "--discount 1 is solved by policy iteration")
        solver = Solver.PI
    started = time.perf_counter()
    name = solver.value + (" (expected total reward)" if total else "")
    if mdp.n_actions == 0:  # every state is a dead end
        zeros = np.zeros(mdp.n_states)
        return Solution(np.full(mdp.n_states, -1), zeros, zeros, np.zeros((0, mdp.n_states)),
                        ((),) * mdp.n_states, discount, epsilon, name, 0, 0.0)
    model = _model(mdp, discount)
    toolbox = mdp.semantics.toolbox_policy
    if toolbox:
        policy, iterations, residual = _reference_policy(mdp, discount)
        name, epsilon = "mdptoolbox (reference)", 0.01
    elif start is not None:
        policy, iterations, residual = model.usable(start), 0, float("nan")
        name += " from a given policy"
        model.direct = True  # a step or two from the start: LU each, no BiCGSTAB first
    elif solver is Solver.MDPTOOLBOX:
        policy, iterations, residual = _mdptoolbox_policy(model, epsilon)
    elif solver is Solver.PI:
        policy, iterations, residual = model.first_policy(), 0, float("nan")
    else:
        policy, iterations, residual = model.value_iteration(
            epsilon, partial=0 if solver is Solver.VI else 100, progress=progress)
    solved = time.perf_counter()
    optimal_policy, optimal_values, steps = model.polish(policy)
    if (solver is Solver.PI or start is not None) and not toolbox:
        iterations = steps
    q = model.q(optimal_values)
    best = np.where(model.absorbing, 0.0, q.max(axis=0, initial=-np.inf))
    tolerance = TIE_TOLERANCE * max(1.0, float(np.abs(optimal_values).max(initial=0.0)))
    within = (q >= best - tolerance) & ~model.absorbing
    optimal = _sets(within)
    if solver is Solver.PI and not toolbox:
        policy = optimal_policy
    elif not toolbox:
        policy = _keep_or_repair(policy, within, optimal_policy, model.absorbing)
    # The polish evaluated its own policy last: the same solve again would give the same.
    values = optimal_values.copy() if np.array_equal(policy, optimal_policy) \
        else model.evaluate(policy)
    polished = time.perf_counter()
    return Solution(policy, values, optimal_values, q, optimal, discount, epsilon, name,
                    iterations, residual,
                    {"solve": solved - started, "polish": polished - solved})


def depths(n: int, rows: np.ndarray, cols: np.ndarray) -> np.ndarray | None:
    """The longest path from each of `n` states to one that depends on no other, over the
    entries (`rows`[k] depends on `cols`[k]; self-loops do not count); None when the graph
    has a cycle.  Kahn's layering from the sinks: a state's depth is settled when the last
    of its successors is."""
    off = rows != cols
    rows, cols = rows[off], cols[off]
    if len(rows):  # each dependency once
        key = np.sort(rows.astype(np.int64) * n + cols)
        key = key[np.r_[True, key[1:] != key[:-1]]]
        rows, cols = key // n, key % n
    waiting = np.bincount(rows, minlength=n)  # successors without a depth yet
    order = np.argsort(cols, kind="stable")  # the dependencies by successor
    starts = np.searchsorted(cols[order], np.arange(n + 1))
    depth = np.full(n, -1, dtype=np.int64)
    frontier = np.flatnonzero(waiting == 0)
    d = 0
    while frontier.size:
        depth[frontier] = d
        counts = starts[frontier + 1] - starts[frontier]
        at = np.repeat(starts[frontier] - np.cumsum(counts) + counts, counts) \
            + np.arange(int(counts.sum()))
        predecessors = rows[order[at]]
        np.subtract.at(waiting, predecessors, 1)
        ready = np.zeros(n, dtype=bool)
        ready[predecessors[waiting[predecessors] == 0]] = True
        frontier = np.flatnonzero(ready)
        d += 1
    return depth if (depth >= 0).all() else None


def acyclic_solve(matrix: Any, reward: np.ndarray, gamma: float) -> np.ndarray | None:
    """V = reward + γ · matrix · V by substitution, a depth at a time (`depths`), where
    the graph of `matrix` (CSR, S × S) has no cycle but self-loops; None where it has one.
    Exact to rounding like LU (the sums in another order): V(s) = (r(s) + γ Σ_{j≠s} M_sj
    V(j)) / (1 − γ M_ss), the values of the depths below already known."""
    n = matrix.shape[0]
    indptr, cols, data = matrix.indptr, matrix.indices, matrix.data
    rows = np.repeat(np.arange(n), np.diff(indptr))
    kept = data != 0
    rows, cols, data = rows[kept], cols[kept], data[kept]
    depth = depths(n, rows, cols)
    if depth is None:
        return None
    loop = rows == cols
    diagonal = 1.0 - gamma * np.bincount(rows[loop], weights=data[loop], minlength=n)
    rows, cols, data = rows[~loop], cols[~loop], gamma * data[~loop]
    by_state = np.argsort(depth, kind="stable")
    state_bounds = np.searchsorted(depth[by_state], np.arange(int(depth.max()) + 2))
    by_entry = np.argsort(depth[rows], kind="stable")
    entry_bounds = np.searchsorted(depth[rows][by_entry], np.arange(int(depth.max()) + 2))
    V = np.zeros(n)
    total = np.asarray(reward, dtype=np.float64).copy()
    for d in range(len(state_bounds) - 1):
        entries = by_entry[entry_bounds[d]:entry_bounds[d + 1]]
        if len(entries):
            np.add.at(total, rows[entries], data[entries] * V[cols[entries]])
        group = by_state[state_bounds[d]:state_bounds[d + 1]]
        V[group] = total[group] / diagonal[group]
    return V


def improper(mdp: MDP) -> tuple[int, tuple[int, ...]] | None:
    """A state from which some policy never ends, and the actions that can keep it going;
    None when every policy reaches a terminal state or dead end with probability 1.

    The states that can stay among non-absorbing states forever are the greatest set T in
    which every state has an action whose successors all lie in T (the union of the end
    components outside the absorbing states; de Alfaro 1997, Baier & Katoen §10.6.1):
    start from every non-absorbing state and drop, until nothing changes, the states that
    have no such action.  A policy that picks those actions in T never ends; if T is
    empty, every policy leaves each state's reach of T, so every policy ends."""
    absorbing = mdp.terminal | mdp.dead_end
    if mdp.semantics.unavailable_self_loops:
        absorbing = np.zeros(mdp.n_states, dtype=bool)  # an unavailable action loops there
    staying = ~absorbing
    import scipy.sparse as sp  # every action's rows at once: one product a round
    stacked = sp.vstack(mdp.P, format="csr") if mdp.n_actions \
        else sp.csr_matrix((0, mdp.n_states))
    while True:
        outside = (~staying).astype(np.float64)
        leaves = np.asarray(stacked @ outside).reshape(mdp.n_actions, mdp.n_states) > 0
        closed = mdp.selectable & ~leaves & staying
        if mdp.semantics.unavailable_self_loops:
            closed |= ~mdp.available & staying  # an unavailable action's self-loop
        kept = staying & closed.any(axis=0)
        if (kept == staying).all():
            break
        staying = kept
    found = np.flatnonzero(staying)
    if not found.size:
        return None
    s = int(found[0])
    return s, tuple(int(a) for a in np.flatnonzero(closed[:, s]))


def _check_proper(mdp: MDP) -> None:
    found = improper(mdp)
    if found is not None:
        s, actions = found
        names = ", ".join(mdp.grounding.actions[a].text for a in actions[:3])
        more = f" and {len(actions) - 3} more" if len(actions) > 3 else ""
        where = " ".join(mdp.true_atoms(s)) or "(nothing true)"
        raise SolverError(
            f"--discount 1 (expected total reward) needs every policy to end, but from state "
            f"{where} a policy that keeps taking {names}{more} never reaches a terminal "
            "state; use a discount below 1 (or make the task end: a terminal :goal with "
            ":goal-reward)")


def other_objective(mdp: MDP, solution: Solution) -> tuple[float, list[int]] | None:
    """The same MDP under the other objective — expected total reward (γ = 1) if the
    solution is discounted, else the reference's γ = 0.96 — when that one is defined
    (γ = 1 needs every policy to end): its discount, and the states where no action is
    optimal under both.  None when the other objective is not defined."""
    other = DISCOUNT if solution.discount == 1 else 1.0
    if other == 1 and improper(mdp) is not None:
        return None
    alternative = solve(mdp, other, solution.epsilon,
                        Solver.PI if other == 1 else Solver.MPI)
    flips = [s for s in range(mdp.n_states)
             if solution.optimal[s] and not set(solution.optimal[s]) & set(alternative.optimal[s])]
    return other, flips


def _sets(within: np.ndarray) -> tuple[tuple[int, ...], ...]:
    """The actions marked in each column of `within` (A, S) bool, ascending."""
    states, actions = np.nonzero(within.T)  # ordered by state, then action
    ends = np.cumsum(np.bincount(states, minlength=within.shape[1])).tolist()
    flat = actions.tolist()
    starts = [0, *ends[:-1]]
    return tuple(tuple(flat[a:b]) for a, b in zip(starts, ends))


def _keep_or_repair(policy: np.ndarray, within: np.ndarray, exact: np.ndarray,
                    absorbing: np.ndarray) -> np.ndarray:
    """Keep the solver's action where it is optimal, else take the polished one."""
    S = len(policy)
    kept = (policy >= 0) & within[np.maximum(policy, 0), np.arange(S)]
    result = np.where(kept, policy, exact)
    result[absorbing] = -1
    return result


class _Stacked:
    """The MDP as one (A·S, S) CSR matrix, for one sparse product per backup.

    `R` (A, S) float64 is the reward, −inf where an action cannot be chosen (its row of `P`
    is empty there).  `sweeps` counts the evaluation sweeps of the last `value_iteration`.
    """

    def __init__(self, mdp: MDP, discount: float) -> None:
        self.mdp = mdp
        self.S, self.A = mdp.n_states, mdp.n_actions
        self.gamma = discount
        loops = mdp.semantics.unavailable_self_loops
        self.mask = mdp.selectable
        # With self-loops for unavailable actions nothing is absorbing: a state without an
        # available action loops.  Every row the solver may choose is a distribution
        # (`MDP`), except the empty rows of goal states there, which stay selectable.
        self.absorbing = np.zeros(self.S, dtype=bool) if loops else mdp.terminal | mdp.dead_end
        self.stochastic = not loops
        self.P = self.stacked(mdp)
        self.R = np.where(self.mask, mdp.R, -np.inf)
        self.sweeps = 0
        self.direct = False  # evaluate by LU only (`evaluate`)

    def stacked(self, mdp: MDP) -> Any:
        """(A·S, S): the rows of every action, action by action."""
        import scipy.sparse as sp  # the sparse path only
        return sp.vstack(mdp.P, format="csr") if self.A else sp.csr_matrix((0, self.S))

    def lowest_reward(self) -> float:
        return float(self.R[self.mask].min(initial=0.0))

    def q(self, V: np.ndarray) -> np.ndarray:
        Q: np.ndarray = (self.P @ V).reshape(self.A, self.S)
        Q *= self.gamma
        Q += self.R  # in place: Q has A·S entries
        return Q

    def backup(self, V: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(TV, greedy policy); absorbing states keep value 0 and policy −1."""
        if self.A == 0:
            return np.zeros(self.S), np.full(self.S, -1)
        Q = self.q(V)
        TV: np.ndarray = Q.max(axis=0)
        policy = np.empty(self.S, dtype=np.int64)
        for a in range(self.A - 1, -1, -1):  # ties to the lowest index; a row at a time is
            policy[Q[a] == TV] = a            # faster than Q.argmax(axis=0), which transposes
        TV[self.absorbing] = 0.0
        policy[self.absorbing] = -1
        return TV, policy

    def first_policy(self) -> np.ndarray:
        policy = np.where(self.mask.any(axis=0), self.mask.argmax(axis=0), -1)
        policy[self.absorbing] = -1
        return policy

    def usable(self, start: np.ndarray) -> np.ndarray:
        """`start` where it names an action that can be chosen, else `first_policy`'s."""
        first = self.first_policy()
        if start.shape != first.shape:
            return first
        chosen = np.asarray(start, dtype=np.int64)
        ok = (chosen >= 0) & (chosen < self.A) & (first >= 0)
        ok[ok] = self.mask[chosen[ok], np.flatnonzero(ok)]
        return np.where(ok, chosen, first)

    def _sweeps_fit(self, residual: float, threshold: float) -> None:
        """Refuse plain value iteration that would need more than `MAX_SWEEPS` sweeps to
        shrink its first `residual` below `threshold`, by γ a sweep."""
        import math
        needed = math.log(residual / threshold) / -math.log(self.gamma)
        if needed > MAX_SWEEPS:
            raise SolverError(f"plain value iteration cannot solve this at discount "
                              f"{discount_text(self.gamma)}: it would need about "
                              f"{needed:,.0f} sweeps (the residual shrinks by γ a sweep; at "
                              f"most {MAX_SWEEPS:,}); "
                              "the default solver (modified policy iteration) and "
                              "--solver pi solve it exactly")

    def value_iteration(self, epsilon: float, partial: int,
                        progress: Callable[[int, float], None] | None
                        ) -> tuple[np.ndarray, int, float]:
        """Stop when ‖TV − V‖∞ < ε(1−γ)/2γ; between backups, up to `partial` evaluation sweeps.

        `partial` = 0 is plain value iteration.  Otherwise this is modified policy iteration
        (Puterman §6.5): sweeps V ← R_π + γ P_π V evaluate the greedy policy π, and each
        backup or sweep, taking V to W, is followed by V ← W + γ/(1−γ)·min(W − V), MacQueen's
        lower bound on the value of π (Puterman §6.6.3).  V stays below V* with TV ≥ V, so it
        still rises monotonically, and the error loses its constant part, which a sweep only
        shrinks by γ.  The shift needs rows that sum to 1: absorbing states loop here on
        themselves with reward 0 (W = γV), which changes no value and no policy.  The sweeps
        stop once γ·span(W − V), which bounds the next residual while π stays greedy, is below
        `EVALUATION_SHARE` of the last residual or below the threshold.
        """
        threshold = epsilon * (1 - self.gamma) / (2 * self.gamma)
        lift = self.gamma / (1 - self.gamma) if partial and self.stochastic else 0.0
        absorbing = np.flatnonzero(self.absorbing)
        low = min(0.0, self.lowest_reward()) / (1 - self.gamma)
        V = np.where(self.absorbing, 0.0, low)  # a lower bound, so that TV ≥ V throughout
        iterations = self.sweeps = 0
        while True:
            iterations += 1
            TV, policy = self.backup(V)
            TV[absorbing] = self.gamma * V[absorbing]  # 0 unless V was shifted
            change = TV - V
            residual = float(np.abs(change).max(initial=0.0))
            if progress is not None:
                progress(iterations, residual)
            if residual < threshold:
                return policy, iterations, residual
            if iterations == 1 and not partial:
                self._sweeps_fit(residual, threshold)
            V = TV + lift * change.min()
            if not partial:
                continue
            matrix, reward = self.restricted(policy)
            target = max(EVALUATION_SHARE * residual, threshold)
            for _ in range(partial):
                W = matrix @ V
                W *= self.gamma
                W += reward
                W[absorbing] = self.gamma * V[absorbing]
                change = W - V
                least = change.min()
                W += lift * least
                V = W
                self.sweeps += 1
                if self.gamma * (change.max() - least) < target:
                    break

    def restricted(self, policy: np.ndarray) -> tuple[sp.csr_matrix, np.ndarray]:
        """P_π (S, S) and R_π (S,); absorbing rows are empty with reward 0."""
        import scipy.sparse as sp
        if self.A == 0:
            return sp.csr_matrix((self.S, self.S)), np.zeros(self.S)
        taken = policy >= 0
        rows = np.where(taken, policy, 0) * self.S + np.arange(self.S)
        matrix = self.P[rows]
        if not taken.all():
            matrix.data[np.repeat(~taken, np.diff(matrix.indptr))] = 0.0
        reward = self.R.reshape(-1)[rows]
        # An action that cannot be chosen has an empty row: it earns 0, like absorbing states.
        reward = np.where(taken & (reward > -np.inf), reward, 0.0)
        return matrix, reward

    def evaluate(self, policy: np.ndarray) -> np.ndarray:
        """Solve V = R_π + γ P_π V exactly (to rounding).

        The eigenvalues of I − γP_π lie within γ of 1, so BiCGSTAB usually converges fast;
        the direct solve is kept for small models, for a warm-started solve (`direct`: a
        step or two from its start, often on the same acyclic system, which is solved by
        substitution where π's graph has no cycle: `acyclic_solve`), and for when
        BiCGSTAB breaks down (it does on acyclic ones) or stops short of the accuracy the optimal sets need (with γ = 1
        the eigenvalues are no longer bounded away from 0: long episodes), since on random
        models SuperLU's fill-in makes the factors nearly dense (S = 10⁴: 47 s,
        bench/RESULTS.md).
        """
        import scipy.sparse as sp
        import scipy.sparse.linalg as spla  # only where a policy is evaluated
        matrix, reward = self.restricted(policy)
        if self.direct:
            by_depth = acyclic_solve(matrix, reward, self.gamma)
            if by_depth is not None:
                return by_depth
        system = sp.identity(self.S, format="csr") - self.gamma * matrix
        if self.S > 1_000 and not self.direct:
            V, info = spla.bicgstab(system, reward, rtol=1e-13, atol=0.0, maxiter=10_000)
            V = np.asarray(V, dtype=np.float64)
            scale = max(1.0, float(np.abs(V).max(initial=0.0)))
            if info == 0 and np.abs(system @ V - reward).max(initial=0.0) <= 1e-11 * scale:
                return V
        return np.asarray(spla.spsolve(system.tocsc(), reward), dtype=np.float64).reshape(self.S)

    def polish(self, policy: np.ndarray) -> tuple[np.ndarray, np.ndarray, int]:
        """Policy iteration from `policy`: exact values, improved where strictly better."""
        policy = policy.copy()
        if self.A == 0:
            return policy, np.zeros(self.S), 0
        for step in range(1, 1001):
            V = self.evaluate(policy)
            tolerance = TIE_TOLERANCE * max(1.0, float(np.abs(V).max(initial=0.0)))
            current, best, greedy = self.compare(V, policy)
            better = ~self.absorbing & (best > current + tolerance)
            if not better.any():
                return policy, V, step
            policy[better] = greedy[better]
        raise SolverError("policy iteration did not settle in 1000 steps")

    def compare(self, V: np.ndarray, policy: np.ndarray
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Under V: the Q of each state's action in `policy` (−inf if it cannot be chosen,
        0 for none), the best Q, and the lowest action reaching it."""
        Q = self.q(V)
        current = np.where(policy >= 0, Q[np.maximum(policy, 0), np.arange(self.S)], 0.0)
        return current, Q.max(axis=0, initial=-np.inf), Q.argmax(axis=0)


class _Pairs(_Stacked):
    """The MDP as one CSR row per selectable (action, state) pair, ordered by state and
    then action: for models where most actions apply in few states (IPPC problems: 1 % of
    A·S on triangle-tireworld p04), where the stacked (A·S, S) matrix and its (A, S) arrays
    would be mostly empty rows.  Backups take each state's best pair with `reduceat`;
    ties go to the lowest action, as in `_Stacked`."""

    def __init__(self, mdp: MDP, discount: float) -> None:
        import scipy.sparse as sp
        self.mdp = mdp
        self.S, self.A = mdp.n_states, mdp.n_actions
        self.gamma = discount
        self.mask = mdp.selectable
        self.absorbing = mdp.terminal | mdp.dead_end
        self.stochastic = True
        pair_action, pair_state = np.nonzero(self.mask)  # by action, then state
        # A row of P[a] is empty exactly where `a` cannot be chosen, so the entries of all
        # P[a], one after another, are the pairs' rows in this order.
        lengths = np.concatenate([np.diff(m.indptr)[self.mask[a]]
                                  for a, m in enumerate(mdp.P)])
        data = np.concatenate([m.data for m in mdp.P])
        columns = np.concatenate([m.indices for m in mdp.P])
        by_action = sp.csr_matrix((data, columns, np.concatenate([[0], np.cumsum(lengths)])),
                                  shape=(len(pair_action), self.S))
        assert by_action.nnz == sum(m.nnz for m in mdp.P)
        order = np.lexsort((pair_action, pair_state))
        self.pair_action = pair_action[order].astype(np.int64)
        self.pair_state = pair_state[order].astype(np.int64)
        self.P = by_action[order]
        self.pair_reward = mdp.R[self.pair_action, self.pair_state]
        self.key = self.pair_state * self.A + self.pair_action  # sorted
        self.starts = np.flatnonzero(np.r_[True, self.pair_state[1:] != self.pair_state[:-1]]) \
            if len(self.key) else np.zeros(0, dtype=np.int64)
        self.owners = self.pair_state[self.starts]
        self.sweeps = 0
        self.direct = False

    def lowest_reward(self) -> float:
        return float(self.pair_reward.min(initial=0.0))

    def pair_q(self, V: np.ndarray) -> np.ndarray:
        Q: np.ndarray = self.P @ V
        Q *= self.gamma
        Q += self.pair_reward
        return Q

    def q(self, V: np.ndarray) -> np.ndarray:
        Q = np.full((self.A, self.S), -np.inf)
        Q[self.pair_action, self.pair_state] = self.pair_q(V)
        return Q

    def _best(self, qp: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(each state's best Q, −inf without pairs; its lowest action at the best, −1)."""
        best = np.full(self.S, -np.inf)
        policy = np.full(self.S, -1, dtype=np.int64)
        if len(qp):
            best[self.owners] = np.maximum.reduceat(qp, self.starts)
            at_best = np.flatnonzero(qp == best[self.pair_state])
            owner = self.pair_state[at_best]
            first = at_best[np.r_[True, owner[1:] != owner[:-1]]]
            policy[self.pair_state[first]] = self.pair_action[first]
        return best, policy

    def backup(self, V: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        TV, policy = self._best(self.pair_q(V))
        TV[self.absorbing] = 0.0
        policy[self.absorbing] = -1
        return TV, policy

    def first_policy(self) -> np.ndarray:
        policy = np.full(self.S, -1, dtype=np.int64)
        policy[self.owners] = self.pair_action[self.starts]
        policy[self.absorbing] = -1
        return policy

    def _pairs_of(self, policy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(the pair of each state's action, clipped; whether that pair exists)."""
        taken = policy >= 0
        wanted = np.arange(self.S) * self.A + np.maximum(policy, 0)
        if not len(self.key):
            return np.zeros(self.S, dtype=np.int64), np.zeros(self.S, dtype=bool)
        position = np.minimum(np.searchsorted(self.key, wanted), len(self.key) - 1)
        return position, taken & (self.key[position] == wanted)

    def restricted(self, policy: np.ndarray) -> tuple[sp.csr_matrix, np.ndarray]:
        import scipy.sparse as sp
        if not len(self.key):
            return sp.csr_matrix((self.S, self.S)), np.zeros(self.S)
        position, valid = self._pairs_of(policy)
        matrix = self.P[position]
        if not valid.all():
            matrix.data[np.repeat(~valid, np.diff(matrix.indptr))] = 0.0
        return matrix, np.where(valid, self.pair_reward[position], 0.0)

    def compare(self, V: np.ndarray, policy: np.ndarray
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        qp = self.pair_q(V)
        position, valid = self._pairs_of(policy)
        current = np.where(valid, qp[position] if len(qp) else 0.0,
                           np.where(policy >= 0, -np.inf, 0.0))
        best, greedy = self._best(qp)
        return current, best, greedy


class _Dense(_Stacked):
    """`_Stacked` with dense arrays: (A·S, S) rows, P_π an (S, S) array, and the policy
    evaluated by LU (`numpy.linalg.solve`), for small models."""

    def stacked(self, mdp: MDP) -> Any:
        P, _ = mdp.dense()
        return P.reshape(self.A * self.S, self.S)

    def restricted(self, policy: np.ndarray) -> tuple[Any, np.ndarray]:
        taken = policy >= 0
        rows = np.where(taken, policy, 0) * self.S + np.arange(self.S)
        matrix = self.P[rows]  # a copy
        matrix[~taken] = 0.0
        reward = self.R.reshape(-1)[rows]
        reward = np.where(taken & (reward > -np.inf), reward, 0.0)
        return matrix, reward

    def evaluate(self, policy: np.ndarray) -> np.ndarray:
        """Solve V = R_π + γ P_π V exactly (to rounding), by LU with partial pivoting."""
        matrix, reward = self.restricted(policy)
        system = np.identity(self.S) - self.gamma * matrix
        V: np.ndarray = np.linalg.solve(system, reward)
        return V


def _model(mdp: MDP, discount: float) -> _Stacked:
    """`_Dense` for small models; `_Pairs` where at most half the (action, state) pairs
    can be chosen, else `_Stacked`."""
    if mdp.n_states <= DENSE_MAX_STATES and \
            mdp.n_actions * mdp.n_states ** 2 <= 1 << 22:
        return _Dense(mdp, discount)
    if not mdp.semantics.unavailable_self_loops and mdp.n_actions and \
            int(mdp.selectable.sum()) <= mdp.n_actions * mdp.n_states // 2:
        return _Pairs(mdp, discount)
    return _Stacked(mdp, discount)


# ---------------------------------------------------------------- pymdptoolbox


@contextlib.contextmanager
def _without_input_check() -> Iterator[None]:
    """pymdptoolbox checks its input by building dense S×S arrays (S = 10⁴: 55 s, 2.5 GB).
    `mdp.validate` has checked the model already, so that check is skipped while it runs."""
    import mdptoolbox.mdp as toolbox
    import mdptoolbox.util as util
    original = util.check
    util.check = toolbox._util.check = lambda *args, **kwargs: None
    try:
        yield
    finally:
        util.check = toolbox._util.check = original


def export(mdp: MDP) -> tuple[list[sp.csr_matrix], np.ndarray]:
    """The model for pymdptoolbox: a list of A (S, S) `csr_matrix` and (S, A) rewards.

    An action that cannot be taken in a state becomes a self-loop whose reward is so low
    that it can never be optimal; absorbing states loop on every action with reward 0.
    """
    import scipy.sparse as sp
    S = mdp.n_states
    absorbing = mdp.terminal | mdp.dead_end
    scale = float(np.abs(mdp.R[mdp.selectable]).max(initial=0.0))
    penalty = -(2 * scale / (1 - 0.999) + 1.0)
    matrices = []
    rewards = np.zeros((S, mdp.n_actions))
    for a, matrix in enumerate(mdp.P):
        loops = (~mdp.selectable[a]).astype(np.float64)
        matrices.append(sp.csr_matrix(matrix + sp.diags(loops)))
        rewards[:, a] = np.where(mdp.selectable[a], mdp.R[a],
                                 np.where(absorbing, 0.0, penalty))
    return matrices, rewards


def toolbox_value_iteration(P: object, R: object, discount: float, epsilon: float,
                            max_iter: int = 1000, bound: bool = True) -> object:
    """Run pymdptoolbox's ValueIteration (input check skipped: `mdp.validate` has run).

    With `bound`, pymdptoolbox caps the iterations by Puterman's bound, as the reference
    runs it; that costs A·S column slices, so large models pass `bound=False` and keep
    `max_iter`.  pymdptoolbox divides by the span of the first update, which is 0 when
    every state changes alike (the reference crashes there); VI then stops after one sweep
    anyway, so `max_iter` stands in for the bound.
    """
    import mdptoolbox.mdp as toolbox

    class Guarded(toolbox.ValueIteration):  # type: ignore[misc]
        def _boundIter(self, epsilon: float) -> None:
            if not bound:
                return
            try:
                with np.errstate(divide="ignore", invalid="ignore"):
                    super()._boundIter(epsilon)
            except (OverflowError, ZeroDivisionError, ValueError):
                self.max_iter = max_iter

    with _without_input_check():
        vi = Guarded(P, R, discount, epsilon=epsilon, max_iter=max_iter)
        vi.run()
    return vi


def _mdptoolbox_policy(model: _Stacked, epsilon: float) -> tuple[np.ndarray, int, float]:
    matrices, rewards = export(model.mdp)
    vi: Any = toolbox_value_iteration(matrices, rewards, model.gamma, epsilon, 100_000,
                                      bound=False)
    policy = np.array(vi.policy, dtype=np.int64)
    policy[model.absorbing] = -1
    return policy, int(vi.iter), float("nan")


def _reference_policy(mdp: MDP, discount: float) -> tuple[np.ndarray, int, float]:
    """pymdptoolbox's ValueIteration on dense (A, S, S) P and R, as the reference runs it:
    ε = 0.01, V₀ = 0, ties to the lowest index."""
    P, _ = mdp.dense()
    vi: Any = toolbox_value_iteration(P, mdp.transition_rewards, discount, 0.01)
    return np.array(vi.policy, dtype=np.int64), int(vi.iter), float("nan")


def policy_table(mdp: MDP, solution: Solution) -> dict[str, object]:
    """The policy as data: the `btsynth solve --json` format, atoms and actions in PPDDL."""
    g = mdp.grounding
    names = [a.text for a in g.actions]
    states = []
    for s in range(mdp.n_states):
        chosen = int(solution.policy[s])
        states.append({
            "true_atoms": mdp.true_atoms(s),
            "action": names[chosen] if chosen >= 0 else None,
            "value": float(solution.values[s]),
            "optimal_actions": [names[a] for a in solution.optimal[s]],
            "available_actions": [names[a] for a in np.flatnonzero(mdp.available[:, s])],
            "terminal": bool(mdp.terminal[s]),
            "dead_end": bool(mdp.dead_end[s]),
        })
    return {
        "atoms": ["(" + " ".join(a) + ")" for a in g.atoms],
        "actions": names,
        "discount": solution.discount,
        "semantics": mdp.semantics.name,
        "states": states,
        "initial_state": mdp.initial,
    }


def evaluate_policy(mdp: MDP, discount: float, policy: np.ndarray) -> np.ndarray:
    """The exact value (S,) of `policy` (S,) int64; where it is −1 or names an action that
    cannot be taken, the robot stops there: no reward, and value 0 from then on."""
    model = _model(mdp, discount)
    S = mdp.n_states
    if model.A == 0:
        return np.zeros(S)
    taken = (policy >= 0) & model.mask[np.maximum(policy, 0), np.arange(S)]
    return model.evaluate(np.where(taken, policy, -1))
