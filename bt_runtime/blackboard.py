"""The blackboard, and the values it holds, as BehaviorTree.CPP 4.8 keeps them.

A value is BT.CPP's `BT::Any`: every integer (bool and enums included) is stored as a
64-bit signed integer, except `unsigned long`; floating point as `double`; text as a
string; anything else (a loop's queue) as an object.  The value remembers the C++ type it
was made from, and converts to another type only where BT.CPP's `Any::cast` does: an
integer to a double when it is exact, a double to an integer when it has no fraction, a
number to bool only when it is 0 or 1 (a double: when it is not negative), a string to a
number by `std::stol` or `std::stod`, a number to a string by `std::to_string`.  A failed conversion
raises `Conversion` with BT.CPP's message.

A `Blackboard` is BT.CPP's: entries by key, each with a declared type (or "any type"),
a value and a sequence number that grows with every write; a SubTree's blackboard has a
parent, a remapping of its keys to the parent's, and optionally `_autoremap` (every key
not found locally is the parent's, except private `_keys`); `@key` is the root's entry.
References: BehaviorTree.CPP 4.8, `safe_any.hpp`, `convert_impl.hpp`, `blackboard.h`,
`basic_types.cpp`; the documentation's "Blackboard and ports" and "Remapping ports"."""

from __future__ import annotations

import math
import re
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field

# C++ types by the name BT.CPP's demangler gives them.  Integers: (bits, signed).
INTEGERS = {"bool": (1, False), "int": (32, True), "unsigned int": (32, False),
            "long": (64, True), "unsigned long": (64, False)}
DOUBLE, STRING, STATUS = "double", "std::string", "BT::NodeStatus"
ANY_TYPE = "BT::AnyTypeAllowed"  # an entry or port of no declared type
ANY = "BT::Any"  # a port declared as `Any`: not strongly typed either
STATUSES = ("IDLE", "RUNNING", "SUCCESS", "FAILURE", "SKIPPED")


class Conversion(Exception):
    """A value that cannot become the type asked for; `str()` is BT.CPP's message."""


def queue_type(element: str) -> str:
    """The type of a loop's queue of `element`s (`SharedQueue<T>`)."""
    return f"SharedQueue<{element}>"


@dataclass(frozen=True, slots=True)
class Any:
    """BT.CPP's `Any`: how the value is stored, the C++ type it came from, the value.

    `stored` is "int" (int64), "uint" (uint64), "double", "string", "object", or None for an
    empty value.  A queue is stored as an object holding a Python list, which loops pop in
    place, as BT.CPP's shared deque."""

    stored: str | None
    type: str
    value: object = None

    @property
    def empty(self) -> bool:
        return self.stored is None

    @property
    def is_number(self) -> bool:
        return self.stored in ("int", "uint", "double")

    @property
    def is_string(self) -> bool:
        return self.stored == "string"

    def cast(self, target: str) -> object:
        """This value as a `target` (a C++ type name), as `Any::cast<T>()`."""
        if self.stored is None:
            raise Conversion("Any::cast failed because it is empty")
        if target == _stored_type(self):
            return self.value
        if target == STATUS:
            if self.is_number:
                number = self._convert("int")
                assert isinstance(number, int)
                return _status(number)
            if self.is_string:
                parsed = _stol(str(self.value), "long")
                if parsed is not None:
                    return _status(parsed)
            raise Conversion("Any::cast failed to cast to enum type")
        if self.is_string and (target in INTEGERS and target != "bool" or target == DOUBLE):
            parsed_number = (stod(str(self.value)) if target == DOUBLE
                             else _stol(str(self.value), target))
            if parsed_number is None:
                raise Conversion("Any failed string to number conversion")
            return parsed_number
        return self._convert(target)

    def _convert(self, target: str) -> object:
        if target == STRING:
            if self.stored == "string":
                return self.value
            if self.stored in ("int", "uint"):
                return str(self.value)
            if self.stored == "double":
                assert isinstance(self.value, float)
                return to_string(self.value)
            raise self._no_conversion(target)
        if target in INTEGERS or target == DOUBLE:
            if not self.is_number:
                raise self._no_conversion(target)
            assert isinstance(self.value, (int, float))
            source = {"int": "long", "uint": "unsigned long", "double": DOUBLE}[str(self.stored)]
            return convert_number(self.value, source, target)
        raise self._no_conversion(target)

    def _no_conversion(self, target: str) -> Conversion:
        return Conversion(f"[Any::convert]: no known safe conversion between [{self.type}] "
                          f"and [{target}]")

    def copy_into(self, destination: Any) -> Any:
        """`Any::copyInto`: this value converted to the way `destination` is stored."""
        if destination.stored is None:
            return self
        if self.stored == destination.stored or (self.is_string and destination.is_string):
            return Any(destination.stored, destination.type, self.value)
        if self.is_number and destination.is_number:
            target = {"int": "long", "uint": "unsigned long", "double": DOUBLE}[
                str(destination.stored)]
            return Any(destination.stored, destination.type, self.cast(target))
        raise Conversion("Any::copyInto fails")


