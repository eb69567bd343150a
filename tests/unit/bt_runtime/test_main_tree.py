"""A file of several BehaviorTrees that does not say which one runs: btsynth takes the one
no SubTree names (else the first) and says so, since BT.CPP 4's createTreeFromFile would
refuse the file."""

from __future__ import annotations

from pathlib import Path

import pytest

import cli

TWO = """<root BTCPP_format="4"{main}>
  <BehaviorTree ID="{first}"><AlwaysSuccess/></BehaviorTree>
  <BehaviorTree ID="{second}"><Sequence><SubTree ID="{named}"/></Sequence></BehaviorTree>
</root>
"""


@pytest.mark.parametrize(("main", "named", "note"), [
    ("", "Helper", "btsynth takes 'Main' (the one no SubTree names)"),
    ("", "Other", "btsynth takes 'Helper' (the first)"),
    (' main_tree_to_execute="Main"', "Helper", None),
])
def test_which_tree_runs_is_said_when_the_file_does_not_say(
        main: str, named: str, note: str | None, tmp_path: Path,
        capsys: pytest.CaptureFixture[str]) -> None:
    path = tmp_path / "two.xml"
    (tmp_path / "other.xml").write_text(
        '<root BTCPP_format="4"><BehaviorTree ID="Other"><AlwaysFailure/></BehaviorTree>'
        "</root>")
    text = TWO.format(main=main, first="Helper", second="Main", named=named)
    if named == "Other":
        text = text.replace("<BehaviorTree", '<include path="other.xml"/><BehaviorTree', 1)
    path.write_text(text)
    assert cli.main(["render", str(path), "-o", str(tmp_path / "t.svg")]) == 0
    err = capsys.readouterr().err
    if note is None:
        assert "note:" not in err
    else:
        assert f"note: {path}: 2 BehaviorTrees and no main_tree_to_execute: {note}" in err
        assert "createTreeFromFile refuses such a file" in err


def test_a_state_the_picture_cannot_show_names_the_file(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = tmp_path / "two.xml"
    path.write_text(TWO.format(main=' main_tree_to_execute="Main"', first="Helper",
                               second="Main", named="Helper"))
    assert cli.main(["render", str(path), "--state", "(x)", "-o", str(tmp_path / "t.svg")]) \
        == 1
    assert capsys.readouterr().err == \
        f"{path}:3: error: a SubTree node has no one-tick meaning here\n"
