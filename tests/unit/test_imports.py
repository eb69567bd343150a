"""Imports point one way (DESIGN.md §1): the command line → bt_study → bt_synth → ppddl,
bt_synth → bt_runtime.spec; every package may use the root's `btsynth.errors` and
`btsynth.precision`, which import nothing; no library package imports the command line
(`btsynth.cli`); the engine side of bt_runtime never imports a world; and there is no cycle,
between packages or inside one.  No exception is written into these rules."""

from __future__ import annotations

import ast
from pathlib import Path

import networkx as nx
import pytest

ROOT = Path(__file__).resolve().parents[2]
PROJECT = {"btsynth", "ppddl", "bt_synth", "bt_runtime", "bt_study", "cli"}
ROOTS = {"btsynth.errors", "btsynth.precision"}

# What each unit may import, besides itself and the root modules.
ALLOWED = {
    "btsynth.errors": set(),
    "btsynth.precision": set(),
    "ppddl": set(),
    "bt_runtime": set(),
    "bt_synth": {"ppddl", "bt_runtime.spec"},
    "bt_study": {"bt_synth", "bt_runtime", "ppddl"},
    "btsynth.cli": {"bt_study", "bt_synth", "bt_runtime", "ppddl"},
}
WORLDS = "bt_runtime.mocks"


def imports_of(path: Path) -> set[str]:
    found: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            found.add(node.module)
            # `from bt_synth import ground` imports the module bt_synth.ground
            found.update(f"{node.module}.{alias.name}" for alias in node.names
                         if (ROOT / node.module.replace(".", "/") / f"{alias.name}.py").exists()
                         or (ROOT / node.module.replace(".", "/") / alias.name).is_dir())
    return {name for name in found if name.split(".")[0] in PROJECT}


def module_name(path: Path) -> str:
    parts = path.relative_to(ROOT).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def unit_of(module: str) -> str:
    """The package a module belongs to, for these rules: the root's modules and the
    command line are units of their own."""
    if module in ROOTS or module == "btsynth":
        return module
    if module.startswith("btsynth."):
        return "btsynth.cli"
    return module.split(".")[0]


def within(name: str, allowed: str) -> bool:
    return name == allowed or name.startswith(allowed + ".")


def units() -> list[tuple[str, list[Path]]]:
    found = []
    for unit in sorted(ALLOWED):
        folder = ROOT / unit.replace(".", "/")
        found.append((unit, sorted(folder.rglob("*.py")) if folder.is_dir()
                      else [folder.with_suffix(".py")]))
    return found


@pytest.mark.parametrize("unit,modules", units(), ids=[u for u, _ in units()])
def test_a_package_imports_only_what_it_may(unit: str, modules: list[Path]) -> None:
    assert modules and all(m.exists() for m in modules)
    for module in modules:
        for name in imports_of(module):
            if name == "btsynth" or name in ROOTS and unit not in ROOTS:
                continue
            assert unit_of(name) == unit or any(within(name, a) for a in ALLOWED[unit]), \
                f"{module.relative_to(ROOT)} imports {name}"


def test_the_engine_side_imports_no_world() -> None:
    for path in sorted((ROOT / "bt_runtime").rglob("*.py")):
        if within(module_name(path), WORLDS):
            continue
        worlds = sorted(n for n in imports_of(path) if within(n, WORLDS))
        assert not worlds, f"{path.relative_to(ROOT)} imports {worlds}"


def import_graph() -> nx.DiGraph:
    graph = nx.DiGraph()
    for package in sorted(PROJECT - {"cli"}):
        for path in sorted((ROOT / package).rglob("*.py")):
            source = module_name(path)
            graph.add_node(source)
            for target in imports_of(path):
                exists = ((ROOT / (target.replace(".", "/") + ".py")).exists()
                          or (ROOT / target.replace(".", "/") / "__init__.py").exists())
                if target != source and exists:
                    graph.add_edge(source, target)
    return graph


def test_no_module_imports_itself_back() -> None:
    # Imports under `if TYPE_CHECKING:` count too: a cycle there is a cycle in the design.
    cycles = list(nx.simple_cycles(import_graph()))
    assert not cycles, f"import cycles: {cycles}"


def test_no_package_imports_itself_back() -> None:
    packages = nx.DiGraph()
    for source, target in import_graph().edges:
        if unit_of(source) != unit_of(target):
            packages.add_edge(unit_of(source), unit_of(target))
    cycles = list(nx.simple_cycles(packages))
    assert not cycles, f"package cycles: {cycles}"


def test_the_rules_see_a_violation(tmp_path: Path) -> None:
    bad = tmp_path / "bad.py"
    bad.write_text("from bt_synth import ground\nimport numpy\n")
    assert imports_of(bad) == {"bt_synth", "bt_synth.ground"}
    assert unit_of("btsynth.cli.files") == "btsynth.cli" != unit_of("btsynth.errors")
    assert not any(within("btsynth.cli.files", a) for a in ALLOWED["bt_study"])
    graph = nx.DiGraph([("a.x", "a.y"), ("a.y", "a.x")])
    assert list(nx.simple_cycles(graph))


@pytest.mark.parametrize("arguments", [
    ["--help"],
    ["simulate", "table", "docs/gobot.xml", "domains/gobot_session.jsonl"],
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
