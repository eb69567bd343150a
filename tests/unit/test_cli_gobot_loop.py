"""`btsynth study gobot-loop`: the files it writes, what it prints, its errors; and (slow) the
committed run in docs/gobot_loop reproduced byte for byte."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

import cli

ROOT = Path(__file__).resolve().parents[2]
TINY = ["--sessions", "2,1", "--phase-minutes", "0.3", "--held-out", "3",
        "--world-sessions", "1", "--explore-phases", "2"]
COMMITTED = (ROOT / "bench" / "RESULTS.md")


def run(args: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str, str]:
    try:
        status = cli.main(args)
    except SystemExit as stop:  # argparse's own refusals
        status = int(stop.code or 0)
    captured = capsys.readouterr()
    return status, captured.out, captured.err


@pytest.fixture(scope="module")
def loop_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("loop") / "new"  # created by the study
    assert cli.main(["study", "gobot-loop", *TINY, "--seed", "2", "--out", str(out)]) == 0
    return out


def test_the_loop_writes_its_files(loop_dir: Path) -> None:
    names = sorted(p.name for p in loop_dir.iterdir())
    assert names == [".btsynth-study", "gobot_fit_1.json", "gobot_fit_2.json",
                     "gobot_fitted_1.ppddl", "gobot_fitted_2.ppddl",
                     "gobot_fitted_limit.ppddl", "gobot_fitted_random.ppddl", "gobot_loop.png",
                     "gobot_loop.svg",
                     "gobot_refit_1.xml", "gobot_refit_2.xml", "gobot_refit_limit.xml",
                     "gobot_refit_random.xml", "gobot_robust_1.xml", "gobot_robust_2.xml",
                     "report.md", "results.json"]
    results = json.loads((loop_dir / "results.json").read_text())
    assert results["study"]["sessions"] == [1, 2]  # sorted
    assert results["study"]["phase_seconds"] == 18 and results["study"]["seed"] == 2
    assert results["study"]["domain"] == "domains/gobot.ppddl"
    assert results["study"]["trees"]["M-BT"]["source"] == "domains/gobot_manual.xml"
    assert (loop_dir / "gobot_loop.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert (loop_dir / "gobot_refit_1.xml").read_text().startswith("<?xml")


def test_the_loop_prints_one_line_per_count(tmp_path: Path,
                                            capsys: pytest.CaptureFixture[str]) -> None:
    status, out, err = run(["study", "gobot-loop", *TINY, "--out", str(tmp_path)], capsys)
    assert status == 0, err
    lines = out.splitlines()
    assert re.match(r" +1 sessions: \d+ transitions \(\d+ explained\), \d+ of 24 ", lines[0])
    assert lines[1].lstrip().startswith("robust: tree ") and "worst case" in lines[1]
    assert lines[2].lstrip().startswith("2 sessions: ") and "distance" in lines[2]
    assert lines[-1].startswith("wrote ")


@pytest.mark.parametrize(("extra", "message"), [
    (["--sessions", "a,b"], "--sessions a,b: write session counts such as 1,3,11,30"),
    (["--sessions", "0,3"], "a fit needs at least one session"),
    (["--sessions", "3,3"], "3 is given twice"),
    (["--sessions", ","], "give at least one session count"),
    (["--held-out", "2"], "at least 3 held-out children"),
    (["--held-out", "0"], "must be positive"),
    (["--world", "WORLD"], "w.toml:2: error: 'robot.keep_away_range' must be a number"),
    (["--domain", "missing.ppddl"], "missing.ppddl: cannot read"),
    (["--domain", "BROKEN"], "broken.ppddl:1:"),
    (["--manual", "TXT"], "read trees from .xml (BT.CPP) or .tree"),
    (["--manual", "DANCE"], "is not registered by this world"),
])
def test_errors_are_one_clear_line(extra: list[str], message: str, tmp_path: Path,
                                   capsys: pytest.CaptureFixture[str]) -> None:
    (tmp_path / "w.toml").write_text("[robot]\nkeep_away_range = 'far'\n")
    (tmp_path / "t.txt").write_text("")
    (tmp_path / "broken.ppddl").write_text("(define (domain d) (:action a :effect (p))\n")
    (tmp_path / "dance.xml").write_text(
        '<root BTCPP_format="4" main_tree_to_execute="T"><BehaviorTree ID="T">'
        '<Dance name="(dance)"/></BehaviorTree><TreeNodesModel><Action ID="Dance"/>'
        '</TreeNodesModel></root>')
    names = {"WORLD": "w.toml", "TXT": "t.txt", "DANCE": "dance.xml", "BROKEN": "broken.ppddl"}
    args = [str(tmp_path / names[a]) if a in names else a for a in extra]
    status, out, err = run(["study", "gobot-loop", *TINY, "--out", str(tmp_path / "out")]
                           + args, capsys)
    assert status != 0 and out == ""
    assert message in err and "Traceback" not in err
    assert not (tmp_path / "out" / "results.json").exists()


def test_an_out_it_cannot_write_is_refused(tmp_path: Path,
                                           capsys: pytest.CaptureFixture[str]) -> None:
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    status, out, err = run(["study", "gobot-loop", *TINY, "--out", str(blocker / "out")],
                           capsys)
    assert status == 1 and out == ""
    assert err.startswith(f"{blocker / 'out'}: cannot write the study there: ")


def test_the_loop_is_listed(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit):
        cli.main(["study", "--help"])
    assert "gobot-loop" in capsys.readouterr().out


@pytest.mark.slow
@pytest.mark.reproduce
@pytest.mark.parametrize("folder", ["gobot_loop", "gobot_loop_variant"])
def test_the_committed_run_is_reproduced(tmp_path: Path, folder: str) -> None:
    """docs/gobot_loop (the paper's model) and docs/gobot_loop_variant
    (domains/gobot_variant.ppddl) are what the commands in bench/RESULTS.md write (5-7
    minutes each: `make reproduce`, not `make test`)."""
    text = COMMITTED.read_text()
    found = re.search(rf"btsynth study gobot-loop ([^\n`]*) --out docs/{folder}(?!\w)", text)
    assert found, f"bench/RESULTS.md names the command that wrote docs/{folder}"
    args = found.group(1).split()
    assert cli.main(["study", "gobot-loop", *args, "--out", str(tmp_path)]) == 0
    docs = ROOT / "docs" / folder
    committed = sorted(p.name for p in docs.iterdir())
    assert committed == sorted(p.name for p in tmp_path.iterdir())
    for name in committed:
        assert (tmp_path / name).read_bytes() == (docs / name).read_bytes(), name


def test_the_command_defaults_are_the_studys() -> None:
    from bt_study import gobot_loop
    from btsynth.cli.studies import gobot_loop as face
    assert (face.WORLD_SESSIONS, face.EXPLORE_PHASES) == (gobot_loop.WORLD_SESSIONS,
                                                        gobot_loop.EXPLORE_PHASES)
    assert face.SESSIONS == ",".join(map(str, gobot_loop.SESSIONS))


@pytest.mark.slow
def test_the_variant_loop_senses_walking_and_holds_out_its_written_tree(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """`--domain domains/gobot_variant.ppddl --sbt docs/gobot.xml --no-models`: the paper's
    S-BT, the variant fitted, `(infant-walking)` and the last action sensed, the variant's
    own tree held out as `written`, no fitted models written."""
    out = tmp_path / "variant"
    status, _, err = run(["study", "gobot-loop", "--sessions", "1", "--phase-minutes", "0.2",
                          "--held-out", "3", "--world-sessions", "1", "--explore-phases", "1",
                          "--domain", str(ROOT / "domains" / "gobot_variant.ppddl"),
                          "--sbt", str(ROOT / "docs" / "gobot.xml"), "--no-models",
                          "--out", str(out)], capsys)
    assert status == 0, err
    assert not list(out.glob("gobot_fit*"))  # --no-models: no fitted models, no reports
    results = json.loads((out / "results.json").read_text())
    assert results["study"]["world"]["sensing"]["walking"] is True
    assert results["study"]["world"]["sensing"]["last_action"] is True
    assert results["study"]["trees"]["S-BT"]["source"].endswith("docs/gobot.xml")
    assert results["held_out"]["conditions"][:4] == ["control", "M-BT", "S-BT", "written"]
    assert set(results["held_out"]["vs_mbt"]) >= {"written", "refit-1", "robust-1"}
    assert results["written"]["nodes"] > 0 and (out / "gobot_written.xml").exists()
    assert results["fits"][0]["explained"] == results["fits"][0]["transitions"]
    states = {s["state"] for s in results["fits"][0]["tree"]["states"]}
    assert len(states) == 162 and "SP·S·W·after-KA+B" in states and "SP·S·W" in states
