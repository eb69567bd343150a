"""docs/examples/turn_taking: a user's own robot, end to end, as its README says (issue 21).

The README's commands run in a copy of the folder: compile, diff hand-written against
synthesized, simulate the user's world, a within-subjects study of it, fit from the study's
records, recompile.  A second test installs btsynth non-editable into a fresh virtual
environment and runs `btsynth simulate gobot` and the same example from outside the
repository."""

from __future__ import annotations

import glob
import json
import os
import re
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

import cli

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "docs" / "examples" / "turn_taking"
WORLD = EXAMPLE / "world.py"


def readme_commands() -> list[list[str]]:
    text = (EXAMPLE / "README.md").read_text(encoding="utf-8")
    block = re.search(r"```\n(btsynth .*?)```", text, re.S)
    assert block, "the README has its commands in a code block"
    return [shlex.split(line) for line in block.group(1).splitlines() if line.strip()]


def expand(command: list[str], folder: Path) -> list[str]:
    out = []
    for arg in command:
        found = sorted(glob.glob(str(folder / arg))) if "*" in arg else []
        out += [str(Path(p).relative_to(folder)) for p in found] or [arg]
    return out


def test_the_world_is_small_and_imports_only_the_protocol() -> None:
    text = WORLD.read_text(encoding="utf-8")
    assert len(text.splitlines()) <= 100
    project = re.findall(r"^from (\w+(?:\.\w+)*) import|^import (\w+)", text, re.M)
    modules = {a or b for a, b in project}
    assert modules <= {"__future__", "math", "collections.abc", "functools", "pathlib",
                       "numpy", "bt_runtime.world"}


def test_the_readme_sequence_runs(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                  capsys: pytest.CaptureFixture[str]) -> None:
    folder = tmp_path / "turn_taking"
    shutil.copytree(EXAMPLE, folder)
    monkeypatch.chdir(folder)
    monkeypatch.syspath_prepend(str(folder))
    printed = []
    for command in readme_commands():
        assert command[0] == "btsynth"
        status = cli.main(expand(command[1:], folder))
        out = capsys.readouterr()
        assert status == 0, (command, out.err)
        printed.append(out.out)
    results = json.loads((folder / "study" / "results.json").read_text())
    assert results["study"]["conditions"] == ["idle", "hand-written", "synthesized"]
    assert set(results["tests"]) == {"turns_per_minute", "prompts_per_turn", "time_on_task"}
    assert len(list((folder / "study" / "records").glob("*.json"))) == 12 * 3
    assert "92.2 % of optimal" in printed[1]  # the diff, as the README says
    # Under the model, the hand-written tree's undeclared leaves get the model's kinds,
    # as `simulate model` binds them: 2 conditions and 3 actions.
    assert re.search(r"Action\s+3\s+4\n\s+Condition\s+2\s+4", printed[1]), printed[1]
    refit = (folder / "refit.xml").read_text()
    assert "(wait)" in refit and "(prompt)" not in refit  # as the README says
    turns = results["tests"]["turns_per_minute"]["descriptives"]
    assert turns["hand-written"]["mean"] > turns["synthesized"]["mean"]  # as the README says


def test_an_option_the_world_does_not_read_is_an_error(tmp_path: Path,
                                                       monkeypatch: pytest.MonkeyPatch,
                                                       capsys: pytest.CaptureFixture[str]
                                                       ) -> None:
    monkeypatch.chdir(EXAMPLE)
    monkeypatch.syspath_prepend(str(EXAMPLE))
    tree = str(EXAMPLE / "hand_written.xml")
    assert cli.main(["simulate", "world:TurnTaking", tree, "--episodes", "3"]) == 2
    assert "not an option of this world" in capsys.readouterr().err
    assert cli.main(["simulate", "world:TurnTaking", tree, "--set", "robot.speed=3"]) == 1
    assert "unknown key 'robot.speed'" in capsys.readouterr().err
    assert cli.main(["simulate", "world:Nothing", tree]) == 1
    assert "world has no Nothing" in capsys.readouterr().err


@pytest.mark.slow
def test_a_non_editable_install_runs_the_worlds_from_outside_the_repository(
        tmp_path: Path) -> None:
    """`pip install .` into a fresh venv (btsynth's dependencies are taken from this
    environment's site-packages, not downloaded again), then run from a folder that is not
    the repository."""
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
    python = venv / "bin" / "python"
    site = subprocess.run([str(python), "-c", "import sysconfig; print(sysconfig.get_path("
                           "'purelib'))"], capture_output=True, text=True,
                          check=True).stdout.strip()
    assert site.startswith(str(venv))
    ours = [p for p in sys.path if p.endswith("site-packages")]
    (Path(site) / "dependencies.pth").write_text("\n".join(ours) + "\n")
    build = tmp_path / "src"
    shutil.copytree(ROOT, build, ignore=shutil.ignore_patterns(
        ".venv", ".git", "*.egg-info", "build", "__pycache__", ".hypothesis", "out"))
    subprocess.run([str(python), "-m", "pip", "install", "--quiet", "--no-deps", str(build)],
                   check=True, cwd=tmp_path)
    shutil.rmtree(build)
    outside = tmp_path / "work"
    shutil.copytree(EXAMPLE, outside)
    btsynth = str(venv / "bin" / "btsynth")
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}

    def run(*args: str) -> str:
        done = subprocess.run([btsynth, *args], cwd=outside, capture_output=True, text=True,
                              env=env)
        assert done.returncode == 0, (args, done.stderr)
        return done.stdout

    located = subprocess.run([str(python), "-c", "import btsynth, bt_runtime; "
                              "print(btsynth.__file__, bt_runtime.__file__)"],
                             cwd=outside, capture_output=True, text=True, env=env, check=True)
    assert str(ROOT) not in located.stdout  # the installed copy, not the checkout
    manual = venv / "share" / "btsynth" / "domains" / "gobot_manual.xml"
    assert "mean distance" in run("simulate", "gobot", str(manual), "--duration", "2")
    assert "wrote" in run("study", "gobot", "--participants", "1", "--phase-minutes", "0.05",
                          "--no-lidar", "--out", "gobot_study")
    for command in readme_commands():
        run(*expand(command[1:], outside))
    assert (outside / "refit.xml").exists()
