"""The studies of `btsynth study NAME`, one module each (`add_arguments`, `study`).

What every study shares is here: the tree a study runs (given, or compiled now through the
one pipeline function with the study's model options), the check of `--out` before any
work, and the one writer of a study's folder.

A study's folder is written as a whole: every file into a temporary folder beside `--out`
with a manifest (`.btsynth-study`, the files' names and SHA-256), then swapped into place.
A study killed at any moment leaves the old folder or the new one, never a mix, and never
files of an earlier study beside a later one's.  A non-empty `--out` that a study did not
write (no manifest) is refused, unless `--force`.  The temporary folders a killed study
leaves beside `--out` (`.NAME.new.*`) are removed by the next study written there.
"""

from __future__ import annotations

import argparse
import glob
import hashlib
import os
import shutil
import tempfile
from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING

from btsynth.errors import BtsynthError

if TYPE_CHECKING:
    from bt_runtime.spec import Tree

MANIFEST = ".btsynth-study"


def tree_source(parser: argparse.ArgumentParser, model: str, what: str) -> None:
    """The options of a study that runs one compiled tree: `--tree FILE` instead of the
    compile, its `--labels`, and the model (bundled `model` by default) with every model and
    tree option of `compile`."""
    from btsynth.cli.arguments import model_arguments, tree_arguments
    from btsynth.cli.worlds import bundled

    parser.add_argument("--tree", type=Path, metavar="FILE",
                        help=f"run this {what} (.xml or .tree) instead of compiling one")
    parser.add_argument("--labels", type=Path, metavar="FILE",
                        help="label map for an abbreviated --tree (as for render)")
    model_arguments(parser, positional=False, domain=bundled(model),
                    domain_help=f"the model the {what} is compiled from (default "
                                f"domains/{model})")
    tree_arguments(parser)


def compiled(args: argparse.Namespace, domain: Path, problem: Path | None = None) -> Tree:
    """The tree `btsynth compile DOMAIN` writes with the study's model options, compiled
    now (never a stale file)."""
    from bt_synth.pipeline import Stage
    from btsynth.cli.commands.model import run_model

    result, _ = run_model(args, Stage.TREE, domain, problem)
    return result.synthesis.tree


def study_tree(args: argparse.Namespace, tree: Path | None, labels: Path | None,
               domain: Path) -> tuple[Tree, str]:
    """The tree a study runs and where it came from: `--tree FILE` as given, else compiled
    from `--domain` now with the model options."""
    from btsynth.cli.files import read_labels, read_tree
    from btsynth.cli.worlds import shown

    if tree is not None:
        return read_tree(tree, read_labels(labels)), shown(tree)
    return compiled(args, domain), f"compiled from {shown(domain)}"


def check_out(args: argparse.Namespace) -> None:
    """Refuse, before any work, an `--out` the study could not write or must not replace:
    one that holds an input of the run (the folder is replaced as a whole, `--force` or
    not)."""
    out: Path = args.out
    force = bool(args.force)
    named: list[Path] = []  # the inputs: paths, and the FILE of a NAME=FILE
    for dest, value in vars(args).items():
        for v in value if isinstance(value, list) else [value]:
            if isinstance(v, Path) and dest != "out":
                named.append(v)
            elif isinstance(v, str) and "=" in v:
                named.append(Path(v.partition("=")[2]))
    try:
        _check_out(out, force, named)
    except OSError as error:
        raise BtsynthError(f"{out}: cannot write the study there: "
                           f"{error.strerror or error}") from None


def _inside(path: str, folder: str) -> bool:
    return os.path.commonpath([path, folder]) == folder


def _holds_input(out: Path, inputs: list[str]) -> None:
    """Refuse a folder a study would replace that holds one of `inputs` (real paths)."""
    folder = os.path.realpath(out)
    for path in inputs:
        if _inside(path, folder):
            raise BtsynthError(f"{out}: holds {path}, which this study reads; a study "
                               "replaces its folder as a whole: write it to another folder "
                               "(btsynth never overwrites what it reads)")


