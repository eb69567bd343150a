"""`btsynth check`: parse PPDDL files and check each problem against its domain."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Iterator
from pathlib import Path

from btsynth.cli.arguments import dialect_arguments, dialect_of, files_of
from btsynth.cli.commands import Commands
from btsynth.cli.files import PPDDL_SUFFIXES
from btsynth.cli.progress import Meter
from btsynth.errors import BtsynthError


def register(commands: Commands) -> None:
    check_parser = commands.add_parser(
        "check", help="parse and check PPDDL files",
        description="Parse every file (folders are searched for *.pddl and *.ppddl) and "
                    "check each problem against the domain it names.")
    check_parser.add_argument("paths", nargs="+", type=Path, metavar="PATH")
    check_parser.add_argument("-v", "--verbose", action="store_true", help="also print warnings")
    dialect_arguments(check_parser)
    check_parser.set_defaults(run=check)


def _expand(paths: list[Path]) -> Iterator[Path]:
    for path in paths:
        if path.is_dir():
            yield from sorted(p for p in path.rglob("*")
                              if p.is_file() and p.suffix.lower() in PPDDL_SUFFIXES)
        elif path.exists():
            yield path
        else:
            raise BtsynthError(f"{path}: no such file or folder")


def check(args: argparse.Namespace) -> int:
    from ppddl.ast import Domain, Problem
    from ppddl.check import summary
    from ppddl.parser import reporting
    from ppddl.resolve import Library
    paths = list(dict.fromkeys(_expand(args.paths)))
    if not paths:
        raise BtsynthError("no PPDDL files (*.pddl, *.ppddl) found")
    dialect = dialect_of(args)
    library = Library(files_of(args), dialect)
    meter = Meter()
    files = []
    with reporting(meter.reading):
        for count, path in enumerate(paths, 1):
            meter.files(count, 2 * len(paths))
            files.append(library.add(str(path)))
    for count, f in enumerate(files, len(paths) + 1):
        meter.files(count, 2 * len(paths))
        library.check(f)
    meter.done()
    detailed = len(files) <= 2
    failed = 0
    for f in files:
        errors = [f.error] if f.error else [d for d in f.diagnostics if d.severity == "error"]
        if errors:  # errors and warnings on stderr, as every command prints them
            failed += 1
            print(errors[0].render(f.path, f.text if detailed else None), file=sys.stderr)
        else:
            print(f"{f.path}: ok", flush=True)
        if args.verbose:
            for w in (d for d in f.diagnostics if d.severity == "warning"):
                print(w.render(f.path, f.text if detailed else None), file=sys.stderr)
    domains = [d for f in files for d in f.definitions if isinstance(d, Domain)]
    problems = [d for f in files for d in f.definitions if isinstance(d, Problem)]
    if detailed and not failed and len(domains) == 1 and len(problems) <= 1:
        sys.stdout.write(summary(domains[0], problems[0] if problems else None, dialect))
    print(f"{len(files) - failed} passed, {failed} failed")
    return 1 if failed else 0
