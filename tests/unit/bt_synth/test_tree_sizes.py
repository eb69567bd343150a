"""Every bundled and reference model compiles to a verified tree no larger than before
issue 24's search (`before`) and than the sizes recorded since (`now`).

`tree_sizes.json` maps `btsynth compile` arguments (paths relative to this checkout or to
the shared folder) to both counts; `--update-golden` records the current sizes as `now`
(never above `before`).  `bench/tree_sizes.py` measures the same models in fresh
processes, with timings.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

import cli

ROOT = Path(__file__).resolve().parents[3]
SIZES = Path(__file__).with_name("tree_sizes.json")
TABLE: dict[str, dict[str, int]] = json.loads(SIZES.read_text())
SLOW = {"domains/aba_trial.ppddl", "bench/mastery.ppddl"}


def compiled_nodes(arguments: list[str], request: pytest.FixtureRequest,
                   tmp_path: Path) -> int:
    resolved = []
    for argument in arguments:
        if argument.startswith("corpus/"):
            corpus: Path = request.getfixturevalue("corpus")  # skips when it is not here
            argument = str(corpus.parent / argument)
        elif argument.endswith(".ppddl") or argument.endswith(".pddl"):
            argument = str(ROOT / argument)
        resolved.append(argument)
    report = tmp_path / "report.json"
    assert cli.main(["compile", *resolved, "--max-states", "65536", "-o",
                     str(tmp_path / "tree.xml"), "--report", str(report)]) == 0
    return int(json.loads(report.read_text())["nodes"])


@pytest.mark.parametrize("arguments", [
    pytest.param(key, marks=pytest.mark.slow) if key.split()[0] in SLOW else key
    for key in sorted(TABLE)])
def test_the_tree_is_no_larger_than_recorded(arguments: str, tmp_path: Path,
                                            update_golden: bool,
                                            request: pytest.FixtureRequest,
                                            capsys: pytest.CaptureFixture[str]) -> None:
    nodes = compiled_nodes(arguments.split(), request, tmp_path)
    capsys.readouterr()
    entry = TABLE[arguments]
    if update_golden:
        entry["now"] = min(nodes, entry["before"])
        SIZES.write_text(json.dumps(TABLE, indent=1, sort_keys=True) + "\n")
    assert nodes <= entry["now"] <= entry["before"]
