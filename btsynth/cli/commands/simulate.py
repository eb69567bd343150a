"""`btsynth simulate WORLD TREE`: run a tree in a world, with BT.CPP's semantics.

Each bundled world is a module of `btsynth.cli.worlds` with its own options
(`add_arguments`) and its run (`simulate`); `WORLDS` names them.  Any other WORLD is a world
of the user's own (`package.module:Name`, or a `btsynth.worlds` entry point), run by
`btsynth.cli.worlds.plugin`: its parser is made only when it is asked for, so that a
bundled world never pays for looking plugins up.
"""

from __future__ import annotations

import argparse
import importlib
from collections.abc import Callable, Collection, Sequence

from btsynth.cli.commands import Commands
from btsynth.cli.worlds import WORLDS, check_picture

OWN = ("a world of your own: package.module:Name (a bt_runtime.world.World), or the name "
       "of a btsynth.worlds entry point (docs/examples/turn_taking)")


def register(commands: Commands, argv: Sequence[str] = ()) -> None:
    parser = commands.add_parser(
        "simulate", help="run a tree in a world, with BT.CPP's semantics",
        description="Tick TREE (.xml or .tree) in WORLD on a simulated clock, as "
                    "BehaviorTree.CPP 4.8 ticks it, and print what the robot did. "
                    f"WORLD is one of {', '.join(sorted(WORLDS))}, or {OWN}. "
                    "`btsynth simulate WORLD --help` lists that world's options.")
    worlds = parser.add_subparsers(dest="world_name", metavar="WORLD", required=True)
    for name in sorted(WORLDS):
        module = importlib.import_module(WORLDS[name])
        doc = module.__doc__ or ""
        sub = worlds.add_parser(name, help=doc.splitlines()[0] if doc else None,
                                description=doc)
        module.add_arguments(sub)
        sub.set_defaults(run=_checked(module.simulate))
    wanted = plugin_name(argv, "simulate", WORLDS)
    if wanted is not None:
        from btsynth.cli.worlds import plugin
        sub = worlds.add_parser(wanted, help="your own world",
                                description=f"Run TREE in {wanted}, {OWN}.")
        plugin.add_arguments(sub)
        sub.set_defaults(run=_checked(plugin.simulate), world_spec=wanted)


def _checked(simulate: Callable[[argparse.Namespace], int]
             ) -> Callable[[argparse.Namespace], int]:
    """`simulate`, after the options every world shares are checked (before any work)."""
    def run(args: argparse.Namespace) -> int:
        check_picture(args)
        return simulate(args)
    return run


def plugin_name(argv: Sequence[str], command: str, known: Collection[str]) -> str | None:
    """The world of `btsynth COMMAND WORLD …` when it is not a bundled one."""
    args = list(argv)
    if len(args) < 2 or args[0] != command:
        return None
    name = args[1]
    return None if name.startswith("-") or name in known else name
