"""The studies of `btsynth study NAME`, one module each (`add_arguments`, `study`)."""

from __future__ import annotations

import os
import sys
import tempfile
from pathlib import Path
from typing import TYPE_CHECKING

from btsynth.cli.files import Files
from btsynth.errors import BtsynthError

if TYPE_CHECKING:
    from bt_runtime.spec import Tree


def compiled(domain: Path) -> Tree:
    """The tree `btsynth compile DOMAIN` writes (default options), compiled now through
    `bt_synth.pipeline`, so that a study never runs a stale tree."""
    from bt_synth import pipeline
    from bt_synth.options import Options
    from btsynth.cli.progress import Meter
    from ppddl.errors import PPDDLError
    from ppddl.resolve import Library

    options = Options()
    library = Library(Files(), options.dialect)
    try:
        model = library.model(str(domain), None)
        result = pipeline.run(model.domain, model.problem, options, progress=Meter())
    except PPDDLError as error:
        raise library.locate(error) from None
    for warning in model.warnings:
        print(f"warning: {warning}", file=sys.stderr)
    if result.synthesis is None:
        raise BtsynthError(f"{domain}: internal error: the compiler made no tree")
    return result.synthesis.tree


def study_tree(tree: Path | None, labels: Path | None, domain: Path, out: Path
               ) -> tuple[Tree, str]:
    """The tree a study runs and where it came from: `--tree FILE` as given, else compiled
    from `--domain` now.  Checks that --out can be written first."""
    from btsynth.cli.files import read_labels, read_tree
    from btsynth.cli.worlds import shown

    if tree is not None:
        found = read_tree(tree, read_labels(labels))
        writable(out)
        return found, shown(tree)
    writable(out)  # before the compile: a folder it cannot write says so at once
    return compiled(domain), f"compiled from {shown(domain)}"


def writable(out: Path) -> None:
    """Make --out a folder one can write to, or say why not, before any work is done."""
    try:
        out.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryFile(dir=out):
            pass
    except OSError as error:
        raise BtsynthError(f"{out}: cannot write the study there: "
                           f"{error.strerror or error}") from None
    if not os.access(out, os.W_OK):
        raise BtsynthError(f"{out}: cannot write the study there: permission denied")


def session_counts(text: str, flag: str, example: str, what: str) -> list[int]:
    """`8,32,128` → [8, 32, 128], in the order given; `flag`, `example` and `what` (what a
    count is needed for) make the error say what is wrong."""
    found = []
    for part in text.split(","):
        if not part.strip():
            continue
        try:
            n = int(part)
        except ValueError:
            raise BtsynthError(f"{flag} {text}: write session counts such as {example}"
                               ) from None
        if n < 1:
            raise BtsynthError(f"{flag} {text}: {what} needs at least one session")
        found.append(n)
    return found
