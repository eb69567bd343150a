"""`btsynth simulate`: run a tree in a world, with BT.CPP's semantics.

Each world is a module of `btsynth.cli.worlds` with its own options (`add_arguments`) and its
run (`simulate`); `WORLDS` names them.  The options here are the ones every world reads.
"""

from __future__ import annotations

import argparse
import importlib
from pathlib import Path

from btsynth.cli.arguments import positive
from btsynth.cli.commands import Commands

WORLDS = {"gobot": "btsynth.cli.worlds.gobot", "model": "btsynth.cli.worlds.model",
          "nao-imitation": "btsynth.cli.worlds.nao_imitation",
          "nao-prompting": "btsynth.cli.worlds.nao_prompting", "table": "btsynth.cli.worlds.table"}
"""`--mock NAME` → the module that runs that world."""


def register(commands: Commands) -> None:
    parser = commands.add_parser(
        "simulate", help="run a tree in a world, with BT.CPP's semantics",
        description="Tick TREE (.xml or .tree) in a world on a simulated clock, as "
                    "BehaviorTree.CPP 4.8 ticks it, and print what the robot did.")
    parser.add_argument("tree", type=Path, metavar="TREE")
    parser.add_argument("--mock", choices=sorted(WORLDS), required=True,
                        help="the world to run the tree in")
    parser.add_argument("--hz", type=positive(float), default=10.0,
                        help="tick rate of the simulated clock (default 10)")
    parser.add_argument("--seed", type=int, default=0,
                        help="the seed of the world's randomness (default 0): the same seed "
                             "gives the same run, byte for byte")
    parser.add_argument("--trace", action="store_true",
                        help="also print the status of every node ticked")
    parser.add_argument("--labels", type=Path, metavar="FILE",
                        help="label map for abbreviated leaves (as for render)")
    parser.add_argument("--json", type=Path, metavar="FILE", help="write the run's log")
    parser.add_argument("--svg", type=Path, metavar="FILE", help="draw the run")
    parser.add_argument("--title", help="a caption above the picture")
    parser.add_argument("--world", type=Path, metavar="FILE",
                        help="the world's parameters, TOML merged over its documented defaults "
                             "(gobot: bt_runtime/mocks/gobot_world.toml; nao-prompting: "
                             "domains/nao_prompting_world.toml; nao-imitation: "
                             "bt_runtime/mocks/imitation/world.toml)")
    parser.add_argument("--child", metavar="TEXT",
                        help="the simulated child, in the world's own terms (default: drawn "
                             "from the world's population with --seed): gobot key=value "
                             "traits (age=3.5,seed=7, …); nao-prompting f_jatt=L,f_name=L; "
                             "nao-imitation td, asd or profile=…,age=…,skill=…,hand=…")
    parser.add_argument("--duration", type=positive(float), metavar="S",
                        help="simulated seconds (gobot: default 300, one phase of the study)")
    for name in sorted(WORLDS):
        importlib.import_module(WORLDS[name]).add_arguments(parser)
    parser.set_defaults(run=simulate)


def simulate(args: argparse.Namespace) -> int:
    status: int = importlib.import_module(WORLDS[args.mock]).simulate(args)
    return status
