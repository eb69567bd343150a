"""The options every command that reads a model takes, from one place."""

from __future__ import annotations

import argparse
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING

from bt_synth.options import (
    DISCOUNT,
    EPSILON,
    MAX_ORDERS,
    MAX_STATES,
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


def positive(kind: type[int] | type[float]) -> Callable[[str], float]:
    def parse(text: str) -> float:
        try:
            value = kind(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"not a number: {text}") from None
        if not value > 0:
            raise argparse.ArgumentTypeError(f"must be positive, not {text}")
        return value

    return parse


def dialect_arguments(parser: argparse.ArgumentParser) -> argparse._ArgumentGroup:
    """How PPDDL is read, for every command that reads it."""
    group = parser.add_argument_group("PPDDL dialect")
    group.add_argument("--lenient", action="store_true",
                       help="declare undeclared types and predicates where first used, with "
                            "a warning, as MDPSim does (default: an error)")
    group.add_argument("--oneof", choices=("uniform",),
                       help="read FOND's oneof as a uniform probabilistic (default: refused)")
    group.add_argument("--max-file-size", type=float, default=None, metavar="MB",
                       help="read PPDDL files up to MB megabytes (default 16; 0: any size)")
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
                    states_flag: str = "--states", domain_help: str = "the model") -> None:
    """The model and the options every command that reads a model takes.  (`simulate`,
    whose table world reads `--states FILE`, names the state space `--state-space`.)"""
    if positional:
        parser.add_argument("domain", type=Path, metavar="DOMAIN")
        parser.add_argument("problem", type=Path, nargs="?", metavar="PROBLEM")
    else:
        parser.add_argument("--domain", type=Path, metavar="DOMAIN", help=domain_help)
        parser.add_argument("--problem", type=Path, metavar="PROBLEM")
    dialect_arguments(parser)
    model = parser.add_argument_group("model options")
    model.add_argument(states_flag, dest="state_space", choices=[s.value for s in StateSpace],
                       default="valid",
                       help="every assignment that respects the functional groups "
                            "(default), or only what :init reaches")
    model.add_argument("--max-states", type=positive(int), default=MAX_STATES, metavar="N",
                       help=f"refuse state spaces larger than N (default {MAX_STATES:,})")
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


def options_of(args: argparse.Namespace) -> Options:
    """The typed options of a command's arguments."""
    return Options(
        dialect=dialect_of(args), semantics=SEMANTICS[args.semantics],
        states=StateSpace(args.state_space),
        goal=GoalMode(args.goal) if args.goal else None, discount=args.discount,
        solver=Solver(args.solver), epsilon=args.epsilon, max_states=int(args.max_states),
        ties=not getattr(args, "no_ties", False), reorder=not getattr(args, "no_reorder", False),
        orders=int(getattr(args, "orders", MAX_ORDERS)),
        reactive=getattr(args, "reactive", False), groups=getattr(args, "groups", False),
        terminal=Terminal(getattr(args, "terminal", Terminal.NO_ACTION.value)))
