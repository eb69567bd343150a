"""render, convert and diff refuse what BT.CPP could not build (the check `simulate` makes
when it builds a tree, without a world), read XML trees as UTF-8 (or the encoding their
declaration names) and refuse other bytes at their line and column, and every message
about a tree names its file."""

from __future__ import annotations

from pathlib import Path

import pytest

import cli

ROOT = Path(__file__).resolve().parents[1].parent
GOBOT = ROOT / "domains" / "gobot.ppddl"
GOBOT_TREE = ROOT / "docs" / "gobot.xml"


def xml(body: str, extra: str = "", head: str = "") -> str:
    return (f'{head}<root BTCPP_format="4" main_tree_to_execute="A">\n'
            f'  <BehaviorTree ID="A">{body}</BehaviorTree>\n{extra}</root>\n')


def run(args: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str]:
    status = cli.main(args)
    return status, capsys.readouterr().err


BAD = {
    "selfcycle": ('<Sequence><AlwaysSuccess/><SubTree ID="A"/></Sequence>',
                  "2: error: SubTree 'A' contains itself (A → A)"),
    "emptyseq": ("<Sequence/>", "2: error: The node 'Sequence' must have 1 or more children"),
    "inverter": ("<Inverter><Foo/><Bar/></Inverter>",
                 "2: error: The node 'Inverter' must have exactly 1 child"),
    "switch": ('<Switch3 variable="{v}" case_1="a"><AlwaysSuccess/></Switch3>',
               "2: error: Switch3 'Switch3': 3 cases and the default need 4 children"),
    "parallel": ('<Parallel success_count="5"><AlwaysSuccess/></Parallel>',
                 '2: error: Parallel \'Parallel\': success_count="5" with 1 child'),
    "repeat": ('<Repeat num_cycles="abc"><AlwaysSuccess/></Repeat>',
               '2: error: The port with name "num_cycles" and value "abc" can not be'),
    "script": ('<Sequence><Script code="x := ((((1+"/><FollowSounds/></Sequence>',
               "2: error: Script 'Script': the script 'x := ((((1+' does not parse"),
}


