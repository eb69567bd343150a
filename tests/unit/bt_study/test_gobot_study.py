"""The simulated GoBot study: seeds, orders, sessions back to back, results.json's shape and
tests, the S-BT compiled when the study runs.  Small studies (2-3 children, 20 s phases)."""

from __future__ import annotations

import json
from collections import Counter
from itertools import permutations
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from bt_runtime.engine import LoadError
from bt_runtime.mocks.gobot import simulate_gobot
from bt_runtime.mocks.gobot_config import load_world
from bt_runtime.mocks.gobot_population import sample_child
from bt_runtime.spec import from_xml, to_xml
from bt_study.errors import StudyError
from bt_study.gobot import MEASURES, PAPER_CONDITIONS, results_json, run_study
from bt_study.gobot_report import files
from bt_study.stats import analyse
from bt_study.within import Condition
from bt_synth import pipeline
from btsynth.cli.files import Files
from ppddl.resolve import Library

ROOT = Path(__file__).resolve().parents[3]
WORLD = load_world()


def condition(name: str, path: str) -> Condition:
    tree = from_xml((ROOT / path).read_text(), path)
    return Condition(name, tree, path, tree.counts()["total"])


PAPER = [Condition("control", None, "inactive"), condition("M-BT", "domains/gobot_manual.xml"),
         condition("S-BT", "docs/gobot.xml")]
WITH_LIDAR = PAPER + [condition("LIDAR", "domains/gobot_lidar.xml")]


def small(seed: int, n: int = 2, conditions: list[Condition] = WITH_LIDAR,
          seconds: float = 20.0) -> dict[str, bytes]:
    return files(run_study(conditions, WORLD, participants=n, seconds=seconds, seed=seed))


def results(seed: int, n: int = 2, conditions: list[Condition] = WITH_LIDAR,
            seconds: float = 20.0) -> dict[str, Any]:
    """results.json's data (as read back from its text), without drawing the figure."""
    run = run_study(conditions, WORLD, participants=n, seconds=seconds, seed=seed)
    return json.loads(results_json(run.as_json()))  # type: ignore[no-any-return]


@pytest.fixture(scope="module")
def three() -> dict[str, Any]:
    return results(5, n=3)


def test_the_same_seed_gives_the_same_files_byte_for_byte() -> None:
    first, again = small(7), small(7)
    assert sorted(first) == ["fig9.png", "fig9.svg", "report.md", "results.json"]
    for name in first:
        assert first[name] == again[name], name


def test_different_seeds_give_different_children() -> None:
    a, b = (results(seed) for seed in (1, 2))
    assert [p["child"] for p in a["participants"]] != [p["child"] for p in b["participants"]]
    assert a["participants"][0]["phases"] != b["participants"][0]["phases"]


def orders(conditions: list[Condition], n: int, seed: int) -> list[tuple[str, ...]]:
    run = run_study(conditions, WORLD, participants=n, seconds=0.2, seed=seed)
    return [p.order for p in run.participants]


def test_orders_come_from_a_latin_square_over_the_papers_three_conditions() -> None:
    found = orders(PAPER, 11, 3)
    assert set(found) == set(permutations(PAPER_CONDITIONS))  # every order at least once
    for position in range(3):
        tally = Counter(order[position] for order in found)
        assert sorted(tally.values()) == [3, 4, 4]  # as balanced as 11 children allow
    assert orders(PAPER, 11, 3) == found


def test_the_lidar_baseline_is_counterbalanced_never_always_last() -> None:
    found = orders(WITH_LIDAR, 12, 5)
    for position in range(4):  # a Williams square of 4: each condition once per position
        assert Counter(order[position] for order in found) == Counter(
            {c: 3 for c in (*PAPER_CONDITIONS, "LIDAR")}), position
    follows = Counter((a, b) for order in found for a, b in zip(order, order[1:]))
    assert len(follows) == 12 and set(follows.values()) == {3}  # carry-over balanced


def test_adding_participants_changes_none_of_the_first() -> None:
    two = results(4, n=2, conditions=PAPER)
    three = results(4, n=3, conditions=PAPER)
    assert [p["child"] for p in three["participants"][:2]] == \
        [p["child"] for p in two["participants"]]


