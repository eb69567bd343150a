"""Files: what the commands read and write, and how (atomically, deterministically)."""

from __future__ import annotations

import argparse
import contextlib
import errno
import os
import re
import stat
import sys
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import IO, TYPE_CHECKING, TextIO

from btsynth.errors import BtsynthError
from btsynth.precision import json_text

if TYPE_CHECKING:
    from bt_runtime.spec import Tree

PPDDL_SUFFIXES = (".pddl", ".ppddl")
MAX_FILE_MB = 16.0
"""Largest PPDDL file read unless `--max-file-size` says more: reading takes about 4 s and
25 times the file's size in memory per MB (bench/RESULTS.md)."""


READ: set[str] = set()
"""The real paths of every file this run has read (a study's folder must not hold one:
`btsynth.cli.studies.write_study` replaces the folder as a whole)."""


class Files:
    """The file system, as `ppddl.resolve` asks for it; a file larger than `max_mb`
    megabytes (None: any size) cannot be read, with a message that says how to read it."""

    def __init__(self, max_mb: float | None = MAX_FILE_MB) -> None:
        self.max_mb = max_mb

    def read(self, path: str) -> bytes:
        """The file's bytes; over the limit, refused before it is read (by its size), or
        as soon as one byte past the limit is read (a device or a pipe, which has none)."""
        size = os.stat(path).st_size
        if self.max_mb is not None and size > self.max_mb * 1_000_000:
            raise self._over(f"the file is {size / 1e6:,.1f} MB, over")
        data = read_at_most(path, self.max_mb)
        if data is None:
            raise self._over("the file (not a regular file: a device, a pipe?) is over")
        return data

    def _over(self, what: str) -> OSError:
        return OSError(errno.EFBIG, f"{what} the limit of {self.max_mb:g} MB (reading "
                       "takes about 4 s and 25 times the size in memory per MB); "
                       "--max-file-size MB raises the limit, --max-file-size 0 lifts it")

    def identity(self, path: str) -> str:
        return os.path.realpath(path)  # a symlink loop is then an OSError of `read`

    def siblings(self, path: str) -> list[str]:
        folder = Path(path).parent
        try:
            return [str(p) for p in sorted(folder.iterdir())
                    if p.is_file() and p.suffix.lower() in PPDDL_SUFFIXES]
        except OSError:
            return []


_LIMIT_MB: list[float | None] = [MAX_FILE_MB]
"""The largest file `read_text` reads in this run (None: any): `--max-file-size`."""


def limit_reading(args: argparse.Namespace) -> None:
    """Take the run's `--max-file-size` (0: no limit) for every file it reads."""
    limit = getattr(args, "max_file_size", None)
    _LIMIT_MB[0] = MAX_FILE_MB if limit is None else (limit or None)


def read_text(path: Path) -> str:
    """A file btsynth reads besides PPDDL (a tree, labels, a world, sessions, logs, …),
    decoded; larger than the run's limit, refused before it is read into memory (a pipe
    too: it is read up to one byte past the limit)."""
    from ppddl.text import decode
    return decode(read_bytes(path))


def read_at_most(path: str | Path, limit_mb: float | None) -> bytes | None:
    """The file's bytes, read up to one byte past `limit_mb` megabytes (None: all), so that
    a device or a pipe is bounded too; None where it is over the limit.  The file is
    counted among the run's reads (`READ`)."""
    READ.add(os.path.realpath(path))
    with open(path, "rb") as source:
        if limit_mb is None:
            return source.read()
        data = source.read(int(limit_mb * 1_000_000) + 1)
    return None if len(data) > limit_mb * 1_000_000 else data


def read_bytes(path: Path) -> bytes:
    """A file's bytes, within the run's limit (see `read_text`)."""
    limit = _LIMIT_MB[0]
    try:
        data = read_at_most(path, limit)
    except OSError as error:
        raise BtsynthError(f"{path}: cannot read: {error.strerror}") from None
    if data is None:
        raise BtsynthError(f"{path}: the file is over the limit of {limit:g} MB; "
                           "--max-file-size MB raises the limit, --max-file-size 0 lifts it")
    return data


_DECLARED = re.compile(rb"""<\?xml\s[^>]*?\bencoding\s*=\s*["']([A-Za-z][A-Za-z0-9._-]*)["']""")
_UTF_8_BOM = b"\xef\xbb\xbf"


