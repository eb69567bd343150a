"""The table mock and `btsynth simulate`: states files, output, and located errors."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

import cli
from bt_runtime.mocks.table import StatesError, read_states

TREE = """<root BTCPP_format="4" main_tree_to_execute="T">
  <BehaviorTree ID="T">
    <Fallback>
      <Sequence>
        <Near name="(near child)"/>
        <Bubbles name="(bubbles)"/>
      </Sequence>
      <Follow name="(follow)"/>
    </Fallback>
  </BehaviorTree>
  <TreeNodesModel><Condition ID="Near"/><Action ID="Bubbles"/><Action ID="Follow"/>
  </TreeNodesModel>
</root>
"""


def test_json_lines_csv_and_simulate_json_read_alike(tmp_path: Path) -> None:
    lines = '{"true_atoms": ["(near  child)"]}\n\n{"true_atoms": []}\n'
    csv = "(near child),(far child)\n1,0\nfalse,TRUE\n"
    steps = json.dumps({"steps": [{"tick": 0, "true_atoms": ["(near child)"]},
                                  {"tick": 1, "true_atoms": []}]})
    assert read_states(lines) == [("(near child)",), ()]
    assert read_states(csv) == [("(near child)",), ("(far child)",)]
    assert read_states(steps) == [("(near child)",), ()]


@pytest.mark.parametrize("text", [
    '{"true_atoms": ["(near child)"]}\n{"true_atoms": []}\n',
    "(near child),(far child)\n1,0\n",
    json.dumps({"steps": [{"tick": 0, "true_atoms": ["(near child)"]}]}),
])
def test_a_byte_order_mark_is_skipped(text: str) -> None:
    # It used to make JSON lines read as CSV, and the first CSV column '(\ufeff near child)'.
    assert read_states("\ufeff" + text) == read_states(text)
    assert read_states("\ufeff" + text)[0] == ("(near child)",)


@pytest.mark.parametrize("text, message", [
    ('{"true_atoms": ["(a)"]}\n{"true_atoms": [1]}\n',
     's.txt:2: error: "true_atoms" in this line must be a list of strings'),
    ('{"true_atoms": ["(a)"]}\n{"true_atoms": \n', "s.txt:2: error: not JSON"),
    ('{"atoms": []}\n', 's.txt:1: error: this line needs a "true_atoms" list'),
    ("(a),(b)\n1,0\n1\n", "s.txt:3: error: 1 cells, but the header has 2 atoms"),
    ("(a),(b)\n1,maybe\n", "s.txt:2: error: cell 'maybe' for (b) is not 1/0 or true/false"),
    ("(a),\n1,0\n", "s.txt:1: error: every column of the header names an atom"),
    ("\n\n", "s.txt: error: no states in this file"),
])
def test_bad_states_files_are_located(text: str, message: str) -> None:
    with pytest.raises(StatesError) as error:
        read_states(text, "s.txt")
    assert str(error.value).startswith(message)


def write(tmp_path: Path, name: str, text: str) -> str:
    path = tmp_path / name
    path.write_text(text)
    return str(path)


def test_simulate_prints_each_tick_and_writes_json(tmp_path: Path,
                                                   capsys: pytest.CaptureFixture[str]) -> None:
    tree = write(tmp_path, "t.xml", TREE)
    states = write(tmp_path, "s.csv", "(near child)\n1\n0\n1\n")
    out_json = tmp_path / "run.json"
    assert cli.main(["simulate", "table", tree, states, "--json",
                     str(out_json), "--trace"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[0].split() == ["tick", "time", "status", "actions"]
    assert out[1].split() == ["0", "0.0", "s", "SUCCESS", "(bubbles)"]
    assert out[2:7] == ["    Fallback: SUCCESS", "      Sequence: SUCCESS",
                        "        (near child): SUCCESS", "        (bubbles): SUCCESS",
                        out[6]]
    assert out[6].split() == ["1", "0.1", "s", "SUCCESS", "(follow)"]
    assert out[-1] == "3 ticks at 10 Hz; (bubbles) ×2, (follow) ×1"
    data = json.loads(out_json.read_text())
    assert data["steps"][1] == {"tick": 1, "time": 0.1, "true_atoms": [],
                                "actions": ["(follow)"], "status": "SUCCESS"}


@pytest.mark.parametrize("encoding", ["utf-8-sig", "utf-16"])
def test_simulate_reads_files_with_a_byte_order_mark(encoding: str, tmp_path: Path,
                                                      capsys: pytest.CaptureFixture[str]) -> None:
    def run(tree: str, states: str) -> str:
        assert cli.main(["simulate", "table", tree, states]) == 0
        return capsys.readouterr().out

    plain = run(write(tmp_path, "t.xml", TREE), write(tmp_path, "s.csv", "(near child)\n1\n0\n"))
    marked = tmp_path / "marked"
    marked.mkdir()
    (marked / "t.xml").write_bytes(TREE.encode(encoding))
    (marked / "s.csv").write_bytes("(near child)\n1\n0\n".encode(encoding))
    (marked / "s.jsonl").write_bytes(
        '{"true_atoms": ["(near child)"]}\n{"true_atoms": []}\n'.encode(encoding))
    assert run(str(marked / "t.xml"), str(marked / "s.csv")) == plain
    assert run(str(marked / "t.xml"), str(marked / "s.jsonl")) == plain


def test_long_actions_and_the_clock(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    tree = write(tmp_path, "t.xml", TREE)
    states = write(tmp_path, "s.csv", "(near child)\n1\n0\n0\n")
    assert cli.main(["simulate", "table", tree, states,
                     "--action-ticks", "2", "--hz", "4"]) == 0
    rows = [line.split() for line in capsys.readouterr().out.splitlines()[1:4]]
    assert rows == [["0", "0.0", "s", "RUNNING", "(bubbles)"],
                    ["1", "0.2", "s", "SUCCESS", "(bubbles)"],  # not re-checked: memory
                    ["2", "0.5", "s", "RUNNING", "(follow)"]]


def test_a_misspelt_predicate_is_warned_about(tmp_path: Path,
                                             capsys: pytest.CaptureFixture[str]) -> None:
    tree = write(tmp_path, "t.xml", TREE)
    states = write(tmp_path, "s.jsonl", '{"true_atoms": ["(naer child)"]}\n')
    assert cli.main(["simulate", "table", tree, states]) == 0
    assert "warning: no condition of the tree reads the predicate of (naer child)" in \
        capsys.readouterr().err


@pytest.mark.parametrize("tree_text, states_text, message", [
    (TREE.replace("<Fallback>", "<Switch2>").replace("</Fallback>", "</Switch2>"),
     "(a)\n1\n", "t.xml:3: error: Switch2 'Switch2': Wrong number of children in SwitchNode"),
    (TREE, '{"true_atoms": "(a)"}\n', 's.txt:1: error: "true_atoms" in this line must be'),
    (TREE.replace('<Follow name="(follow)"/>', "<Parallel success_count=\"3\"><Follow/>"
                  "</Parallel>"), "(a)\n1\n",
     "t.xml:8: error: Parallel 'Parallel': Number of children is less than threshold. Can "
     "never succeed."),
])
def test_simulate_errors_exit_1_with_a_location(tree_text: str, states_text: str,
                                                message: str, tmp_path: Path,
                                                capsys: pytest.CaptureFixture[str],
                                                monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    write(tmp_path, "t.xml", tree_text)
    write(tmp_path, "s.txt", states_text)
    assert cli.main(["simulate", "table", "t.xml", "s.txt"]) == 1
    assert message in capsys.readouterr().err


def test_simulate_needs_states(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    tree = write(tmp_path, "t.xml", TREE)
    with pytest.raises(SystemExit) as usage:
        cli.main(["simulate", "table", tree])
    assert usage.value.code == 2
    assert "the following arguments are required: STATES" in capsys.readouterr().err
    assert cli.main(["simulate", "table", tree,
                     str(tmp_path / "none.jsonl")]) == 1
    assert "cannot read" in capsys.readouterr().err


@pytest.mark.parametrize("option", [["--hz", "0"], ["--action-ticks", "0"], ["--hz", "fast"]])
def test_bad_numbers_are_usage_errors(option: list[str], tmp_path: Path,
                                      capsys: pytest.CaptureFixture[str]) -> None:
    tree = write(tmp_path, "t.xml", TREE)
    with pytest.raises(SystemExit) as exit_:
        cli.main(["simulate", "table", tree, "s.csv", *option])
    assert exit_.value.code == 2
    assert f"argument {option[0]}:" in capsys.readouterr().err


def test_the_timeline_picture(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    import xml.etree.ElementTree as ET

    tree = write(tmp_path, "t.xml", TREE)
    states = write(tmp_path, "s.csv", "(near child)\n1\n0\n1\n")
    pictures = [tmp_path / "a.svg", tmp_path / "b.svg"]
    for picture in pictures:
        assert cli.main(["simulate", "table", tree, states,
                         "--action-ticks", "2", "--svg", str(picture), "--title", "t"]) == 0
    assert pictures[0].read_bytes() == pictures[1].read_bytes()
    svg = ET.parse(pictures[0]).getroot()
    ns = "{http://www.w3.org/2000/svg}"
    texts = [t.text for t in svg.iter(ns + "text")]
    assert texts[:4] == ["t", "(near child)", "(bubbles)", "tree"]  # (follow): never ticked
    tips = [t.text for t in svg.iter(ns + "title")]
    assert tips[:2] == ["tick 0: (near child) true", "tick 2: (near child) true"]
    assert "tick 1: (bubbles), tree SUCCESS" in tips and "tick 2: (bubbles), tree RUNNING" in tips
    capsys.readouterr()
    assert cli.main(["simulate", "table", tree, states, "--svg",
                     str(tmp_path / "x.png")]) == 1
    assert "the timeline is an .svg file" in capsys.readouterr().err
