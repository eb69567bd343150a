"""The NAO commands: `simulate nao-prompting | nao-imitation`, `study nao-prompting |
nao-imitation`, `grade`; their output, files, seeds and errors; the committed NAO trees and
pictures are what the commands make today."""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest

import cli
from bt_runtime.mocks.imitation import child as kid

ROOT = Path(__file__).resolve().parents[2]
PROMPTING = str(ROOT / "docs" / "nao_prompting.xml")
IMITATION = str(ROOT / "domains" / "nao_imitation.xml")
PRESS_LINE = re.compile(r"^ *(\d+\.\d) s  (assessment|main) +(JATT|NAME)  (assess|exploit|explore)"
                        r" +(left|right|-) +p([1-4]) +(hit|timeout) \((\d+\.\d) s\)$")


def run(args: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str, str]:
    status = cli.main(args)
    captured = capsys.readouterr()
    return status, captured.out, captured.err


# ---------------------------------------------------------------- simulate nao-prompting


def test_simulate_prompting_prints_every_press(tmp_path: Path,
                                               capsys: pytest.CaptureFixture[str]) -> None:
    log = tmp_path / "run.json"
    status, out, _ = run(["simulate", "nao-prompting", PROMPTING, "--child",
                          "f_jatt=2,f_name=3", "--seed", "4", "--json", str(log)], capsys)
    assert status == 0
    lines = out.splitlines()
    assert lines[0].startswith("NAO prompting: docs/nao_prompting.xml in "
                               "domains/nao_prompting_session.xml, seed 4; child f_jatt=2 "
                               "f_name=3 (given)")
    data = json.loads(log.read_text())
    printed = [PRESS_LINE.match(line) for line in lines]
    presses = [m.groups() for m in printed if m]
    logged = [(f"{p['time']:.1f}", t["phase"], t["task"].upper(), t["mode"], t["screen"] or "-",
               str(p["level"]), p["outcome"], f"{p['end'] - p['time']:.1f}")
              for t in data["trials"] for p in t["presses"]]
    assert presses == logged and len(presses) >= 24  # 24 sequences, every press a line
    assert any("profile by eq. (1) JATT" in line for line in lines)
    assert lines[-1].startswith("completed after")
    assert data["true_profile"] == {"jatt": 2, "name": 3} and data["seed"] == 4
    assert data["steps"][0]["tick"] == 0 and {"gaze", "screens", "robot"} <= set(data["steps"][0])


def test_simulate_prompting_same_seed_same_log(tmp_path: Path,
                                               capsys: pytest.CaptureFixture[str]) -> None:
    outs = []
    for seed in (7, 7, 8):
        status, out, _ = run(["simulate", "nao-prompting", PROMPTING, "--seed",
                              str(seed)], capsys)
        assert status == 0
        outs.append(out)
    assert outs[0] == outs[1] != outs[2]
    assert "(drawn from the population)" in outs[0]


@pytest.mark.parametrize("extra, message", [
    (["--child", "f_jatt=9,f_name=1"], "--child takes f_jatt=L,f_name=L with levels 1-5"),
    (["--child", "f_jatt=2"], "--child needs both f_jatt and f_name"),
    (["--session", "missing.xml"], "missing.xml: cannot read"),
    (["--world", "WORLD"], "WORLD:2: error: unknown key 'session.snippets' (known here: "),
    (["--svg", "run.png"], "run.png: the timeline is an .svg file"),
])
def test_simulate_prompting_errors(extra: list[str], message: str, tmp_path: Path,
                                   capsys: pytest.CaptureFixture[str]) -> None:
    world = tmp_path / "world.toml"
    world.write_text("[session]\nsnippets = 12.0\n")
    extra = [str(world) if a == "WORLD" else str(tmp_path / a) if a.endswith((".xml", ".png"))
             else a for a in extra]
    status, _, err = run(["simulate", "nao-prompting", PROMPTING, *extra], capsys)
    assert status == 1
    assert message.replace("WORLD", "world.toml") in err.replace(str(tmp_path) + "/", ""), err
    assert "Traceback" not in err