def read_xml(path: Path) -> str:
    """An XML file's text: in the encoding its declaration names (`<?xml … encoding="…"?>`),
    else UTF-8, XML's default (a UTF-16 file with its byte-order mark, as `read_text`).
    Bytes that are not of that encoding are refused at their line and column, never read
    as Latin-1 (which would turn a byte 0xff in a name into `ÿ`)."""
    import codecs
    data = read_bytes(path)
    if data.startswith((b"\xff\xfe", b"\xfe\xff")):
        from ppddl.text import decode
        return decode(data)
    body = data.removeprefix(_UTF_8_BOM)
    declared = _DECLARED.match(body)
    name, encoding = "UTF-8", "utf-8"
    if declared is not None:
        name = declared.group(1).decode("ascii")
        try:
            encoding = codecs.lookup(name).name
        except LookupError:
            raise BtsynthError(f"{path}:1: error: the XML declaration names the encoding "
                               f"'{name}', which btsynth does not know (write the file in "
                               "UTF-8)") from None
        if encoding.startswith(("utf-16", "utf-32")):
            name, encoding = "UTF-8", "utf-8"  # declared in ASCII bytes: not UTF-16 after all
    try:
        return body.decode(encoding)
    except UnicodeDecodeError as error:
        start = error.start
        line_start = body.rfind(b"\n", 0, start) + 1
        line = body.count(b"\n", 0, start) + 1
        column = len(body[line_start:start].decode(encoding, errors="replace")) + 1
        what = "UTF-8" if encoding == "utf-8" else f"{name}, as the XML declaration says"
        raise BtsynthError(f"{path}:{line}:{column}: error: not {what} "
                           f"(byte 0x{body[start]:02x})") from None


def once_each(paths: list[Path], what: str) -> None:
    """Refuse a file given twice (by its real path: `./x`, a symlink) where each one read
    counts (`what`: "log", "file of demonstrations")."""
    seen: dict[str, Path] = {}
    for path in paths:
        first = seen.setdefault(os.path.realpath(path), path)
        if first is not path:
            raise BtsynthError(f"{path}: is also the {what} {first}: given twice, it would "
                               "count twice")


def read_tree(path: Path, forms: dict[str, str] | None = None) -> Tree:
    """A .xml or .tree file; `forms` maps abbreviated leaf names to PPDDL forms."""
    from bt_runtime.labels import rename_leaves
    from bt_runtime.spec import from_tree_text, from_xml
    suffix = path.suffix.lower()
    if suffix not in (".tree", ".xml"):
        raise BtsynthError(f"{path}: read trees from .xml (BT.CPP) or .tree (the reference's)")
    text = read_text(path) if suffix == ".tree" else read_xml(path)
    if suffix == ".tree":
        tree = from_tree_text(text, str(path))
    else:
        tree = from_xml(text, str(path))
        _note_inferred_main(tree, path)
        found: dict[str, tuple[Path, Tree]] = {}
        _include(tree, path, (os.path.realpath(path),), found)
        if found:
            from bt_runtime.spec import with_included
            tree = with_included(tree, [(str(p), t) for p, t in found.values()], str(path))
    return rename_leaves(tree, forms) if forms else tree


def _note_inferred_main(tree: Tree, path: Path) -> None:
    """BT.CPP 4's `createTreeFromFile` refuses a file of several BehaviorTrees that does not
    say which one runs (a program names it: `createTree("ID")`, as BT.CPP's tutorials do);
    btsynth takes the one no SubTree names, and says so."""
    document = tree.document
    if document is None or len(document.trees) < 2:
        return
    said = dict(document.attributes)
    if "main_tree_to_execute" in said or "main_tree" in said:
        return
    from bt_runtime.spec import unreferenced
    why = "the one no SubTree names" if unreferenced(tree.trees) == tree.main else "the first"
    print(f"note: {path}: {len(document.trees)} BehaviorTrees and no main_tree_to_execute: "
          f"btsynth takes '{tree.main}' ({why}); BT.CPP 4's "
          "createTreeFromFile refuses such a file, a program names the tree "
          f'(createTree("{tree.main}")) or the file does (main_tree_to_execute)',
          file=sys.stderr)


