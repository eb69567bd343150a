"""Start-up: compiling a small model loads only what it needs (issue 24).  Modules are
counted, not seconds (bench/compile.py --only start-up times the commands)."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[3]
MODULES = 270
"""Modules a GoBot compile may load, the interpreter's own included (328 when this was
written, 247 without Lark and shutil: numpy is most of them; scipy.sparse alone would add
400)."""


def loaded(arguments: list[str], tmp_path: Path) -> tuple[set[str], int]:
    code = ("import sys, cli\n"
            "status = cli.main(sys.argv[1:])\n"
            "print('LOADED', len(sys.modules), ' '.join(sorted(sys.modules)), file=sys.stderr)\n"
            "sys.exit(status)\n")
    # the grammar's tables cached first, as after any first run (the first reads Lark's)
    env = {**os.environ, "XDG_CACHE_HOME": str(tmp_path / "cache")}
    for _ in range(2):
        done = subprocess.run([sys.executable, "-c", code, *arguments], cwd=tmp_path,
                              env=env, capture_output=True, text=True, check=True)
    line = next(x for x in done.stderr.splitlines() if x.startswith("LOADED"))
    _, count, *names = line.split()
    return set(names), int(count)


@pytest.mark.parametrize("model", ["domains/gobot.ppddl", "domains/nao_imitation.ppddl"])
def test_a_small_model_compiles_without_scipy(model: str, tmp_path: Path) -> None:
    names, count = loaded(["compile", str(ROOT / model), "-o", str(tmp_path / "tree.xml")],
                          tmp_path)
    heavy = {n.split(".")[0] for n in names} & {"scipy", "sympy", "matplotlib", "pandas",
                                                 "networkx"}
    assert not heavy
    assert count <= MODULES
    assert "bt_runtime.draw" not in names  # drawing only for a .dot output
    # nor the other commands, JSON (no JSON is written), difflib (for errors only), Lark
    # (its tables are cached: ppddl.lalr) or shutil (argparse's, for the terminal's width)
    assert not names & {"btsynth.cli.commands.learn", "btsynth.cli.commands.simulate",
                        "btsynth.cli.worlds", "json", "difflib", "lark", "shutil"}
    assert "btsynth.cli.commands.model" in names


def test_a_large_model_still_uses_the_sparse_solver(tmp_path: Path) -> None:
    names, _ = loaded(["solve", str(ROOT / "domains" / "aba_trial.ppddl"), "--discount", "1"],
                      tmp_path)
    assert "scipy.sparse" in names