def _check_out(out: Path, force: bool, inputs: list[Path]) -> None:
    # An input by its real path, and a symlink to one by its own place (it would go too).
    _holds_input(out, [os.path.realpath(p) for p in inputs if p.is_file()]
                 + [os.path.join(os.path.realpath(p.parent), p.name) for p in inputs
                    if p.is_symlink()])
    here = os.path.realpath(os.getcwd())
    if _inside(here, os.path.realpath(out)):
        raise BtsynthError(f"{out}: holds the current folder ({here}); a study replaces its "
                           "folder as a whole: run it from elsewhere or write it to another "
                           "folder")
    if out.exists() and not out.is_dir():
        raise BtsynthError(f"{out}: cannot write the study there: not a folder")
    if out.is_dir() and any(out.iterdir()) and not force:
        if not (out / MANIFEST).exists():
            raise BtsynthError(f"{out}: holds files a study did not write; choose an empty or "
                               "new folder (--force replaces it)")
        changed = _not_as_written(out)
        if changed:
            shown = ", ".join(changed[:3]) + (f" and {len(changed) - 3} more"
                                              if len(changed) > 3 else "")
            raise BtsynthError(f"{out}: holds files the study there did not write, or has "
                               f"changed since ({shown}); a study replaces its folder as a "
                               "whole: move them, or --force replaces them")
    parent = Path(os.path.realpath(out)).parent  # Path.resolve raises on a symlink loop
    above = next(p for p in (out.parent, *out.parent.parents, parent) if p.exists())
    if not above.is_dir():
        raise BtsynthError(f"{out}: cannot write the study there: {above} is a file, not a "
                           "folder")
    from btsynth.cli.files import short_name
    parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(dir=parent, prefix=f".{short_name(out.name, 10)}."):
        pass


def _not_as_written(out: Path) -> list[str]:
    """The files of a study's folder that its manifest does not list with their SHA-256:
    added by someone, or changed (a manifest that cannot be read lists nothing)."""
    listed: dict[str, str] = {}
    try:
        for line in (out / MANIFEST).read_text(encoding="utf-8").splitlines():
            digest, _, name = line.partition("  ")
            listed[name] = digest
    except (OSError, UnicodeDecodeError):
        listed = {}
    found = []
    for path in sorted(out.rglob("*")):
        name = path.relative_to(out).as_posix()
        if name == MANIFEST or path.is_dir() and not path.is_symlink():
            continue
        if path.is_symlink() or not path.is_file() or name not in listed or \
                hashlib.sha256(path.read_bytes()).hexdigest() != listed[name]:
            found.append(name)
    return found


def write_study(out: Path, files: Mapping[str, bytes]) -> None:
    """Write a study's folder as a whole (see the module docstring); never over a file
    the run has read (a tree named in a `--condition`, a world's module)."""
    from btsynth.cli.files import READ, short_name
    _holds_input(out, sorted(READ) + _modules())
    out = Path(os.path.realpath(out))
    manifest = "".join(f"{hashlib.sha256(data).hexdigest()}  {name}\n"
                       for name, data in sorted(files.items()))
    stem = short_name(out.name, 14)  # ".", ".new." and mkdtemp's 8 characters
    staging = Path(tempfile.mkdtemp(dir=out.parent, prefix=f".{stem}.new."))
    try:
        for name, data in files.items():
            (staging / name).parent.mkdir(parents=True, exist_ok=True)
            (staging / name).write_bytes(data)
        (staging / MANIFEST).write_text(manifest, encoding="utf-8")
        mask = os.umask(0)
        os.umask(mask)
        os.chmod(staging, 0o777 & ~mask)
        if not out.exists():
            os.rename(staging, out)
        elif not _exchange(staging, out):  # no atomic swap here: the nearest to it
            aside = staging.with_name(staging.name.replace(".new.", ".old."))
            os.rename(out, aside)
            os.rename(staging, out)
            shutil.rmtree(aside, ignore_errors=True)
    except OSError as error:
        raise BtsynthError(f"{out}: cannot write the study there: "
                           f"{error.strerror or error}") from None
    finally:
        shutil.rmtree(staging, ignore_errors=True)  # the earlier study, after a swap
    for kind in ("new", "old"):  # what studies killed while writing here left
        for left in out.parent.glob(f".{glob.escape(stem)}.{kind}.*"):
            if left.is_dir() and not left.is_symlink():
                shutil.rmtree(left, ignore_errors=True)


def _modules() -> list[str]:
    """The real paths of the Python files this run has imported (a world of the user's)."""
    import sys
    return [os.path.realpath(f) for m in list(sys.modules.values())
            if isinstance(f := getattr(m, "__file__", None), str)]


def _exchange(a: Path, b: Path) -> bool:
    """Swap two folders in one step (Linux's renameat2 with RENAME_EXCHANGE); False where
    the system cannot."""
    import ctypes
    import sys

    if not sys.platform.startswith("linux"):
        return False
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        renameat2 = libc.renameat2
    except (OSError, AttributeError):
        return False
    at_fdcwd, exchange = -100, 2
    done = renameat2(at_fdcwd, os.fsencode(a), at_fdcwd, os.fsencode(b), exchange)
    if done != 0:
        errno = ctypes.get_errno()
        if errno in (22, 38, 95):  # EINVAL, ENOSYS, EOPNOTSUPP: the file system cannot
            return False
        raise OSError(errno, os.strerror(errno))
    return True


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
