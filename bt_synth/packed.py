"""States packed as rows of uint64 words, and the MDP's two hot loops over them.

`mdp.py` builds the state space and the transition matrices; doing that one state at a time
in Python costs microseconds per state and action.  Here the same work is done per action
over all states at once: a state is a row of W = ⌈n/64⌉ words (word 0 holds variables
0–63), a precondition or goal is evaluated on every row together (`holds_all`), and the
successors of an outcome are one array operation.  An effect with `when` reads a few atoms;
it is compiled once per context (the values of those atoms) and applied to the rows of that
context.  Rows are looked up by a one-dimensional key (the word itself, or the row's bytes
as a numpy void scalar), which sorts, searches and deduplicates like any array.

The results are exactly those of the state-at-a-time code (tests compare both): the same
states in the same order, the same matrices up to the order in which duplicate entries are
summed.
"""

from __future__ import annotations

import functools
import operator
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from bt_synth.ground import (
    AllOf,
    AnyOf,
    Both,
    Chance,
    Cond,
    Const,
    GroundEffect,
    Grounding,
    If,
    Lit,
)
from bt_synth.transitions import Compiled, Transitions

WORD = (1 << 64) - 1


def words(grounding: Grounding) -> int:
    return max(1, (len(grounding.atoms) + 63) // 64)


def pack(states: Sequence[int], width: int) -> np.ndarray:
    """(S, width) uint64: the states as rows, word 0 the lowest 64 variables; stored by
    column, so that one word of every state is a contiguous array."""
    if width == 1:
        return np.array(states, dtype=np.uint64).reshape(-1, 1)
    rows = np.empty((len(states), width), dtype=np.uint64, order="F")
    for w in range(width):
        rows[:, w] = np.fromiter(((s >> 64 * w) & WORD for s in states), dtype=np.uint64,
                                 count=len(states))
    return rows


def unpack(rows: np.ndarray) -> list[int]:
    if rows.shape[1] == 1:
        return [int(s) for s in rows[:, 0].tolist()]
    little = np.ascontiguousarray(rows, dtype="<u8")
    return [int.from_bytes(row.tobytes(), "little") for row in little]


def keys(rows: np.ndarray) -> np.ndarray:
    """(S,) keys that compare equal exactly when the rows do, and sort consistently."""
    if rows.shape[1] == 1:
        flat: np.ndarray = rows[:, 0]
        return flat
    contiguous = np.ascontiguousarray(rows)
    return contiguous.view(np.dtype((np.void, 8 * rows.shape[1]))).ravel()


def rows_of(found: np.ndarray, width: int) -> np.ndarray:
    """The rows of keys made by `keys` (stored by column, as `pack` stores them)."""
    if width == 1:
        return found.reshape(-1, 1).astype(np.uint64)
    return np.asfortranarray(np.ascontiguousarray(found).view(np.uint64).reshape(-1, width))


def mask_words(mask: int, width: int) -> np.ndarray:
    return np.array([(mask >> 64 * w) & WORD for w in range(width)], dtype=np.uint64)


def holds_all(cond: Cond, rows: np.ndarray) -> np.ndarray:
    """`ground.holds(cond, s)` for every row at once: (S,) bool."""
    match cond:
        case Lit(var, positive):
            bit = (rows[:, var // 64] >> np.uint64(var % 64)) & np.uint64(1)
            result: np.ndarray = bit == (1 if positive else 0)
            return result
        case Const(value):
            return np.full(len(rows), value)
        case AllOf(args):
            every: np.ndarray = np.logical_and.reduce([holds_all(c, rows) for c in args])
            return every
        case AnyOf(args):
            some: np.ndarray = np.logical_or.reduce([holds_all(c, rows) for c in args])
            return some
    raise TypeError(cond)


def read_mask(effect: GroundEffect) -> int:
    """The state variables an effect's `when` conditions read."""
    match effect:
        case If(cond, inner):
            return _cond_mask(cond) | read_mask(inner)
        case Both(effects):
            return functools.reduce(operator.or_, map(read_mask, effects), 0)
        case Chance(branches):
            return functools.reduce(operator.or_, (read_mask(e) for _, e in branches), 0)
    return 0


def _cond_mask(cond: Cond) -> int:
    match cond:
        case Lit(var, _):
            return 1 << var
        case AllOf(args) | AnyOf(args):
            return functools.reduce(operator.or_, map(_cond_mask, args), 0)
    return 0


def applicable_rows(grounding: Grounding, transitions: Transitions, a: int,
                    rows: np.ndarray) -> np.ndarray:
    """(S,) bool: where action `a` is available."""
    masks = transitions.masks[a]
    if masks is None:
        return holds_all(grounding.actions[a].precondition, rows)
    here = np.ones(len(rows), dtype=bool)
    for w in range(rows.shape[1]):  # only the words the precondition reads
        need, forbid = (masks[0] >> 64 * w) & WORD, (masks[1] >> 64 * w) & WORD
        if need or forbid:
            word = rows[:, w]
            if need:
                here &= (word & np.uint64(need)) == np.uint64(need)
            if forbid:
                here &= (word & np.uint64(forbid)) == 0
    return here


def contexts(grounding: Grounding, transitions: Transitions, a: int, rows: np.ndarray,
             source: np.ndarray, limit: int | None = None
             ) -> list[tuple[np.ndarray, Compiled]] | None:
    """The positions in `source` grouped by the outcomes action `a` has there: one group
    for an effect without `when`, else one per context (None beyond `limit` of them)."""
    fixed = transitions.fixed[a]
    if fixed is not None:
        return [(source, fixed)]
    read = mask_words(read_mask(grounding.actions[a].effect), rows.shape[1])
    picked = rows[source] & read
    if picked.shape[1] == 1:  # one word a state: the rows as numbers (3-4 × faster)
        seen, inverse = np.unique(picked[:, 0], return_inverse=True)
        seen = seen[:, None]
    else:
        seen, inverse = np.unique(picked, axis=0, return_inverse=True)
    if limit is not None and len(seen) > limit:
        return None
    # Each context's positions in `source` order, from one stable sort.
    inverse = inverse.ravel()
    order = np.argsort(inverse, kind="stable")
    bounds = np.searchsorted(inverse[order], np.arange(len(seen) + 1))
    return [(source[order[bounds[k]:bounds[k + 1]]], transitions.outcomes(a, context))
            for k, context in enumerate(unpack(seen))]


def successor_rows(rows: np.ndarray, p_add_delete: tuple[int, int]) -> np.ndarray:
    add, delete = p_add_delete
    width = rows.shape[1]
    result: np.ndarray = (rows & ~mask_words(delete, width)) | mask_words(add, width)
    return result


def reachable(grounding: Grounding, transitions: Transitions, max_states: int,
              progress: Callable[[int], None] | None,
              too_many: Callable[[], Exception],
              spend: Callable[[int, int], None]) -> tuple[int, ...]:
    """Breadth-first from the initial states a level at a time, in exactly the order of
    the state-at-a-time search: a level's new states come in the order (parent, action,
    outcome) in which that search meets them.  `spend(n, states)` is told of n more
    successors before their arrays are made (and may refuse: a level's arrays cost about
    40 bytes per successor)."""
    width = words(grounding)
    frontier = pack(list(dict.fromkeys(s for _, s in grounding.initial)), width)
    seen = np.sort(keys(frontier))
    levels = [frontier]
    while len(frontier):
        expand = ~holds_all(transitions.goal, frontier) if transitions.goal is not None \
            else np.ones(len(frontier), dtype=bool)
        parents: list[np.ndarray] = []
        actions: list[np.ndarray] = []
        ranks: list[np.ndarray] = []
        found: list[np.ndarray] = []
        for a in _candidates(transitions, frontier):
            source = np.flatnonzero(applicable_rows(grounding, transitions, a, frontier)
                                    & expand)
            groups = contexts(grounding, transitions, a, frontier, source) or []
            for positions, compiled in groups:
                # a successor costs 8 bytes per word of its key, and 24 of bookkeeping
                spend(len(positions) * len(compiled) * (width + 3) // 4, len(seen))
                for rank, (_, add, delete, _, _) in enumerate(compiled):
                    parents.append(positions)
                    actions.append(np.full(len(positions), a))
                    ranks.append(np.full(len(positions), rank))
                    found.append(keys(successor_rows(frontier[positions], (add, delete))))
        if not found:
            break
        met = np.lexsort((np.concatenate(ranks), np.concatenate(actions),
                          np.concatenate(parents)))
        candidates = np.concatenate(found)[met]
        values, first = np.unique(candidates, return_index=True)
        position = np.minimum(np.searchsorted(seen, values), len(seen) - 1)
        new = seen[position] != values
        fresh = values[new][np.argsort(first[new], kind="stable")]
        total = len(seen) + len(fresh)
        if total > max_states:
            raise too_many()
        seen = np.union1d(seen, fresh)
        frontier = rows_of(fresh, width)
        levels.append(frontier)
        if progress is not None:
            progress(total)
    return tuple(unpack(np.concatenate(levels)))


def _candidates(transitions: Transitions, rows: np.ndarray) -> list[int]:
    """The actions that may apply to some row: those needing no atom, and those filed
    (by the successor generator) under an atom true in some row."""
    present = np.bitwise_or.reduce(rows, axis=0) if len(rows) else np.zeros(rows.shape[1])
    found = set(transitions.unkeyed)
    for w, word in enumerate(int(x) for x in present):
        while word:
            low = word & -word
            word ^= low
            found.update(transitions.buckets.get(64 * w + low.bit_length() - 1, ()))
    return sorted(found)


def assemble(grounding: Grounding, rows: np.ndarray, transitions: Transitions,
             candidates: set[int], terminal: np.ndarray, goal_reward: float,
             available: np.ndarray, R: np.ndarray, entries: list[list[Any]],
             broken: Callable[[int], Exception], limit: int,
             spend: Callable[[int], None]) -> set[int]:
    """The rows of the candidate actions' transition matrices in every state; return the
    actions built (an action with more than `limit` `when` contexts is left to the
    per-state loop).  `entries[a]` collects (rows, cols, probs) arrays; duplicates are
    summed by the CSR constructor, as the per-state loop merges them."""
    key = keys(rows)
    order = np.argsort(key, kind="stable")
    ordered = key[order]
    built: set[int] = set()
    for a in sorted(candidates):
        here = applicable_rows(grounding, transitions, a, rows)
        groups = contexts(grounding, transitions, a, rows, np.flatnonzero(here & ~terminal),
                          limit)
        if groups is None:
            continue
        available[a] = here
        built.add(a)
        for positions, compiled in groups:
            spend(len(positions) * len(compiled))
            for p, add, delete, _, r in compiled:
                successor = keys(successor_rows(rows[positions], (add, delete)))
                found = np.minimum(np.searchsorted(ordered, successor), len(ordered) - 1)
                if not (ordered[found] == successor).all():
                    raise broken(a)
                target = order[found]
                entries[a].append((positions, target, np.full(len(positions), p)))
                R[a, positions] += p * r
                if goal_reward:
                    R[a, positions] += p * goal_reward * terminal[target]
    return built
