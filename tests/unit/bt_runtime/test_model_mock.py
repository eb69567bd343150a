"""`simulate model`: the tree in the world its model describes (DESIGN.md §9)."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

import cli

ROOT = Path(__file__).resolve().parents[3]
GOBOT = str(ROOT / "domains" / "gobot.ppddl")
PROMPTING = str(ROOT / "tests" / "fixtures" / "prompting.ppddl")


def summary(out: str) -> tuple[float, float, float]:
    """(mean return, its standard error, solve's value) from the last line."""
    found = re.search(r"return (-?[\d.]+) ± ([\d.]+) \(s\.e\.; successors sampled, each "
                      r"step's expected reward\); solve's value of the start state (-?[\d.]+)",
                      out)
    assert found, out
    mean, error, value = map(float, found.groups())
    return mean, error, value


@pytest.mark.slow
def test_the_gobot_tree_earns_what_solve_says_over_2000_episodes(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert cli.main(["simulate", "model", str(ROOT / "docs" / "gobot.xml"),
                     "--domain", GOBOT, "--episodes", "2000", "--seed", "2026"]) == 0
    mean, error, value = summary(capsys.readouterr().out)
    assert abs(mean - value) <= 3 * error and error < 0.01


def test_an_episodic_tree_in_its_world(tmp_path: Path,
                                       capsys: pytest.CaptureFixture[str]) -> None:
    tree = tmp_path / "prompting.xml"
    assert cli.main(["compile", PROMPTING, "-o", str(tree), "--discount", "1"]) == 0
    logs = []
    for name in ("a.json", "b.json"):
        capsys.readouterr()
        assert cli.main(["simulate", "model", str(tree), "--domain", PROMPTING,
                         "--discount", "1", "--episodes", "400", "--seed", "7", "--json",
                         str(tmp_path / name)]) == 0
        logs.append((tmp_path / name).read_bytes())
    out = capsys.readouterr().out
    assert logs[0] == logs[1]  # the same seed, the same log, byte for byte
    mean, error, value = summary(out)
    assert "total return" in out and abs(mean - value) <= 3 * error
    log = json.loads(logs[0])
    assert log["world"]["horizon"] is None and len(log["returns"]) == 400
    steps = log["steps"]
    assert all({"episode", "step", "expected_reward", "true_atoms", "actions"} <= set(s)
               for s in steps)
    for step in steps:  # a press ends in a hit or after four; the tree presses before that
        over = "(hit)" in step["true_atoms"] or "(presses c4)" in step["true_atoms"]
        assert bool(step["actions"]) != over, step
    per_episode: dict[int, float] = {}
    for step in steps:
        episode = step["episode"]
        per_episode[episode] = per_episode.get(episode, 0.0) + step["expected_reward"]
    assert [round(per_episode[k], 9) for k in range(400)] == \
        [round(r, 9) for r in log["returns"]]


def test_a_tree_that_stops_ends_its_episodes(tmp_path: Path,
                                             capsys: pytest.CaptureFixture[str]) -> None:
    idle = tmp_path / "idle.xml"
    idle.write_text('<root BTCPP_format="4"><BehaviorTree ID="T"><Fallback><AlwaysFailure/>'
                    '</Fallback></BehaviorTree></root>')
    assert cli.main(["simulate", "model", str(idle), "--domain", GOBOT,
                     "--episodes", "3"]) == 0
    captured = capsys.readouterr()
    mean, error, _ = summary(captured.out)
    assert mean == 0.0 and error == 0.0
    assert "the robot stopped" in captured.err


def test_leaves_the_model_lacks_are_an_error(tmp_path: Path,
                                             capsys: pytest.CaptureFixture[str]) -> None:
    odd = tmp_path / "odd.xml"
    odd.write_text('<root BTCPP_format="4"><BehaviorTree ID="T"><Sequence>'
                   '<Dance name="(dance)"/></Sequence></BehaviorTree></root>')
    assert cli.main(["simulate", "model", str(odd), "--domain", GOBOT]) == 1
    err = capsys.readouterr().err
    assert "odd.xml:1: error: leaf 'Dance' ('(dance)') is not registered by this world" in err
    assert "the actions (follow), (keep-away)" in err
    assert cli.main(["simulate", "model", str(odd)]) == 1
    assert "needs --domain" in capsys.readouterr().err


def test_a_long_run_reports_its_episodes(monkeypatch: pytest.MonkeyPatch,
                                         capsys: pytest.CaptureFixture[str]) -> None:
    """Episodes × horizon can be 10¹² steps: the run says how far it is (on stderr, the
    meter's pace), episode by episode and every 10,000 steps of a long one."""
    from btsynth.cli.progress import Meter
    said: list[tuple[int, int, str]] = []
    monkeypatch.setattr(Meter, "progress", lambda self, done, total, label:
                        said.append((done, total, label)))
    assert cli.main(["simulate", "model", str(ROOT / "docs" / "gobot.xml"), "--domain", GOBOT,
                     "--episodes", "3", "--horizon", "25000"]) == 0
    capsys.readouterr()
    assert said == [(0, 3, "episodes"), (0, 3, "episodes"), (1, 3, "episodes"),
                    (1, 3, "episodes"), (1, 3, "episodes"), (2, 3, "episodes"),
                    (2, 3, "episodes"), (2, 3, "episodes"), (3, 3, "episodes")]
