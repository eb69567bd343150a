"""The precision btsynth writes numbers at: 12 significant digits, rounded here and only here.

The last bits of a float that went through a linear solve depend on the BLAS kernel the CPU
picked and on its thread count (OpenBLAS's Prescott, Sandybridge and Haswell kernels give
three different last digits of the same value).  A file that must be byte-identical for
the same input and seed on any machine (results.json, a diff's data, a compile report)
therefore holds every float rounded to `SIGNIFICANT` digits, far above the 1e-15 relative
error of the solves and far below the 1e-12 tolerance within which btsynth calls two
values equal (DESIGN.md §7, §10).

It is also the one place JSON is read and written (DESIGN.md §7, §8; issue 26): `json_text`
refuses a number that is not finite (JSON has no Infinity or NaN, and a null in its place
would hide garbage), and `read_json` reads JSON with bounded nesting and number sizes,
refusing `NaN`, `Infinity` and numbers past a float's range, so that a hostile file is a
located message rather than a RecursionError or a `ValueError` of `int()`.

Like `btsynth.errors`, this module imports nothing of the project, so every package may
use it; its errors are `ValueError`s that the command line reports as messages.
"""

from __future__ import annotations

import math
import re
from typing import Any

SIGNIFICANT = 12


MAX_JSON_DEPTH = 200
"""Deepest nesting of arrays and objects `read_json` accepts; btsynth's own files nest
fewer than 10 levels."""
MAX_JSON_DIGITS = 400
"""Longest number `read_json` accepts (as `ppddl.parser.MAX_DIGITS`)."""


class NonFiniteError(ValueError):
    """A number that JSON cannot hold (inf, nan) was about to be written; `where` is its
    place in the data (`steps[3].robot.x`)."""

    def __init__(self, value: float, where: str) -> None:
        super().__init__(f"cannot write {value} as JSON (at {where or 'the top'}): a "
                         "number went out of range; check the parameters that produced it")
        self.value, self.where = value, where


class JSONInputError(ValueError):
    """JSON that cannot be read: not JSON, nested too deep, a number too long or not
    finite.  `line` and `column` locate it (1-based) where known."""

    def __init__(self, message: str, line: int | None = None, column: int | None = None
                 ) -> None:
        super().__init__(message)
        self.message, self.line, self.column = message, line, column


def rounded(value: float) -> float | None:
    """`value` at 12 significant digits; a non-finite value is None (callers that may meet
    one say so: `rounded_data` refuses it)."""
    if not math.isfinite(value):
        return None
    return float(f"{value:.{SIGNIFICANT}g}")


def rounded_data(data: Any, where: str = "") -> Any:
    """`data` (JSON-like: dicts, lists, tuples, numbers, strings) with every float rounded.

    numpy scalars count as numbers too; a tuple comes back as a list, as JSON writes it.
    A float that is not finite raises `NonFiniteError` naming where it is: None is the
    writer's way to say "undefined", and it must say so itself (`bt_study.stats._num`).
    """
    if isinstance(data, bool) or data is None or isinstance(data, (str, int)):
        return data
    if isinstance(data, float):
        if not math.isfinite(data):
            raise NonFiniteError(data, where)
        return rounded(data)
    if isinstance(data, dict):
        return {key: rounded_data(value, f"{where}.{key}" if where else str(key))
                for key, value in data.items()}
    if isinstance(data, (list, tuple)):
        return [rounded_data(value, f"{where}[{i}]") for i, value in enumerate(data)]
    as_list = getattr(data, "tolist", None)  # a numpy array or scalar
    if callable(as_list):
        return rounded_data(as_list(), where)
    raise TypeError(f"cannot write {type(data).__name__} as JSON")


def json_text(data: Any, *, indent: int | None = 1, sort_keys: bool = False) -> str:
    """`data` as JSON text, floats at 12 significant digits, with no trailing newline."""
    import json  # here, not at the top: a command that writes no JSON starts without it
    return json.dumps(rounded_data(data), indent=indent, sort_keys=sort_keys,
                      allow_nan=False)


def read_json(text: str) -> Any:
    """JSON text as data, bounded: nesting at most `MAX_JSON_DEPTH` levels, numbers at most
    `MAX_JSON_DIGITS` characters and finite (no `NaN`, `Infinity`, `1e400`).  Anything else
    raises `JSONInputError` with the line and column where it is known."""
    import json
    deep = _nesting(text)
    if deep is not None:
        raise JSONInputError(f"nested more than {MAX_JSON_DEPTH} levels deep", deep)
    try:
        return json.loads(text, parse_int=_integer, parse_float=_float,
                          parse_constant=_constant)
    except json.JSONDecodeError as error:
        raise JSONInputError(f"not JSON: {error.msg}", error.lineno, error.colno) from None
    except _Refused as refused:
        found = text.find(refused.text)
        line, column = _position(text, found) if found >= 0 else (None, None)
        raise JSONInputError(refused.message, line, column) from None
    except RecursionError:  # defensive: `_nesting` refuses what could recurse this deep
        raise JSONInputError(f"nested more than {MAX_JSON_DEPTH} levels deep") from None


class _Refused(Exception):
    def __init__(self, message: str, text: str) -> None:
        self.message, self.text = message, text


def _shown_number(text: str) -> str:
    return text if len(text) <= 40 else f"{text[:37]}... ({len(text):,} characters)"


def _integer(text: str) -> int:
    if len(text) > MAX_JSON_DIGITS:
        raise _Refused(f"the number {_shown_number(text)} is longer than "
                       f"{MAX_JSON_DIGITS} characters", text[:40])
    return int(text)


def _float(text: str) -> float:
    if len(text) > MAX_JSON_DIGITS:
        raise _Refused(f"the number {_shown_number(text)} is longer than "
                       f"{MAX_JSON_DIGITS} characters", text[:40])
    value = float(text)
    if not math.isfinite(value):
        raise _Refused(f"the number {_shown_number(text)} does not fit a float (the largest "
                       "is about 1.8e308)", text[:40])
    return value


def _constant(text: str) -> float:
    raise _Refused(f"{text} is not a JSON number (JSON has no NaN or Infinity)", text)


def _nesting(text: str) -> int | None:
    """The line where nesting first passes `MAX_JSON_DEPTH`, or None (strings skipped;
    they hold no raw newline, so lines count the same without them)."""
    if text.count("[") + text.count("{") <= MAX_JSON_DEPTH:
        return None
    import numpy as np  # only for a file with this many brackets
    bare = _STRING.sub("", text).encode("utf-8", "replace")
    codes = np.frombuffer(bare, dtype=np.uint8)
    step = ((codes == 0x5B) | (codes == 0x7B)).astype(np.int32) - \
        ((codes == 0x5D) | (codes == 0x7D))
    depth = np.cumsum(step)
    deep = np.flatnonzero(depth > MAX_JSON_DEPTH)
    if not len(deep):
        return None
    return bare.count(b"\n", 0, int(deep[0])) + 1


_STRING = re.compile(r'"(?:[^"\\\n]|\\.)*"')


def _position(text: str, offset: int) -> tuple[int, int]:
    line = text.count("\n", 0, offset) + 1
    return line, offset - (text.rfind("\n", 0, offset) + 1) + 1