@pytest.mark.parametrize("name", sorted(BAD))
@pytest.mark.parametrize("command", ["render", "convert", "diff"])
def test_render_convert_and_diff_refuse_what_bt_cpp_could_not_build(
        name: str, command: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    body, message = BAD[name]
    bad = tmp_path / f"{name}.xml"
    bad.write_text(xml(body), encoding="utf-8")
    good = tmp_path / "good.xml"
    good.write_text(xml("<Sequence><Foo/><Bar/></Sequence>"), encoding="utf-8")
    args = {"render": ["render", str(bad), "-o", str(tmp_path / "out.svg")],
            "convert": ["convert", str(bad), str(tmp_path / "out.tree")],
            "diff": ["diff", str(good), str(bad)]}[command]
    status, err = run(args, capsys)
    assert status == 1 and err.startswith(f"{bad}:{message}"), err
    assert not (tmp_path / "out.svg").exists() and not (tmp_path / "out.tree").exists()


def test_a_valid_tree_with_a_users_own_nodes_still_renders_converts_and_diffs(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    tree = tmp_path / "own.xml"
    tree.write_text(xml('<MyControl><Detect target="{t}"/><Parallel success_count="2">'
                        '<Grasp/><Look/></Parallel><Script code="n := n + 1"/></MyControl>'),
                    encoding="utf-8")
    assert run(["render", str(tree), "-o", str(tmp_path / "own.svg")], capsys)[0] == 0
    assert run(["convert", str(tree), str(tmp_path / "own2.xml")], capsys)[0] == 0
    assert run(["diff", str(tree), str(tmp_path / "own2.xml")], capsys)[0] == 0


def test_an_undefined_subtree_is_a_note_not_a_refusal(tmp_path: Path,
                                                      capsys: pytest.CaptureFixture[str]
                                                      ) -> None:
    tree = tmp_path / "main.xml"
    tree.write_text(xml('<Sequence><Say/><SubTree ID="SubA"/></Sequence>'), encoding="utf-8")
    status, err = run(["convert", str(tree), str(tmp_path / "out.xml")], capsys)
    assert status == 0
    assert f"note: {tree}:2: SubTree 'SubA' names no tree of this file" in err


def test_an_empty_sequence_is_not_converted_to_a_tree_file_that_cannot_be_read_back(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    tree = tmp_path / "es.xml"
    tree.write_text(xml("<Sequence/>"), encoding="utf-8")
    status, _ = run(["convert", str(tree), str(tmp_path / "es.tree")], capsys)
    assert status == 1 and not (tmp_path / "es.tree").exists()


# ---------------------------------------------------------------- encodings

def test_a_byte_that_is_not_utf8_is_refused_at_its_line_and_column(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    tree = tmp_path / "bad.xml"
    tree.write_bytes(xml("<Sequence><Sou@nds/></Sequence>",
                         head='<?xml version="1.0" encoding="UTF-8"?>\n')
                     .encode("utf-8").replace(b"@", b"\xff"))
    for args in (["convert", str(tree), str(tmp_path / "out.xml")],
                 ["render", str(tree), "-o", str(tmp_path / "out.svg")]):
        status, err = run(args, capsys)
        assert (status, err) == (1, f"{tree}:3:38: error: not UTF-8 (byte 0xff)\n")
    assert not (tmp_path / "out.xml").exists()


def test_bad_bytes_in_a_comment_are_refused_too_not_dropped(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    tree = tmp_path / "comment.xml"
    tree.write_bytes(b"<!-- caf\xe9 -->\n" + xml("<Foo/>").encode("utf-8"))
    states = tmp_path / "s.jsonl"
    states.write_text('{"true_atoms": []}\n', encoding="utf-8")
    status, err = run(["simulate", "table", str(tree), str(states)], capsys)
    assert (status, err) == (1, f"{tree}:1:9: error: not UTF-8 (byte 0xe9)\n")


def test_an_included_file_that_is_not_utf8_is_refused_naming_both(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    (tmp_path / "sub.xml").write_bytes(
        b'<root BTCPP_format="4"><BehaviorTree ID="S"><X\xc3/></BehaviorTree></root>')
    tree = tmp_path / "main.xml"
    tree.write_text(xml('<SubTree ID="S"/>', head='<?xml version="1.0"?>\n')
                    .replace('main_tree_to_execute="A">',
                             'main_tree_to_execute="A">\n<include path="sub.xml"/>'),
                    encoding="utf-8")
    status, err = run(["convert", str(tree), str(tmp_path / "out.xml")], capsys)
    assert status == 1
    assert err.startswith(f"{tree}:3: error: <include path=\"sub.xml\">: ")
    assert f"{tmp_path / 'sub.xml'}:1:47: error: not UTF-8 (byte 0xc3)" in err


def test_the_encoding_an_xml_declaration_names_is_read(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    text = xml('<Sequence><Caf\xe9 name="(café)"/></Sequence>',
               head='<?xml version="1.0" encoding="ISO-8859-1"?>\n')
    tree = tmp_path / "latin1.xml"
    tree.write_bytes(text.encode("latin-1"))
    out = tmp_path / "out.xml"
    assert run(["convert", str(tree), str(out)], capsys)[0] == 0
    assert 'name="(café)"' in out.read_text(encoding="utf-8")  # written as UTF-8
    unknown = tmp_path / "unknown.xml"
    unknown.write_text(xml("<Foo/>", head='<?xml version="1.0" encoding="klingon"?>\n'),
                       encoding="utf-8")
    status, err = run(["convert", str(unknown), str(tmp_path / "u.xml")], capsys)
    assert status == 1 and err.startswith(f"{unknown}:1: error: the XML declaration names "
                                          "the encoding 'klingon'")


@pytest.mark.parametrize("encoding", ["utf-8", "utf-8-sig", "utf-16"])
def test_utf8_with_or_without_its_mark_and_utf16_with_its_mark_are_read(
        encoding: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    tree = tmp_path / "t.xml"
    tree.write_bytes(xml('<Sequence><Foo name="(é ÿ)"/></Sequence>').encode(encoding))
    out = tmp_path / "out.xml"
    assert run(["convert", str(tree), str(out)], capsys)[0] == 0
    assert 'name="(é ÿ)"' in out.read_text(encoding="utf-8")


def test_ppddl_keeps_its_latin1_reading() -> None:
    """Left as it was: PPDDL files fall back to Latin-1 (`ppddl.text.decode`)."""
    from ppddl.text import decode
    assert decode(b"; caf\xe9\n") == "; café\n"


# ---------------------------------------------------------------- messages name the file

@pytest.mark.parametrize("side", ["a", "b"])
def test_diff_under_a_model_names_the_tree_a_message_is_about(
        side: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    odd = tmp_path / "repeat.xml"
    odd.write_text(xml('<Repeat num_cycles="2"><FollowSounds name="(follow-sounds)"/>'
                       "</Repeat>"), encoding="utf-8")
    pair = [str(GOBOT_TREE), str(odd)] if side == "b" else [str(odd), str(GOBOT_TREE)]
    status, err = run(["diff", *pair, "--domain", str(GOBOT)], capsys)
    assert (status, err) == (1, f"{odd}:2: error: a Repeat node has no one-tick meaning "
                                "here\n")


def test_diff_under_a_model_refuses_a_script_that_does_not_parse(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bad = tmp_path / "scriptonly.xml"
    bad.write_text(xml('<Sequence><Script code="x := ((((1+"/>'
                       '<FollowSounds name="(follow-sounds)"/></Sequence>'), encoding="utf-8")
    status, err = run(["diff", str(GOBOT_TREE), str(bad), "--domain", str(GOBOT)], capsys)
    assert status == 1 and err.startswith(f"{bad}:2: error: Script 'Script': the script")


def test_a_session_tree_without_the_prompting_subtree_is_named(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    session = tmp_path / "session.xml"
    session.write_text(xml("<AlwaysSuccess/>"), encoding="utf-8")
    status, err = run(["simulate", "nao-prompting", str(ROOT / "docs" / "nao_prompting.xml"),
                       "--session", str(session)], capsys)
    assert (status, err) == (1, f'{session}: error: the session tree has no <SubTree '
                                'ID="Prompting"/> to run the prompting tree in\n')
