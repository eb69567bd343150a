"""The options every command that reads a model takes, from one place."""

from __future__ import annotations

import argparse
import math
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING

from bt_synth.options import (
    DISCOUNT,
    EPSILON,
    MAX_GROUND,
    MAX_ORDERS,
    MAX_STATES,
    MAX_TRANSITIONS,
    SEMANTICS,
    GoalMode,
    Options,
    Solver,
    StateSpace,
    Terminal,
)

if TYPE_CHECKING:
    from btsynth.cli.files import Files
    from ppddl.dialect import Dialect


def positive(kind: type[int] | type[float], high: float | None = None,
             low: float | None = None) -> Callable[[str], float]:
    """An option's value: a finite number above 0 (a rate, a duration, a count), at most
    `high` and at least `low` where given (the documented range, issue 26)."""
    def parse(text: str) -> float:
        try:
            value = kind(text)
        except ValueError:
            if kind is int and _is_number(text):
                raise argparse.ArgumentTypeError(f"must be a whole number, not {text}"
                                                 ) from None
            raise argparse.ArgumentTypeError(f"not a number: {text}") from None
        if not math.isfinite(value):
            raise argparse.ArgumentTypeError(f"must be a finite number, not {text}")
        if not value > 0:
            raise argparse.ArgumentTypeError(f"must be positive, not {text}")
        if high is not None and value > high:
            raise argparse.ArgumentTypeError(f"must be at most {high:g}, not {text}")
        if low is not None and value < low:
            raise argparse.ArgumentTypeError(f"must be at least {low:g}, not {text}")
        return value

    return parse


def study_count(text: str) -> float:
    """A study's count (participants, sessions, runs, phases): a whole number in
    [1, MAX_STUDY_COUNT]."""
    return positive(int, MAX_STUDY_COUNT)(text)


