"""The GoBot world's population of children, and pinning one child by text."""

from __future__ import annotations

import numpy as np
import pytest

from bt_runtime.mocks.gobot_config import load_world
from bt_runtime.mocks.gobot_population import (
    CHILD_KEYS,
    child_from_text,
    interpolate,
    parse_child,
    sample_child,
)
from bt_runtime.parameters import WorldError

WORLD = load_world()


def test_the_population_has_the_studys_ages() -> None:
    rng = np.random.default_rng(0)
    ages = np.array([sample_child(WORLD, rng).age for _ in range(3000)])
    assert ages.min() >= 1.6 and ages.max() <= 8.6
    assert abs(ages.mean() - 3.8) < 0.2  # truncation pulls the SD in a little
    assert 1.4 < ages.std() < 2.0


def test_children_differ_and_their_traits_follow_the_sources() -> None:
    rng = np.random.default_rng(1)
    kids = [sample_child(WORLD, rng) for _ in range(200)]
    assert len({k.interest_bubbles for k in kids}) == 200
    for kid in kids:
        assert WORLD.population.speed_min <= kid.speed <= WORLD.population.speed_max
        assert 0 < kid.wariness < 1
    young = [k.speed for k in kids if k.age < 2.2]
    old = [k.speed for k in kids if k.age > 6]
    assert np.mean(young) < np.mean(old)
    assert np.median([k.interest_bubbles for k in kids]) > \
        np.median([k.interest_lights for k in kids])


def test_interpolation_is_flat_beyond_the_table() -> None:
    table = ((1.6, 0.8), (3.5, 1.0))
    assert interpolate(table, 1.0) == 0.8 and interpolate(table, 9.0) == 1.0
    assert interpolate(table, 2.55) == pytest.approx(0.9)


def test_a_child_is_pinned_by_text() -> None:
    a = child_from_text("age=3.5,seed=7", WORLD, np.random.default_rng(1))
    b = child_from_text("age=3.5 seed=7", WORLD, np.random.default_rng(2))
    assert a == b and a.age == 3.5  # its own seed: the run's generator does not matter
    steady = load_world("[population]\nspeed_sd = 0\n")
    assert child_from_text("age=3.5", steady, np.random.default_rng(1)).speed == 1.0
    assert child_from_text("age=6.5", steady, np.random.default_rng(1)).step_length == 0.573
    c = child_from_text("seed=7,interest_bubbles=0", WORLD, np.random.default_rng(1))
    d = child_from_text("seed=7", WORLD, np.random.default_rng(1))
    assert c.interest_bubbles == 0 and c.interest_sounds == d.interest_sounds
    assert c.age == d.age  # pinning one trait leaves the others as drawn
    assert parse_child("") == (None, {})


@pytest.mark.parametrize("text, message", [
    ("agee=3", "--child: error: unknown key 'agee' (keys: seed, age,"),
    ("age", "--child: error: 'age' is not key=value"),
    ("age=old", "--child: error: age=old is not a number"),
    ("seed=1.5", "--child: error: seed=1.5 is not an integer"),
    ("speed=0", "--child: error: speed=0 must be a positive number"),
])
def test_a_bad_child_is_an_error(text: str, message: str) -> None:
    with pytest.raises(WorldError) as error:
        parse_child(text)
    assert str(error.value).startswith(message)


def test_the_child_keys_are_documented_in_the_error() -> None:
    with pytest.raises(WorldError) as error:
        parse_child("x=1")
    assert all(key in str(error.value) for key in CHILD_KEYS)