def of(value: object, type: str | None = None) -> Any:
    """A value made from a Python one, as `Any(T(value))` with T = `type` (by default:
    bool, long, double or std::string after the Python type)."""
    if type is None:
        type = ("bool" if isinstance(value, bool) else "long" if isinstance(value, int)
                else DOUBLE if isinstance(value, float) else STRING if isinstance(value, str)
                else "object")
    if type == "unsigned long":
        assert isinstance(value, int)
        return Any("uint", type, value)
    if type in INTEGERS or type == STATUS:
        assert isinstance(value, (int, bool))
        return Any("int", type, int(value))
    if type == DOUBLE:
        assert isinstance(value, (int, float))
        return Any("double", type, float(value))
    if type == STRING:
        return Any("string", type, str(value))
    return Any("object", type, value)


def empty(type: str = "nullptr") -> Any:
    """An empty value that remembers its type (BT.CPP's `Any(type_index)`)."""
    return Any(None, type)


def _stored_type(value: Any) -> str:
    return {"int": "long", "uint": "unsigned long", "double": DOUBLE, "string": STRING}.get(
        str(value.stored), value.type)


def _status(number: int) -> int:
    return number  # BT.CPP's static_cast<NodeStatus>: any integer is accepted


def to_string(value: float) -> str:
    """`std::to_string(double)`: six decimals, C's spelling of infinities and NaNs."""
    if math.isnan(value):
        return "-nan" if math.copysign(1.0, value) < 0 else "nan"
    if math.isinf(value):
        return "inf" if value > 0 else "-inf"
    return f"{value:f}"


def _limits(target: str) -> tuple[int, int]:
    bits, signed = INTEGERS[target]
    if target == "bool":
        return 0, 1
    return (-(1 << (bits - 1)), (1 << (bits - 1)) - 1) if signed else (0, (1 << bits) - 1)


def convert_number(value: int | float, source: str, target: str) -> int | float:
    """BT.CPP's `convertNumber<SRC, DST>`: the checks it makes, with its messages."""
    source_signed = source == DOUBLE or INTEGERS[source][1]
    target_signed = target == DOUBLE or INTEGERS[target][1]
    if source_signed and not target_signed and value < 0:
        raise Conversion("Value is negative and can't be converted to unsigned")
    if source == target:
        return value
    if source in INTEGERS and target in INTEGERS:
        assert isinstance(value, int)
        source_bits, target_bits = INTEGERS[source][0], INTEGERS[target][0]
        low, high = _limits(target)
        if source_bits == target_bits and not source_signed and target_signed:
            if value > high:
                raise Conversion("Value outside the max numerical limit.")
        elif source_bits > target_bits:
            if source_signed:
                if target == "bool" and value not in (0, 1):
                    raise Conversion("Implicit casting to bool is not allowed")
                if value < low:
                    raise Conversion("Value outside the lovest numerical limit.")
            if value > high:
                raise Conversion("Value outside the max numerical limit.")
        return _wrap(value, target)
    if target == "bool":  # a double: any value that is not negative
        return int(value != 0)
    if source in INTEGERS:  # an integer to a double
        if abs(int(value)) > (1 << 53) - 1:
            raise Conversion("Loss of precision when converting a large integer number to "
                             f"floating point:{value}")
        return float(value)
    low, high = _limits(target)  # a double to an integer
    assert isinstance(value, float)
    if math.isnan(value) or value > high or value < low or value != round(value):
        raise Conversion("Invalid floating point to integer conversion")
    return int(value)


def _wrap(value: int, target: str) -> int:
    """A C++ `static_cast` between integer types."""
    bits, signed = INTEGERS[target]
    if target == "bool":
        return int(value != 0)
    value &= (1 << bits) - 1
    return value - (1 << bits) if signed and value >> (bits - 1) else value


_INT = re.compile(r"-?[0-9]+")  # std::from_chars
_SPACE = "[ \t\n\v\f\r]*"
_STOL = re.compile(_SPACE + r"[-+]?[0-9]+")
_STOD = re.compile(_SPACE + r"[-+]?(?:0[xX](?:[0-9a-fA-F]+\.?[0-9a-fA-F]*|\.[0-9a-fA-F]+)"
                   r"(?:[pP][-+]?[0-9]+)?|(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][-+]?[0-9]+)?|"
                   r"inf(?:inity)?|nan(?:\([0-9A-Za-z_]*\))?)", re.IGNORECASE)


