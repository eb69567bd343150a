"""`btsynth simulate gobot` and `btsynth study gobot`: output, logs, files, errors."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import pytest

import cli
from bt_runtime.mocks.gobot import MOTIONS, ZONES, motion_of, zone_of
from bt_runtime.mocks.gobot_config import load_world

ROOT = Path(__file__).resolve().parents[2]
MANUAL = str(ROOT / "domains/gobot_manual.xml")
SYNTHESIZED = str(ROOT / "docs/gobot.xml")
DANCE = ('<root BTCPP_format="4" main_tree_to_execute="T"><BehaviorTree ID="T">'
         '<Dance name="(dance)"/></BehaviorTree><TreeNodesModel><Action ID="Dance"/>'
         '</TreeNodesModel></root>')


def run(args: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str, str]:
    status = cli.main(args)
    captured = capsys.readouterr()
    return status, captured.out, captured.err


# ---------------------------------------------------------------- simulate gobot


def test_simulate_prints_every_second_and_the_measures(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    status, out, err = run(["simulate", "gobot", SYNTHESIZED, "--duration", "12",
                            "--seed", "4", "--svg", str(tmp_path / "run.svg")], capsys)
    assert status == 0, err
    lines = out.splitlines()
    assert lines[0].startswith("child: ") and "years" in lines[0]
    seconds = lines[2:-1]
    assert [int(line.split()[0]) for line in seconds] == list(range(12))
    for line in seconds:
        assert line.split()[2] in ("DSI", "SI", "SP") and line.split()[3] in ("MT", "MA", "S")
    assert lines[-1].startswith("12 s at 10 Hz (120 ticks): mean distance ")
    assert "steps" in lines[-1] and "actions: " in lines[-1]
    svg = (tmp_path / "run.svg").read_text()
    assert svg.startswith("<svg") and "polyline" in svg


def test_simulate_log_atoms_are_what_the_logged_positions_say(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    log = tmp_path / "run.json"
    status, _, err = run(["simulate", "gobot", MANUAL, "--duration", "40",
                          "--seed", "2", "--json", str(log)], capsys)
    assert status == 0, err
    data: dict[str, Any] = json.loads(log.read_text())
    header, steps = data["header"], data["steps"]
    assert header["world"] == "gobot" and header["seed"] == 2 and len(steps) == 400
    world = load_world()
    sensing = world.sensing
    before: tuple[float, float] | None = None
    previous: tuple[float, float] | None = None
    last = None
    zones_seen, motions_seen = set(), set()
    for step in steps:
        assert {"tick", "time", "true_atoms", "actions", "status", "robot", "child"} <= set(step)
        tracked = step["tracked"]
        if tracked["frame"] != last:  # a new frame: the atoms are sensed from it
            if last is not None:
                before = previous
            previous, last = (tracked["child"][0], tracked["child"][1]), tracked["frame"]
        (rx, ry), (cx, cy) = tracked["robot"], tracked["child"]
        zone = ZONES[zone_of(math.hypot(cx - rx, cy - ry), sensing.dsi, sensing.sp)]
        motion = MOTIONS[2] if before is None else \
            MOTIONS[motion_of(before, (cx, cy), (rx, ry), sensing.motion_floor)]
        assert sorted([zone, motion]) == step["true_atoms"], step["tick"]
        zones_seen.add(zone)
        motions_seen.add(motion)
    assert len(zones_seen) >= 2 and len(motions_seen) == 3  # the check saw variety


def test_simulate_is_byte_identical_for_a_seed(tmp_path: Path,
                                               capsys: pytest.CaptureFixture[str]) -> None:
    texts = []
    for name in ("a", "b", "c"):
        seed = "9" if name != "c" else "10"
        assert run(["simulate", "gobot", MANUAL, "--duration", "5", "--seed", seed,
                    "--json", str(tmp_path / f"{name}.json")], capsys)[0] == 0
        texts.append((tmp_path / f"{name}.json").read_bytes())
    assert texts[0] == texts[1] != texts[2]


def test_simulate_takes_a_child_and_a_world(tmp_path: Path,
                                            capsys: pytest.CaptureFixture[str]) -> None:
    world = tmp_path / "w.toml"
    world.write_text("[space]\nmats_x = 9\n")
    status, out, err = run(["simulate", "gobot", MANUAL, "--duration", "2",
                            "--world", str(world), "--child", "age=6,seed=3",
                            "--json", str(tmp_path / "log.json")], capsys)
    assert status == 0, err
    assert out.startswith("child: 6.0 years")
    header = json.loads((tmp_path / "log.json").read_text())["header"]
    assert header["params"]["space"]["mats_x"] == 9 and header["child"]["age"] == 6.0


@pytest.mark.parametrize(("extra", "message"), [
    (["--world", "WORLD"], "w.toml:2: error: unknown key 'robot.wings'"),
    (["--child", "age=old"], "age=old is not a number"),
    (["--svg", "run.png"], "the GoBot picture is an .svg file"),
])
def test_simulate_errors_are_one_clear_line(extra: list[str], message: str, tmp_path: Path,
                                            capsys: pytest.CaptureFixture[str]) -> None:
    (tmp_path / "w.toml").write_text("[robot]\nwings = 2\n")
    extra = [str(tmp_path / "w.toml") if a == "WORLD" else a for a in extra]
    status, out, err = run(["simulate", "gobot", MANUAL, "--duration", "1"] + extra,
                           capsys)
    assert status == 1 and out == ""
    assert message in err and "Traceback" not in err and len(err.splitlines()) == 1


def test_a_tree_with_a_leaf_the_world_does_not_know(tmp_path: Path,
                                                    capsys: pytest.CaptureFixture[str]) -> None:
    tree = tmp_path / "dance.xml"
    tree.write_text(DANCE)
    status, _, err = run(["simulate", "gobot", str(tree), "--duration", "1"], capsys)
    assert status == 1 and "is not registered by this world" in err and str(tree) in err


# ---------------------------------------------------------------- study gobot


@pytest.fixture(scope="module")
def study_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("study") / "new" / "folder"  # created by the study
    status = cli.main(["study", "gobot", "--participants", "3", "--phase-minutes", "0.25",
                       "--seed", "6", "--out", str(out),
                       "--tree", f"again={SYNTHESIZED}"])
    assert status == 0
    return out


def test_study_writes_results_figures_and_report(study_dir: Path) -> None:
    out = study_dir
    assert sorted(p.name for p in out.iterdir()) == [".btsynth-study", "fig9.png", "fig9.svg",
                                                     "report.md", "results.json"]
    results = json.loads((out / "results.json").read_text())
    assert results["study"]["conditions"] == ["control", "M-BT", "S-BT", "LIDAR", "again"]
    assert results["study"]["trees"]["S-BT"]["source"].startswith("compiled from ")
    assert results["study"]["participants"] == 3 and results["study"]["phase_seconds"] == 15
    assert results["tests"]["mean_distance"]["df"] == [2, 4]
    assert (out / "fig9.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    report = (out / "report.md").read_text()
    assert report.startswith("# GoBot study, simulated: 3 children, seed 6")
    assert "F(2, 4)" in report and "of 3 children were closer to the robot" in report
    assert "**again.**" in report and "**LIDAR.**" in report
    assert results["study"]["beside"] == ["LIDAR", "again"]
    for p in results["participants"]:  # every condition counterbalanced
        assert set(p["phases"]) == set(p["order"]) == set(results["study"]["conditions"])
    assert {p["order"][-1] for p in results["participants"]} != {"again"}


def test_study_prints_the_tests(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    status, out, err = run(["study", "gobot", "--participants", "2", "--phase-minutes", "0.1",
                            "--seed", "1", "--out", str(tmp_path), "--no-lidar"], capsys)
    assert status == 0, err
    assert out.splitlines()[0].startswith("mean_distance: F(2, 2) = undefined; vs control: ")
    assert "LIDAR" not in out and out.splitlines()[-1].startswith("wrote ")


@pytest.mark.parametrize(("extra", "message"), [
    (["--tree", "nofile"], "--tree nofile: write NAME=FILE"),
    (["--tree", "control=TREE"], "control is the inactive robot"),
    (["--tree", "x=missing.xml"], "missing.xml: cannot read"),
    (["--tree", "x=TXT"], "read trees from .xml (BT.CPP) or .tree"),
    (["--tree", "x=DANCE"], "is not registered by this world"),
    (["--world", "WORLD"], "w.toml:2: error: 'robot.keep_away_range' must be a number"),
    (["--domain", "missing.ppddl"], "missing.ppddl"),
])
def test_study_errors_are_one_clear_line(extra: list[str], message: str, tmp_path: Path,
                                         capsys: pytest.CaptureFixture[str]) -> None:
    (tmp_path / "w.toml").write_text("[robot]\nkeep_away_range = 'far'\n")
    (tmp_path / "t.txt").write_text("")
    (tmp_path / "dance.xml").write_text(DANCE)
    names = {"WORLD": "w.toml", "TREE": "dance.xml", "TXT": "t.txt", "DANCE": "dance.xml"}
    args = []
    for a in extra:
        for key, file in names.items():
            a = a.replace(key, str(tmp_path / file))
        args.append(a)
    status, out, err = run(["study", "gobot", "--participants", "2", "--phase-minutes", "0.05",
                            "--out", str(tmp_path / "out")] + args, capsys)
    assert status == 1 and out == ""
    assert message in err and "Traceback" not in err
    assert not (tmp_path / "out" / "results.json").exists()


def test_study_refuses_an_out_it_cannot_write(tmp_path: Path,
                                              capsys: pytest.CaptureFixture[str]) -> None:
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    status, out, err = run(["study", "gobot", "--participants", "2", "--phase-minutes", "0.05",
                            "--out", str(blocker / "out")], capsys)
    assert status == 1 and out == ""
    assert err.startswith(f"{blocker / 'out'}: cannot write the study there: ")


def test_study_is_listed(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit):
        cli.main(["study", "--help"])
    assert "gobot" in capsys.readouterr().out
