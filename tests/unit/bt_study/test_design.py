"""bt_study.design: Williams squares, balanced orders for N participants, sampling, progress."""

from __future__ import annotations

from collections import Counter
from itertools import permutations

import numpy as np
import pytest

from bt_study.design import (
    balanced_orders,
    no_progress,
    plan_study,
    progress_line,
    sample_participants,
    williams_square,
)
from ppddl.errors import BtsynthError

PHASES = ("control", "M-BT", "S-BT")


@pytest.mark.parametrize("k", range(1, 9))
def test_williams_square_is_latin_and_balances_carry_over(k: int) -> None:
    rows = williams_square(k)
    assert len(rows) == (2 * k if k % 2 and k > 1 else k)
    for start in range(0, len(rows), k):
        block = rows[start:start + k]
        assert all(sorted(row) == list(range(k)) for row in block)
        for position in range(k):  # each symbol once in each position of each square
            assert sorted(row[position] for row in block) == list(range(k))
    follows = Counter((row[i], row[i + 1]) for row in rows for i in range(k - 1))
    if k > 1:
        assert set(follows) == {(a, b) for a in range(k) for b in range(k) if a != b}
        assert len(set(follows.values())) == 1


def test_three_conditions_give_every_order() -> None:
    orders = balanced_orders(PHASES, 6)
    assert sorted(orders) == sorted(permutations(PHASES))


@pytest.mark.parametrize("seed", range(20))
def test_eleven_children_as_documented(seed: int) -> None:
    orders = balanced_orders(PHASES, 11, np.random.default_rng(seed))
    counts = Counter(orders)
    assert set(counts) == set(permutations(PHASES))
    assert sorted(counts.values()) == [1, 2, 2, 2, 2, 2]
    for position in range(3):
        assert sorted(Counter(o[position] for o in orders).values()) == [3, 4, 4]
    for start in (0, 3, 6):  # participants 1–3, 4–6, 7–9: complete Latin squares
        block = orders[start:start + 3]
        assert all(len({o[p] for o in block}) == 3 for p in range(3))
    assert orders[0:3] == orders[6:9]


def test_orders_are_deterministic_and_depend_on_the_seed() -> None:
    def draw(seed: int) -> tuple[tuple[str, ...], ...]:
        return balanced_orders(PHASES, 11, np.random.default_rng(seed))

    assert draw(3) == draw(3)
    assert len({draw(seed) for seed in range(10)}) > 3
    assert balanced_orders(PHASES, 3) == (PHASES, ("M-BT", "S-BT", "control"),
                                          ("S-BT", "control", "M-BT"))


def test_four_conditions_cycle_a_williams_square() -> None:
    names = ("control", "M-BT", "S-BT", "LIDAR")
    orders = balanced_orders(names, 11, np.random.default_rng(0))
    assert len(set(orders)) == 4
    assert sorted(Counter(orders).values()) == [2, 3, 3, 3]
    for position in range(4):
        assert set(Counter(o[position] for o in orders[:8]).values()) == {2}


@pytest.mark.parametrize(("conditions", "n", "message"), [
    ((), 3, "at least one condition"),
    (("a", "a"), 3, "distinct"),
    (("a", "b"), 0, "at least one participant"),
])
def test_bad_designs_are_clear_errors(conditions: tuple[str, ...], n: int, message: str) -> None:
    with pytest.raises(BtsynthError, match=message):
        balanced_orders(conditions, n)


def test_participant_i_does_not_depend_on_what_others_drew() -> None:
    def first(rng: np.random.Generator) -> float:
        return float(rng.random())

    def first_then_more(rng: np.random.Generator) -> float:
        value = float(rng.random())
        rng.random(1 + int(value * 100))  # a varying number of further draws
        return value

    a = sample_participants(first, 11, np.random.default_rng(5))
    assert sample_participants(first_then_more, 11, np.random.default_rng(5)) == a
    assert sample_participants(first, 20, np.random.default_rng(5))[:11] == a
    assert len(set(a)) == 11


def test_plan_study_is_seeded_and_leaves_the_generator_alone() -> None:
    def child(rng: np.random.Generator) -> dict[str, float]:
        return {"age": round(float(rng.uniform(1.6, 8.6)), 2)}

    rng = np.random.default_rng(42)
    plan = plan_study(PHASES, 11, rng, child)
    assert rng.random() == np.random.default_rng(42).random()
    again = plan_study(PHASES, 11, np.random.default_rng(42), child)
    assert plan == again
    other = plan_study(PHASES, 11, np.random.default_rng(43), child)
    assert [a.participant for a in other.assignments] != [a.participant
                                                          for a in plan.assignments]
    assert [a.id for a in plan.assignments] == [f"P{i:02d}" for i in range(1, 12)]
    assert plan.conditions == PHASES
    assert sorted(Counter(a.order for a in plan.assignments).values()) == [1, 2, 2, 2, 2, 2]
    assert plan_study(PHASES, 120, np.random.default_rng(1), child).assignments[-1].id == "P120"


def test_progress_lines() -> None:
    assert progress_line(0, 33, "start") == "0/33 start"
    assert progress_line(12, 33, "P04 S-BT", width=10) == "[####······] 12/33 P04 S-BT"
    assert progress_line(33, 33, "", width=4) == "[####] 33/33"
    assert no_progress(1, 2, "x") is None