def _stol(text: str, target: str) -> int | None:
    """`std::stol` (leading space and sign, digits, the rest ignored), then BT.CPP's
    range checks into `target`; None where BT.CPP fails."""
    match = _STOL.match(text)
    if match is None:
        return None
    number = int(match.group())
    low, high = _limits("long")
    if not low <= number <= high:
        return None
    try:
        result = convert_number(number, "long", target)
    except Conversion:
        return None
    assert isinstance(result, int)
    return result


def stoi(text: str) -> int | None:
    """`std::stoi`: as `std::stol`, into an `int`; None where it throws."""
    match = _STOL.match(text)
    if match is None:
        return None
    value = int(match.group())
    return value if -(1 << 31) <= value < (1 << 31) else None


def stod(text: str) -> float | None:
    """`std::stod`: leading space, a sign, a decimal or hexadecimal number, infinity or
    NaN, the rest ignored; None where it throws (nothing read, or out of range)."""
    match = _STOD.match(text)
    if match is None:
        return None
    body = match.group().strip(" \t\n\v\f\r")
    sign = -1.0 if body.startswith("-") else 1.0
    digits = body.lstrip("+-")
    if digits[:2].lower() == "0x":
        number = sign * float.fromhex(digits if "p" in digits.lower() else digits + "p0")
    elif digits[:1].lower() == "n":
        return math.copysign(math.nan, sign)
    else:
        number = sign * float(digits)
    if math.isinf(number) and "inf" not in digits.lower():
        return None  # out of range
    return number


# ---------------------------------------------------------------- strings to values


def from_string(text: str, target: str) -> object:
    """BT.CPP's `convertFromString<T>`, which reads port literals; raises `Conversion`."""
    if target in (STRING, ANY_TYPE, ANY):
        return text
    if target == "bool":
        if text in ("1", "true", "TRUE", "True"):
            return 1
        if text in ("0", "false", "FALSE", "False"):
            return 0
        raise Conversion("convertFromString(): invalid bool conversion")
    if target in INTEGERS:
        match = _INT.match(text)
        if match is None or (target == "unsigned long" and match.group().startswith("-")):
            raise Conversion(f"Can't convert string [{text}] to integer")
        number = int(match.group())
        low, high = _limits("long" if target != "unsigned long" else target)
        if not low <= number <= high:
            raise Conversion(f"Can't convert string [{text}] to integer")
        low, high = _limits(target)
        if not low <= number <= high:
            raise Conversion(f"Value out of bound when converting [{text}] to integer")
        return number
    if target == DOUBLE:
        real = stod(text)
        if real is None:
            raise Conversion("stod")
        return real
    if target == STATUS:
        if text in STATUSES:
            return STATUSES.index(text)
        raise Conversion(f"Cannot convert this to NodeStatus: {text}")
    if target.startswith("SharedQueue<"):
        element = target[len("SharedQueue<"):-1]
        parts = text.split(";")
        if parts and parts[-1] == "":
            parts.pop()  # BT.CPP's splitString drops what follows a last `;`
        return [from_string(part, element) for part in parts]
    raise Conversion(f"no converter from string to [{target}]")


def parse(text: str, target: str) -> Any:
    """A port literal read as a `target`, as a value (`convertFromString` then `Any(T)`)."""
    return of(from_string(text, target), target if target not in (ANY_TYPE, ANY) else STRING)


# ---------------------------------------------------------------- entries


@dataclass(frozen=True, slots=True)
class TypeInfo:
    """The declared type of an entry or port (BT.CPP's `TypeInfo`)."""

    type: str = ANY_TYPE

    @property
    def strongly_typed(self) -> bool:
        return self.type not in (ANY_TYPE, ANY)

    def converter(self) -> Callable[[str], Any] | None:
        """How a string becomes a value of this type (BT.CPP's string converter): none for
        "any type"; one that always fails for `BT::Any`, as BT.CPP's has no
        `convertFromString<Any>`."""
        if self.type == ANY_TYPE:
            return None
        if self.type == ANY:
            return _no_converter
        known = self.type in INTEGERS or self.type in (DOUBLE, STRING, STATUS) or \
            self.type.startswith("SharedQueue<")
        return (lambda text: parse(text, self.type)) if known else None


