"""Each `tests/errors/*.ppddl` and the exact output `btsynth check` must print for it:
its findings on stderr, then what passed on stdout.

A file whose first line is `; btsynth check ARGS` is checked with those arguments (such as
`--lenient -v`); a file whose expected output ends in ", 0 failed" must pass.
"""

from __future__ import annotations

import os
import shlex
from pathlib import Path

import pytest

import cli

ROOT = Path(__file__).resolve().parents[3]
ERRORS = ROOT / "tests" / "errors"
CASES = sorted(p.name for p in ERRORS.glob("*.ppddl"))
HEADER = "; btsynth check "


def arguments(name: str) -> list[str]:
    """The extra arguments in the file's first line, if it has them."""
    first = (ERRORS / name).read_bytes().decode("utf-8-sig").split("\n", 1)[0]
    return shlex.split(first[len(HEADER):]) if first.startswith(HEADER) else []


@pytest.mark.parametrize("name", CASES)
def test_snapshot(name: str, update_golden: bool, capsys: pytest.CaptureFixture[str],
                  monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(ROOT)
    status = cli.main(["check", *arguments(name), os.path.join("tests", "errors", name)])
    captured = capsys.readouterr()
    out = captured.err + captured.out  # the findings (stderr), then the tally (stdout)
    expected = ERRORS / name.replace(".ppddl", ".expected")
    if update_golden:
        expected.write_text(out, encoding="utf-8")
    text = expected.read_text(encoding="utf-8")
    assert out == text
    assert status == (0 if text.endswith(", 0 failed\n") else 1)


def test_enough_distinct_mistakes() -> None:
    messages = set()
    for path in ERRORS.glob("*.expected"):
        first = path.read_text(encoding="utf-8").splitlines()[0]
        if ": error: " in first:
            messages.add(first.split(": error: ", 1)[1].split("'")[0][:30])
    assert len(messages) >= 15


FOLDERS = sorted(p.parent.name for p in ERRORS.glob("*/command"))


@pytest.mark.parametrize("name", FOLDERS)
def test_folder_snapshot(name: str, update_golden: bool, capsys: pytest.CaptureFixture[str],
                         monkeypatch: pytest.MonkeyPatch) -> None:
    """A case that needs several files: each line of `command` is one btsynth command, and
    `expected` what each prints (`$ btsynth …`, then its stderr and stdout).  A command
    whose output has an error must exit 1, any other 0."""
    monkeypatch.chdir(ROOT)
    folder = ERRORS / name
    outputs, statuses = [], []
    for line in (folder / "command").read_text(encoding="utf-8").splitlines():
        statuses.append(cli.main(shlex.split(line)))
        captured = capsys.readouterr()
        outputs.append(f"$ btsynth {line}\n{captured.err}{captured.out}")
    out = "".join(outputs)
    if update_golden:
        (folder / "expected").write_text(out, encoding="utf-8")
    assert out == (folder / "expected").read_text(encoding="utf-8")
    assert statuses == [1 if ": error: " in o else 0 for o in outputs]
