"""`fit` on what sessions record (issue 23): episodes and sessions are units no transition
joins, unknown atoms and actions are errors, a fit of nothing is refused."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

import cli

ROOT = Path(__file__).resolve().parents[3]
GOBOT = str(ROOT / "domains" / "gobot.ppddl")
TREE = str(ROOT / "docs" / "gobot.xml")


@pytest.fixture(scope="module")
def log(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("fit") / "run.json"
    assert cli.main(["simulate", "model", TREE, "--domain", GOBOT, "--episodes", "20",
                     "--horizon", "12", "--seed", "5", "--json", str(path)]) == 0
    return path


def test_a_20_episode_log_is_20_episodes(log: Path, tmp_path: Path,
                                         capsys: pytest.CaptureFixture[str]) -> None:
    steps = json.loads(log.read_text())["steps"]
    assert sum(1 for s in steps if s.get("end")) == 20
    capsys.readouterr()
    report = tmp_path / "fit.json"
    assert cli.main(["fit", GOBOT, str(log), "-o", str(tmp_path / "f.ppddl"), "--report",
                     str(report)]) == 0
    out = capsys.readouterr().out
    data = json.loads(report.read_text())
    assert data["transitions"] == len(steps) - 20  # every step but each episode's end
    assert data["explained"] == data["transitions"] and data["mismatches"] == {}
    assert "model mismatch" not in out
    units = data["units"]
    assert len(units) == 20 and all(u["transitions"] == 12 for u in units)
    assert units[0]["unit"].endswith("episode 0") and units[0]["informs"]


def test_episodes_are_never_joined_without_an_end_step(tmp_path: Path) -> None:
    from bt_synth.fit import ENDED, IDLE, from_steps
    steps = [{"true_atoms": ["(a)"], "actions": ["(x)"], "status": "SUCCESS", "episode": 0},
             {"true_atoms": ["(b)"], "actions": ["(x)"], "status": "SUCCESS", "episode": 0},
             {"true_atoms": ["(a)"], "actions": ["(x)"], "status": "SUCCESS", "episode": 1},
             {"true_atoms": ["(c)"], "actions": [], "status": "SUCCESS", "episode": 1}]
    found, skipped = from_steps(steps, "log")
    assert [(t.true_atoms, t.next_true_atoms) for t in found] == [(("(a)",), ("(b)",)),
                                                                 (("(a)",), ("(c)",))]
    assert skipped == {ENDED: 1, IDLE: 1}
    assert [t.unit for t in found] == ["log episode 0", "log episode 1"]


def write_lines(path: Path, rows: list[dict[str, object]]) -> Path:
    path.write_text("".join(json.dumps(r) + "\n" for r in rows))
    return path


def test_an_unknown_atom_or_action_is_an_error(tmp_path: Path,
                                               capsys: pytest.CaptureFixture[str]) -> None:
    row = {"true_atoms": ["(infant-activity stationary)",
                          "(infant-robot-distance solitary-play)"],
           "action": "(follow)",
           "next_true_atoms": ["(infant-activity moving-toward)",
                               "(infant-robot-distance social-interaction)"]}
    odd = write_lines(tmp_path / "odd.jsonl", [row, {**row, "action": "(dance)"},
                                               {**row, "true_atoms": ["(infant-mood happy)"]}])
    out = tmp_path / "f.ppddl"
    assert cli.main(["fit", GOBOT, str(odd), "-o", str(out)]) == 1
    err = capsys.readouterr().err
    assert "the logs name what the model does not have" in err
    assert "odd.jsonl:2: error: the logs name what the model does not have: (dance) is no "\
           "ground action of the model" in err
    assert "odd.jsonl:3: (infant-mood happy) is no atom of the model" in err
    assert "--skip-unknown" in err and not out.exists()
    assert cli.main(["fit", GOBOT, str(odd), "-o", str(out), "--skip-unknown"]) == 0
    assert "1 unknown action" in capsys.readouterr().out and out.exists()


def test_a_log_that_explains_nothing_is_refused(tmp_path: Path,
                                                capsys: pytest.CaptureFixture[str]) -> None:
    row = {"true_atoms": ["(infant-activity stationary)",
                          "(infant-robot-distance solitary-play)"],
           "action": "(follow)",
           "next_true_atoms": ["(infant-activity stationary)",
                               "(infant-robot-distance direct-social-interaction)"]}
    bad = write_lines(tmp_path / "bad.jsonl", [row])
    out = tmp_path / "f.ppddl"
    assert cli.main(["fit", GOBOT, str(bad), "-o", str(out)]) == 1
    err = capsys.readouterr().err
    assert "the model explains none of the 1 transitions of the logs" in err
    assert "1 unexplained" in err and not out.exists()


def test_a_tracker_csv_with_sessions(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    csv = tmp_path / "tracker.csv"
    head = ("session,action,(infant-activity moving-toward),(infant-activity moving-away),"
            "(infant-activity stationary),(infant-robot-distance direct-social-interaction),"
            "(infant-robot-distance social-interaction),(infant-robot-distance solitary-play)")
    csv.write_text(head + "\n1,follow,0,0,1,0,0,1\n1,follow,1,0,0,0,1,0\n"
                   "1,sounds,1,0,0,1,0,0\n2,follow,0,0,1,0,0,1\n2,,1,0,0,0,1,0\n")
    report = tmp_path / "r.json"
    assert cli.main(["fit", GOBOT, str(csv), "-o", str(tmp_path / "f.ppddl"), "--report",
                     str(report)]) == 0
    data = json.loads(report.read_text())
    assert data["transitions"] == 3  # 2 in session 1, 1 in session 2, none across them
    assert sorted(u["unit"].rsplit(" ", 1)[-1] for u in data["units"]) == ["1", "2"]


def test_a_decision_still_running_at_the_end_of_the_log_is_counted() -> None:
    from bt_synth.fit import UNFINISHED, from_steps
    steps = [{"true_atoms": ["(a)"], "actions": ["(x)"], "status": "SUCCESS"},
             {"true_atoms": ["(b)"], "actions": ["(y)"], "status": "RUNNING"}]
    found, skipped = from_steps(steps, "log")
    assert len(found) == 1 and skipped == {UNFINISHED: 1}
