"""The table world: a scripted sequence of world states, one per tick.

A condition holds when its atom (its `name`, else its model ID) is among the step's true
atoms; an action runs for `action_ticks` ticks (RUNNING, then SUCCESS), so with the
default of 1 the tree decides afresh every tick.  States come as JSON lines,
`{"true_atoms": ["(atom …)", …]}`, as the JSON that `btsynth simulate --json` or `btsynth
solve --json` writes (its steps, or every state of the model), or as CSV with one column
per atom and 1/0 (true/false) cells.
"""

from __future__ import annotations

import csv
import io
import re
from dataclasses import dataclass, field

from bt_runtime.engine import RUNNING, SUCCESS, Leaf, Status
from bt_runtime.spec import BOM, Tree, TreeError
from bt_runtime.world import Registration, World
from btsynth.precision import JSONInputError, read_json

TRUE = frozenset({"1", "true", "t", "yes", "y"})
FALSE = frozenset({"0", "false", "f", "no", "n", ""})


class StatesError(TreeError):
    """A malformed states file; `str()` is `path:line: error: message`."""


def atom_key(text: str) -> str:
    """How atoms are compared: case-folded, single spaces, in parentheses."""
    words = re.sub(r"[()]", " ", text).split()
    return "(" + " ".join(words).casefold() + ")"


def leaf_key(leaf_name: str, model_id: str) -> str:
    return atom_key(leaf_name or model_id)


@dataclass
class TableWorld(World):
    """Replays `states`, one per tick; each action runs for `action_ticks` ticks.

    Its registration: every atom of the table as a condition (true in the ticks whose state
    lists it), and every other leaf as an action, except that a leaf whose name reads as an
    atom of a predicate the table mentions is a condition too (false wherever the table does
    not list it)."""

    states: list[tuple[str, ...]]
    action_ticks: int = 1
    position: int = 0
    _keys: list[frozenset[str]] = field(default_factory=list)
    _ran: dict[int, int] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if self.action_ticks < 1:
            raise StatesError(f"an action runs for at least one tick, not {self.action_ticks}")
        made: dict[tuple[str, ...], frozenset[str]] = {}  # one set per distinct state
        self._keys = [made.get(state) or made.setdefault(
            state, frozenset(atom_key(a) for a in state)) for state in self.states]

    def registration(self) -> Registration:
        registration = Registration()
        for atom in sorted({a for state in self.states for a in state}, key=atom_key):
            registration.condition(atom, self._holds)
        registration.any_condition(self._holds, self._predicates())
        return registration.any_action(self._start, self._running)

    def observe(self) -> tuple[str, ...]:
        return self.states[self.position] if self.states else ()

    def advance(self, period: float) -> bool:
        self.position += 1
        return self.position < len(self.states)

    def header(self) -> dict[str, object]:
        return {"world": "table", "states": len(self.states), "action_ticks": self.action_ticks}

    def unknown(self, tree: Tree) -> list[str]:
        """Atoms of the table whose predicate no condition of `tree` reads: likely typos
        (an atom the tree does not need, of a predicate it does read, is not listed)."""
        read = {_predicate(leaf_key(n.name, n.tag)) for _, root in tree.trees
                for n in root.walk() if n.kind == "Condition"}
        seen = {atom_key(a): a for state in self.states for a in state}
        return sorted(a for key, a in seen.items() if _predicate(key) not in read)

    def _predicates(self) -> frozenset[str]:
        return frozenset(_predicate(atom_key(a)) for state in self.states for a in state)

    def _holds(self, leaf: Leaf) -> bool:
        keys = self._keys[self.position] if self._keys else frozenset()
        return leaf_key(leaf.name, leaf.model_id) in keys

    def _start(self, leaf: Leaf) -> Status:
        self._ran[leaf.uid] = 1
        return SUCCESS if self.action_ticks == 1 else RUNNING

    def _running(self, leaf: Leaf) -> Status:
        self._ran[leaf.uid] += 1
        return SUCCESS if self._ran[leaf.uid] >= self.action_ticks else RUNNING


def _predicate(key: str) -> str:
    return key[1:-1].split(" ", 1)[0]


