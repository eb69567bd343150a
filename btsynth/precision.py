"""The precision btsynth writes numbers at: 12 significant digits, rounded here and only here.

The last bits of a float that went through a linear solve depend on the BLAS kernel the CPU
picked and on its thread count (OpenBLAS's Prescott, Sandybridge and Haswell kernels give
three different last digits of the same value).  A file that must be byte-identical for
the same input and seed on any machine (results.json, a diff's data, a compile report)
therefore holds every float rounded to `SIGNIFICANT` digits, far above the 1e-15 relative
error of the solves and far below the 1e-12 tolerance within which btsynth calls two
values equal (DESIGN.md §7, §10).

Like `btsynth.errors`, this module imports nothing of the project, so every package may
use it.
"""

from __future__ import annotations

import json
import math
from typing import Any

SIGNIFICANT = 12


def rounded(value: float) -> float | None:
    """`value` at 12 significant digits; a non-finite value is None (JSON has no NaN)."""
    if not math.isfinite(value):
        return None
    return float(f"{value:.{SIGNIFICANT}g}")


def rounded_data(data: Any) -> Any:
    """`data` (JSON-like: dicts, lists, tuples, numbers, strings) with every float rounded.

    numpy scalars count as numbers too; a tuple comes back as a list, as JSON writes it.
    """
    if isinstance(data, bool) or data is None or isinstance(data, (str, int)):
        return data
    if isinstance(data, float):
        return rounded(data)
    if isinstance(data, dict):
        return {key: rounded_data(value) for key, value in data.items()}
    if isinstance(data, (list, tuple)):
        return [rounded_data(value) for value in data]
    as_list = getattr(data, "tolist", None)  # a numpy array or scalar
    if callable(as_list):
        return rounded_data(as_list())
    raise TypeError(f"cannot write {type(data).__name__} as JSON")


def json_text(data: Any, *, indent: int | None = 1, sort_keys: bool = False) -> str:
    """`data` as JSON text, floats at 12 significant digits, with no trailing newline."""
    return json.dumps(rounded_data(data), indent=indent, sort_keys=sort_keys,
                      allow_nan=False)
