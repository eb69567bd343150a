"""The NAO prompting world: eq. (1), the world file, the child, the session rules, and the
mock's robustness against trees that misbehave (Baraka et al., nao_prompting.txt)."""

from __future__ import annotations

import itertools
import json
from fractions import Fraction
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from bt_runtime.mocks import nao_prompting as nao
from bt_runtime.mocks.nao_session import (
    assessment_screens,
    estimate_level,
    main_screens,
    session_tree,
)
from bt_runtime.mocks.nao_world import Child, Profile, load_world
from bt_runtime.parameters import WorldError
from bt_runtime.spec import TreeError, from_xml
from bt_runtime.world import start

ROOT = Path(__file__).resolve().parents[3]
SESSION_TEXT = (ROOT / "domains" / "nao_prompting_session.xml").read_text(encoding="utf-8")
PROMPTING_TEXT = (ROOT / "docs" / "nao_prompting.xml").read_text(encoding="utf-8")
WORLD = load_world()

# ---------------------------------------------------------------- eq. (1)


def test_eq1_reproduces_the_papers_examples() -> None:
    assert estimate_level([3, 3, 4, 2]) == 3  # rnd(12 / 4)
    assert estimate_level([3, 3, 2, 2]) == 2  # mean 2.5: rnd((3 + 2 + 2) / 3)


def test_eq1_rounds_and_drops_the_first_sample_only_at_a_half() -> None:
    assert estimate_level([1, 2, 2]) == 2  # 5/3
    assert estimate_level([2, 1, 1, 2]) == 1  # 1.5 -> (1 + 1 + 2) / 3 (the prose, not "mod 2")
    assert estimate_level([4, 5]) == 5  # 4.5 -> the second sample alone
    assert estimate_level([5]) == 5


def test_eq1_rejects_what_is_not_a_sample() -> None:
    for bad in ([], [0, 2], [6], [2.5]):
        with pytest.raises(ValueError):
            estimate_level(bad)  # type: ignore[arg-type]


samples = st.lists(st.integers(1, 5), min_size=1, max_size=9)


@given(samples, st.randoms())
def test_eq1_ignores_the_order_of_samples_2_to_n(fs: list[int], rnd: object) -> None:
    rest = fs[1:]
    rnd.shuffle(rest)  # type: ignore[attr-defined]
    assert estimate_level([fs[0], *rest]) == estimate_level(fs)


@given(samples)
def test_eq1_stays_a_level_and_is_the_rounded_mean_off_the_half(fs: list[int]) -> None:
    f = estimate_level(fs)
    assert 1 <= f <= 5
    mean = Fraction(sum(fs), len(fs))
    if mean.denominator != 2:
        assert abs(f - mean) <= Fraction(1, 2)
    else:
        assert abs(f - Fraction(sum(fs[1:]), len(fs) - 1)) < Fraction(1, 2)


# ---------------------------------------------------------------- the world file


def test_the_world_file_loads_with_its_published_figures() -> None:
    assert WORLD.session["snippet_s"] == 12.0
    assert WORLD.session["dropout_after_assessment"] == pytest.approx(1 / 11, abs=1e-3)
    assert WORLD.child.latency_mean_s == 2.02
    assert sum(WORLD.population["name"]) == pytest.approx(1.0)


@pytest.mark.parametrize("text, message", [
    ("[child.response]\nat = 1.55\n", r"^w.toml:2: error: 'child.response.at' must be at most 1, "
                                       r"not 1.55"),
    ("[population]\nname = [0.6, 0.2]\n", r"^w.toml:2: error: 'population.name' must be 5 "
                                          r"numbers like"),
    ("[population]\nname = [0.6, 0.2, 0.1, 0.0, 0.0]\n", r"^w.toml:2: error: 'population.name' "
                                                      r"must list 5 probabilities that sum to 1"),
    ("[session]\nhz = 0.0\n", r"^w.toml:2: error: 'session.hz' must be more than 0"),
    ("[child.gaze]\nshifts = 0.1\n", r"^w.toml:2: error: unknown key 'child.gaze.shifts' "
                                     r"\(known here: away, left"),
    ("[session", r"^w.toml:1: error: not TOML"),
])
def test_a_bad_world_file_names_its_key_and_line(text: str, message: str) -> None:
    with pytest.raises(WorldError, match=message):
        load_world(text, "w.toml")


