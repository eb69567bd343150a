"""The simulated NAO imitation study: same seed, byte-identical results; the report; the
grader's validation pilot."""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest

from bt_runtime.mocks.imitation import child as kid
from bt_runtime.mocks.imitation.pilot import LABELS, run_pilot
from bt_runtime.spec import from_xml
from bt_study.imitation import run_study

ROOT = Path(__file__).resolve().parents[3]
TREE = from_xml((ROOT / "domains" / "nao_imitation.xml").read_text())


def test_same_seed_same_bytes_and_another_seed_differs() -> None:
    a = run_study(TREE, 3, asd=1, td=1, pilots=0).files()
    b = run_study(TREE, 3, asd=1, td=1, pilots=0).files()
    c = run_study(TREE, 4, asd=1, td=1, pilots=0).files()
    assert a == b
    assert a["results.json"] != c["results.json"]
    assert a["figure.svg"].startswith(b"<?xml") and b"<svg" in a["figure.svg"]


def test_results_follow_the_design() -> None:
    study = run_study(TREE, 5, asd=1, td=1, pilots=0)
    results = json.loads(study.files()["results.json"])
    for child in results["children"]:
        assert sorted(child["order"]) == sorted(["wave", "raise-one", "raise-two", "reach-out"])
        assert [s["gestures"] for s in child["sessions"]] == [child["order"][:2],
                                                              child["order"][2:]]
        for session in child["sessions"]:
            assert session["violations"] == [] and session["mirroring"]["outside_range"] == 0
            for trial in session["trials"]:
                assert 0.0 <= trial["score"] <= 10.0 and trial["time"] > 0
    assert "## Per trial" in study.report and "| ASD | Trial1 |" in study.report


@pytest.mark.slow
def test_the_pilot_measures_recognition_and_false_positives() -> None:
    result = run_pilot(kid.load_config(), np.random.default_rng(2014))
    assert result.recordings == 400 and len(result.confusion) == len(LABELS) == 5
    assert sum(map(sum, result.confusion)) == 400
    assert result.recognition > 0.95  # the paper: "> 98%", on people
    movements = kid.OTHER_MOVEMENTS
    assert result.negative_recordings == 10 * 6 * len(movements)
    assert [sum(row) for row in result.negatives] == [60] * len(movements)
    flagged = {m: sum(row[:-1]) for m, row in zip(movements, result.negatives)}
    assert result.false_positive == pytest.approx(sum(flagged.values()) / (60 * len(movements)))
    # A stretch, both arms up, is what the paper's grader takes for raise-two; a clap, a
    # scratch of the head or a hand to the mouth is no gesture at all.
    assert flagged["stretch"] > 30
    assert flagged["clap"] == flagged["scratch-head"] == flagged["hand-to-mouth"] == 0


def test_the_generator_knows_nothing_of_the_grader() -> None:
    import bt_runtime.mocks.imitation.child as generator
    source = open(generator.__file__, encoding="utf-8").read()
    assert not re.search(r"^\s*(from|import) .*(grader|pilot)", source, re.M)
    assert not hasattr(generator, "EXPECTED")  # what the grader scores: the tests' own data
