"""The GoBot loop: the sessions are the study's, more sessions only add data, the fitted
files differ from the model only in numbers, the random robot takes every action, the
held-out children see the same streams, results.json's shape, byte-identical outputs.
Tiny loops (1-2 sessions, 20 s phases, 3 held-out children)."""

from __future__ import annotations

import json
import re
from collections import Counter
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from bt_runtime.mocks.gobot_config import load_world
from bt_runtime.mocks.gobot_population import sample_child
from bt_runtime.spec import from_xml
from bt_study.errors import StudyError
from bt_study.gobot import results_json, run_study
from bt_study.gobot_loop import (
    EXPLORED,
    STUDY_LIMIT,
    LoopRun,
    Sample,
    Settings,
    decisions,
    held_out,
    markov,
    random_robot,
    record_sessions,
    refit,
    run_loop,
    run_random,
    short,
)
from bt_study.gobot_loop_report import files
from bt_study.models import Compiler, Model
from bt_study.within import Condition
from bt_synth import fit as fitting
from bt_synth.errors import ModelError

ROOT = Path(__file__).resolve().parents[3]
WORLD = load_world()
DOMAIN = "domains/gobot.ppddl"
TEXT = (ROOT / DOMAIN).read_text()
MANUAL = from_xml((ROOT / "domains/gobot_manual.xml").read_text(), "domains/gobot_manual.xml")
TINY = Settings(sessions=(1, 2), seed=3, seconds=20.0, children=3, world_sessions=2,
                explore_phases=3)
NUMBER = re.compile(r"(?<![\w.-])\d+(?:\.\d+)?(?:/\d+)?(?![\w.])")


@pytest.fixture(scope="module")
def written() -> Model:
    return Compiler(TEXT, DOMAIN).written()


@pytest.fixture(scope="module")
def tiny(written: Model) -> LoopRun:
    return run_loop(written, MANUAL, WORLD, TINY, DOMAIN)


@pytest.fixture(scope="module")
def results(tiny: LoopRun) -> dict[str, Any]:
    data: dict[str, Any] = json.loads(results_json(tiny.results.as_json()))
    return data


def trees(written: Model) -> dict[str, Any]:
    return {"control": None, "M-BT": MANUAL, "S-BT": written.tree}


def test_the_sessions_are_the_studys_phase_for_phase(written: Model) -> None:
    mine = record_sessions(trees(written), WORLD, 2, np.random.default_rng(4), 20.0, 10.0,
                           lambda label: None)
    conditions = [Condition("control", None), Condition("M-BT", MANUAL),
                  Condition("S-BT", written.tree)]
    theirs = run_study(conditions, WORLD, participants=2, seconds=20.0, hz=10.0,
                       seed=4).participants
    for a, b in zip(mine, theirs, strict=True):
        assert a.order == b.order and a.child == b.person
        assert {c: m.as_json() for c, m in a.measures.items()} == \
            {c: dict(m) for c, m in b.phases.items()}
        assert a.phases["control"].transitions == ()  # the inactive robot decides nothing
        assert a.phases["control"].skipped.get("idle", 0) > 0
        assert a.phases["M-BT"].transitions and a.phases["S-BT"].transitions


def test_more_sessions_only_add_data(written: Model) -> None:
    one = record_sessions(trees(written), WORLD, 1, np.random.default_rng(9), 20.0, 10.0,
                          lambda _: None)
    two = record_sessions(trees(written), WORLD, 2, np.random.default_rng(9), 20.0, 10.0,
                          lambda _: None)
    assert one[0].transitions == two[0].transitions
    first = refit(written, DOMAIN, list(two[0].transitions), 1.0, 1)
    both = refit(written, DOMAIN, [t for s in two for t in s.transitions], 1.0, 2)
    assert first.transitions < both.transitions
    for a, b in zip(first.fit.nodes, both.fit.nodes, strict=True):
        assert a.observations <= b.observations
        for x, y in zip(a.categories, b.categories, strict=True):
            assert x.count <= y.count


def numbers_out(text: str) -> str:
    return NUMBER.sub("#", text)


def test_the_fitted_files_differ_from_the_model_only_in_numbers(tiny: LoopRun) -> None:
    assert set(tiny.fitted) == {"1", "2", "limit", "random"}
    for key, text in tiny.fitted.items():
        assert text != TEXT, key
        assert numbers_out(text) == numbers_out(TEXT), key
        assert len(NUMBER.findall(text)) == len(NUMBER.findall(TEXT))


def test_a_fitted_file_compiles_to_the_tree_written_beside_it(tiny: LoopRun) -> None:
    for key in ("1", "2"):
        model = Compiler(tiny.fitted[key], DOMAIN).written()
        assert model.xml == tiny.trees[f"refit-{key}"]