def test_a_partial_world_file_changes_only_what_it_says() -> None:
    world = load_world("[child.gaze]\nshifts_per_s = 0.25\n", "w.toml")
    assert world.child.shifts_per_s == 0.25
    assert world.as_json()["session"] == WORLD.as_json()["session"]
    assert world.child.response == WORLD.child.response


def two_name_calls_fail(rng: np.random.Generator, n: int) -> float:
    """The share of the population that does not orient within two name calls (p1) 3.5 s
    apart, late in a session (no novelty left)."""
    fails = 0
    for _ in range(n):
        child = Child(WORLD.draw_profile(rng), WORLD.child, rng)
        child.gaze = "left"
        t0 = 10 * WORLD.child.novelty_decay_s
        child.perceive_press("name", 1, "robot", t0)
        shifts = child.step(t0, t0 + 3.5, frozenset())
        child.perceive_press("name", 1, "robot", t0 + 3.5)
        shifts += child.step(t0 + 3.5, t0 + 7.0, frozenset())
        fails += not any(s.cause == "response" and s.target == "robot" for s in shifts)
    return fails / n


def test_about_half_of_the_population_fails_two_name_calls() -> None:
    # Nadig et al. 2007: failing to respond within two calls, sensitivity 0.50 for ASD.
    assert 0.42 <= two_name_calls_fail(np.random.default_rng(5), 3000) <= 0.58


def test_novelty_holds_the_gaze_on_the_robot_early_on() -> None:
    child = Child(Profile(2, 2), WORLD.child, np.random.default_rng(0))
    early, late = 0.0, 10 * WORLD.child.novelty_decay_s
    assert child.respond_chance("jatt", 2, early) < child.respond_chance("jatt", 2, late)
    assert child.respond_chance("name", 2, early) > child.respond_chance("name", 2, late)
    assert child.respond_chance("jatt", 1, late) < child.respond_chance("jatt", 2, late) \
        < child.respond_chance("jatt", 3, late)


def test_the_child_holds_nothing_of_the_robot_but_what_it_perceives() -> None:
    child = Child(Profile(2, 3), WORLD.child, np.random.default_rng(0))
    assert set(vars(child)) <= {"profile", "params", "rng", "gaze", "_pending", "_order"} \
        if hasattr(child, "__dict__") else True
    mock = nao.NaoPromptingMock(WORLD, Profile(2, 3), np.random.default_rng(0),
                                first_mode="exploit", first_screen="left")
    assert not any(isinstance(v, (nao.NaoPromptingMock, dict)) for v in vars(mock.child).values())


# ---------------------------------------------------------------- session rules


def test_assessment_screens_alternate_from_the_first() -> None:
    assert assessment_screens("right") == ("right", "left", "right", "left")


def test_main_screens_are_balanced_never_three_in_a_row_and_all_reachable() -> None:
    rng = np.random.default_rng(1)
    seen = set()
    for _ in range(2000):
        screens = main_screens(rng)
        assert screens.count("left") == screens.count("right") == 4
        assert not any(a == b == c for a, b, c in zip(screens, screens[1:], screens[2:]))
        seen.add(screens)
    valid = [s for s in itertools.product(("left", "right"), repeat=8) if s.count("left") == 4
             and not any(a == b == c for a, b, c in zip(s, s[1:], s[2:]))]
    assert seen == set(valid)


def test_the_session_tree_needs_a_prompting_subtree_and_no_clashes() -> None:
    session, prompting = from_xml(SESSION_TEXT), from_xml(PROMPTING_TEXT)
    tree = session_tree(session, prompting)
    assert "Prompting" in dict(tree.trees) and tree.main == "Session"
    with pytest.raises(TreeError, match="no <SubTree ID=\"Prompting\"/>"):
        session_tree(prompting, prompting)
    clash = from_xml('<root BTCPP_format="4" main_tree_to_execute="P"><BehaviorTree ID="P">'
                     '<SubTree ID="Character"/></BehaviorTree><BehaviorTree ID="Character">'
                     '<AlwaysSuccess/></BehaviorTree></root>')
    with pytest.raises(TreeError, match="both define Character"):
        session_tree(session, clash)


def test_parse_child() -> None:
    assert nao.parse_child("f_jatt=2,f_name=3") == Profile(2, 3)
    assert nao.parse_child(" f_name=5 , f_jatt=1") == Profile(1, 5)
    for bad in ("f_jatt=2", "f_jatt=0,f_name=3", "f_jatt=2,f_nam=3", "2,3"):
        with pytest.raises(TreeError, match="--child"):
            nao.parse_child(bad)