def test_simulate_prompting_refuses_a_tree_it_cannot_run(tmp_path: Path,
                                                         capsys: pytest.CaptureFixture[str]
                                                         ) -> None:
    tree = tmp_path / "dance.xml"
    tree.write_text('<root BTCPP_format="4" main_tree_to_execute="P"><BehaviorTree ID="P">'
                    '<Dance name="(dance)"/></BehaviorTree><TreeNodesModel>'
                    '<Action ID="Dance"/></TreeNodesModel></root>')
    status, _, err = run(["simulate", "nao-prompting", str(tree)], capsys)
    assert status == 1 and "an Action leaf 'Dance' ('(dance)') is not registered" in err
    session = tmp_path / "session.xml"
    session.write_text('<root BTCPP_format="4" main_tree_to_execute="S"><BehaviorTree ID="S">'
                       '<EndSession/></BehaviorTree></root>')
    status, _, err = run(["simulate", "nao-prompting", PROMPTING, "--session",
                          str(session)], capsys)
    assert status == 1 and 'no <SubTree ID="Prompting"/>' in err


# ---------------------------------------------------------------- simulate nao-imitation


def test_simulate_imitation_prints_speech_and_trials(tmp_path: Path,
                                                     capsys: pytest.CaptureFixture[str]
                                                     ) -> None:
    log = tmp_path / "run.json"
    args = ["simulate", "nao-imitation", IMITATION, "--child", "td,skill=0.5",
            "--gestures", "wave,reach-out", "--seed", "3", "--json", str(log)]
    status, out, _ = run(args, capsys)
    assert status == 0
    data = json.loads(log.read_text())
    assert data["gestures"] == ["wave", "reach-out"] and data["child"]["profile"] == "td"
    assert data["child"]["skill"] == 0.5
    for trial in data["trials"]:
        line = f"{trial['gesture']} {trial['trial']}"
        assert any(line in x and f"score {trial['score']:.2f} / 10 ({trial['band']})" in x
                   for x in out.splitlines()), line
    for said in data["speech"]:
        assert f'NAO: "{said["text"]}"' in out
    assert out.count("Let's play! I will copy you!") == 2
    assert out.splitlines()[-1].startswith("protocol violations refused: 0;")
    assert out.splitlines()[-1].endswith(", 0 outside it")
    again, _, _ = run(args[:-2], capsys)
    assert again == 0


def test_simulate_imitation_same_seed_same_run(capsys: pytest.CaptureFixture[str]) -> None:
    outs = [run(["simulate", "nao-imitation", IMITATION, "--seed", str(s)], capsys)[1]
            for s in (5, 5, 6)]
    assert outs[0] == outs[1] != outs[2]
    assert "ASD child" in outs[0]  # the default profile


@pytest.mark.parametrize("extra, message", [
    (["--gestures", "wave,clap"], "--gestures wave,clap: the gestures are wave, raise-one"),
    (["--child", "profile=adult"], "--child: the profiles are asd, td, not 'adult'"),
    (["--child", "age=40"], "--child: age is a number from 2.5 to 18, not '40'"),
    (["--child", "hand=both"], "--child: hand is right or left, not 'both'"),
    (["--child", "speed=3"], "--child takes td, asd or profile=, age=, skill=, hand= pairs"),
    (["--world", "WORLD"], "WORLD:2: error: 'kinect.fps' must be at most 1000, not 1e+09"),
])
def test_simulate_imitation_errors(extra: list[str], message: str, tmp_path: Path,
                                   capsys: pytest.CaptureFixture[str]) -> None:
    world = tmp_path / "world.toml"
    world.write_text("[kinect]\nfps = 1e9\n")
    extra = [str(world) if a == "WORLD" else a for a in extra]
    status, _, err = run(["simulate", "nao-imitation", IMITATION, *extra], capsys)
    assert status == 1
    assert message.replace("WORLD", str(world)) in err, err


# ---------------------------------------------------------------- studies


