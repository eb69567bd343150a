"""How far each number of a model may move before its optimal policy changes (DESIGN.md §11).

For every probability and reward written as a plain number (`model_numbers.Number`: its
line and column, its value as written), `sensitivity` finds the interval of values in
which **the policy stays optimal**: the solved policy π (`Solution.policy`, the one the
tree is compiled from) keeps an optimal action in every state where it acts, with every
other number fixed except the siblings of a probability (`Held` says which, and every
printed interval says so).  Inside the interval the tree compiled now is still an optimal
tree; at each end `Change` names the first state where π's action stops being optimal, its
action and the one that becomes better, and how many states change at that value.

How a number moves (DESIGN.md §11): a branch probability θ scales the other explicit
branches of its `probabilistic` so that their total T stays (θ ∈ [0, T]); a lone branch,
or one whose siblings are all 0, trades with the implicit "no change" (θ ∈ [0, 1]).  A
reward moves as written, inside a `decrease` too (θ is the amount written, which the
model pays with its sign), over the whole real line.

The breakpoints are exact where they can be (`parametric`): for a fixed policy the values
are V(θ) = (I − γP_π(θ))⁻¹ R_π(θ), π stays optimal while no action's advantage over it is
positive (policy improvement: Howard 1960, Puterman 1994 §6.4), and the interval ends
where the first advantage, a rational function of θ, crosses zero — solved for directly
for a reward (the advantages are affine in it), bracketed on a grid and found by Brent's
method for a probability.  Ties no number breaks (two actions that do the same) are
ignored.  `check` (`verify`) re-solves the moved model with `pipeline.run` just inside
and just outside each end, independently of `parametric`'s arithmetic (the moved file
grounded, built and solved afresh; the solver warm-started from the solved policy, which
policy iteration leaves for the moved model's optimum).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, fields, is_dataclass, replace
from enum import Enum
from fractions import Fraction
from typing import Any

import numpy as np

from bt_synth import pipeline
from bt_synth.mdp import MDP
from bt_synth.model_numbers import Catalogue, Number
from bt_synth.parametric import Analysis, Change, Interval
from ppddl.ast import Domain, Probabilistic, Problem, Update

__all__ = ["Change", "Held", "Interval", "Sensitivity", "check", "describe", "moved",
           "sensitivity", "solve_moved"]

STEP = 1e-6
"""How far outside and inside a bound `verify` moves the number (times its scale)."""


HELD = ("every other number fixed except the siblings of the same probabilistic: moving a "
        "probability rescales the other branches of its probabilistic so that their total "
        "stays, and a lone branch trades with the implicit \"no change\"")
"""How the numbers that do not move are held, as DESIGN.md §11 words it."""


class Held(Enum):
    """What the other numbers do while one moves: the `others` of every printed interval."""

    FIXED = "others fixed"  # a reward: every other number stays as written
    RESCALED = "siblings rescaled"  # a branch: the other branches of its probabilistic scale
    TRADED = "trades with no change"  # a lone branch (or siblings all 0): "no change" gives


@dataclass(frozen=True)
class Sensitivity:
    """Every number's interval, narrowest (relative width) first, then the nearest end;
    `held` says, by `Number.index`, how the others are held while it moves."""

    intervals: tuple[Interval, ...]
    discount: float
    notes: tuple[str, ...] = ()
    held: Mapping[int, Held] = field(default_factory=dict)

    def others(self, interval: Interval) -> Held:
        return self.held.get(interval.number.index, Held.FIXED)

    def as_json(self) -> dict[str, object]:
        return {"discount": self.discount, "held": HELD,
                "numbers": [i.as_json() | {"others": self.others(i).value}
                            for i in self.intervals],
                "notes": list(self.notes)}


def sensitivity(run: pipeline.Solved, texts: Mapping[str, str] | None = None, *,
                verify: bool = False, only: Callable[[Number], bool] | None = None,
                progress: Callable[[int, int, str], None] | None = None) -> Sensitivity:
    """The interval of every number of `run`'s model (a run up to `Stage.SOLVE`).

    `texts` (path → text) shows each number as written; `verify` checks every end found
    by re-solving the moved model with `pipeline.run` (slower: two solves per end);
    `only` picks the numbers to analyse (default: all); `progress(done, total, label)`
    hears of each number done.
    """
    catalogue = Catalogue(run.grounding, texts)
    analysis = Analysis(catalogue, run.mdp, run.solution)
    numbers = [n for n in catalogue.numbers if only is None or only(n)]
    intervals = []
    for k, n in enumerate(numbers):
        interval = analysis.interval(n)
        if verify:
            interval = replace(interval, verified=check(run, interval))
        intervals.append(interval)
        if progress is not None:
            progress(k + 1, len(numbers), f"numbers analysed ({n.where})")
    # Rounded, so that widths equal but for rounding sort by place, the same everywhere.
    intervals.sort(key=lambda i: (_rounded(i.relative_width), _rounded(i.relative_margin),
                                  i.number.path, i.number.span.start))
    notes = list(analysis.notes)
    if catalogue.computed:
        first = catalogue.computed[0].span
        notes.append(f"{len(catalogue.computed)} reward amount"
                     f"{'s are' if len(catalogue.computed) > 1 else ' is'} computed (arithmetic "
                     f"or a fluent), not written as a number, and not analysed (first: line "
                     f"{first.line if first else '?'})")
    unused = [i.number.where for i in intervals if i.rows == 0]
    if unused:
        notes.append(f"{len(unused)} number{'s' if len(unused) > 1 else ''} enter no ground "
                     f"action of this problem (first: {unused[0]})")
    held = {n.index: _held(catalogue, n) for n in numbers}
    return Sensitivity(tuple(intervals), run.solution.discount, tuple(notes), held)


def _held(catalogue: Catalogue, number: Number) -> Held:
    """How the other numbers are held while `number` moves (as `moved` moves them)."""
    if number.kind != "probability" or number.node is None or number.branch is None:
        return Held.FIXED
    p = catalogue.nodes[number.node].probabilities
    return Held.RESCALED if sum(p) - p[number.branch] > 0 else Held.TRADED


def _rounded(x: float) -> float:
    return float(f"{x:.9g}") if math.isfinite(x) else x


# ---------------------------------------------------------------- moving a number in the AST


def moved(domain: Domain, problem: Problem | None, number: Number, value: Fraction
          ) -> tuple[Domain, Problem | None]:
    """The model with `number` set to `value`, its siblings moved as DESIGN.md §11 says."""
    if number.goal:
        if problem is None:
            raise ValueError("a goal reward needs its problem")
        return domain, replace(problem, goal_reward=value)
    start = number.span.start

    def change(node: object) -> object | None:
        if isinstance(node, Probabilistic) and number.kind == "probability" and any(
                b.span is not None and b.span.start == start for b in node.branches):
            i = next(k for k, b in enumerate(node.branches)
                     if b.span is not None and b.span.start == start)
            p = [b.probability for b in node.branches]
            total, others = sum(p), sum(p) - p[i]
            new = [x * (total - value) / others for x in p] if others > 0 else list(p)
            new[i] = value
            return replace(node, branches=tuple(replace(b, probability=q)
                                                for b, q in zip(node.branches, new)))
        if isinstance(node, Update) and number.kind == "reward" \
                and node.value_span is not None and node.value_span.start == start:
            return replace(node, value=value)
        return None

    rebuilt: Domain = _rebuild(domain, change)
    return rebuilt, problem


def _rebuild(node: Any, change: Callable[[object], object | None]) -> Any:
    """`node` with every sub-node that `change` replaces replaced (the frozen AST is rebuilt
    along the paths that lead to them, and shared elsewhere)."""
    found = change(node)
    if found is not None:
        return found
    if isinstance(node, tuple):
        items = tuple(_rebuild(x, change) for x in node)
        return node if all(a is b for a, b in zip(items, node)) else items
    if is_dataclass(node) and not isinstance(node, type):
        updates = {}
        for f in fields(node):
            value = getattr(node, f.name)
            if isinstance(value, tuple) or is_dataclass(value) and f.compare:
                new = _rebuild(value, change)
                if new is not value:
                    updates[f.name] = new
        return replace(node, **updates) if updates else node
    return node


# ---------------------------------------------------------------- verification


def check(run: pipeline.Solved, interval: Interval) -> bool:
    """Re-solve the moved model with `pipeline.run`: just inside each end π stays optimal,
    just outside its action at the reported state is no longer optimal and the reported
    one is."""
    number = interval.number
    theta = float(number.value)
    scale = 1.0 if number.kind == "probability" else max(1.0, abs(theta))
    ok = True
    for bound, change, direction, limit in (
            (interval.lower, interval.at_lower, -1.0, interval.low_limit),
            (interval.upper, interval.at_upper, 1.0, interval.high_limit)):
        if bound is None or change is None:
            continue
        inside = bound - direction * STEP * scale
        if (inside - theta) * direction < 0:
            inside = theta
        ok &= _keeps(run, number, inside)
        outside = bound + direction * STEP * scale
        if limit is not None and (outside - limit) * direction > 0:
            continue
        # Just past a crossing the two actions' Q differ by less than the solver's tie
        # tolerance (relative to |V|, which may dwarf the number), so the probe moves out
        # by decades until the change shows, it is 10^4 steps away or at the number's
        # limit (a probability past it would make a sibling negative).
        probes = (bound + direction * STEP * 10 ** k * scale for k in range(5))
        ok &= any(_changes(run, number, value, change) for value in probes
                  if limit is None or (value - limit) * direction <= 0)
    return ok


def solve_moved(run: pipeline.Solved, number: Number, value: float) -> pipeline.Solved:
    """`run`'s model re-solved with `number` at `value` (exactly that binary fraction):
    parsed model moved, then grounded, built and solved afresh, the solver warm-started
    from `run`'s policy (policy iteration ends at the moved model's optimum from any
    start; near a bound it takes a step or two)."""
    domain, problem = moved(run.model.domain, run.model.problem, number, Fraction(value))
    return pipeline.run(domain, problem, run.options, until=pipeline.Stage.SOLVE,
                        start=lambda built: _policy_on(run, built))


def _policy_on(run: pipeline.Solved, built: MDP) -> np.ndarray:
    """`run`'s policy over the states and actions of `built` (−1 where it has none)."""
    policy = np.full(built.n_states, -1, dtype=np.int64)
    if built.grounding.atoms != run.grounding.atoms:
        return policy
    texts = {a.text: k for k, a in enumerate(built.grounding.actions)}
    action = np.array([texts.get(a.text, -1) for a in run.grounding.actions] + [-1],
                      dtype=np.int64)
    old = run.solution.policy
    if built.states == run.mdp.states:
        same: np.ndarray = action[old]
        return same
    where = {s: i for i, s in enumerate(built.states)}
    for i, s in enumerate(run.mdp.states):
        j = where.get(s)
        if j is not None:
            policy[j] = action[old[i]]  # −1 (no action) indexes the appended −1
    return policy