def _no_converter(text: str) -> Any:
    raise Conversion("You didn't implement the template specialization of convertFromString "
                     "for this type: BT::Any")


@dataclass(slots=True)
class Entry:
    """A blackboard entry: its declared type, value and sequence number (mutable, as the
    blackboard is runtime state)."""

    info: TypeInfo
    value: Any
    sequence: int = 0


class BlackboardError(Exception):
    """A blackboard operation BT.CPP refuses; `str()` is its message."""


@dataclass(eq=False)
class Blackboard:
    """BT.CPP's `Blackboard`: local entries, a parent, a remapping into it, `_autoremap`."""

    parent: Blackboard | None = None
    autoremap: bool = False
    storage: dict[str, Entry] = field(default_factory=dict)
    remapping: dict[str, str] = field(default_factory=dict)  # internal key → parent key

    def root(self) -> Blackboard:
        board = self
        while board.parent is not None:
            board = board.parent
        return board

    def entry(self, key: str) -> Entry | None:
        """`getEntry`: local, else remapped to the parent, else autoremapped."""
        if key.startswith("@"):
            return self.root().entry(key[1:])
        found = self.storage.get(key)
        if found is not None:
            return found
        if self.parent is not None:
            if key in self.remapping:
                return self.parent.entry(self.remapping[key])
            if self.autoremap and not key.startswith("_"):
                return self.parent.entry(key)
        return None

    def create(self, key: str, info: TypeInfo) -> Entry:
        """`createEntry`: find or make the entry `key` would resolve to."""
        if key.startswith("@"):
            if "@" in key[1:]:
                raise BlackboardError("Character '@' used multiple times in the key")
            return self.root()._create(key[1:], info)
        return self._create(key, info)

    def _create(self, key: str, info: TypeInfo) -> Entry:
        found = self.storage.get(key)
        if found is not None:
            previous = found.info
            if previous.type != info.type and previous.strongly_typed and info.strongly_typed:
                raise BlackboardError(
                    f"Blackboard entry [{key}]: once declared, the type of a port shall not "
                    f"change. Previously declared type [{previous.type}], current type "
                    f"[{info.type}]")
            return found
        if key in self.remapping:
            if self.parent is None:
                raise BlackboardError("Missing parent blackboard")
            return self.parent._create(self.remapping[key], info)
        if self.autoremap and not key.startswith("_"):
            if self.parent is None:
                raise BlackboardError("Missing parent blackboard")
            return self.parent._create(key, info)
        entry = Entry(info, empty(info.type))
        self.storage[key] = entry
        return entry

    def set(self, key: str, value: Any, declared: str) -> None:
        """`Blackboard::set<T>(key, value)` with T = `declared` (`BT::Any` for a value
        passed through as it is)."""
        if key.startswith("@"):
            self.root().set(key[1:], value, declared)
            return
        found = self.storage.get(key)
        if found is None:
            info = TypeInfo() if declared == STRING else TypeInfo(value.type)
            entry = self.create(key, info)
            entry.value = value
            entry.sequence += 1
            return
        if not found.info.strongly_typed:
            found.info = TypeInfo(declared)
            found.value = value
            found.sequence += 1
            return
        previous = found.info.type
        if previous != declared and previous != value.type:
            mismatching = True
            if declared == STRING and value.is_string:
                converter = found.info.converter()
                if converter is not None:
                    try:
                        value = converter(str(value.value))
                        mismatching = False
                    except Conversion:
                        pass
            if mismatching and (declared in INTEGERS or declared == DOUBLE):
                mismatching = not _safe_cast(previous, value)
            if mismatching:
                raise BlackboardError(
                    f"Blackboard::set({key}): once declared, the type of a port shall not "
                    f"change. Previously declared type [{previous}], current type "
                    f"[{declared}]")
        found.value = value if declared == ANY else value.copy_into(found.value)
        found.sequence += 1

    def unset(self, key: str) -> None:
        """`Blackboard::unset`: remove a local entry (a remapped one stays)."""
        self.storage.pop(key, None)

    def keys(self) -> Iterator[str]:
        """The local keys, sorted (BT.CPP's `getKeys` lists them in no stated order)."""
        return iter(sorted(self.storage))


def _safe_cast(previous: str, value: Any) -> bool:
    """BT.CPP's `isCastingSafe`: the number fits the declared integer or double exactly."""
    if not value.is_number or not (previous in INTEGERS or previous == DOUBLE):
        return False
    number = value.value
    assert isinstance(number, (int, float))
    if previous == DOUBLE:
        return float(number) == number
    if previous == "bool":
        return False
    low, high = _limits(previous)
    return low <= number <= high and int(number) == number
