"""World files: a world's documented defaults, with a user's TOML merged over them.

Every world has one TOML file of defaults, shipped as package data beside its code, where
each number carries its source (a paper's section, a published figure) or says it was
chosen, and why (DESIGN.md §9).  `load(defaults, text)` reads a user's file as a set of
changes to it: key by key (a table merges into the default table, any other value replaces
the default's), every key the defaults do not have refused with its name and line, every
value of the default's shape (a number where a number is, a list of as many numbers, an
array of tables whose tables have the default's keys).  A partial file is the normal case.

The result, `Parameters`, reads values by dotted key and checks them where they are read
(`number(key, low=0)`, `probability(key)`, …); a value out of range is a `WorldError`
located at the line it came from, in the user's file or in the defaults.
"""

from __future__ import annotations

import math
import re
import tomllib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from importlib.resources import files
from typing import Any

from bt_runtime.spec import MAX_DEPTH, TreeError

Key = tuple[str, ...]


class WorldError(TreeError):
    """A world file or world parameter that cannot be used; the message names the key."""


def defaults_text(package: str, name: str) -> str:
    """The text of a world's defaults file, shipped as package data of `package`."""
    return files(package).joinpath(name).read_text(encoding="utf-8")


def parse(text: str, path: str) -> dict[str, Any]:
    """TOML text as data, nested at most `MAX_DEPTH` levels (tables and arrays), or a
    located `WorldError`."""
    try:
        data = tomllib.loads(text.removeprefix("\ufeff"))
    except tomllib.TOMLDecodeError as error:
        found = re.search(r"line (\d+)", str(error))
        line = int(found.group(1)) if found else max(1, len(text.splitlines())) \
            if "end of document" in str(error) else None
        raise WorldError(f"not TOML: {error}", path, line) from None
    except RecursionError:  # tomllib reads nested arrays and inline tables recursively
        raise WorldError("nested too deeply to read (arrays or inline tables inside one "
                         "another)", path) from None
    if _deeper_than(data, MAX_DEPTH):  # `[a.b.c…]` headers nest without recursing
        raise WorldError(f"nested more than {MAX_DEPTH} levels deep", path)
    return data


def _deeper_than(data: object, limit: int) -> bool:
    """Whether tables and arrays nest more than `limit` levels in `data` (in a loop)."""
    stack: list[tuple[object, int]] = [(data, 0)]
    while stack:
        node, depth = stack.pop()
        if isinstance(node, (dict, list)):
            if depth > limit:
                return True
            stack.extend((child, depth + 1)
                         for child in (node.values() if isinstance(node, dict) else node))
    return False


@dataclass(frozen=True)
class Source:
    """One TOML text and the path it is shown as."""

    text: str
    path: str


