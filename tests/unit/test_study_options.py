"""Every study that compiles a tree takes the model and tree options of `compile`, and they
reach the compile (issue 21); `--out` is checked before any work."""

from __future__ import annotations

from pathlib import Path

import pytest

import cli

STUDIES = [["gobot", "--participants", "1", "--phase-minutes", "0.05", "--no-lidar"],
           ["nao-prompting", "--participants", "1"],
           ["nao-imitation", "--asd", "1", "--td", "0", "--pilots", "0"],
           ["aba", "--sessions", "1", "--sweep", ""]]


@pytest.mark.parametrize("study", STUDIES, ids=[s[0] for s in STUDIES])
def test_a_model_option_reaches_the_compile(study: list[str], tmp_path: Path,
                                            capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "out"
    assert cli.main(["study", *study, "--max-states", "3", "--out", str(out)]) == 1
    assert "more than --max-states 3" in capsys.readouterr().err
    assert not out.exists() or not any(out.iterdir())  # nothing written


def test_the_discount_reaches_the_gobot_compile(tmp_path: Path,
                                                capsys: pytest.CaptureFixture[str]) -> None:
    # GoBot's model is continuing: with --discount 1 the compile refuses, as compile does.
    assert cli.main(["study", *STUDIES[0], "--discount", "1", "--out", str(tmp_path)]) == 1
    assert "--discount 1 (expected total reward) needs every policy to end" in \
        capsys.readouterr().err


@pytest.mark.parametrize("study", STUDIES, ids=[s[0] for s in STUDIES])
def test_out_is_checked_before_any_work(study: list[str], tmp_path: Path,
                                        capsys: pytest.CaptureFixture[str]) -> None:
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "notes.txt").write_text("a user's own file")
    assert cli.main(["study", *study, "--out", str(mine)]) == 1
    assert "holds files a study did not write" in capsys.readouterr().err
    assert sorted(p.name for p in mine.iterdir()) == ["notes.txt"]
    blocked = tmp_path / "file"
    blocked.write_text("x")
    assert cli.main(["study", *study, "--out", str(blocked / "out")]) == 1
    assert "cannot write the study there" in capsys.readouterr().err
