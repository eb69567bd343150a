"""Error snapshots for trees users write: each file of tests/errors/trees and the exact
message it must produce (`--update-golden` rewrites them), located at the file's line."""

from __future__ import annotations

from pathlib import Path

import pytest

import cli
from bt_runtime.engine import Engine, Leaf, Registry
from bt_runtime.spec import SUCCESS, Status, TreeError, from_xml

ROOT = Path(__file__).resolve().parents[3]
FOLDER = ROOT / "tests" / "errors" / "trees"


def engine(path: str) -> Engine:
    """The tree on a registry that binds OpenGripper, ThinkWhatToSay (which writes
    nothing) and SaySomething (which reads its message)."""
    def say(leaf: Leaf) -> Status:
        print(leaf.input("message"))
        return SUCCESS

    tree = from_xml((ROOT / path).read_text(encoding="utf-8"), path)
    registry = (Registry().action("OpenGripper", lambda leaf: SUCCESS)
                .action("ThinkWhatToSay", lambda leaf: SUCCESS).action("SaySomething", say))
    run = Engine(tree, registry, path=path)
    run.tick()
    return run


def convert(path: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> str:
    assert cli.main(["convert", str(ROOT / path), str(tmp_path / "out.tree")]) == 1
    return capsys.readouterr().err.replace(str(ROOT) + "/", "")


CASES = {
    "unregistered_leaf": "engine",
    "script_does_not_parse": "engine",
    "port_never_written": "engine",
    "tree_cannot_hold_a_port": "convert",
}


@pytest.mark.parametrize("name", sorted(CASES))
def test_error_snapshot(name: str, tmp_path: Path, capsys: pytest.CaptureFixture[str],
                        update_golden: bool) -> None:
    path = f"tests/errors/trees/{name}.xml"
    if CASES[name] == "engine":
        with pytest.raises(TreeError) as caught:
            engine(path)
        message = str(caught.value) + "\n"
    else:
        message = convert(path, tmp_path, capsys)
    expected = FOLDER / f"{name}.expected"
    if update_golden:
        expected.write_text(message, encoding="utf-8")
    assert message == expected.read_text(encoding="utf-8")
    assert message.startswith(f"{path}:")  # located: the file and its line
