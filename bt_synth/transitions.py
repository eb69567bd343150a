"""Which ground actions apply in a state, and where they lead (DESIGN.md §3).

`Transitions` is shared by the two ways the MDP is built (`mdp.py` state by state,
`packed.py` for all states at once): availability by precondition bit masks, a successor
generator that files each action under one atom its precondition needs, and each action's
outcomes compiled to (probability, add, delete, clear, reward), where `clear` drops the
other members of a functional group that an outcome adds to.
"""

from __future__ import annotations

from bt_synth.errors import GroundingError
from bt_synth.ground import (
    AllOf,
    Cond,
    GroundAction,
    Grounding,
    Lit,
    Outcome,
    holds,
    literal_masks,
    outcomes,
    state_independent,
)

Compiled = list[tuple[float, int, int, int, float]]
"""Outcomes as (probability, add mask, delete mask with the group's others, clear, reward)."""


class Transitions:
    """Availability and successors of the ground actions, their constant parts cached."""

    def __init__(self, grounding: Grounding) -> None:
        self.grounding = grounding
        self.actions = grounding.actions
        self.masks = [literal_masks(a.precondition) for a in self.actions]
        self.merge = not grounding.semantics.summed_rewards
        self.fixed: list[Compiled | None] = [
            self.compile(a, outcomes(a.effect, 0, self.merge))
            if state_independent(a.effect) else None for a in self.actions]
        self.goal = grounding.goal if grounding.terminal_goal else None
        # A successor generator: each action is filed under one atom its precondition
        # needs, the one fewest preconditions need, so a state only tries the actions
        # filed under its true atoms (plus those that need no atom).
        needs = [_required(a.precondition) for a in self.actions]
        popularity: dict[int, int] = {}
        for required in needs:
            for v in required:
                popularity[v] = popularity.get(v, 0) + 1
        self.buckets: dict[int, list[int]] = {}
        self.unkeyed: list[int] = []
        for index, required in enumerate(needs):
            if required:
                key = min(required, key=lambda v: (popularity[v], v))
                self.buckets.setdefault(key, []).append(index)
            else:
                self.unkeyed.append(index)

    def applicable(self, s: int) -> list[int]:
        """The actions available in `s`, in index order."""
        found = [a for a in self.unkeyed if self.available(a, s)]
        if s.bit_count() < len(self.buckets):
            bits = s
            while bits:
                low = bits & -bits
                bits ^= low
                for a in self.buckets.get(low.bit_length() - 1, ()):
                    if self.available(a, s):
                        found.append(a)
        else:
            for v, actions in self.buckets.items():
                if s >> v & 1:
                    found.extend(a for a in actions if self.available(a, s))
        found.sort()
        return found

    def absorbing(self, s: int) -> bool:
        """True in a goal state of a terminal goal."""
        return self.goal is not None and holds(self.goal, s)

    def available(self, a: int, s: int) -> bool:
        masks = self.masks[a]
        if masks is not None:
            return s & masks[0] == masks[0] and not s & masks[1]
        return holds(self.actions[a].precondition, s)

    def outcomes(self, a: int, s: int) -> Compiled:
        """The compiled outcomes of action `a` in state `s` (its `when`s read `s`)."""
        fixed = self.fixed[a]
        if fixed is not None:
            return fixed
        return self.compile(self.actions[a], outcomes(self.actions[a].effect, s, self.merge))

    def successors(self, a: int, s: int) -> list[tuple[int, float, float]]:
        """(successor, probability, reward) of each outcome, not yet merged."""
        return [((s & ~delete) | add, p, r) for p, add, delete, _, r in self.outcomes(a, s)]

    def compile(self, action: GroundAction, found: tuple[Outcome, ...]) -> Compiled:
        """Outcomes with the group members each one clears; two members of one group
        made true at once is an error of the model."""
        result: Compiled = []
        for p, add, delete, reward in found:
            clear = 0
            for g in self.grounding.groups:
                added = add & g.mask
                if added:
                    if added & (added - 1):
                        line = action.schema.span.line if action.schema.span else "?"
                        raise GroundingError(f"action {action.text} makes two members of a "
                                             f"functional group true at once (line {line})")
                    clear |= g.mask & ~add
            result.append((p, add, delete | clear, clear, reward))
        return result


def _required(cond: Cond) -> list[int]:
    """State variables that must be true for `cond` to hold."""
    match cond:
        case Lit(var, True):
            return [var]
        case AllOf(args):
            return [v for c in args for v in _required(c)]
    return []