@dataclass(frozen=True)
class Parameters:
    """A world's parameters: the defaults with the user's files merged over them."""

    data: Mapping[str, Any]
    sources: tuple[Source, ...]  # the defaults, then each file merged over them, in order
    origin: Mapping[Key, int] = field(default_factory=dict)  # key → the source that set it

    # ------------------------------------------------------------ where a value came from

    def where(self, key: str) -> tuple[str, int | None]:
        """The file and line a value was read from (the last file that sets it)."""
        parts = tuple(key.split("."))
        found = [self.origin[parts[:i]] for i in range(len(parts), 0, -1)
                 if parts[:i] in self.origin]
        source = self.sources[found[0] if found else 0]
        return source.path, line_of(source.text, parts[:-1], parts[-1])

    def error(self, key: str, message: str) -> WorldError:
        path, line = self.where(key)
        return WorldError(f"'{key}' {message}", path, line)

    # ------------------------------------------------------------ reading values

    def value(self, key: str) -> Any:
        node: Any = self.data
        for part in key.split("."):
            if not isinstance(node, Mapping) or part not in node:
                raise WorldError(f"no parameter '{key}' in this world", self.sources[0].path)
            node = node[part]
        return node

    def table(self, key: str) -> Mapping[str, Any]:
        value = self.value(key)
        if not isinstance(value, Mapping):
            raise self.error(key, "must be a table")
        return value

    def number(self, key: str, *, low: float | None = None, high: float | None = None,
               above: float | None = None, integer: bool = False) -> float:
        """A finite number, at least `low`, above `above`, at most `high`."""
        value = self.value(key)
        if isinstance(value, bool) or not isinstance(value, (int, float)) or \
                not math.isfinite(value):
            raise self.error(key, f"must be a finite number, not {_shown(value)}")
        if integer and not float(value).is_integer():
            raise self.error(key, f"must be a whole number, not {_shown(value)}")
        if low is not None and value < low:
            raise self.error(key, f"must be at least {low:g}, not {_shown(value)}")
        if above is not None and value <= above:
            raise self.error(key, f"must be more than {above:g}, not {_shown(value)}")
        if high is not None and value > high:
            raise self.error(key, f"must be at most {high:g}, not {_shown(value)}")
        return float(value)

    def integer(self, key: str, *, low: int | None = None, high: int | None = None) -> int:
        return int(self.number(key, low=low, high=high, integer=True))

    def positive(self, key: str) -> float:
        """A rate, a duration, a length: finite and more than 0."""
        return self.number(key, above=0.0)

    def probability(self, key: str) -> float:
        return self.number(key, low=0.0, high=1.0)

    def text(self, key: str) -> str:
        value = self.value(key)
        if not isinstance(value, str):
            raise self.error(key, f"must be a string, not {value!r}")
        return value

    def flag(self, key: str) -> bool:
        value = self.value(key)
        if not isinstance(value, bool):
            raise self.error(key, f"must be true or false, not {value!r}")
        return value

    def numbers(self, key: str, size: int | None = None, *,
                low: float | None = None) -> tuple[float, ...]:
        """A list of finite numbers (of `size` of them), each at least `low`."""
        value = self.value(key)
        if not isinstance(value, list) or (size is not None and len(value) != size) or \
                not all(isinstance(v, (int, float)) and not isinstance(v, bool)
                        and math.isfinite(v) and (low is None or v >= low) for v in value):
            count = f"{size} " if size is not None else ""
            bound = f" of at least {low:g}" if low is not None else ""
            raise self.error(key, f"must be a list of {count}finite numbers{bound}, not "
                                  f"{value!r}")
        return tuple(float(v) for v in value)

    def pair(self, key: str, *, low: float | None = None) -> tuple[float, float]:
        """Two finite numbers (a range, a mean and a spread, Beta parameters)."""
        first, second = self.numbers(key, 2, low=low)
        return first, second

    def distribution(self, key: str, size: int) -> tuple[float, ...]:
        value = self.numbers(key, size, low=0.0)
        if abs(sum(value) - 1.0) > 1e-9:
            raise self.error(key, f"must list {size} probabilities that sum to 1, not "
                                  f"{sum(value):g}")
        return value


def load(defaults: Source, user: Source | None = None, *, more: Sequence[Source] = (),
         free: frozenset[Key] = frozenset()) -> Parameters:
    """The defaults, with the user's TOML (any subset of their keys) merged over them, then
    each of `more` (a command line's `--set key=value`) over that.

    The tables named in `free` take keys the defaults do not have (tables keyed by a name
    the world defines elsewhere: the ABA world's emotions); the world checks those."""
    base = parse(defaults.text, defaults.path)
    sources = (defaults, *([user] if user is not None else []), *more)
    data: dict[str, Any] = base
    origin: dict[Key, int] = {}
    for index, source in enumerate(sources[1:], 1):
        over = parse(source.text, source.path)
        written: set[Key] = set()
        _check(over, base, (), source, written, free)
        origin.update(dict.fromkeys(written, index))
        data = _merge(data, over)
    params = Parameters(data, sources, origin)
    if len(sources) > 1:
        _finite(params, params.data, ())
    return params


def _finite(params: Parameters, data: Any, where: Key) -> None:
    """No number of a world is infinite or not a number (TOML allows both)."""
    if isinstance(data, Mapping):
        for key, value in data.items():
            _finite(params, value, where + (key,))
    elif isinstance(data, list):
        for value in data:
            _finite(params, value, where)
    elif isinstance(data, float) and not math.isfinite(data):
        raise params.error(".".join(where), f"must be a finite number, not {data!r}")


def _merge(base: Mapping[str, Any], over: Mapping[str, Any]) -> dict[str, Any]:
    out = dict(base)
    for key, value in over.items():
        if isinstance(value, dict) and isinstance(base.get(key), dict):
            out[key] = _merge(base[key], value)
        else:
            out[key] = value
    return out


