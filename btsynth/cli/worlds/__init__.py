"""The worlds of `btsynth simulate WORLD TREE`, one module each (`add_arguments`, `simulate`).

Every world has its own options: an option a world does not read is a usage error, never
silently ignored.  The options several worlds share are made here, by `common`, so that
they mean the same everywhere.  A user's own world (`package.module:Name`, or a name under
the `btsynth.worlds` entry point) goes through `plugin`.
"""

from __future__ import annotations

import argparse
import os
import sys
import sysconfig
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

from btsynth.cli.arguments import MAX_HZ, MAX_SECONDS, finite, positive, seed, world_file
from btsynth.cli.files import write
from btsynth.errors import BtsynthError

if TYPE_CHECKING:
    from bt_runtime.limits import Limits
    from bt_runtime.world import Step

ROOT = Path(__file__).resolve().parents[3]
"""The source tree, in a checkout or an editable install."""

WORLDS = {"gobot": "btsynth.cli.worlds.gobot", "model": "btsynth.cli.worlds.model",
          "nao-imitation": "btsynth.cli.worlds.nao_imitation",
          "nao-prompting": "btsynth.cli.worlds.nao_prompting",
          "table": "btsynth.cli.worlds.table"}
"""`btsynth simulate NAME` → the module that runs that bundled world."""


def bundled(name: str) -> Path:
    """A file btsynth ships under domains/ (models, hand-written trees, sessions): in the
    checkout when there is one, else where `pip install` put the data files."""
    here = ROOT / "domains" / name
    if here.exists():
        return here
    installed = Path(sysconfig.get_path("data")) / "share" / "btsynth" / "domains" / name
    return installed if installed.exists() else here


def shown(path: Path) -> str:
    """A bundled file by its place in the repository (the same in any checkout and
    install), any other file as given."""
    resolved = Path(os.path.realpath(path))  # a symlink loop too (Path.resolve raises)
    for base in (ROOT, Path(sysconfig.get_path("data")) / "share" / "btsynth"):
        try:
            return str(resolved.relative_to(os.path.realpath(base)))
        except ValueError:
            continue
    return str(path)


def common(parser: argparse.ArgumentParser, *, trace: bool = True,
           picture: str = "the timeline", world: str | None = None,
           duration: str | None = None, child: str | None = None) -> None:
    """The options of a world that reads them: the tree, the clock, the seed, the outputs
    (`--svg` draws `picture`), and (where the world has them) its parameter file, its
    duration and its person."""
    parser.add_argument("tree", type=Path, metavar="TREE", help="the tree (.xml or .tree)")
    parser.add_argument("--hz", type=positive(float, MAX_HZ), default=10.0,
                        help="tick rate of the simulated clock (default 10, at most "
                             f"{MAX_HZ:g})")
    parser.add_argument("--seed", type=seed, default=0,
                        help="the seed of the world's randomness (default 0): the same seed "
                             "gives the same run, byte for byte")
    parser.add_argument("--labels", type=Path, metavar="FILE",
                        help="label map for abbreviated leaves (as for render)")
    parser.add_argument("--json", type=Path, metavar="FILE",
                        help="write the run's log (JSON; DESIGN.md §9)")
    if trace:
        parser.add_argument("--trace", action="store_true",
                            help="also print the status of every node ticked")
    parser.set_defaults(picture=picture)
    parser.add_argument("--svg", type=Path, metavar="FILE", help="draw the run (.svg)")
    parser.add_argument("--title", help="a caption above the picture")
    parser.add_argument("--from", dest="window_from", type=finite, metavar="S",
                        help="draw the timeline from S seconds (default: the start)")
    parser.add_argument("--to", dest="window_to", type=finite, metavar="S",
                        help="draw the timeline up to S seconds (default: the end)")
    if world is not None:
        world_file(parser, world)
    if duration is not None:
        parser.add_argument("--duration", type=positive(float, MAX_SECONDS), metavar="S",
                            help=f"simulated seconds ({duration}; at most {MAX_SECONDS:g})")
    if child is not None:
        parser.add_argument("--child", metavar="TEXT", help=child)
    _limits(parser)


def _limits(parser: argparse.ArgumentParser) -> None:
    from bt_runtime.limits import LIMITS
    group = parser.add_argument_group("limits (a run is refused past them, before it grows)")
    group.add_argument("--max-nodes", type=positive(int), default=LIMITS.nodes, metavar="N",
                       help="most nodes of the tree with its SubTrees expanded (default "
                            f"{LIMITS.nodes:,})")
    group.add_argument("--max-ticks-per-tick", type=positive(int),
                       default=LIMITS.ticks_per_tick, metavar="N",
                       help="most node ticks within one tick of the root: a loop that never "
                            f"returns RUNNING (default {LIMITS.ticks_per_tick:,})")
    group.add_argument("--max-steps", type=positive(int), default=LIMITS.steps, metavar="N",
                       help="most steps a run keeps in memory, about 1-4 KB each (default "
                            f"{LIMITS.steps:,})")


def limits(args: argparse.Namespace) -> Limits:
    """The run's `Limits` from `--max-nodes`, `--max-ticks-per-tick` and `--max-steps`."""
    from bt_runtime.limits import Limits
    return Limits(int(args.max_nodes), int(args.max_ticks_per_tick), int(args.max_steps))


def check_picture(args: argparse.Namespace) -> None:
    """Refuse, before any work, an `--svg` that is not an .svg file."""
    svg = getattr(args, "svg", None)
    if svg is not None and svg.suffix.lower() != ".svg":
        raise BtsynthError(f"{svg}: {args.picture} is an .svg file")


def write_timeline(args: argparse.Namespace, steps: Sequence[Step], title: str) -> None:
    """Draw the run's timeline into `--svg` (if given), within `--from`/`--to`, captioned
    `--title` or else `title`."""
    if args.svg:
        from bt_runtime.timeline import timeline
        write(args.svg, timeline(steps, args.title or title, start=args.window_from,
                                 end=args.window_to))


def warn(text: str) -> None:
    print(f"warning: {text}", file=sys.stderr)
