"""Imports point one way (DESIGN.md §1): cli → bt_study → bt_synth → ppddl, bt_synth →
bt_runtime.spec, and every package may raise the shared root `btsynth.errors`; no module
imports itself back through another of its package.

`cli.py` and `btsynth` (but its `errors`) are the face: they may import everything, and
nothing but the face imports them."""

from __future__ import annotations

import ast
from pathlib import Path

import networkx as nx
import pytest

ROOT = Path(__file__).resolve().parents[2]
PROJECT = {"btsynth", "ppddl", "bt_synth", "bt_runtime", "bt_study", "cli"}

ALLOWED = {
    "btsynth.errors": set(),
    "btsynth.precision": set(),
    "ppddl": {"ppddl", "btsynth.errors", "btsynth.precision"},
    "bt_runtime": {"bt_runtime", "btsynth.errors", "btsynth.precision"},
    "bt_synth": {"bt_synth", "ppddl", "bt_runtime.spec", "btsynth.errors",
                 "btsynth.precision"},
    "bt_study": {"bt_study", "bt_synth", "bt_runtime", "ppddl", "btsynth.errors",
                 "btsynth.precision"},
}


def imports_of(path: Path) -> set[str]:
    found: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            found.add(node.module)
            # `from bt_synth import ground` imports the module bt_synth.ground
            found.update(f"{node.module}.{alias.name}" for alias in node.names
                         if (ROOT / node.module.replace(".", "/") / f"{alias.name}.py").exists())
    return {name for name in found if name.split(".")[0] in PROJECT}


def module_name(path: Path) -> str:
    parts = path.relative_to(ROOT).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


@pytest.mark.parametrize("package", sorted(ALLOWED))
def test_package_imports_only_what_it_may(package: str) -> None:
    folder = ROOT / package.replace(".", "/")
    modules = sorted(folder.rglob("*.py")) if folder.is_dir() else [folder.with_suffix(".py")]
    assert modules
    for module in modules:
        for name in imports_of(module):
            assert any(name == allowed or name.startswith(allowed + ".")
                       for allowed in ALLOWED[package]), f"{module.name} imports {name}"


def import_graph() -> nx.DiGraph:
    graph = nx.DiGraph()
    for package in sorted(PROJECT - {"cli"}):
        for path in sorted((ROOT / package).rglob("*.py")):
            source = module_name(path)
            graph.add_node(source)
            for target in imports_of(path):
                if target != source and (ROOT / (target.replace(".", "/") + ".py")).exists():
                    graph.add_edge(source, target)
    return graph


def test_no_module_imports_itself_back() -> None:
    # Imports under `if TYPE_CHECKING:` count too: a cycle there is a cycle in the design.
    cycles = list(nx.simple_cycles(import_graph()))
    assert not cycles, f"import cycles: {cycles}"


def test_the_rules_see_a_violation(tmp_path: Path) -> None:
    bad = tmp_path / "bad.py"
    bad.write_text("from bt_synth import ground\nimport numpy\n")
    assert imports_of(bad) == {"bt_synth", "bt_synth.ground"}
    graph = nx.DiGraph([("a.x", "a.y"), ("a.y", "a.x")])
    assert list(nx.simple_cycles(graph))


@pytest.mark.parametrize("arguments", [
    ["--help"],
    ["simulate", "docs/gobot.xml", "--mock", "table", "--states", "domains/gobot_session.jsonl"],
])
def test_light_commands_load_no_heavy_library(arguments: list[str]) -> None:
    """`btsynth --help` and `simulate` start without scipy or sympy (issue 10): a CLI run
    in loops must start fast."""
    import subprocess
    import sys
    code = ("import sys, cli\n"
            "try:\n    cli.main(sys.argv[1:])\nexcept SystemExit:\n    pass\n"
            "heavy = sorted({m.split('.')[0] for m in sys.modules} & "
            "{'scipy', 'sympy', 'matplotlib', 'networkx', 'pandas'})\n"
            "print('HEAVY', heavy, file=sys.stderr)\n")
    done = subprocess.run([sys.executable, "-c", code, *arguments], cwd=ROOT,
                          capture_output=True, text=True, check=True)
    assert "HEAVY []" in done.stderr, done.stderr
