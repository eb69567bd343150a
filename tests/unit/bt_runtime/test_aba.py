"""The simulated ABA sessions: the plan, the demonstrator's rules, the child, the log."""

from __future__ import annotations

import json
from collections import Counter

import numpy as np
import pytest

from bt_runtime.mocks.aba import (
    CORRECT,
    PRAISE,
    SD,
    START,
    load_world,
    session,
    sessions,
)
from bt_runtime.parameters import WorldError


def test_a_session_is_nine_trials_of_three_emotions_three_times() -> None:
    world = load_world()
    records = session(world, np.random.default_rng(1))
    sds = [r for r in records if r["behaviour"] == SD]
    assert len(sds) == 9
    shown = Counter(r["next_true_atoms"][[a.startswith("(target") for a in
                                          r["next_true_atoms"]].index(True)] for r in sds)
    assert sorted(shown.values()) == [3, 3, 3]
    assert records[0]["last"] == START and records[0]["action"] == "(sd)"
    last = records[-1]
    assert "(trial t9)" in last["next_true_atoms"]


def test_records_chain_and_are_what_fit_reads() -> None:
    records = session(load_world(), np.random.default_rng(2))
    for a, b in zip(records, records[1:]):
        assert a["next_true_atoms"] == b["true_atoms"]
        assert b["last"] == a["behaviour"]
    for r in records:
        json.dumps(r)
        assert {"true_atoms", "action", "next_true_atoms"} <= set(r)
        assert r["action"] in ("(sd)", "(praise)") or r["action"].startswith("(prompt ")


def test_a_perfect_therapist_follows_the_trial_rules() -> None:
    world = load_world('[therapist]\nmissed_praise = 0\npraise_error = 0\nwrong_prompt = 0\n')
    for r in (r for s in sessions(world, 20, np.random.default_rng(3)) for r in s):
        atoms = set(r["true_atoms"])
        if r["last"] in (START, PRAISE):
            assert r["behaviour"] == SD
        elif f"(response {CORRECT})" in atoms:
            assert r["behaviour"] == PRAISE
        elif "(prompts k3)" in atoms:
            assert r["behaviour"] == SD
        else:
            assert r["behaviour"] == r["target"]


def test_the_child_answers_at_its_rates() -> None:
    world = load_world()
    answers: Counter[str] = Counter()
    for r in (r for s in sessions(world, 400, np.random.default_rng(4)) for r in s):
        if r["behaviour"] == SD and "(target happy)" in r["next_true_atoms"]:
            answers[[a for a in r["next_true_atoms"] if a.startswith("(response")][0]] += 1
    n = sum(answers.values())
    assert abs(answers["(response correct)"] / n - world.sd["happy"].correct) < 4 * (
        0.25 / n) ** 0.5


def test_same_seed_same_sessions_other_seed_others() -> None:
    world = load_world()
    one = json.dumps(sessions(world, 3, np.random.default_rng(5)))
    assert one == json.dumps(sessions(world, 3, np.random.default_rng(5)))
    assert one != json.dumps(sessions(world, 3, np.random.default_rng(6)))


@pytest.mark.parametrize("text, message", [
    ("[child.sd]\nhappy = { correct = 0.9, silent = 0.2 }\n", "more than 1"),
    ("[therapist]\nmissed_praise = 2\n", "therapist.missed_praise"),
    ("[therapist]\nslips = 0.1\n", "unknown key 'therapist.slips'"),
    ("[session]\npresentations = 2\n", "9 trials"),
    ("[child.confusion]\nhappy = { joyful = 2 }\n", "not another emotion"),
    ("[session\n", "not TOML"),
])
def test_bad_worlds_are_refused_by_name(text: str, message: str) -> None:
    with pytest.raises(WorldError, match=message):
        load_world(text, "w.toml")
