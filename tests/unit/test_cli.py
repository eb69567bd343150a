"""The `btsynth` command: exit codes, output, domain lookup, and the README's examples."""

from __future__ import annotations

import argparse
import importlib
import re
import subprocess
import sys
from pathlib import Path

import pytest

import cli

ROOT = Path(__file__).resolve().parents[2]

DOMAIN = """(define (domain lamp)
  (:requirements :probabilistic-effects :rewards)
  (:predicates (on))
  (:action switch :effect (probabilistic 0.9 (and (on) (increase (reward) 1)))))
"""
PROBLEM = "(define (problem night) (:domain lamp) (:init) (:goal (on)))\n"


def run(args: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str, str]:
    status = cli.main(args)
    captured = capsys.readouterr()
    return status, captured.out, captured.err


def test_ok_files_and_summary(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    (tmp_path / "lamp.ppddl").write_text(DOMAIN)
    (tmp_path / "night.ppddl").write_text(PROBLEM)
    status, out, _ = run(["check", str(tmp_path / "lamp.ppddl"), str(tmp_path / "night.ppddl")],
                         capsys)
    assert status == 0
    lines = out.splitlines()
    assert lines[0] == f"{tmp_path / 'lamp.ppddl'}: ok"
    assert lines[1] == f"{tmp_path / 'night.ppddl'}: ok"
    assert "domain lamp: 0 types, 0 constants, 1 predicates, 1 actions" in lines
    assert "problem night: 0 objects, 0 facts in :init, goal yes" in lines
    assert lines[-1] == "2 passed, 0 failed"


def test_a_problem_finds_its_domain_in_its_folder(tmp_path: Path,
                                                 capsys: pytest.CaptureFixture[str]) -> None:
    (tmp_path / "lamp.ppddl").write_text(DOMAIN)
    (tmp_path / "night.ppddl").write_text(PROBLEM.replace("(on)))", "(off)))"))
    status, _, err = run(["check", str(tmp_path / "night.ppddl")], capsys)
    assert status == 1
    assert err.splitlines()[0] == (f"{tmp_path / 'night.ppddl'}:1:55: error: undeclared "
                                   "predicate 'off'; --lenient declares it implicitly, as "
                                   "MDPSim does")


def test_a_folder_is_searched_and_failures_counted(tmp_path: Path,
                                                  capsys: pytest.CaptureFixture[str]) -> None:
    (tmp_path / "sub").mkdir()
    (tmp_path / "sub" / "lamp.pddl").write_text(DOMAIN)
    (tmp_path / "sub" / "night.ppddl").write_text(PROBLEM)
    (tmp_path / "broken.pddl").write_text("(define (domain x)")
    (tmp_path / "notes.txt").write_text("not PPDDL")
    status, out, err = run(["check", str(tmp_path)], capsys)
    assert status == 1
    assert err.splitlines() == [f"{tmp_path / 'broken.pddl'}:1:1: error: this '(' is never "
                                "closed"]
    assert out.splitlines() == [
        f"{tmp_path / 'sub' / 'lamp.pddl'}: ok",
        f"{tmp_path / 'sub' / 'night.ppddl'}: ok",
        "2 passed, 1 failed",
    ]


def test_a_problem_without_domain_uses_the_only_domain(tmp_path: Path,
                                                       capsys: pytest.CaptureFixture[str]
                                                       ) -> None:
    (tmp_path / "both.ppddl").write_text(DOMAIN + "(define (problem p) (:goal (on)))")
    status, out, _ = run(["check", str(tmp_path / "both.ppddl")], capsys)
    assert status == 0, out


def test_warnings_with_verbose(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = tmp_path / "lamp.ppddl"
    path.write_text(DOMAIN.replace(":probabilistic-effects :rewards", ""))
    status, out, err = run(["check", str(path)], capsys)
    assert status == 0 and ": warning:" not in out + err
    status, out, err = run(["check", "-v", str(path)], capsys)
    assert status == 0
    assert (f"{path}:4:27: warning: uses probabilistic effects without declaring "
            ":probabilistic-effects") in err.splitlines()


def test_missing_path_is_an_error_not_a_traceback(capsys: pytest.CaptureFixture[str]) -> None:
    status, out, err = run(["check", "no/such/file.ppddl"], capsys)
    assert status == 1
    assert err == "no/such/file.ppddl: no such file or folder\n"


def test_usage_errors_exit_2(capsys: pytest.CaptureFixture[str]) -> None:
    assert cli.main([]) == 2
    with pytest.raises(SystemExit) as caught:
        cli.main(["check"])
    assert caught.value.code == 2



def _subcommands(parser: argparse.ArgumentParser) -> dict[str, argparse.ArgumentParser]:
    action = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return dict(action.choices)


def test_each_command_module_names_the_subcommands_it_registers() -> None:
    """A command alone registers only its own module (start-up): the parser for it is the
    full parser's, and every command of the full parser is some module's."""
    full = _subcommands(cli.argument_parser())
    assert list(full) == [n for names in cli.COMMANDS.values() for n in names]
    for module, names in cli.COMMANDS.items():
        parser = argparse.ArgumentParser()
        registered = parser.add_subparsers()
        register = importlib.import_module(f"btsynth.cli.commands.{module}").register
        register(registered, ["x"]) if module in cli.LISTING else register(registered)
        assert tuple(_subcommands(parser)) == names, module
        for name in names:
            alone = _subcommands(cli.argument_parser([name]))
            # (`simulate` and `study` list their worlds and studies when argv names them:
            # the full parser, with the name later in argv, does too)
            full = _subcommands(cli.argument_parser(["", name]))
            assert tuple(alone) == names, name
            assert alone[name].format_help() == full[name].format_help(), name


def test_a_command_btsynth_does_not_have_lists_the_commands(
        capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as caught:
        cli.main(["compiler", "x.ppddl"])
    assert caught.value.code == 2
    err = capsys.readouterr().err
    assert "invalid choice: 'compiler'" in err and "'compile'" in err and "'study'" in err

def test_the_console_script_reports_bad_input_without_a_traceback(tmp_path: Path) -> None:
    path = tmp_path / "bad.ppddl"
    path.write_bytes(b"(define (domain d) (:action a :effect (probabilistic x (p))))\xff\x00")
    done = subprocess.run([sys.executable, "-m", "cli", "check", str(path)], cwd=ROOT,
                          capture_output=True, text=True, check=False)
    assert done.returncode == 1
    assert "Traceback" not in done.stdout + done.stderr
    assert ":1:54: error: a probability must be a number" in done.stderr


# ---------------------------------------------------------------- README examples


def readme_examples() -> list[tuple[str, list[str]]]:
    """The README's `$ btsynth …` blocks: the command and the output shown under it."""
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    examples = []
    for block in re.findall(r"```\n(\$ btsynth .*?)```", text, re.DOTALL):
        command, *output = block.rstrip("\n").split("\n")
        examples.append((command[2:], output))
    return examples


@pytest.mark.parametrize("command, shown", readme_examples(),
                         ids=[c for c, _ in readme_examples()])
def test_readme_example(command: str, shown: list[str], monkeypatch: pytest.MonkeyPatch,
                        capsys: pytest.CaptureFixture[str]) -> None:
    monkeypatch.chdir(ROOT)
    cli.main(command.split()[1:])
    captured = capsys.readouterr()  # what a terminal shows: check's findings, then its tally;
    words = command.split()  # with an output to stdout (-), the summary (stderr), then it
    both = words[1] == "check" or "-" in words
    shown_text = captured.err + captured.out if both else captured.out
    actual = shown_text.rstrip("\n").split("\n")
    pattern = "\n".join(".*?" if line.strip() == "..." else re.escape(line) for line in shown)
    assert re.fullmatch(pattern, "\n".join(actual), re.DOTALL), "\n".join(actual)


def test_readme_python_examples(monkeypatch: pytest.MonkeyPatch,
                                capsys: pytest.CaptureFixture[str]) -> None:
    """The README's ```python blocks run, and print what their `# prints:` comments say."""
    monkeypatch.chdir(ROOT)
    blocks = re.findall(r"```python\n(.*?)```", (ROOT / "README.md").read_text(), re.DOTALL)
    assert blocks
    for block in blocks:
        exec(compile(block, "README.md", "exec"), {})
        expected = re.findall(r"# prints: (.*)", block)
        assert capsys.readouterr().out.splitlines() == expected


def test_check_refuses_a_name_defined_twice_in_a_file(tmp_path: Path,
                                                      capsys: pytest.CaptureFixture[str]) -> None:
    """Which of two same-named definitions a command would take is not the file's to say:
    `check` refuses the second as `compile` does, at its line; distinct names pass."""
    domain = "(define (domain t) (:action {} :effect (increase (reward) 1)))\n"
    problem = "(define (problem {}) (:domain t))\n"
    cases = {"domains.ppddl": (domain.format("a") + domain.format("b"), "2:1: error: domain 't'"
                               " is defined twice in this file (first at line 1)"),
             "problems.ppddl": (domain.format("a") + problem.format("p") + problem.format("p"),
                                "3:1: error: problem 'p' is defined twice in this file (first "
                                "at line 2)"),
             "fine.ppddl": (domain.format("a") + problem.format("p") + problem.format("q"), "")}
    for name, (text, message) in cases.items():
        (tmp_path / name).write_text(text, encoding="utf-8")
        status = cli.main(["check", str(tmp_path / name)])
        err = capsys.readouterr().err
        assert status == (1 if message else 0), err
        assert message in err