# ---------------------------------------------------------------- one session, recorded


def simulate_child(prompting: str, session: str, **options: Any) -> dict[str, Any]:
    """One child's session from the texts of the prompting and session trees."""
    return nao.simulate_session(from_xml(prompting, "<prompting>"),
                                from_xml(session, "<session>"), WORLD, **options)


@pytest.fixture(scope="module")
def recorded() -> dict[str, object]:
    return simulate_child(PROMPTING_TEXT, SESSION_TEXT, profile=Profile(2, 3),
                              seed=13, first_mode="explore", first_screen="right")


def test_the_same_seed_gives_the_same_log_byte_for_byte(recorded: dict[str, object]) -> None:
    again = simulate_child(PROMPTING_TEXT, SESSION_TEXT, profile=Profile(2, 3),
                               seed=13, first_mode="explore", first_screen="right")
    assert json.dumps(again) == json.dumps(recorded)
    other = simulate_child(PROMPTING_TEXT, SESSION_TEXT, profile=Profile(2, 3),
                               seed=12, first_mode="explore", first_screen="right",
                               record=False)
    assert other["trials"] != recorded["trials"]


def test_the_log_has_a_header_steps_and_the_robots_lines(recorded: dict[str, object]) -> None:
    steps = recorded["steps"]
    assert isinstance(steps, list) and len(steps) > 5000
    assert {"tick", "time", "true_atoms", "actions", "status", "gaze", "screens",
            "robot"} <= set(steps[0])
    lines = [e["text"] for e in recorded["events"] if e["kind"] == "tts"]  # type: ignore
    assert "Ana, look at that!" in lines and "Ana, look over here!" in lines
    assert "What do you think will happen?" in lines
    assert recorded["world"]["session"]["snippet_s"] == 12.0  # type: ignore[index]


def test_every_jatt_sequence_is_followed_by_the_snippet_on_its_screen(
        recorded: dict[str, object]) -> None:
    events = recorded["events"]
    ends = [e for e in events if e["kind"] == "sequence"]  # type: ignore[union-attr]
    snippets = [e for e in events if e["kind"] == "screen-state"  # type: ignore[union-attr]
                and e["shows"] == "snippet"]
    jatt = [t for t in recorded["trials"] if t["task"] == "jatt"]  # type: ignore[union-attr]
    assert len(snippets) == len(jatt) == 12
    for trial, snippet, end in zip(jatt, snippets,
                                   [e for e in ends if e["task"] == "jatt"]):
        assert snippet["side"] == trial["screen"]
        assert snippet["time"] == end["time"]  # at once, after a hit or the 4th timeout


def test_a_name_hit_blacks_both_screens_then_shows_the_next_image(
        recorded: dict[str, object]) -> None:
    events = recorded["events"]
    for end in (e for e in events if e["kind"] == "sequence" and e["task"] == "name"):
        after = [e for e in events if e["kind"] == "screen-state" and e["time"] >= end["time"]]
        shown = [e["shows"] for e in after[:4]]
        if end["outcome"] == "hit":
            assert shown == ["black", "black", "image", "image"]
            assert after[2]["time"] - end["time"] == pytest.approx(1.0)
        else:
            assert shown[:2] == ["image", "image"]


def test_a_hit_stops_the_press_at_once(recorded: dict[str, object]) -> None:
    steps, trials = recorded["steps"], recorded["trials"]
    by_time = {round(s["time"], 6): s for s in steps}  # type: ignore[union-attr]
    hits = [(t, p) for t in trials for p in t["presses"]  # type: ignore[union-attr]
            if p["outcome"] == "hit"]
    assert hits
    for trial, press in hits:
        assert press is trial["presses"][-1]
        assert press["end"] - press["time"] < 3.5 + 1e-6
        state = by_time[press["end"]]
        assert state["press"] is None and state["robot"]["pointing"] is None
        assert state["robot"]["arm"] is None and state["robot"]["leds"] is None


# ---------------------------------------------------------------- robustness