def test_the_robust_tree_is_what_compile_robust_makes_of_the_files_beside_it(
        tiny: LoopRun, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    import cli
    written = files(tiny)
    for key in ("1", "2"):
        fitted, report = tmp_path / f"gobot_fitted_{key}.ppddl", tmp_path / f"fit_{key}.json"
        fitted.write_bytes(written[f"gobot_fitted_{key}.ppddl"])
        report.write_bytes(written[f"gobot_fit_{key}.json"])
        out = tmp_path / f"robust_{key}.xml"
        assert cli.main(["compile", str(fitted), "--robust", str(report), "-o",
                         str(out)]) == 0
        assert from_xml(out.read_text(), str(out)) == from_xml(tiny.trees[f"robust-{key}"],
                                                              "loop")
    capsys.readouterr()


def test_the_random_robot_takes_every_action_and_one_per_decision(written: Model) -> None:
    grounding = written.run.grounding
    assert grounding is not None
    actions = [a.text for a in grounding.actions]
    rng, picks = np.random.default_rng(1).spawn(2)
    child = sample_child(WORLD, np.random.default_rng(2))
    run = run_random(actions, WORLD, child, rng, picks, 120.0, 10.0)
    found = decisions(run, "random")
    taken = Counter(t.action for t in found.transitions)
    assert set(taken) == set(actions)
    assert len(found.transitions) > 30 and not found.skipped.get("several actions at once")
    tree = random_robot(actions)
    assert tree.counts()["total"] == 1 + 3 * len(actions)
    assert {n.name for n in tree.root.walk() if n.kind == "Action"} == set(actions)


def test_held_out_children_see_the_same_stream_in_every_condition(written: Model) -> None:
    children = tuple(sample_child(WORLD, np.random.default_rng(i)) for i in range(3))
    labels: list[str] = []
    again = from_xml(written.xml, "again")
    played = held_out([("S-BT", written.tree), ("again", again), ("control", None),
                       ("control again", None)], WORLD, 5, children, 15.0, 10.0, labels.append)
    assert len(labels) == 12 and sum("the same tree" in x for x in labels) == 6
    assert played["S-BT"] == played["again"]
    assert played["control"] == played["control again"]
    assert played["control"][0].measures != played["S-BT"][0].measures  # the tree acts
    assert all(p.decisions == 0 and p.approach is None for p in played["control"])


def test_markov_is_zero_for_a_sample_against_itself(tiny: LoopRun) -> None:
    sample = tiny.results.world.random_robot
    assert sum(p.n for p in sample.structure) == sample.transitions
    transitions = tuple(fitting.Transition(("(a)",), "(x)", ("(b)",)) for _ in range(5))
    fitted = fitting.Fit((), 1.0, 0, 0, (), {}, (), 0, True)
    same = Sample("a", "", transitions, fitted)
    found = markov(same, same, at_least=5)
    assert found.compared == 1 and found.mean_tv == 0 and found.different == 0
    assert found.as_json()["pairs"] == [{"state": "(a)", "action": "(x)", "n": [5, 5],
                                         "tv": 0.0, "p": 1.0}]


def test_results_have_every_part(results: dict[str, Any]) -> None:
    assert set(results) == {"study", "sessions", "coverage", "world", "markov", "fits",
                            "limits", "held_out"}
    assert results["study"]["sessions"] == [1, 2] and len(results["sessions"]) == 2
    assert [f["sessions"] for f in results["fits"]] == [1, 2]
    held = results["held_out"]
    assert held["conditions"] == ["control", "M-BT", "S-BT", "refit-1", "refit-2",
                                  "robust-1", "robust-2", STUDY_LIMIT, EXPLORED]
    assert set(held["vs_sbt"]) == set(held["conditions"]) - {"control", "S-BT"}
    assert set(held["vs_mbt"]) == set(held["conditions"]) - {"control", "S-BT", "M-BT"}
    for name in held["conditions"]:
        assert len(held["values"][name]["mean_distance"]) == 3
    for fitted in results["fits"]:
        assert len(fitted["branches"]) == fitted["nodes_with_data"]  # with data only
        assert all(n["observations"] > 0 for n in fitted["branches"])
        assert fitted["tree"]["nodes"] > 0
        assert len(fitted["tree"]["states"]) == 9
        assert fitted["nodes_with_data"] == 24 - len(fitted["no_data"])
        robust = fitted["robust"]  # the worst case over the fit's intervals
        assert robust["probabilistics"] == {"data": fitted["nodes_with_data"],
                                            "prior": len(fitted["no_data"])}
        assert robust["tree_worst_case"] == pytest.approx(robust["robust_value"], abs=1e-9)
        assert robust["sbt_worst_case"] <= robust["robust_value"] + 1e-9
        assert robust["refit_worst_case"] <= robust["robust_value"] + 1e-9
        assert robust["tree_point_value"] <= robust["point_optimal"] + 1e-9
    d = held["vs_sbt"]["refit-1"]["mean_distance"]
    assert d["paired_t"]["a"] == "refit-1" and d["paired_t"]["b"] == "S-BT"
    assert d["mean_a"] - d["mean_b"] == pytest.approx(d["paired_t"]["diff"])
    assert d["ci95"][0] <= d["paired_t"]["diff"] <= d["ci95"][1]
    assert set(results["world"]) == {"study_trees", "random_robot"}
    one, two = results["fits"]  # nested: the second count only adds transitions
    assert one["transitions"] < two["transitions"]
    later = {n["node"]: n for n in two["branches"]}
    for a in one["branches"]:  # a node with data after one count has it after the next
        b = later[a["node"]]
        assert all(x["count"] <= y["count"] for x, y in zip(a["branches"], b["branches"],
                                                            strict=True))
    expected = held["expected_approach"]["by_condition"]
    assert set(expected) == set(held["conditions"]) - {"control"}


def test_coverage_says_which_tree_informs_which_branch(results: dict[str, Any]) -> None:
    pairs = results["coverage"]["pairs"]
    assert "SP·MT (bubbles-lights-sounds)" in pairs["S-BT"]  # docs/gobot.xml
    assert "SP·S (follow)" in pairs["M-BT"] and len(pairs["M-BT"]) == 9
    nodes = {n["node"]: n for n in results["coverage"]["nodes"]}
    assert nodes["46:9"]["data_from"] == {"M-BT": ["SP·S (follow)"]}  # follow from SP
    assert nodes["62:9"]["data_from"] == {}  # keep-away: neither tree takes it
    fitted = results["fits"][-1]
    informed = {n["node"] for n in results["coverage"]["nodes"] if n["data_from"]}
    assert {n["node"] for n in fitted["branches"] if n["observations"]} <= informed


def test_same_seed_same_bytes_and_another_seed_other_children(written: Model,
                                                              tiny: LoopRun) -> None:
    first = files(tiny)
    again = files(run_loop(written, MANUAL, WORLD, TINY, DOMAIN))
    assert sorted(first) == sorted(again)
    for name in first:
        assert first[name] == again[name], name
    assert {"results.json", "report.md", "gobot_loop.svg", "gobot_loop.png",
            "gobot_fitted_1.ppddl", "gobot_refit_2.xml", "gobot_refit_limit.xml",
            "gobot_robust_1.xml", "gobot_fit_2.json"} <= set(first)
    other = run_loop(written, MANUAL, WORLD, Settings(sessions=(1,), seed=4, seconds=20.0,
                                                      children=3, world_sessions=1,
                                                      explore_phases=1), DOMAIN)
    assert other.results.sessions[0].as_json() != tiny.results.sessions[0].as_json()


def test_the_report_says_what_happens(results: dict[str, Any], tiny: LoopRun) -> None:
    text = files(tiny)["report.md"].decode()
    assert text.startswith("# Closing GoBot's loop: fit, recompile, held out (seed 3)")
    for part in ("## What happens", "## Why", "## What it depends on", "## Held out",
                 "locomotion toward the robot, not proximity", "## Is the model's state Markov"):
        assert part in text, part
    m = tiny.results.markov
    said = ("the samples cannot tell" if not m.compared else
            "looked Markov" if not m.different else "is not Markov in this world")
    assert said in text, said
    assert "does not make the tree better" in text or "makes the tree better" in text


@pytest.mark.parametrize(("settings", "message"), [
    (Settings(sessions=()), "at least 1"),
    (Settings(sessions=(3, 1)), "must increase"),
    (Settings(sessions=(1, 1)), "must increase"),
    (Settings(children=2), "at least 3 held-out children"),
    (Settings(seconds=0.0), "positive length"),
    (Settings(prior=0.0), "positive number"),
    (Settings(world_sessions=0), "the world's numbers"),
])
def test_bad_settings_say_what_is_wrong(settings: Settings, message: str) -> None:
    with pytest.raises(StudyError, match=message):
        settings.check()


def test_a_file_without_a_domain_is_refused() -> None:
    with pytest.raises(ModelError, match="one domain and at most one problem"):
        Compiler("(define (problem p) (:domain d))", "p.ppddl").written()


def test_short_names_states_as_the_paper() -> None:
    assert short(["(infant-activity stationary)", "(infant-robot-distance solitary-play)"]) \
        == "SP·S"
