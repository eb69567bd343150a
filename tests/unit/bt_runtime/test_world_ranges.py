"""Every number of every bundled world's defaults has the range it physically has: the
numbers are walked from the defaults files themselves (a key added later is walked too),
each set negative in a user's file of that one key, which must be refused with a message
that names the table it is in; the defaults themselves load."""

from __future__ import annotations

import json
import tomllib
from collections.abc import Callable, Iterator
from typing import Any

import pytest

from bt_runtime.mocks import aba, gobot_config, nao_world
from bt_runtime.mocks.imitation import child
from bt_runtime.parameters import Source, WorldError

WORLDS: dict[str, tuple[Callable[[], Source], Callable[..., object]]] = {
    "gobot": (gobot_config.defaults, gobot_config.load_world),
    "nao-prompting": (nao_world.defaults, nao_world.load_world),
    "nao-imitation": (child.defaults, child.load_config),
    "aba": (aba.defaults, aba.load_world),
}
SIGNED = {
    ("gobot", "robot.start", (2,)),  # the robot's heading (rad), in [-2 pi, 2 pi]
    ("nao-imitation", "kinect.shoulder_height", ()),  # above or below the sensor's axis
}
"""The numbers that may be negative: angles and offsets, where the sign is a direction."""

Path = tuple[Any, ...]  # table keys, then indices into lists


def numbers(value: Any, path: Path = ()) -> Iterator[Path]:
    """The path of every number in `value` (booleans are not numbers)."""
    if isinstance(value, dict):
        for key, item in value.items():
            yield from numbers(item, path + (key,))
    elif isinstance(value, list):
        for index, item in enumerate(value):
            yield from numbers(item, path + (index,))
    elif isinstance(value, (int, float)) and not isinstance(value, bool):
        yield path


def replaced(value: Any, path: Path, new: object) -> Any:
    if not path:
        return new
    copy = dict(value) if isinstance(value, dict) else list(value)
    copy[path[0]] = replaced(value[path[0]], path[1:], new)
    return copy


def inline(value: Any) -> str:
    """A value as inline TOML."""
    if isinstance(value, dict):
        return "{" + ", ".join(f"{json.dumps(k)} = {inline(v)}" for k, v in value.items()) + "}"
    if isinstance(value, list):
        return "[" + ", ".join(inline(v) for v in value) + "]"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return json.dumps(value)
    return repr(value)


def cases() -> Iterator[tuple[str, Path]]:
    for world, (defaults, _) in WORLDS.items():
        for path in numbers(tomllib.loads(defaults().text)):
            yield world, path


def split(data: dict[str, Any], path: Path) -> tuple[tuple[str, ...], str, Path]:
    """The table, the key in it and the indices into its value, of a number's path."""
    keys: list[str] = []
    node: Any = data
    for part in path:
        if not isinstance(part, str) or not isinstance(node, dict):
            break
        keys.append(part)
        node = node[part]
    return tuple(keys[:-1]), keys[-1], path[len(keys):]


CASES = list(cases())


def test_the_walk_finds_every_world_s_numbers() -> None:
    counted = {world: sum(1 for w, _ in CASES if w == world) for world in WORLDS}
    assert all(count >= 40 for count in counted.values()), counted
    assert ("gobot", ("robot", "follow_standoff")) in CASES
    assert ("gobot", ("space", "toys", 0, "box", 0)) in CASES


@pytest.mark.parametrize("world", WORLDS)
def test_the_defaults_are_in_range(world: str) -> None:
    defaults, load_world = WORLDS[world]
    load_world(None)
    load_world(defaults().text, "copy.toml")


@pytest.mark.parametrize("world, path", CASES, ids=[f"{w}:{'.'.join(map(str, p))}"
                                                   for w, p in CASES])
def test_a_negative_number_is_refused_unless_its_sign_means_a_direction(world: str,
                                                                       path: Path) -> None:
    defaults, load_world = WORLDS[world]
    data = tomllib.loads(defaults().text)
    table, key, indices = split(data, path)
    old = data
    for part in path:
        old = old[part]
    new = -1 if isinstance(old, int) else -0.5
    value = replaced(data, path, new)
    for part in (*table, key):
        value = value[part]
    text = (f"[{'.'.join(json.dumps(t) for t in table)}]\n" if table else "") + \
        f"{json.dumps(key)} = {inline(value)}\n"
    dotted = ".".join((*table, key))
    if (world, dotted, indices) in SIGNED:
        load_world(text, "w.toml")
        return
    with pytest.raises(WorldError) as caught:
        load_world(text, "w.toml")
    message = str(caught.value)
    assert message.startswith("w.toml:") or "(its defaults)" in message or \
        message.startswith("bt_runtime/"), message
    assert f"'{'.'.join(table)}" in message or f"'{key}" in message, message
