"""The ABA styles study: each therapist style learned from its demonstrations, held out,
beside the model-compiled tree; Table II per style; byte-identical for the same seed."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from bt_runtime.mocks.aba import load_world
from bt_study.aba import LABELS
from bt_study.aba_report import styles_report
from bt_study.aba_results import StyleResult
from bt_study.aba_styles import run_styles
from bt_study.models import Compiler
from bt_synth.options import Options

ROOT = Path(__file__).resolve().parents[3]
DOMAIN = ROOT / "domains" / "aba_trial.ppddl"


@pytest.fixture(scope="module")
def quick() -> Compiler:
    return Compiler(DOMAIN.read_text(encoding="utf-8"), "domains/aba_trial.ppddl",
                    Options(discount=1.0, reorder=False, orders=20))


@pytest.fixture(scope="module")
def two(quick: Compiler) -> list[StyleResult]:
    found = run_styles(quick, load_world(), ["rules", "attempts"], seed=0, seeds=1,
                       sessions_count=8, folds=2, budget=5)
    return [s.result() for s in found]


def _mean(st: StyleResult, predictor: str) -> float:
    found = st.accuracy[predictor].mean
    assert found is not None
    return found


def test_the_learned_tree_follows_a_style_the_model_tree_cannot(two: list[StyleResult]
                                                                ) -> None:
    rules, attempts = two
    assert (rules.style.name, attempts.style.name) == ("rules", "attempts")
    # the model's own rule: both trees do what the therapist does, slips aside
    assert _mean(rules, "model_tree") > 0.85
    assert _mean(rules, "learned_tree") > 0.8
    # praising attempts is no rule of the model: only the learned tree follows it
    assert _mean(attempts, "learned_tree") > _mean(attempts, "model_tree") + 0.1
    for st in two:
        for name in ("learned_tree", "model_tree"):
            table = st.tables[name]
            assert table.confusion.columns == LABELS
            assert sum(map(sum, table.confusion.matrix)) == table.tuples
        assert len(st.runs) == 1 and all(r.held_out == r.demonstrations for r in st.runs)


def test_the_report_names_every_style_and_its_tables(two: list[StyleResult]) -> None:
    text = styles_report(two)
    assert "`rules`" in text and "`attempts`" in text
    assert text.count("Table II over the") == 4


def test_same_seed_same_results(quick: Compiler, two: list[StyleResult]) -> None:
    # the same seed gives the same numbers, and a style's runs do not depend on which other
    # styles run beside it
    alone = run_styles(quick, load_world(), ["attempts"], seed=0, seeds=1,
                       sessions_count=8, folds=2, budget=5)
    assert json.dumps(alone[0].result().as_json()) == json.dumps(two[1].as_json())
