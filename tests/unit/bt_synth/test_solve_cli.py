"""`btsynth solve`: summary, table, JSON, stages as text, and its errors."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

import cli

ROOT = Path(__file__).resolve().parents[3]
GOBOT = str(ROOT / "domains" / "gobot.ppddl")

LAMP = """(define (domain lamp) (:requirements :probabilistic-effects :rewards)
  (:predicates (on) (broken))
  (:action switch :precondition (not (broken))
    :effect (probabilistic 0.9 (and (on) (increase (reward) 1)) 0.1 (broken)))
  (:action wait :effect (when (on) (increase (reward) 1))))
(define (problem night) (:domain lamp) (:init))
"""


def run(args: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str, str]:
    status = cli.main(args)
    captured = capsys.readouterr()
    return status, captured.out, captured.err


def test_summary_and_table(capsys: pytest.CaptureFixture[str]) -> None:
    status, out, _ = run(["solve", GOBOT], capsys)
    assert status == 0
    assert "gobot / gobot-session: 6 state variables (0 static atoms true), 2 functional " \
           "groups, 8 ground actions" in out
    assert "states: 9 (valid), 0 terminal, 0 dead ends; semantics default" in out
    assert "value of the initial state: " in out
    table = out.split("\n\n", 1)[1].splitlines()
    assert table[0].split() == ["state", "action", "value", "optimal"]
    assert len(table) == 10


def test_json_policy_table(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "policy.json"
    status, _, _ = run(["solve", GOBOT, "--json", str(out)], capsys)
    assert status == 0
    data = json.loads(out.read_text())
    assert set(data) >= {"atoms", "actions", "discount", "semantics", "states",
                         "initial_state"}
    assert "(infant-activity moving-away)" in data["atoms"]
    assert "(keep-away-bubbles)" in data["actions"]
    state = data["states"][data["initial_state"]]
    assert state["true_atoms"] == ["(infant-activity moving-away)",
                                   "(infant-robot-distance solitary-play)"]
    assert state["action"] in state["optimal_actions"]
    assert state["action"] in state["available_actions"]
    first = out.read_bytes()
    run(["solve", GOBOT, "--json", str(out)], capsys)
    assert out.read_bytes() == first  # same input, byte-identical output


def test_stop_after_ground_and_mdp(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = tmp_path / "lamp.ppddl"
    path.write_text(LAMP)
    status, out, _ = run(["solve", str(path), "--stop-after", "ground"], capsys)
    assert status == 0
    assert out.splitlines()[:4] == [
        "; ground model of domain lamp, problem night (default semantics)",
        "state variables: 2", "     0 (on)", "     1 (broken)"]
    assert "    effect (probabilistic 0.9 (and (on) (increase (reward) 1)) 0.1 (broken))" in out
    status, out, _ = run(["solve", str(path), "--stop-after", "mdp"], capsys)
    assert status == 0
    assert "  s0: (nothing true)  [initial]" in out
    assert "  s0 -> s0:0.1 s1:0.9  reward 0.9" not in out  # successors are (broken), (on)
    assert "action (switch)" in out and "  s3 -> s3:1  reward 1" in out


def test_terminal_goal_and_dead_ends_are_reported(tmp_path: Path,
                                                  capsys: pytest.CaptureFixture[str]) -> None:
    path = tmp_path / "lamp.ppddl"
    path.write_text(LAMP.replace("(:init))", "(:init) (:goal (on)) (:goal-reward 5))"))
    status, out, _ = run(["solve", str(path)], capsys)
    assert status == 0
    assert "states: 4 (valid), 2 terminal, 0 dead ends" in out
    assert "note: goal states are terminal (goal reward 5)" in out
    assert "(terminal)" in out


def test_reachable_states(capsys: pytest.CaptureFixture[str]) -> None:
    status, out, _ = run(["solve", GOBOT, "--states", "reachable"], capsys)
    assert status == 0
    assert "(reachable)" in out


def test_too_many_states_is_a_clear_error(capsys: pytest.CaptureFixture[str]) -> None:
    status, _, err = run(["solve", GOBOT, "--max-states", "4"], capsys)
    assert status == 1
    assert err == ("the valid state space has 9 states, more than --max-states 4; use "
                   "--states reachable to explore only what :init can reach\n")


def test_bad_model_is_a_located_error(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = tmp_path / "bad.ppddl"
    path.write_text("(define (domain d) (:action a :effect (probabilistic 0.7 (p) 0.7 (q))))")
    status, _, err = run(["solve", str(path)], capsys)
    assert status == 1
    assert err.splitlines() == [
        f"{path}:1:39: error: probabilities sum to 1.4 (0.7 + 0.7), more than 1",
        "    (define (domain d) (:action a :effect (probabilistic 0.7 (p) 0.7 (q))))",
        "                                          " + "^" * 31]


@pytest.mark.parametrize("solver", ["mpi", "vi", "pi", "mdptoolbox"])
def test_every_solver_gives_the_same_policy(solver: str, tmp_path: Path,
                                            capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / f"{solver}.json"
    assert cli.main(["solve", GOBOT, "--solver", solver, "--json", str(out)]) == 0
    capsys.readouterr()
    data = json.loads(out.read_text())
    default = tmp_path / "default.json"
    cli.main(["solve", GOBOT, "--json", str(default)])
    capsys.readouterr()
    reference = json.loads(default.read_text())
    for ours, theirs in zip(data["states"], reference["states"], strict=True):
        assert ours["action"] in theirs["optimal_actions"]
        assert ours["value"] == pytest.approx(theirs["value"], abs=1e-9)


def test_value_iteration_that_cannot_end_is_refused(capsys: pytest.CaptureFixture[str]) -> None:
    """Plain value iteration shrinks its residual by γ a sweep: near γ = 1 it would run for
    days, so it is refused at its first sweep with the solvers that take such a discount;
    those solve the same model at once, and plain value iteration still runs where it ends."""
    for discount in ("0.999999999999", "0.99999", "0.9999999999999999"):
        status, _, err = run(["solve", GOBOT, "--solver", "vi", "--discount", discount],
                             capsys)
        assert status == 1
        assert f"plain value iteration cannot solve this at discount {discount}" in err
        assert "sweeps" in err and "--solver pi" in err
        for solver in ("mpi", "pi"):
            assert run(["solve", GOBOT, "--solver", solver, "--discount", discount],
                       capsys)[0] == 0
    assert run(["solve", GOBOT, "--solver", "vi", "--discount", "0.99"], capsys)[0] == 0
