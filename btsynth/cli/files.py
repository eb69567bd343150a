"""Files: what the commands read and write, and how (atomically, deterministically)."""

from __future__ import annotations

import errno
import os
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING

from btsynth.errors import BtsynthError
from btsynth.precision import json_text

if TYPE_CHECKING:
    from bt_runtime.spec import Tree

PPDDL_SUFFIXES = (".pddl", ".ppddl")
MAX_FILE_MB = 16.0
"""Largest PPDDL file read unless `--max-file-size` says more: reading takes about 4 s and
25 times the file's size in memory per MB (bench/RESULTS.md)."""


class Files:
    """The file system, as `ppddl.resolve` asks for it; a file larger than `max_mb`
    megabytes (None: any size) cannot be read, with a message that says how to read it."""

    def __init__(self, max_mb: float | None = MAX_FILE_MB) -> None:
        self.max_mb = max_mb

    def read(self, path: str) -> bytes:
        size = os.stat(path).st_size
        if self.max_mb is not None and size > self.max_mb * 1_000_000:
            raise OSError(errno.EFBIG, f"the file is {size / 1e6:,.1f} MB, over the limit of "
                          f"{self.max_mb:g} MB (reading takes about 4 s and 25 times the "
                          "size in memory per MB); --max-file-size MB raises the limit, "
                          "--max-file-size 0 lifts it")
        return Path(path).read_bytes()

    def identity(self, path: str) -> str:
        return str(Path(path).resolve())

    def siblings(self, path: str) -> list[str]:
        folder = Path(path).parent
        try:
            return [str(p) for p in sorted(folder.iterdir())
                    if p.is_file() and p.suffix.lower() in PPDDL_SUFFIXES]
        except OSError:
            return []


def read_text(path: Path) -> str:
    try:
        data = path.read_bytes()
    except OSError as error:
        raise BtsynthError(f"{path}: cannot read: {error.strerror}") from None
    from ppddl.text import decode
    return decode(data)


def read_tree(path: Path, forms: dict[str, str] | None = None) -> Tree:
    """A .xml or .tree file; `forms` maps abbreviated leaf names to PPDDL forms."""
    from bt_runtime.labels import rename_leaves
    from bt_runtime.spec import from_tree_text, from_xml
    suffix = path.suffix.lower()
    if suffix not in (".tree", ".xml"):
        raise BtsynthError(f"{path}: read trees from .xml (BT.CPP) or .tree (the reference's)")
    text = read_text(path)
    tree = from_tree_text(text, str(path)) if suffix == ".tree" else from_xml(text, str(path))
    return rename_leaves(tree, forms) if forms else tree


def read_labels(path: Path | None) -> dict[str, str]:
    from bt_runtime.labels import parse_labels
    return {} if path is None else parse_labels(read_text(path), str(path))


def write_bytes(path: Path, data: bytes) -> None:
    """Write to a temporary file beside `path`, then rename: never a half-written file."""
    path = path.resolve()
    try:
        with tempfile.NamedTemporaryFile("wb", dir=path.parent, prefix=f".{path.name}.",
                                         delete=False) as handle:
            handle.write(data)
            temporary = Path(handle.name)
        mask = os.umask(0)
        os.umask(mask)
        os.chmod(temporary, 0o666 & ~mask)  # a temporary file is private; the result is not
        os.replace(temporary, path)
    except OSError as error:
        raise BtsynthError(f"{path}: cannot write: {error.strerror}") from None


def write(path: Path, text: str) -> None:
    write_bytes(path, text.encode("utf-8"))


def write_json(path: Path, data: object) -> None:
    write(path, json_text(data) + "\n")


def write_picture(path: Path, svg: Callable[[], str], dot: Callable[[], str]) -> None:
    """A picture in the format `path` names: SVG or PNG drawn by btsynth, or DOT text."""
    from bt_runtime.draw import png
    suffix = path.suffix.lower()
    if suffix == ".svg":
        write(path, svg())
    elif suffix == ".png":
        write_bytes(path, png(svg()))
    elif suffix == ".dot":
        write(path, dot())
    else:
        raise BtsynthError(f"{path}: write .svg, .png or .dot")