def study_files(out: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted(out.iterdir())}


@pytest.mark.slow  # three (two) studies with figures: 5-10 s
def test_study_prompting_is_byte_identical_for_a_seed(tmp_path: Path,
                                                      capsys: pytest.CaptureFixture[str]
                                                      ) -> None:
    made = []
    for name, seed in (("a", 3), ("b", 3)):
        status, out, err = run(["study", "nao-prompting", "--participants", "2", "--seed",
                                str(seed), "--out", str(tmp_path / name)], capsys)
        assert status == 0, err
        made.append(study_files(tmp_path / name))
    assert set(made[0]) == {"results.json", "figure.svg", "figure.png", "report.md",
                            ".btsynth-study"}
    assert made[0] == made[1]
    assert made[0]["figure.png"].startswith(b"\x89PNG")
    results = json.loads(made[0]["results.json"])
    assert results["study"]["sources"]["prompting"] == \
        "compiled from domains/nao_prompting.ppddl"
    child = results["children"][0]
    assert {"id", "true_profile", "first_mode", "first_screen", "samples", "profile",
            "trials"} <= set(child)
    assert {"phase", "task", "mode", "screen", "presses"} <= set(child["trials"][0])
    assert "profile JATT: eq. (1) exact for" in out and "wrote " in out
    assert "](figure.svg)" in made[0]["report.md"].decode()
    # the committed tree is the compiled one: the same study, but for where it came from
    status, _, _ = run(["study", "nao-prompting", "--participants", "2", "--seed", "3", "--out",
                        str(tmp_path / "d"), "--tree", PROMPTING], capsys)
    given = json.loads((tmp_path / "d" / "results.json").read_text())
    assert given["study"]["sources"]["prompting"] == "docs/nao_prompting.xml"
    given["study"]["sources"] = results["study"]["sources"]
    assert given == results


def tiny_pilot_world(tmp_path: Path) -> Path:
    text = kid.default_config_text()
    for key, value in (("adults", "1"), ("children", "1"), ("repetitions", "1"),
                       ("negatives", "1")):
        text = re.sub(rf"^{key} = \d+", f"{key} = {value}", text, count=1, flags=re.M)
    world = tmp_path / "tiny_pilot.toml"
    world.write_text(text)
    return world


@pytest.mark.slow  # three (two) studies with figures: 5-10 s
def test_study_imitation_is_byte_identical_for_a_seed(tmp_path: Path,
                                                      capsys: pytest.CaptureFixture[str]
                                                      ) -> None:
    world = tiny_pilot_world(tmp_path)
    made = []
    for name, seed in (("a", 2), ("b", 2)):
        status, out, err = run(["study", "nao-imitation", "--asd", "1", "--td", "1", "--seed",
                                str(seed), "--world", str(world), "--pilots", "2", "--out",
                                str(tmp_path / name)], capsys)
        assert status == 0, err
        made.append(study_files(tmp_path / name))
    assert set(made[0]) == {"results.json", "figure.svg", "figure.png", "report.md",
                            ".btsynth-study"}
    assert made[0] == made[1]
    results = json.loads(made[0]["results.json"])
    assert results["sources"]["tree"] == "compiled from domains/nao_imitation.ppddl"
    assert results["pilot"]["recordings"] == 8 and len(results["pilot"]["confusion"]) == 5
    assert [c["profile"] for c in results["children"]] == ["asd", "td"]
    for child in results["children"]:
        assert [len(s["gestures"]) for s in child["sessions"]] == [2, 2]
        assert sorted(g for s in child["sessions"] for g in s["gestures"]) == sorted(
            ["wave", "raise-one", "raise-two", "reach-out"])
    assert results["pilot"]["pilots"] == 2 and len(results["pilot"]["per_pilot"]) == 2
    assert results["pilot"]["negative_recordings"] > 0
    assert "grader pilot (synthetic recordings), 2 pilots: recognition" in out
    assert "## Grader validation pilot" in made[0]["report.md"].decode()