def _include(tree: Tree, path: Path, chain: tuple[str, ...],
             found: dict[str, tuple[Path, Tree]]) -> None:
    """Read what `tree` (read from `path`) includes, and what that includes, into `found`
    (by real path, every file once): BT.CPP 4's `<include path>`, relative to the including
    file's folder.  A file that includes itself again, an include nested deeper than
    `MAX_DEPTH`, or one this run writes, is refused."""
    from bt_runtime.spec import MAX_DEPTH, TreeError, from_xml, includes
    for written, line in includes(tree, str(path)):
        target = path.parent / written
        real = os.path.realpath(target)
        where = f'<include path="{written}">'
        if real in chain:
            loop = " → ".join(os.path.basename(c) for c in (*chain[chain.index(real):], real))
            raise TreeError(f"{where}: the file includes itself ({loop})", str(path), line)
        if len(chain) > MAX_DEPTH:
            raise TreeError(f"{where}: includes nest more than {MAX_DEPTH} files deep",
                            str(path), line)
        if real in _WRITTEN:
            raise TreeError(f"{where}: {target} is an output of this run; btsynth never "
                            "overwrites what it reads", str(path), line)
        if real in found:
            continue
        if not os.path.isfile(target):
            what = ("is a folder, not a tree file" if os.path.isdir(target) else
                    "is not a regular file (a device, a pipe?)" if os.path.exists(target)
                    else "no such file")
            raise TreeError(f"{where}: {target}: {what}" if what != "no such file" else
                            f"{where}: no such file {target}", str(path), line)
        try:
            text = read_xml(target)
        except BtsynthError as error:
            raise TreeError(f"{where}: {error}", str(path), line) from None
        child = from_xml(text, str(target))
        found[real] = (target, child)
        _include(child, target, (*chain, real), found)


def read_labels(path: Path | None) -> dict[str, str]:
    from bt_runtime.labels import parse_labels
    return {} if path is None else parse_labels(read_text(path), str(path))


_WRITTEN: set[str] = set()
"""The real paths of the files this run writes (set by `check_outputs`): an input named
in another input, as an `<include>` is, must not be one of them either."""

DATA: list[TextIO | None] = [None]
"""Where an output named `-` goes: standard output, while what the command prints besides
goes to standard error (`data_on_stdout`), so that `btsynth compile M -o - > tree.xml`
writes the tree alone."""

OUTPUTS = ("output", "report", "json", "svg", "export")
"""The options (by dest) that name a file a command writes; every other path is an input."""
STDOUT = Path("-")


def check_outputs(args: argparse.Namespace) -> None:
    """The one output rule, before any work: an output is a regular file (or `-`, stdout)
    in a folder one can write to; never an input of the run, not even through a symlink;
    a read-only one only with --force; no two outputs on one file."""
    try:
        _check_outputs(args)
    except OSError as error:  # a name too long, a folder one cannot enter, …
        raise BtsynthError(f"{error.filename or '?'}: cannot use this path: "
                           f"{error.strerror or error}") from None


def _check_outputs(args: argparse.Namespace) -> None:
    outputs: list[Path] = []
    inputs: list[Path] = []
    for dest, value in vars(args).items():
        paths = value if isinstance(value, list) else [value]
        paths = [p for p in paths if isinstance(p, Path)]
        (outputs if dest in OUTPUTS else inputs).extend(paths)
    if sum(out == STDOUT for out in outputs) > 1:
        raise BtsynthError("-: only one output can go to standard output")
    _WRITTEN.clear()
    _WRITTEN.update(os.path.realpath(out) for out in outputs if out != STDOUT)
    read = {}
    for p in inputs:
        if p != STDOUT and p.exists():
            read[os.path.realpath(p)] = p
    force = bool(getattr(args, "force", False))
    written: dict[str, Path] = {}
    for out in outputs:
        if out == STDOUT:
            continue
        earlier = written.setdefault(os.path.realpath(out), out)
        if earlier is not out:
            raise BtsynthError(f"{out}: is also the output {earlier}: give each output its "
                               "own file")
        if out.is_symlink() or out.exists():
            if os.path.realpath(out) in read or any(
                    os.path.samefile(out, i) for i in read.values() if out.exists()):
                raise BtsynthError(f"{out}: is an input of this run; write the output "
                                   "elsewhere (btsynth never overwrites what it reads)")
        if out.exists():
            if out.is_dir():
                raise BtsynthError(f"{out}: is a folder; give a file name")
            if not stat.S_ISREG(out.stat().st_mode):
                raise BtsynthError(f"{out}: is not a regular file (a device, a pipe?); "
                                   "btsynth writes regular files (- writes to stdout "
                                   "where the command prints)")
            if not out.stat().st_mode & 0o222 and not force:  # by its mode: root too
                raise BtsynthError(f"{out}: is read-only; --force replaces it")
        parent = Path(os.path.realpath(out)).parent
        if not parent.is_dir():
            raise BtsynthError(f"{out}: cannot write: no folder {parent}")
        if not os.access(parent, os.W_OK | os.X_OK):
            raise BtsynthError(f"{out}: cannot write: the folder {parent} is not writable")


