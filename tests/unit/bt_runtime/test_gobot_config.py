"""The GoBot world's config file: its defaults, their sources, overrides and errors."""

from __future__ import annotations

import re
import tomllib
from dataclasses import fields

import pytest

from bt_runtime.mocks.gobot_config import default_world_text, load_world
from bt_runtime.parameters import WorldError

WORLD = load_world()


def test_the_defaults_are_the_papers_and_the_kobukis_figures() -> None:
    assert (WORLD.sensing.dsi, WORLD.sensing.sp, WORLD.sensing.motion_floor) == \
        (0.91, 1.83, 0.02)
    assert (WORLD.measures.min_change, WORLD.measures.max_change) == (0.02, 0.15)
    assert (WORLD.lidar.hz, WORLD.lidar.stop_distance, WORLD.tracking.hz) == (10, 0.15, 10)
    assert (WORLD.robot.max_linear, WORLD.robot.max_angular) == (0.7, 180.0)
    assert WORLD.space.mat == 0.61
    assert (WORLD.population.age_min, WORLD.population.age_max) == (1.6, 8.6)


def test_every_parameter_is_documented_in_the_file() -> None:
    # Each key sits in a block of keys under a comment: no number without a word about
    # where it is from (the toys' boxes are documented once, above the first).
    lines = default_world_text().splitlines()
    table = ""
    for number, line in enumerate(lines):
        if line.startswith("["):
            table = line
        if re.match(r"[a-z_-]+\s*=", line) and table != "[[space.toys]]":
            above = number - 1
            while above >= 0 and re.match(r"[a-z_-]+\s*=", lines[above]):
                above -= 1
            assert above >= 0 and lines[above].startswith("#"), f"line {number + 1}: {line}"


def test_a_partial_override_merges_over_the_defaults() -> None:
    world = load_world("[robot]\nfollow_speed = 0.5\n\n[population]\nspeed_sd = 0\n")
    assert world.robot.follow_speed == 0.5 and world.population.speed_sd == 0.0
    assert world.robot.max_linear == 0.7 and world.sensing == WORLD.sensing
    toys = load_world('[[space.toys]]\nname = "tunnel"\nbox = [1.0, 1.0, 1.5, 1.2]\n')
    assert [t.name for t in toys.space.toys] == ["tunnel"]  # a list is replaced whole


@pytest.mark.parametrize("text, message", [
    ("[robot]\nfollow_sped = 0.5\n", "w.toml:2: error: unknown key 'robot.follow_sped'"),
    ("[lidar]\nhz = 10\n\n[sensors]\nx = 1\n", "w.toml:4: error: unknown key 'sensors'"),
    ("[sensing]\ndsi = \"near\"\n", "w.toml:2: error: 'sensing.dsi' must be a number"),
    ("[robot]\nstart = [1.0, 2.0]\n", "w.toml:2: error: 'robot.start' must be 3 numbers"),
    ("[space]\nmats_x = 7.5\n", "w.toml:2: error: 'space.mats_x' must be an integer"),
    ("[sensing]\ndsi = 2.0\n", "w.toml:2: error: 'sensing.dsi' must be positive and below"),
    ("[robot]\nfollow_speed = 0.9\n", "w.toml:2: error: 'robot.follow_speed' must lie in"),
    ("[robot]\nstart = [0.6, 0.6, 0.0]\n", "w.toml:2: error: 'robot.start' puts the robot "
                                           "inside toy 'block table'"),
    ("[durations]\nbubbles = 0\n", "w.toml:2: error: 'durations.bubbles' must be positive"),
    ("[durations]\nbubbels = 1\n", "w.toml:2: error: unknown key 'durations.bubbels'"),
    ("[[space.toys]]\nname = \"x\"\nbox = [1, 2, 3]\n", "w.toml:3: error: 'space.toys.box'"),
    ("[robot\n", "w.toml:1: error: not TOML"),
])
def test_a_bad_world_file_is_a_located_error(text: str, message: str) -> None:
    with pytest.raises(WorldError) as error:
        load_world(text, "w.toml")
    assert str(error.value).startswith(message)


def test_the_dataclasses_and_the_file_hold_the_same_keys() -> None:
    data = tomllib.loads(default_world_text())
    for table, part in (("robot", WORLD.robot), ("lidar", WORLD.lidar),
                        ("population", WORLD.population), ("sensing", WORLD.sensing)):
        assert set(data[table]) == {f.name for f in fields(part)}