MINI = """<root BTCPP_format="4" main_tree_to_execute="Session">
  <BehaviorTree ID="Session"><Sequence>
    <ChooseScreen phase="assessment"/>
    <StartTask task="jatt" mode="{mode}"/>
    <Repeat num_cycles="7"><ForceSuccess><Timeout msec="3500">
      <SubTree ID="Prompting"/></Timeout></ForceSuccess></Repeat>
    <StartTask task="name" mode="assess"/>
    <SubTree ID="Loop"/>
    <EndSession/>
  </Sequence></BehaviorTree>
  <BehaviorTree ID="Loop">
    <RetryUntilSuccessful num_attempts="-1"><Fallback><PromptingOver/><ForceFailure>
      <Timeout msec="3500"><SubTree ID="Prompting"/></Timeout></ForceFailure></Fallback>
    </RetryUntilSuccessful>
  </BehaviorTree>
  <TreeNodesModel><Condition ID="PromptingOver"/></TreeNodesModel>
</root>"""
ALWAYS_P1 = """<root BTCPP_format="4" main_tree_to_execute="P"><BehaviorTree ID="P">
  <Press_Jatt_P1 name="(press jatt p1)"/></BehaviorTree>
  <TreeNodesModel><Action ID="Press_Jatt_P1"/></TreeNodesModel></root>"""


def test_the_mock_ends_a_sequence_itself_whatever_the_tree_does() -> None:
    # A tree that presses JATT p1 forever, in a session that asks it 7 times: at most 4
    # presses count, the rest are refused; on NAME it presses the wrong task and gives up.
    log = simulate_child(ALWAYS_P1, MINI.format(mode="assess"),
                             profile=Profile(5, 5), seed=3, first_mode="exploit",
                             first_screen="left", record=False)
    jatt, name = log["trials"]
    assert 1 <= len(jatt["presses"]) <= 4 and all(p["level"] == 1 for p in jatt["presses"])
    assert jatt["outcome"] in ("hit", "timeout")
    refused = [e for e in log["events"] if e["kind"] == "refused"]
    assert len(refused) >= 3 and {e["why"] for e in refused} >= {"the sequence is over",
                                                                "the task is name"}
    assert name["outcome"] == "aborted" and name["presses"] == []
    assert log["completed"]


def test_a_press_without_a_task_is_the_running_sequences_task() -> None:
    # The compiled tree's (press pL) (the model has no task): JATT p1 in the JATT sequence,
    # NAME p1 in the NAME sequence, none refused for its task.
    tree = ALWAYS_P1.replace("Press_Jatt_P1", "Press_P1").replace("(press jatt p1)",
                                                                  "(press p1)")
    log = simulate_child(tree, MINI.format(mode="assess"),
                             profile=Profile(5, 5), seed=3, first_mode="exploit",
                             first_screen="left", record=False)
    jatt, name = log["trials"]
    assert jatt["task"] == "jatt" and name["task"] == "name"
    assert name["presses"] and all(p["level"] == 1 for p in name["presses"])
    assert not [e for e in log["events"] if e["kind"] == "refused"
                and e["why"].startswith("the task is")]
    pressed = {(e["task"], e["level"]) for e in log["events"] if e["kind"] == "press"}
    assert pressed == {("jatt", 1), ("name", 1)}


def test_the_compiled_tree_does_nothing_where_the_sequence_is_over() -> None:
    # Its first child returns SUCCESS at (hit) or (presses n4) without ticking an action
    # (the session's PromptingOver guards the same states).
    from bt_runtime.engine import SUCCESS
    from bt_runtime.mocks.nao_story import Press, Trial

    tree = from_xml(PROMPTING_TEXT, "nao_prompting.xml")
    for mode, hit, presses in (("assess", True, 1), ("exploit", False, 4), ("explore", True, 3)):
        mock = nao.NaoPromptingMock(WORLD, Profile(2, 2), np.random.default_rng(0),
                                    first_mode="exploit", first_screen="left")
        trial = Trial(1, "main", "jatt", mode, "left", 1)
        trial.presses = [Press(1, float(i), end=float(i) + 1, outcome="timeout")
                         for i in range(presses)]
        trial.hit, trial.over = hit, True
        if hit:
            trial.presses[-1].outcome = "hit"
        mock.current = trial
        mock.estimate = Profile(2, 2)
        engine = start(tree, mock)
        assert engine.tick() is SUCCESS
        assert not list(engine.ticked_actions()), (mode, hit, presses)


def test_an_unknown_action_is_a_clear_error() -> None:
    bad = ALWAYS_P1.replace("Press_Jatt_P1", "Dance").replace("(press jatt p1)", "(dance)")
    with pytest.raises(TreeError, match=r"an Action leaf 'Dance' \('\(dance\)'\) is not "
                                        r"registered by this world"):
        simulate_child(bad, MINI.format(mode="assess"), profile=Profile(1, 1),
                           seed=0, record=False)