@contextlib.contextmanager
def data_on_stdout(args: argparse.Namespace) -> Iterator[None]:
    """While a command runs whose output is `-`: that output to standard output, everything
    it prints to standard error."""
    if not any(value == STDOUT for dest, value in vars(args).items() if dest in OUTPUTS):
        yield
        return
    DATA[0] = sys.stdout
    try:
        with contextlib.redirect_stdout(sys.stderr):
            yield
    finally:
        DATA[0] = None


def write_bytes(path: Path, data: bytes) -> None:
    """Write to a temporary file beside `path`, then rename: never a half-written file,
    and no temporary left behind (`-` writes to stdout)."""
    if path == STDOUT:
        stdout = DATA[0] or sys.stdout
        stdout.buffer.write(data)
        stdout.flush()
        return
    path = Path(os.path.realpath(path))
    temporary: Path | None = None
    try:
        fd, temporary = _temporary(path)
        with os.fdopen(fd, "wb") as handle:
            handle.write(data)
        mask = os.umask(0)
        os.umask(mask)
        os.chmod(temporary, 0o666 & ~mask)  # a temporary file is private; the result is not
        os.replace(temporary, path)
        temporary = None
    except OSError as error:
        raise BtsynthError(f"{path}: cannot write: {error.strerror}") from None
    finally:
        if temporary is not None:
            temporary.unlink(missing_ok=True)


def _temporary(target: Path) -> tuple[int, Path]:
    """A new file beside `target` (`.NAME.` and 12 random hex digits), open for writing and
    readable by its owner only, as `tempfile.mkstemp` makes one (without the 4 ms its
    imports add to every command's start-up)."""
    flags = os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_CLOEXEC", 0)
    base = short_name(target.name, 14)
    for _ in range(100):
        name = target.with_name(f".{base}.{os.urandom(6).hex()}")
        try:
            return os.open(name, flags, 0o600), name
        except FileExistsError:
            continue
    raise FileExistsError(errno.EEXIST, "no unused name for a temporary file", str(name))


def short_name(name: str, added: int) -> str:
    """`name`, cut so that `added` more bytes keep it within a file name's 255 (a temporary
    file's name is the target's with a dot and a random part)."""
    while len(name.encode("utf-8", "surrogateescape")) + added > 255:
        name = name[:-1]
    return name


def write(path: Path, text: str) -> None:
    write_bytes(path, text.encode("utf-8"))


def write_json(path: Path, data: object) -> None:
    write(path, json_text(data) + "\n")


@contextlib.contextmanager
def json_list(path: Path, key: str) -> Iterator[Callable[[object], None]]:
    """Write `{"KEY": [item, …]}` as the items come (`add(item)`), byte for byte as
    `write_json` writes it whole, so that a log of any length takes bounded memory: to a
    temporary file beside `path`, renamed into place at the end, removed on any failure
    (an interruption included; `-` writes to stdout)."""
    if path == STDOUT:
        handle: IO[str] = DATA[0] or sys.stdout
        temporary: Path | None = None
    else:
        target = Path(os.path.realpath(path))
        try:
            fd, temporary = _temporary(target)
        except OSError as error:
            raise BtsynthError(f"{path}: cannot write: {error.strerror}") from None
        handle = os.fdopen(fd, "w", encoding="utf-8")
    count = 0

    def add(item: object) -> None:
        nonlocal count
        text = json_text(item).replace("\n", "\n  ")
        opening = "{\n " + json_text(key, indent=None) + ": [\n  "
        handle.write((opening if count == 0 else ",\n  ") + text)
        count += 1

    try:
        yield add
        handle.write("\n ]\n}\n" if count else "{\n " + json_text(key, indent=None) + ": []\n}\n")
        handle.flush()
        if temporary is not None:
            handle.close()
            mask = os.umask(0)
            os.umask(mask)
            os.chmod(temporary, 0o666 & ~mask)
            os.replace(temporary, target)
            temporary = None
    except OSError as error:
        raise BtsynthError(f"{path}: cannot write: {error.strerror}") from None
    finally:
        if temporary is not None:
            handle.close()
            temporary.unlink(missing_ok=True)


def write_picture(path: Path, svg: Callable[[], str], dot: Callable[[], str] | None = None
                  ) -> None:
    """A picture in the format `path` names: SVG, PNG or PDF drawn by btsynth, or DOT text."""
    from bt_runtime.draw import png
    suffix = path.suffix.lower()
    if suffix == ".svg":
        write(path, svg())
    elif suffix == ".png":
        write_bytes(path, png(svg()))
    elif suffix == ".pdf":
        from bt_runtime.pdf import pdf
        write_bytes(path, pdf(svg()))
    elif suffix == ".dot" and dot is not None:
        write(path, dot())
    else:
        raise BtsynthError(f"{path}: write .svg, .png, .pdf{' or .dot' if dot else ''}")