def finite(text: str) -> float:
    """An option's value: a finite number (a time in a picture, a coordinate)."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"must be a finite number, not {text}")
    return value


def size_mb(text: str) -> float:
    """A size in megabytes: a finite number from 0 (0: no limit)."""
    value = finite(text)
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be 0 (no limit) or more, not {text}")
    return value


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


MAX_HZ = 1000.0
"""Fastest simulated clock (ticks per second): BT.CPP trees tick at 1-100 Hz."""
MAX_SECONDS = 86_400.0
"""Longest simulated run, in seconds (a day)."""
MAX_EPISODES = 1_000_000
MAX_HORIZON = 1_000_000
"""Most episodes, and steps per episode, of `simulate model` (the steps are kept)."""
MAX_STUDY_COUNT = 100_000
"""Most participants, sessions, runs or phases a study option may ask for (the papers' studies
have 11 or 12 participants; the GoBot loop's largest default is 600 phases): the designs
are laid out before the first one runs."""
MIN_PRIOR, MAX_PRIOR = 1e-3, 1e6
"""The Dirichlet prior's pseudo-counts per branch (as `bt_synth.fit.MAX_PRIOR`): past 1e6
the prior drowns any log a lab records (at 1e100 the intervals were NaN, at 1e308 every
branch was written as 0.0001); below 1e-3 an unseen branch's interval is [0, 0] to the
digits printed."""


def seed(text: str) -> int:
    """A seed: a whole number from 0 (numpy's generators take no negative seed)."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"a seed is a whole number, not {text}") from None
    if not 0 <= value < 2 ** 128:
        raise argparse.ArgumentTypeError(f"a seed is a whole number from 0, not {text}")
    return value


def world_file(parser: argparse.ArgumentParser, world: str) -> None:
    """`--world FILE`: the user's TOML, merged key by key over the documented `world`."""
    parser.add_argument("--world", type=Path, metavar="FILE",
                        help=f"TOML merged key by key over the documented {world}")


def dialect_arguments(parser: argparse.ArgumentParser) -> argparse._ArgumentGroup:
    """How PPDDL is read, for every command that reads it."""
    group = parser.add_argument_group("PPDDL dialect")
    group.add_argument("--lenient", action="store_true",
                       help="declare undeclared types and predicates where first used, with "
                            "a warning, as MDPSim does (default: an error)")
    group.add_argument("--oneof", choices=("uniform",),
                       help="read FOND's oneof as a uniform probabilistic (default: refused)")
    group.add_argument("--max-file-size", type=size_mb, default=None, metavar="MB",
                       help="read files (PPDDL, trees, logs, …) up to MB megabytes "
                            "(default 16; 0: any size)")
    return group


def files_of(args: argparse.Namespace) -> Files:
    """The file system as the command reads PPDDL: with the size limit it was given."""
    from btsynth.cli.files import MAX_FILE_MB, Files
    limit = getattr(args, "max_file_size", None)
    return Files(MAX_FILE_MB if limit is None else (limit or None))


def dialect_of(args: argparse.Namespace) -> Dialect:
    from ppddl.dialect import Dialect
    return Dialect(lenient=args.lenient, oneof=args.oneof)


def model_arguments(parser: argparse.ArgumentParser, positional: bool,
                    domain_help: str = "the model", domain: Path | None = None) -> None:
    """The model and the options every command that reads a model takes (`--domain`
    defaults to `domain` where the command has a bundled model)."""
    if positional:
        parser.add_argument("domain", type=Path, metavar="DOMAIN")
        parser.add_argument("problem", type=Path, nargs="?", metavar="PROBLEM")
    else:
        parser.add_argument("--domain", type=Path, metavar="DOMAIN", default=domain,
                            help=domain_help)
        parser.add_argument("--problem", type=Path, metavar="PROBLEM",
                            help="its problem, when it is in a file of its own")
    dialect_arguments(parser)
    model = parser.add_argument_group("model options")
    model.add_argument("--states", dest="state_space", choices=[s.value for s in StateSpace],
                       default="valid",
                       help="every assignment that respects the functional groups "
                            "(default), or only what :init reaches")
    model.add_argument("--max-states", type=positive(int), default=MAX_STATES, metavar="N",
                       help=f"refuse state spaces larger than N (default {MAX_STATES:,})")
    model.add_argument("--max-transitions", type=positive(int), default=MAX_TRANSITIONS,
                       metavar="N",
                       help="refuse an MDP of more than N transitions, or N (action, state) "
                            f"pairs, counted before they are made (default {MAX_TRANSITIONS:,})")
    model.add_argument("--max-ground", type=positive(int), default=MAX_GROUND, metavar="N",
                       help="refuse to try more than N parameter bindings of actions and "
                            f"foralls while grounding (default {MAX_GROUND:,})")
    model.add_argument("--discount", type=float, default=DISCOUNT, metavar="GAMMA",
                       help=f"discount factor (default {DISCOUNT}, as the reference)")
    model.add_argument("--goal", choices=[g.value for g in GoalMode],
                       help="override: goal states absorbing, or the goal ignored (default: "
                            "terminal when the problem has :goal-reward or :metric)")
    model.add_argument("--semantics", choices=sorted(SEMANTICS), default="default",
                       help="DESIGN.md §3, or the reference implementation's (§5)")
    model.add_argument("--solver", choices=[s.value for s in Solver], default="mpi",
                       help="modified policy iteration (default), value iteration, policy "
                            "iteration, or pymdptoolbox")
    model.add_argument("--epsilon", type=positive(float), default=EPSILON,
                       help="sup-norm loss bound of the policy before the exact polish")


def tree_arguments(parser: argparse.ArgumentParser) -> None:
    """How the tree is built, for every command that compiles one."""
    group = parser.add_argument_group("tree options")
    group.add_argument("--no-ties", action="store_true",
                       help="keep the solver's action in every state (no tie freedom)")
    group.add_argument("--no-reorder", action="store_true",
                       help="keep the root's children in action order")
    group.add_argument("--orders", type=positive(int), default=MAX_ORDERS, metavar="N",
                       help="the tree search's work, in orders of the root's children (one "
                            "condition to minimize per child, per order): within it every "
                            "order is tried (as subsets), beyond it a local search (default "
                            f"{MAX_ORDERS}; more may find a smaller tree, slower)")
    group.add_argument("--terminal", choices=[t.value for t in Terminal],
                       default=Terminal.NO_ACTION.value,
                       help="where the task is over (terminal goal states, dead ends): the "
                            "tree ticks no action (no-action, the default), or those states "
                            "are don't-cares (dont-care: a smaller tree that may act there)")
    group.add_argument("--reactive", action="store_true",
                       help="build of ReactiveFallback / ReactiveSequence: conditions "
                            "re-checked every tick, a RUNNING action that no longer applies "
                            "halted")
    group.add_argument("--groups", action="store_true",
                       help="where exactly one of several atoms holds, write 'any of these "
                            "values' as NOT the others when shorter (an Inverter over a "
                            "Fallback of conditions: beyond the paper's shape, verified the "
                            "same)")


def options_of(args: argparse.Namespace) -> Options:
    """The typed options of a command's arguments."""
    return Options(
        dialect=dialect_of(args), semantics=SEMANTICS[args.semantics],
        states=StateSpace(args.state_space),
        goal=GoalMode(args.goal) if args.goal else None, discount=args.discount,
        solver=Solver(args.solver), epsilon=args.epsilon, max_states=int(args.max_states),
        max_ground=int(args.max_ground), max_transitions=int(args.max_transitions),
        ties=not getattr(args, "no_ties", False), reorder=not getattr(args, "no_reorder", False),
        orders=int(getattr(args, "orders", MAX_ORDERS)),
        reactive=getattr(args, "reactive", False), groups=getattr(args, "groups", False),
        terminal=Terminal(getattr(args, "terminal", Terminal.NO_ACTION.value)))
