"""The ABA study: Table I from the compiled tree, the demonstrations `fit` reads, the fitted
child against the simulated one, the confusion matrix, and byte-identical outputs."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from bt_runtime.mocks.aba import load_world, sessions
from bt_study.aba import (
    LABELS,
    PAPER_CONFUSION,
    TABLE_I,
    arm,
    errors,
    run_study,
    samples,
    scores,
    table_i,
    table_i_states,
    tree_choices,
)
from bt_study.aba import results as study_results
from bt_study.models import Compiler
from bt_synth.options import Options
from btsynth.cli.commands.learn import read_log

ROOT = Path(__file__).resolve().parents[3]
DOMAIN = ROOT / "domains" / "aba_trial.ppddl"
PATH = "domains/aba_trial.ppddl"


@pytest.fixture(scope="module")
def quick() -> Compiler:
    """The bundled model, its tree built without the search over orders (same policy,
    verified the same way; a few tenths of a second instead of the search's)."""
    return Compiler(DOMAIN.read_text(encoding="utf-8"), PATH,
                    Options(discount=1.0, reorder=False))


def test_the_compiled_tree_reproduces_table_i(quick: Compiler) -> None:
    rows = table_i(quick.written().tree)
    assert [r.reproduced for r in rows] == [True] * 6
    assert [r.expected for r in rows] == ["Sad", "Social Praise", "SD", "Social Praise",
                                          "SD", "Angry"]
    assert all(r.states >= 9 for r in rows)


def test_table_i_is_a_test_that_can_fail(quick: Compiler) -> None:
    # The same states with the tuple's child answer turned around give another behaviour.
    tree = quick.written().tree
    for last, said, target, expected in TABLE_I:
        if last == "praise":
            continue
        other = target if said != target else ("happy" if target != "happy" else "sad")
        chosen = set(tree_choices(tree, list(table_i_states(last, other, target))))
        assert expected not in chosen


@pytest.mark.slow
def test_the_searched_tree_reproduces_table_i() -> None:
    compiler = Compiler(DOMAIN.read_text(encoding="utf-8"), PATH, Options(discount=1.0))
    assert all(r.reproduced for r in table_i(compiler.written().tree))


def test_the_demonstrations_are_what_fit_reads(quick: Compiler) -> None:
    records = [r for s in sessions(load_world(), 3, np.random.default_rng(0)) for r in s]
    lines = "".join(json.dumps({k: r[k] for k in ("true_atoms", "action",
                                                   "next_true_atoms")}) + "\n"
                    for r in records)
    skipped: dict[str, int] = {}
    transitions = read_log(lines, "demo.jsonl", skipped)
    assert len(transitions) == len(records) and not skipped
    from bt_synth.fit import fit
    grounding = quick.written().run.grounding
    assert grounding is not None
    result = fit(grounding, transitions)
    assert result.explained == len(records) and not result.mismatch_counts
    # the study's own tuple files carry the paper's fields beside them and read the same
    rows = samples(records)
    again = read_log("".join(json.dumps(s.as_json()) + "\n" for s in rows), "t.jsonl", {})
    assert [t.action for t in again] == [s.action for s in rows]


def test_the_confusion_matrix_sums_to_the_held_out_counts(quick: Compiler) -> None:
    main = arm(quick, load_world(), 8, np.random.default_rng(1), 100, 1.0)
    assert (len(main.training), len(main.test)) == (75, 25)
    actual = [s.behaviour for s in main.test]
    for name, predicted in main.predicted.items():
        s = scores(predicted, actual)
        matrix = np.array(s.confusion.matrix)
        assert matrix.sum() == 25 == s.tuples
        for j, column in enumerate(LABELS):
            assert matrix[:, j].sum() == s.per_behaviour[column].held_out
        assert np.trace(matrix) == s.correct
    assert sum(sum(r) for r in PAPER_CONFUSION) == 22  # the paper's Table II as printed


def test_scores_count_rows_as_predicted_and_columns_as_actual() -> None:
    s = scores(["sd", "sd", "praise"], ["sd", "praise", "praise"])
    matrix = s.confusion.matrix
    sd, praise = LABELS.index("SD"), LABELS.index("Social Praise")
    assert matrix[sd][sd] == 1 and matrix[sd][praise] == 1 and matrix[praise][praise] == 1
    assert s.accuracy == pytest.approx(2 / 3)
    assert s.per_behaviour["Social Praise"].recall == 0.5


def test_same_seed_same_bytes(quick: Compiler) -> None:
    world = load_world()

    def once(seed: int) -> str:
        done = run_study(quick, world, sessions_count=2, seed=seed, keep=None, sweep=[2, 3])
        return json.dumps(study_results(done, world, PATH).as_json())

    first = once(7)
    assert first == once(7)
    assert first != once(8)


@pytest.mark.slow
def test_the_command_writes_the_same_files_for_the_same_seed(tmp_path: Path) -> None:
    from cli import main
    outputs = []
    for name in ("a", "b"):
        out = tmp_path / name
        assert main(["study", "aba", "--sessions", "2", "--tuples", "0", "--sweep", "2,3",
                     "--orders", "1", "--seed", "4", "--styles", "attempts", "--style-runs",
                     "1", "--style-sessions", "4", "--folds", "2", "--out", str(out)]) == 0
        outputs.append({p.name: p.read_bytes() for p in sorted(out.iterdir())})
    assert outputs[0] == outputs[1]
    assert set(outputs[0]) == {"results.json", "aba.svg", "aba.png", "report.md",
                               "train.jsonl", "test.jsonl", "fitted.ppddl", "tree.xml",
                               ".btsynth-study"}
    data = json.loads(outputs[0]["results.json"])
    assert [a["sessions"] for a in data["sweep"]] == [2, 3]
    assert b"Table I" in outputs[0]["report.md"] and b"43.48" in outputs[0]["report.md"]
    assert [st["style"] for st in data["styles"]] == ["attempts"]
    assert b"Therapists' styles" in outputs[0]["report.md"]
    fitted = outputs[0]["fitted.ppddl"].decode()
    assert fitted != DOMAIN.read_text(encoding="utf-8")
    assert len(fitted.splitlines()) == len(DOMAIN.read_text(encoding="utf-8").splitlines())


@pytest.mark.slow
@pytest.mark.reproduce
def test_the_committed_run_is_reproduced(tmp_path: Path) -> None:
    """docs/aba_study is what `btsynth study aba --seed 0 --out docs/aba_study` writes, every
    file byte for byte (4-9 minutes: `make reproduce`, not `make test`)."""
    from cli import main
    docs = ROOT / "docs" / "aba_study"
    assert main(["study", "aba", "--seed", "0", "--out", str(tmp_path)]) == 0
    committed = sorted(p.name for p in docs.iterdir())
    assert committed == sorted(p.name for p in tmp_path.iterdir())
    for name in committed:
        assert (tmp_path / name).read_bytes() == (docs / name).read_bytes(), name


def test_the_command_refuses_bad_sweeps(tmp_path: Path, capsys: pytest.CaptureFixture[str]
                                        ) -> None:
    from cli import main
    assert main(["study", "aba", "--sweep", "8,x", "--out", str(tmp_path)]) == 1
    assert "--sweep" in capsys.readouterr().err


@pytest.mark.slow
def test_fit_recovers_the_simulated_child(quick: Compiler) -> None:
    world = load_world()
    big = arm(quick, world, 600, np.random.default_rng(2), None, 1.0)
    found = errors(big.child)
    assert found.branches == 39
    assert found.mae is not None and found.mae < 0.02
    assert found.coverage is not None and found.coverage >= 0.85
    for row in big.child:
        for b in row.branches:
            width = b.high - b.low
            assert abs(b.estimate - b.truth) < 1.5 * width, (row, b)
    small = errors(arm(quick, world, 8, np.random.default_rng(3), None, 1.0).child)
    assert small.mae is not None and small.mae > found.mae