def _keeps(run: pipeline.Solved, number: Number, value: float) -> bool:
    again = solve_moved(run, number, value)
    where = {s: i for i, s in enumerate(again.mdp.states)}
    for i, s in enumerate(run.mdp.states):
        a = int(run.solution.policy[i])
        j = where.get(s)
        if a >= 0 and (j is None or a not in again.solution.optimal[j]):
            return False
    return True


def _changes(run: pipeline.Solved, number: Number, value: float, change: Change) -> bool:
    again = solve_moved(run, number, value)
    texts = [a.text for a in again.mdp.grounding.actions]
    for j in range(again.mdp.n_states):
        if tuple(again.mdp.true_atoms(j)) == change.state:
            optimal = {texts[a] for a in again.solution.optimal[j]}
            return change.before not in optimal and change.after in optimal
    return False


def describe(result: Sensitivity, limit: int | None = None) -> str:
    """The intervals, narrowest first: one line per number (with how the other numbers are
    held while it moves), then the change at each end."""
    lines = [f"{'number':<36} {'kind':<11} {'written':>9}  {'interval':<22}  others"]
    shown = result.intervals if limit is None else result.intervals[:limit]
    for item in shown:
        n = item.number
        low = "-inf" if item.lower is None and item.low_limit is None else \
            f"[{item.low_limit:g}" if item.lower is None else f"{item.lower:.6g}"
        high = "+inf" if item.upper is None and item.high_limit is None else \
            f"{item.high_limit:g}]" if item.upper is None else f"{item.upper:.6g}"
        interval = f"{low} .. {high}"
        lines.append(f"{n.where:<36} {n.kind:<11} {n.written:>9}  {interval:<22}  "
                     f"{result.others(item).value}"
                     + ("  (no ground action uses it)" if item.rows == 0 else ""))
        for side, change in (("below", item.at_lower), ("above", item.at_upper)):
            if change is not None:
                state = " ".join(change.state) or "(nothing true)"
                more = f" (and {change.states - 1} more states)" if change.states > 1 else ""
                lines.append(f"    {side}: in {state}{more}: {change.before} -> {change.after}")
    if limit is not None and len(result.intervals) > limit:
        lines.append(f"… {len(result.intervals) - limit} more (--all, or --json FILE)")
    lines += [f"note: {n}" for n in result.notes]
    return "\n".join(lines) + "\n"