def read_states(text: str, path: str = "<states>") -> list[tuple[str, ...]]:
    """World states from JSON lines, `simulate --json` output, or CSV (by its content).

    A byte-order mark at the start is skipped: it would otherwise hide that the file is
    JSON, and become part of the first CSV column's atom.
    """
    text = text.removeprefix(BOM)
    text = text.replace("\r\n", "\n").replace("\r", "\n")  # CR-only files too
    stripped = text.lstrip()
    found = _read_json(text, path) if stripped.startswith(("{", "[")) else \
        _read_csv(text, path)
    distinct: dict[tuple[str, ...], tuple[str, ...]] = {}  # a long table repeats its states
    return [distinct.setdefault(state, state) for state in found]


def _read_json(text: str, path: str) -> list[tuple[str, ...]]:
    try:
        whole = read_json(text)
    except JSONInputError as error:
        if error.message.startswith("not JSON"):
            whole = None  # JSON lines, read one by one below
        else:
            raise StatesError(error.message, path, error.line) from None
    for key in ("steps", "states"):  # simulate --json, solve --json
        if isinstance(whole, dict) and key in whole:
            rows = whole[key]
            if not isinstance(rows, list) or not rows:
                raise StatesError(f"'{key}' must be a non-empty list", path, 1)
            return [_atoms(row, path, None, f"{key}[{i}]") for i, row in enumerate(rows)]
    states = []
    for number, line in enumerate(text.splitlines(), 1):
        if not line.strip():
            continue
        try:
            row = read_json(line)
        except JSONInputError as error:
            raise StatesError(f"{error.message} (column {error.column})" if error.column
                              else error.message, path, number) from None
        states.append(_atoms(row, path, number, "this line"))
    if not states:
        raise StatesError("no states in this file", path)
    return states


def _atoms(row: object, path: str, line: int | None, where: str) -> tuple[str, ...]:
    if not isinstance(row, dict) or "true_atoms" not in row:
        raise StatesError(f"{where} needs a \"true_atoms\" list", path, line)
    atoms = row["true_atoms"]
    if not isinstance(atoms, list) or not all(isinstance(a, str) for a in atoms):
        raise StatesError(f"\"true_atoms\" in {where} must be a list of strings", path, line)
    return tuple(sorted({_spelled(a) for a in atoms if a.strip()}))


def _spelled(atom: str) -> str:
    words = re.sub(r"[()]", " ", atom).split()
    return "(" + " ".join(words) + ")"


def _read_csv(text: str, path: str) -> list[tuple[str, ...]]:
    rows = csv_rows(text, path)
    numbered = [(i, row) for i, row in enumerate(rows, 1) if any(c.strip() for c in row)]
    if not numbered:
        raise StatesError("no states in this file", path)
    (header_line, header), body = numbered[0], numbered[1:]
    atoms = [_spelled(c) for c in header]
    if any(a == "()" for a in atoms):
        raise StatesError("every column of the header names an atom", path, header_line)
    twice = next((a for k, a in enumerate(atoms) if a in atoms[:k]), None)
    if twice is not None:
        raise StatesError(f"two columns name {twice}", path, header_line)
    states = []
    for number, row in body:
        if len(row) != len(atoms):
            raise StatesError(f"{len(row)} cells, but the header has {len(atoms)} atoms",
                              path, number)
        true = []
        for atom, cell in zip(atoms, row):
            value = cell.strip().casefold()
            if value in TRUE:
                true.append(atom)
            elif value not in FALSE:
                raise StatesError(f"cell '{cell.strip()}' for {atom} is not 1/0 or "
                                  f"true/false", path, number)
        states.append(tuple(sorted(set(true))))
    if not states:
        raise StatesError("a header but no states", path)
    return states


def csv_rows(text: str, path: str) -> list[list[str]]:
    """The rows of CSV text (any line endings), a field longer than `csv.field_size_limit`
    (128 KiB) refused with its line rather than by the csv module's bare error."""
    reader = csv.reader(io.StringIO(text.replace("\r\n", "\n").replace("\r", "\n")))
    try:
        return list(reader)
    except csv.Error as error:
        raise StatesError(f"not CSV: {error}", path, reader.line_num) from None