def test_results_json_has_the_issues_shape(three: dict[str, Any]) -> None:
    participants = three["participants"]
    assert isinstance(participants, list) and len(participants) == 3
    for p in participants:
        assert {"id", "age", "order", "phases"} <= set(p)
        assert sorted(p["order"]) == sorted([*PAPER_CONDITIONS, "LIDAR"])
        assert set(p["phases"]) == set(p["order"])
        for measures in p["phases"].values():
            assert set(measures) == set(MEASURES)
    tests = three["tests"]
    assert isinstance(tests, dict) and set(tests) == set(MEASURES)
    for test in tests.values():
        assert {"F", "df", "p", "eta2", "partial_eta2", "tukey"} <= set(test)
        assert test["df"] == [2, 4]
        assert [(t["a"], t["b"]) for t in test["tukey"]] == \
            [("control", "M-BT"), ("control", "S-BT"), ("M-BT", "S-BT")]
        assert all({"a", "b", "diff", "p"} <= set(t) for t in test["tukey"])
        assert "sphericity" in test and "p_gg" in test
    assert set(three["beside"]) == {"LIDAR"}
    assert three["study"]["analysed"] == list(PAPER_CONDITIONS)


def test_the_tests_are_bt_study_stats_on_the_per_participant_numbers(
        three: dict[str, Any]) -> None:
    participants = three["participants"]
    assert isinstance(participants, list)
    for measure in MEASURES:
        data = {c: [p["phases"][c][measure] for p in participants] for c in PAPER_CONDITIONS}
        expected = analyse(data, PAPER_CONDITIONS).as_json()
        stored = three["tests"][measure]
        for key in ("F", "p", "eta2", "partial_eta2"):
            assert stored[key] == pytest.approx(expected[key], rel=1e-9, abs=1e-12), key
        for got, want in zip(stored["tukey"], expected["tukey"], strict=True):
            assert (got["a"], got["b"]) == (want["a"], want["b"])
            assert (got["diff"], got["p"]) == pytest.approx((want["diff"], want["p"]))
        counts = three["counts"][measure]
        if measure == "mean_distance":
            closer = sum(m < c for m, c in zip(data["S-BT"], data["control"]))
            assert counts["S-BT"]["count"] == closer and counts["S-BT"]["relation"] == "<"


def test_two_children_give_no_anova_but_say_why() -> None:
    for test in results(3, n=2)["tests"].values():
        assert test["F"] is None and test["df"] == [2, 2]
        assert "at least 3 participants" in test["note"]


def test_each_phase_starts_where_the_last_left_robot_and_child() -> None:
    rng = np.random.default_rng(9)
    child = sample_child(WORLD, rng)
    first = simulate_gobot(PAPER[1].tree, WORLD, child, rng, seconds=15.0)
    assert first.end is not None
    second = simulate_gobot(None, WORLD, child, rng, seconds=5.0, carry=first.end)
    state = second.steps[0].state or {}
    robot, kid = state["robot"], state["child"]
    assert isinstance(robot, dict) and isinstance(kid, dict)
    assert (robot["x"], robot["y"], robot["theta"]) == pytest.approx(first.end.robot, abs=1e-6)
    assert (kid["x"], kid["y"]) == pytest.approx(first.end.child, abs=1e-6)
    assert first.end.robot[:2] != pytest.approx(WORLD.robot.start[:2], abs=1e-3)  # it moved
    # and a fresh phase starts at the world's start
    fresh = run_study(PAPER, WORLD, participants=1, seconds=10.0, hz=10.0, seed=2,
                      fresh=True).participants
    carried = run_study(PAPER, WORLD, participants=1, seconds=10.0, hz=10.0,
                        seed=2).participants
    first_phase = carried[0].order[0]
    assert fresh[0].phases[first_phase] == carried[0].phases[first_phase]
    assert [fresh[0].phases[c] for c in carried[0].order[1:]] != \
        [carried[0].phases[c] for c in carried[0].order[1:]]


def test_the_study_refuses_conditions_it_cannot_run() -> None:
    def study(conditions: list[Condition], n: int = 1) -> object:
        return run_study(conditions, WORLD, participants=n, seconds=1, hz=10, seed=0)

    with pytest.raises(StudyError, match="first conditions are control, M-BT, S-BT"):
        study(PAPER[1:])
    with pytest.raises(StudyError, match="distinct"):
        study(PAPER + [PAPER[1]])
    bad = from_xml('<root BTCPP_format="4" main_tree_to_execute="T"><BehaviorTree ID="T">'
                   '<Dance name="(dance)"/></BehaviorTree><TreeNodesModel><Action ID="Dance"/>'
                   '</TreeNodesModel></root>', "bad.xml")
    with pytest.raises(LoadError, match=r"leaf 'Dance' \('\(dance\)'\) is not registered"):
        study(PAPER + [Condition("mine", bad, "bad.xml")])
    with pytest.raises(StudyError, match="at least one participant"):
        study(PAPER, 0)


def test_the_synthesized_tree_is_the_one_in_docs() -> None:
    library = Library(Files())
    model = library.model(str(ROOT / "domains/gobot.ppddl"), None)
    synthesis = pipeline.run(model.domain, model.problem).synthesis
    assert synthesis is not None
    assert to_xml(synthesis.tree) == (ROOT / "docs/gobot.xml").read_text()