@pytest.mark.parametrize("args, message", [
    (["nao-prompting", "--domain", "missing.ppddl"], "missing.ppddl"),
    (["nao-prompting", "--world", "missing.toml"], "missing.toml: cannot read"),
    (["nao-prompting", "--tree", "missing.xml"], "missing.xml: cannot read"),
    (["nao-imitation", "--asd", "0", "--td", "0"], "a study needs at least one child"),
    (["nao-imitation", "--tree", "missing.xml"], "missing.xml: cannot read"),
    (["nao-prompting", "--out", "FILE"], "cannot write the study there"),
])
def test_study_errors(args: list[str], message: str, tmp_path: Path,
                      capsys: pytest.CaptureFixture[str]) -> None:
    blocker = tmp_path / "a_file"
    blocker.write_text("")
    args = [str(blocker / "out") if a == "FILE" else
            str(tmp_path / a) if a.startswith("missing") else a for a in args]
    if "--out" not in args:
        args += ["--out", str(tmp_path / "out")]
    status, _, err = run(["study", *args], capsys)
    assert status == 1
    assert message in err, err
    assert "Traceback" not in err
    assert not (tmp_path / "out" / "results.json").exists()


def test_study_usage_errors(capsys: pytest.CaptureFixture[str]) -> None:
    for args in (["nao-prompting", "--participants", "0", "--out", "x"],
                 ["nao-imitation", "--asd", "-1", "--out", "x"], ["nao-imitation"]):
        with pytest.raises(SystemExit) as exit_:
            cli.main(["study", *args])
        assert exit_.value.code == 2
    capsys.readouterr()


# ---------------------------------------------------------------- grade


@pytest.fixture(scope="module")
def wave_file(tmp_path_factory: pytest.TempPathFactory) -> Path:
    rng = np.random.default_rng(1)
    config = kid.load_config()
    body = kid.draw_body(config, 4.0, rng)
    p = kid.perform(config, body, "wave", "raise-hold", rng)
    frames = kid.render(config, body, kid.home_posture(config), p, 0.5, 0.0,
                        p.duration + 1.0, rng)
    path = tmp_path_factory.mktemp("frames") / "raise_hold.jsonl"
    path.write_text(frames.to_jsonl())
    return path


def test_grade_text_and_json(wave_file: Path, capsys: pytest.CaptureFixture[str]) -> None:
    status, out, _ = run(["grade", str(wave_file), "--gesture", "wave"], capsys)
    assert status == 0
    assert "wave: score 5.00 / 10" in out and "TC4 no" in out
    assert 'feedback: "Wave side by side!"' in out
    status, out, _ = run(["grade", str(wave_file), "--gesture", "wave", "--json", "-"], capsys)
    data = json.loads(out)
    assert data["score"] == 5.0 and data["pc"] is True and data["recognized"] == "not recognized"
    assert [tc["held"] for tc in data["tc"]] == [True, True, True, False, False, False]
    status, out, _ = run(["grade", str(wave_file), "--gesture", "auto", "--json", "-"], capsys)
    data = json.loads(out)
    assert set(data["scores"]) == {"wave", "raise-one", "raise-two", "reach-out"}
    assert data["recognized"] == "not recognized"
    status, out, _ = run(["grade", str(wave_file), "--gesture", "auto"], capsys)
    assert out.splitlines()[1] == "recognized: not recognized"


@pytest.mark.parametrize("text, message", [
    ("{\"t\": 0}\n", "frames.jsonl:1: error: \"joints\" must be an object"),
    ("\n\nnot json\n", "frames.jsonl:3: error: not JSON"),
    ("", "frames.jsonl: error: no frames in this file"),
])
def test_grade_errors(text: str, message: str, tmp_path: Path,
                      capsys: pytest.CaptureFixture[str]) -> None:
    path = tmp_path / "frames.jsonl"
    path.write_text(text)
    status, _, err = run(["grade", str(path), "--gesture", "wave"], capsys)
    assert status == 1
    assert f"{tmp_path}/{message}" in err, err
    status, _, err = run(["grade", str(tmp_path / "none.jsonl"), "--gesture", "wave"], capsys)
    assert status == 1 and "none.jsonl: cannot read" in err
    with pytest.raises(SystemExit):
        cli.main(["grade", str(path), "--gesture", "clap"])
    capsys.readouterr()