def _check(over: Mapping[str, Any], like: Mapping[str, Any], where: Key, user: Source,
           written: set[Key], free: frozenset[Key] = frozenset()) -> None:
    """Every key of `over` exists in `like`, with a value of the same shape."""
    if where in free:
        written.update(where + (key,) for key in over)
        return
    for key, value in over.items():
        name = ".".join(where + (key,))
        line = line_of(user.text, where, key)
        written.add(where + (key,))
        if key not in like:
            known = ", ".join(sorted(like)) or "none"
            raise WorldError(f"unknown key '{name}' (known here: {known})", user.path, line)
        want = like[key]
        if isinstance(want, dict):
            if not isinstance(value, dict):
                raise WorldError(f"'{name}' is a table", user.path, line)
            _check(value, want, where + (key,), user, written, free)
        elif isinstance(want, list) and want and all(isinstance(w, dict) for w in want):
            _check_tables(value, want[0], where + (key,), user)
        elif isinstance(want, list):
            _check_list(value, want, name, user.path, line)
        elif not _same_kind(value, want):
            raise WorldError(f"'{name}' must be {_kind(want)}, not {value!r}", user.path, line)


def _check_tables(value: object, like: Mapping[str, Any], where: Key, user: Source) -> None:
    name = ".".join(where)
    line = line_of(user.text, where[:-1], where[-1])
    if not isinstance(value, list) or not all(isinstance(t, dict) for t in value):
        raise WorldError(f"'{name}' is an array of tables ([[{name}]])", user.path, line)
    for table in value:
        for key in like:
            if key not in table:
                raise WorldError(f"every [[{name}]] needs '{key}'", user.path, line)
        _check(table, like, where, user, set())


def _check_list(value: object, want: list[Any], name: str, path: str,
                line: int | None) -> None:
    if not isinstance(value, list):
        raise WorldError(f"'{name}' must be a list like {want!r}", path, line)
    if want and isinstance(want[0], list):  # a table of rows, any number of them
        if not value:
            raise WorldError(f"'{name}' needs at least one row", path, line)
        for row in value:
            _check_list(row, want[0], name, path, line)
        return
    if all(isinstance(w, str) for w in want):  # a list of names, any number of them
        if not all(isinstance(v, str) for v in value):
            raise WorldError(f"'{name}' must be a list of strings, not {value!r}", path, line)
        return
    if all(isinstance(w, int) and not isinstance(w, bool) for w in want):
        if not all(isinstance(v, int) and not isinstance(v, bool) for v in value):
            raise WorldError(f"'{name}' must be a list of integers, not {value!r}", path, line)
        return  # a list of indices, any number of them
    if len(value) != len(want) or not all(_same_kind(v, w) for v, w in zip(value, want)):
        what = "numbers" if all(isinstance(w, float) for w in want) else "values"
        raise WorldError(f"'{name}' must be {len(want)} {what} like {want!r}, not "
                         f"{value!r}", path, line)


def _shown(value: object) -> str:
    """A value as a message shows it: numbers as people write them (1e+09, 0.5)."""
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        return f"{value:g}"
    return repr(value)


def _same_kind(value: object, want: object) -> bool:
    if isinstance(value, bool) or isinstance(want, bool):
        return type(value) is type(want)
    if isinstance(want, float):
        return isinstance(value, (int, float))
    return type(value) is type(want)


def _kind(want: object) -> str:
    return {float: "a number", int: "an integer", str: "a string",
            bool: "true or false"}.get(type(want), "a value")


def line_of(text: str, table: Key, key: str) -> int | None:
    """The line of `key` in table `table` of `text` (None when it is not written there)."""
    current: Key = ()
    for number, line in enumerate(text.splitlines(), 1):
        stripped = line.split("#", 1)[0].strip()
        header = re.match(r"\[\[?\s*([^\]]+?)\s*\]\]?$", stripped)
        if header:
            current = tuple(p.strip().strip('"') for p in header.group(1).split("."))
            if current == table + (key,):
                return number
            continue
        match = re.match(r"([A-Za-z0-9_.\"-]+)\s*=", stripped)
        if match:
            dotted = tuple(p.strip().strip('"') for p in match.group(1).split("."))
            if current + dotted[:-1] == table and dotted[-1] == key:
                return number
            if current + dotted[:1] == table + (key,):
                return number
    return None
