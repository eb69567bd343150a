"""`btsynth learn`: demonstrations from every log btsynth reads, held-out scores, the model
comparison, the output rule, and byte-identical output for the same seed."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import cli
from bt_runtime.mocks.aba import load_world, sessions
from bt_runtime.spec import from_xml, select

ROOT = Path(__file__).resolve().parents[2]
GOBOT = ROOT / "domains" / "gobot.ppddl"


def run(args: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str, str]:
    status = cli.main(args)
    captured = capsys.readouterr()
    return status, captured.out, captured.err


def rule_lines(count: int, seed: int) -> str:
    """Sessions of a demonstrator who waits when near, follows when the child moves, else
    approaches, and slips to a random action one time in ten."""
    rng = np.random.default_rng(seed)
    atoms = ["(near)", "(moving)", "(toy)"]
    actions = ["(wait)", "(follow)", "(approach)"]
    lines = []
    for session in range(count):
        for _ in range(12):
            true = [a for a in atoms if rng.random() < 0.5]
            action = actions[0] if "(near)" in true else actions[1] if "(moving)" in true \
                else actions[2]
            if rng.random() < 0.1:
                action = actions[int(rng.integers(3))]
            lines.append(json.dumps({"session": session, "true_atoms": true,
                                     "action": action}) + "\n")
    return "".join(lines)


def test_learn_from_aba_sessions_with_the_model(tmp_path: Path,
                                                capsys: pytest.CaptureFixture[str]) -> None:
    world = load_world()
    records = [r for s in sessions(world, 3, np.random.default_rng(4),
                                   world.styles["attempts"]) for r in s]
    demos = tmp_path / "aba.jsonl"
    demos.write_text("".join(json.dumps({k: r[k] for k in ("session", "true_atoms", "action")})
                             + "\n" for r in records))
    status, text, err = run(["learn", str(demos), "--domain",
                             str(ROOT / "domains" / "aba_trial.ppddl"), "--discount", "1",
                             "--folds", "0", "--orders", "2", "-o", str(tmp_path / "t.xml")],
                            capsys)
    assert status == 0, err
    assert "no action in" in text  # the goal check: nothing where the session is over
    assert "demonstrated states' majorities are not optimal" in text


def test_learn_from_json_lines_with_sessions(tmp_path: Path,
                                             capsys: pytest.CaptureFixture[str]) -> None:
    demos = tmp_path / "demos.jsonl"
    demos.write_text(rule_lines(8, 1))
    out = tmp_path / "tree.xml"
    report = tmp_path / "report.json"
    status, text, err = run(["learn", str(demos), "-o", str(out), "--report", str(report)],
                            capsys)
    assert status == 0, err
    assert "held out (5-fold over 8 sessions, seed 0;" in text
    assert f"wrote {out}" in text
    tree = from_xml(out.read_text())
    data = json.loads(report.read_text())
    assert data["verified"] and data["nodes"] == tree.counts()["total"]
    assert data["held_out"]["accuracy"]["tree"] > data["held_out"]["accuracy"]["most_frequent"]
    for row in data["votes"]:  # the tree takes a majority action in every state shown
        true = set(row["true_atoms"])
        _, running, _ = select(tree.root, lambda n: n.name in true)
        assert running is not None and running.name in row["majority"]
        assert running.name == row["tree"]
    first = out.read_bytes(), report.read_bytes()
    assert run(["learn", str(demos), "-o", str(out), "--report", str(report)], capsys)[0] == 0
    assert (out.read_bytes(), report.read_bytes()) == first
    assert run(["learn", str(demos), "-o", str(out), "--report", str(report), "--seed", "3"],
               capsys)[0] == 0
    assert json.loads(report.read_text())["held_out"] != data["held_out"]


def test_learn_from_a_simulate_log_against_its_model(tmp_path: Path,
                                                     capsys: pytest.CaptureFixture[str]
                                                     ) -> None:
    log = tmp_path / "log.json"
    assert cli.main(["simulate", "model", str(ROOT / "docs" / "gobot.xml"), "--domain",
                     str(GOBOT), "--episodes", "6", "--seed", "2", "--json", str(log)]) == 0
    capsys.readouterr()
    out = tmp_path / "learned.xml"
    report = tmp_path / "r.json"
    status, text, err = run(["learn", str(log), "--domain", str(GOBOT), "-o", str(out),
                             "--report", str(report)], capsys)
    assert status == 0, err
    data = json.loads(report.read_text())
    model = data["against_model"]
    # the demonstrator was the optimal tree: every demonstrated majority is optimal
    assert model["demonstrated_not_optimal"] == 0 and model["demonstrated"] >= 1
    assert model["states"] == 9
    assert "against the model: the tree leaves the optimal actions in" in text
    assert data["held_out"]["sessions"] == 6


def test_learn_from_a_tracker_csv(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    demos = tmp_path / "sessions.csv"
    demos.write_text("session,action,(near),(moving)\n"
                     "1,approach,0,0\n1,wait,1,0\n1,,1,1\n"
                     "2,approach,0,1\n2,wait,1,1\n2,approach,0,0\n")
    out = tmp_path / "tree.tree"
    status, text, err = run(["learn", str(demos), "-o", str(out)], capsys)
    assert status == 0, err
    assert "6 demonstrations, 4 states demonstrated" in text
    assert "[approach]" in out.read_text() and "[wait]" in out.read_text()


def test_one_session_gets_no_held_out_score(tmp_path: Path,
                                            capsys: pytest.CaptureFixture[str]) -> None:
    demos = tmp_path / "d.jsonl"
    demos.write_text('{"true_atoms": ["(a)"], "action": "(x)"}\n'
                     '{"true_atoms": [], "action": "(y)"}\n')
    status, text, err = run(["learn", str(demos), "-o", "-"], capsys)
    assert status == 0
    assert "no held-out accuracy" in err and "<BehaviorTree" in text
    status, _, err = run(["learn", str(demos), "-o", "-", "--folds", "2"], capsys)
    assert status == 1 and "k-fold over sessions needs" in err


@pytest.mark.parametrize("content, args, message", [
    ('{"true_atoms": ["(a)"]}\n', [], "d.jsonl:1: error: a demonstration has true_atoms and "
                                      "action (this one has no action"),
    ('{"true_atoms": ["(a)"], "action": 3}\n', [], "d.jsonl:1: error: the action is a string"),
    ("", [], "the files hold no demonstration"),
    ('{"true_atoms": ["(a)"], "action": "(x)"}\n', ["--folds", "-1"], "--folds must be"),
])
def test_bad_demonstrations_are_refused_where_they_are(
        tmp_path: Path, capsys: pytest.CaptureFixture[str], content: str, args: list[str],
        message: str) -> None:
    demos = tmp_path / "d.jsonl"
    demos.write_text(content)
    status, _, err = run(["learn", str(demos), "-o", str(tmp_path / "t.xml"), *args], capsys)
    assert status == 1 and message in err and "Traceback" not in err
    assert not (tmp_path / "t.xml").exists()


def test_the_output_rule_applies(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    demos = tmp_path / "d.jsonl"
    demos.write_text('{"true_atoms": [], "action": "(x)"}\n')
    status, _, err = run(["learn", str(demos), "-o", str(demos)], capsys)
    assert status == 1 and "is an input of this run" in err
    status, _, err = run(["learn", str(demos), "-o", str(tmp_path / "t.svg")], capsys)
    assert status == 1 and "write the tree as .xml" in err


def test_a_problem_without_its_domain_is_an_error(tmp_path: Path,
                                                  capsys: pytest.CaptureFixture[str]) -> None:
    demos = tmp_path / "d.jsonl"
    demos.write_text('{"true_atoms": ["(a)"], "action": "(x)"}\n')
    status, _, err = run(["learn", str(demos), "--problem", str(demos), "-o",
                          str(tmp_path / "t.xml")], capsys)
    assert status == 1 and "a problem is read with its --domain (give both" in err
    assert not (tmp_path / "t.xml").exists()