def test_grade_refuses_a_recording_it_cannot_grade(wave_file: Path, tmp_path: Path,
                                                   capsys: pytest.CaptureFixture[str]) -> None:
    """One frame, and the same gesture in millimetres: an error naming what is wrong."""
    lines = wave_file.read_text().splitlines()
    one = tmp_path / "one.jsonl"
    one.write_text(lines[0] + "\n")
    status, out, err = run(["grade", str(one), "--gesture", "wave"], capsys)
    assert (status, out) == (1, "")
    assert err == (f"{one}: error: 1 frame is too short to grade: a TC holds for 10 "
                   "consecutive frames, and the shortest window is 1 s\n")
    records = [json.loads(line) for line in lines]
    for r in records:
        r["joints"] = {k: [c * 1000 for c in v] for k, v in r["joints"].items()}
    millimetres = tmp_path / "mm.jsonl"
    millimetres.write_text("".join(json.dumps(r) + "\n" for r in records))
    status, out, err = run(["grade", str(millimetres), "--gesture", "wave"], capsys)
    assert status == 1 and out == "" and "the joints look like millimetres" in err


# ---------------------------------------------------------------- committed files


@pytest.mark.parametrize("model, committed, discount", [
    ("domains/nao_prompting.ppddl", "docs/nao_prompting.xml", "0.96"),
    pytest.param("domains/nao_prompting.ppddl", "docs/nao_prompting.xml", "1",
                 marks=pytest.mark.slow),
    ("domains/nao_imitation.ppddl", "domains/nao_imitation.xml", "0.96"),
    ("domains/nao_imitation.ppddl", "domains/nao_imitation.xml", "1"),
])
def test_the_committed_nao_trees_are_what_compile_gives(model: str, committed: str,
                                                        discount: str, tmp_path: Path,
                                                        capsys: pytest.CaptureFixture[str]
                                                        ) -> None:
    # The models are meant for --discount 1; the default discount gives the same trees.
    out = tmp_path / "tree.xml"
    status, _, err = run(["compile", str(ROOT / model), "-o", str(out), "--discount",
                          discount], capsys)
    assert status == 0, err
    assert out.read_bytes() == (ROOT / committed).read_bytes(), \
        f"{committed} is out of date: rerun `btsynth compile {model} -o {committed}`"


def test_the_prompting_tree_picture_is_up_to_date(tmp_path: Path,
                                                  capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "p.svg"
    assert run(["render", PROMPTING, "-o", str(out)], capsys)[0] == 0
    assert out.read_bytes() == (ROOT / "docs" / "nao_prompting.svg").read_bytes(), \
        "rerun `btsynth render docs/nao_prompting.xml -o docs/nao_prompting.svg`"


@pytest.mark.slow
@pytest.mark.parametrize("command", [
    ["study", "nao-prompting", "--participants", "11", "--seed", "0", "--out",
     "docs/nao_prompting_study"],
    pytest.param(["study", "nao-imitation", "--seed", "0", "--out", "docs/nao_imitation_study"],
                 marks=pytest.mark.reproduce),  # ten pilots: 3-4 minutes, `make reproduce`
], ids=["nao-prompting", "nao-imitation"])
def test_the_committed_studies_are_what_the_commands_make(command: list[str], tmp_path: Path,
                                                          monkeypatch: pytest.MonkeyPatch,
                                                          capsys: pytest.CaptureFixture[str]
                                                          ) -> None:
    monkeypatch.chdir(ROOT)
    status, _, err = run([*command[:-1], str(tmp_path)], capsys)
    assert status == 0, err
    assert study_files(tmp_path) == study_files(ROOT / command[-1]), \
        f"{command[-1]} is out of date: rerun `btsynth {' '.join(command)}`"
