"""What a compile may be asked to do: one typed, frozen `Options` (DESIGN.md §3–§6).

Every command that takes a model builds one `Options` and hands it to `bt_synth.pipeline`;
the stages read the fields they need.  This module imports nothing heavy, so that the
command line can offer the options (and `btsynth --help`) without loading scipy.

The reference implementation's semantics (DESIGN.md §5) differ from btsynth's in six
separate ways; `Semantics` names each of them, and `REFERENCE` is the one place that says
which the reference has.  Stages ask for a behaviour (`semantics.summed_rewards`), never
for a mode's name.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum

from ppddl.dialect import STRICT, Dialect


def discount_text(discount: float) -> str:
    """A discount as it reads back exactly: `0.96`, `1`, `0.9999999999999999` (the
    shortest text of the float, where `:g` would print that last one as 1)."""
    text = repr(float(discount))
    return text[:-2] if text.endswith(".0") else text

MAX_STATES = 2**20
"""Largest state space built unless `--max-states` says otherwise."""
MAX_GROUND = 1_000_000
"""Most parameter bindings (of actions and of `forall`s) grounding tries unless
`--max-ground` says otherwise: about 0.5 GB at the limit (bench/RESULTS.md)."""
MAX_TRANSITIONS = 2**23
"""Most transitions (successor entries), and (action, state) pairs, an MDP is built with
unless `--max-transitions` says otherwise: each costs about 40-80 bytes while it is built
(a successor of a state of more than 64 variables counts as more than one: its key takes
8 bytes per 64 variables), so a refusal stays under 1 GB (bench/RESULTS.md)."""
MAX_EDIT_WORK = 10_000_000
"""Most steps of Zhang–Shasha's inner loop `bt_synth.diff.edit_distance` takes on unless
told otherwise (`btsynth diff --max-edit-work`): about 7 s and 100 MB at the limit."""
MAX_ORDERS = 500
"""The tree search's work, in orders of the root's children: it prices at most this many
times as many children as the root has (a count, not seconds)."""
DISCOUNT = 0.96
"""The reference implementation's discount factor."""
EPSILON = 1e-6
"""Sup-norm loss bound of the solver's policy before the exact polish."""
LEARN_ORDERS = 10
"""The same budget for a tree learned from demonstrations (`btsynth learn`): its conditions
are minimum over up to 64 atoms, each costlier than a model's (the ABA trial's 32 atoms and
8 actions: about 2–5 s a tree at 10; bench/RESULTS.md)."""


class StateSpace(Enum):
    """Which states the MDP has: every assignment that respects the functional groups
    (`valid`: a robot must act in any state its sensors report), or what `:init` reaches."""

    VALID = "valid"
    REACHABLE = "reachable"


class GoalMode(Enum):
    """Overrides of the problem's own goal mode (terminal with `:goal-reward`/`:metric`)."""

    TERMINAL = "terminal"
    IGNORE = "ignore"


class Terminal(Enum):
    """What a synthesized tree does where the task is over (terminal goal states, dead
    ends): nothing — it returns SUCCESS and ticks no action (DESIGN.md §3) — or whatever
    makes the tree smallest (those states are don't-cares: the tree may act there)."""

    NO_ACTION = "no-action"
    DONT_CARE = "dont-care"


class Solver(Enum):
    MPI = "mpi"  # modified policy iteration (Puterman §6.5), then the exact polish
    VI = "vi"  # value iteration
    PI = "pi"  # policy iteration from scratch
    MDPTOOLBOX = "mdptoolbox"  # pymdptoolbox's ValueIteration


@dataclass(frozen=True, slots=True)
class Semantics:
    """How a PPDDL model becomes an MDP: btsynth's (DESIGN.md §3) or the reference's (§5).

    Each flag is one way the reference implementation reads a model, named for what it does.
    """

    name: str
    unary_groups: bool = False
    """Every unary predicate is functional within itself (one-hot), and a group named in
    `:constraints` is exactly-one."""
    unary_atoms_only: bool = False
    """The state variables are the atoms of unary predicates: 0-ary atoms vanish, and
    predicates of higher arity are refused."""
    ignores_goal: bool = False
    """`:goal` is ignored, by the checks too."""
    summed_rewards: bool = False
    """Outcomes reaching the same successor sum their rewards instead of weighting them by
    probability; rewards are kept per transition, (A, S, S), as pymdptoolbox takes them."""
    unavailable_self_loops: bool = False
    """An action whose precondition fails is a 0-reward self-loop the solver may choose."""
    toolbox_policy: bool = False
    """The policy is pymdptoolbox's ValueIteration at ε = 0.01 from V = 0, ties to the
    lowest index (the exact values and optimal sets are still computed)."""
    pairs_as_given: bool = False
    """DOMAIN and PROBLEM given together are one model whatever domain the problem names
    (with a warning; `ppddl.resolve`)."""


DEFAULT = Semantics("default")
REFERENCE = Semantics("reference", unary_groups=True, unary_atoms_only=True,
                      ignores_goal=True, summed_rewards=True, unavailable_self_loops=True,
                      toolbox_policy=True, pairs_as_given=True)
SEMANTICS = {s.name: s for s in (DEFAULT, REFERENCE)}


@dataclass(frozen=True, slots=True)
class Options:
    """Every choice a compile makes, with btsynth's defaults."""

    dialect: Dialect = STRICT  # how the PPDDL was read: the checks read it the same way
    semantics: Semantics = DEFAULT
    states: StateSpace = StateSpace.VALID
    goal: GoalMode | None = None  # None: as the problem declares
    discount: float = DISCOUNT
    solver: Solver = Solver.MPI
    epsilon: float = EPSILON
    max_states: int = MAX_STATES
    max_ground: int = MAX_GROUND  # parameter bindings grounding may try
    max_transitions: int = MAX_TRANSITIONS  # successor entries and (action, state) pairs
    ties: bool = True  # a state with several optimal actions may take any to shrink the tree
    reorder: bool = True  # search the order of the root's children
    orders: int = MAX_ORDERS  # the search's budget
    reactive: bool = False  # ReactiveFallback / ReactiveSequence
    groups: bool = False  # write groups of values the shorter way (beyond DESIGN §6's shape)
    terminal: Terminal = Terminal.NO_ACTION
