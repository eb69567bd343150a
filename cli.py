"""The `btsynth` command line: the entry point, and every file btsynth reads or writes.

The commands are `btsynth.cli.commands.*`, one module each, and the files they read and write
go through `btsynth.cli.files`; the work is elsewhere — `ppddl.resolve` finds a model's files,
`bt_synth.pipeline` runs the stages, `bt_runtime` runs trees, `bt_study` runs studies.
Each command imports what it needs when it runs, so that `btsynth --help` and `btsynth
simulate` start without scipy.
"""

from __future__ import annotations

import argparse
import gc
import importlib
import os
import signal
import sys
import warnings
from collections.abc import Sequence
from typing import Any

from btsynth.cli.arguments import size_mb
from btsynth.cli.files import (MAX_FILE_MB, OUTPUTS, check_outputs, data_on_stdout,
                                limit_reading)
from btsynth.errors import BtsynthError
from btsynth.precision import JSONInputError, NonFiniteError

COMMANDS = {"check": ("check",), "model": ("solve", "compile"),
            "trees": ("render", "diff", "convert"), "simulate": ("simulate",),
            "learn": ("fit", "sensitivity"), "demonstrations": ("learn",), "study": ("study",),
            "grade": ("grade",)}
"""The modules of `btsynth.cli.commands`, in the order `btsynth --help` lists their
commands, and the subcommands each one's `register` adds."""

LISTING = ("simulate", "study")
"""The modules whose `register` reads argv: it names a world or study of the user's own."""


def main(argv: Sequence[str] | None = None) -> int:
    """Run `btsynth`; return the exit status (0 ok, 1 failure, 2 usage error).

    Linear algebra runs on one thread unless `OPENBLAS_NUM_THREADS` says otherwise:
    btsynth's products are small and many, and on a shared machine BLAS threads cost
    ten times what they bring (bench/RESULTS.md)."""
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # read when numpy first loads
    sys.setrecursionlimit(max(sys.getrecursionlimit(), 3000))  # bt_runtime.script.FRAMES
    argv = list(sys.argv[1:] if argv is None else argv)
    if argv[:1] == ["simulate"] and "--mock" in argv:
        where = argv.index("--mock")
        world = argv[where + 1] if where + 1 < len(argv) else "WORLD"
        print(f"btsynth simulate: the world comes first now: btsynth simulate {world} TREE "
              "… (--mock is gone)", file=sys.stderr)
        return 2
    parser = argument_parser(argv)
    args, extra = parser.parse_known_args(argv)
    if extra:
        named = {"simulate": (getattr(args, "world_name", None), "world"),
                 "study": (getattr(args, "study", None), "study")}.get(args.command)
        if named is not None and isinstance(named[0], str):
            name, noun = named
            print(f"btsynth {args.command} {name}: error: {' '.join(extra)}: not an option "
                  f"of this {noun} (`btsynth {args.command} {name} --help` lists its "
                  "options)", file=sys.stderr)
            return 2
        parser.error(f"unrecognized arguments: {' '.join(extra)}")
    if args.command is None:
        parser.print_help(sys.stderr)
        return 2
    try:
        check_outputs(args)
        limit_reading(args)
        with data_on_stdout(args):
            status: int = args.run(args)
        return status
    except BtsynthError as error:
        print(error, file=sys.stderr)
        return 1
    except (NonFiniteError, JSONInputError) as error:  # the JSON writer's and reader's own
        print(f"btsynth {args.command}: error: {error}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("btsynth: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # `btsynth … | head`: stop quietly, as other tools do
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 141


def _with_force(parser: argparse.ArgumentParser) -> None:
    """Every command that writes a file takes --force (replace a read-only output), and
    every command --max-file-size (the largest file it reads)."""
    subcommands = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
    for action in subcommands:
        for sub in dict.fromkeys(action.choices.values()):
            _with_force(sub)
    dests = {a.dest for a in parser._actions}
    if not subcommands and dests & set(OUTPUTS) and "force" not in dests:
        parser.add_argument("--force", action="store_true",
                            help="replace an output file even when it is read-only")
    if not subcommands and "max_file_size" not in dests:
        parser.add_argument("--max-file-size", type=size_mb, default=None, metavar="MB",
                            help=f"read files up to MB megabytes (default {MAX_FILE_MB:g}; "
                                 "0: any size)")


class _Formatter(argparse.HelpFormatter):
    """argparse's help formatter with the terminal's width found as `shutil` finds it
    ($COLUMNS, else the terminal's, else 80), without importing `shutil`, which argparse
    does for every parser and which brings zlib, bz2 and lzma: 3 ms of every start-up."""

    def __init__(self, prog: str, indent_increment: int = 2, max_help_position: int = 24,
                 width: int | None = None) -> None:
        if width is None:
            width = _columns() - 2
        super().__init__(prog, indent_increment, max_help_position, width)


def _columns() -> int:
    try:
        columns = int(os.environ["COLUMNS"])
    except (KeyError, ValueError):
        columns = 0
    if columns <= 0:
        stream = sys.__stdout__
        try:
            columns = (os.get_terminal_size(stream.fileno()).columns or 80) if stream else 80
        except (AttributeError, ValueError, OSError):
            columns = 80
    return columns


class _Parser(argparse.ArgumentParser):
    """An `ArgumentParser` whose help is laid out by `_Formatter`."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        kwargs.setdefault("formatter_class", _Formatter)
        super().__init__(*args, **kwargs)


def argument_parser(argv: Sequence[str] = ()) -> argparse.ArgumentParser:
    """The parser; `argv` names a world or study of the user's own, when it does.

    Where `argv` starts with a command, only the module of that command is imported and
    registers its subcommands: the others' modules, ~250 arguments and ~15 parsers would
    cost a small compile 5-10 ms of its start-up (bench/RESULTS.md).  Without a command,
    or with one btsynth does not have, every command is registered, for the listing and
    the error."""
    parser = _Parser(
        prog="btsynth",
        description="Compile a PPDDL model of a robot-child interaction into a behavior "
                    "tree that provably acts optimally under the model.")
    commands = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    chosen = [name for name, names in COMMANDS.items() if argv[:1] and argv[0] in names]
    for name in chosen or COMMANDS:
        module = importlib.import_module(f"btsynth.cli.commands.{name}")
        if name in LISTING:
            module.register(commands, argv)
        else:
            module.register(commands)
    _with_force(parser)
    return parser


def _terminated(signum: int, frame: object) -> None:
    """SIGTERM as an interruption: what is being written is cleaned up on the way out."""
    raise KeyboardInterrupt


def run() -> int:
    """The console script: `main` with SIGTERM cleaning up as Ctrl-C does.

    The cyclic collector runs every 100,000 container allocations, not every 700: a command
    builds many long-lived objects (modules, the AST, the grounding, memoized covers) and
    few cycles, and at the default pace the collector walks them again and again (a tenth
    of a small compile's start-up, bench/RESULTS.md)."""
    signal.signal(signal.SIGTERM, _terminated)
    gc.set_threshold(100_000, 50, 50)
    return main()


if __name__ == "__main__":
    warnings.simplefilter("default")
    sys.exit(run())
