"""`btsynth simulate table TREE STATES`: a scripted sequence of world states, one per tick.

The table world (`bt_runtime.mocks.table`) replays STATES, one per tick: JSON lines
{"true_atoms": ["(atom ...)", ...]}, the JSON that --json writes, or CSV with a column per
atom.  Its atoms are its conditions; any other leaf is an action that runs --action-ticks
ticks.
"""

from __future__ import annotations

import argparse
import contextlib
import sys
from pathlib import Path

from btsynth.cli.arguments import positive
from btsynth.cli.files import json_list, read_labels, read_text, read_tree
from btsynth.cli.worlds import common, limits, write_timeline
from btsynth.errors import BtsynthError


def add_arguments(parser: argparse.ArgumentParser) -> None:
    common(parser)
    parser.add_argument("states", type=Path, metavar="STATES",
                        help="the world states, one per tick: JSON lines {\"true_atoms\": "
                             "[\"(atom ...)\", ...]}, the JSON that --json writes, or CSV "
                             "with a column per atom")
    parser.add_argument("--action-ticks", type=positive(int), default=1, metavar="K",
                        help="ticks each action runs: RUNNING K-1 times, then SUCCESS "
                             "(default 1)")


def simulate(args: argparse.Namespace) -> int:
    """Replay the world states of `--states`, one per tick.

    The steps are printed and logged as they come, none kept (issue 26: a run of a
    million ticks in bounded memory), except for a picture (`--svg`), which needs them
    all and is refused past `--max-steps`."""
    from bt_runtime.engine import describe
    from bt_runtime.mocks.table import TableWorld, read_states
    from bt_runtime.world import Step, start, steps
    tree = read_tree(args.tree, read_labels(args.labels))
    states = read_states(read_text(args.states), str(args.states))
    if args.svg and len(states) > args.max_steps:
        raise BtsynthError(f"{args.svg}: a picture of {len(states):,} ticks is more than the "
                           f"{args.max_steps:,} a run keeps in memory (--max-steps lifts the "
                           "limit); draw a part of the states, or leave out --svg (the log "
                           "streams)")
    mock = TableWorld(states, args.action_ticks)
    engine = start(tree, mock, hz=args.hz, path=str(args.tree), limits=limits(args))
    unknown = mock.unknown(tree)
    if unknown:
        listed = ", ".join(unknown[:5]) + (f" and {len(unknown) - 5} more"
                                           if len(unknown) > 5 else "")
        print(f"{args.states}: warning: no condition of the tree reads the predicate of "
              f"{listed} (misspelt?)", file=sys.stderr)
    width = max(4, len(str(len(states) - 1)))
    print(f"{'tick':>{width}}  {'time':>7}  {'status':<7}  actions")
    counts: dict[str, int] = {}
    kept: list[Step] = []
    ticks = 0
    with contextlib.ExitStack() as stack:
        log = stack.enter_context(json_list(args.json, "steps")) if args.json else None
        for step in steps(engine, mock):
            ticks += 1
            actions = " ".join(step.actions) or "-"
            print(f"{step.tick:>{width}}  {step.time:>5.1f} s  {step.status!s:<7}  {actions}")
            if args.trace:
                for line in describe(step.record, engine.nodes):
                    print("    " + line)
            for action in step.actions:
                counts[action] = counts.get(action, 0) + 1
            if log is not None:
                log(step.as_json())
            if args.svg:
                kept.append(step)
    tally = ", ".join(f"{a} ×{n}" for a, n in sorted(counts.items(), key=lambda x: -x[1]))
    print(f"{ticks} ticks at {args.hz:g} Hz; {tally or 'no action ticked'}")
    write_timeline(args, kept, "")
    return 0
