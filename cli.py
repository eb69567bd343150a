"""The `btsynth` command line: every file read and written by btsynth goes through here."""

from __future__ import annotations

import argparse
import json
import os
import re
import sys
import tempfile
import time
import warnings
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import TextIO

from bt_synth import ground as grounding
from bt_synth import mdp as mdps
from bt_runtime.spec import (
    Node, Tree, TreeError, from_tree_text, from_xml, model_id, select, to_tree_text, to_xml,
)
from bt_runtime.engine import describe as describe_tick
from bt_runtime.engine import Engine
from bt_runtime.mocks import run as run_mock
from bt_runtime.mocks.table import TableMock, read_states
from bt_runtime.timeline import timeline
from bt_synth import diff as diffs
from bt_synth.build import MAX_ORDERS, Synthesis, synthesize
from bt_synth.build import describe as describe_decisions
from bt_synth.mdp import MAX_STATES
from bt_synth.render import run_dot, to_dot
from bt_synth.solve import SOLVERS, Solution, policy_table, solve
from ppddl.ast import Definition, Domain, Problem
from ppddl.check import Report, check_domain, check_problem, expand_requirements, load
from ppddl.errors import BtsynthError, Diagnostic, PPDDLError
from ppddl.parse import decode, parse

PPDDL_SUFFIXES = (".pddl", ".ppddl")


def main(argv: Sequence[str] | None = None) -> int:
    """Run `btsynth`; return the exit status (0 ok, 1 failure, 2 usage error)."""
    parser = _argument_parser()
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help(sys.stderr)
        return 2
    try:
        status: int = args.run(args)
        return status
    except (BtsynthError, TreeError) as error:
        print(error, file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("btsynth: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # `btsynth … | head`: stop quietly, as other tools do
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 141


def _argument_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="btsynth",
        description="Compile a PPDDL model of a robot-child interaction into a behavior "
                    "tree that provably acts optimally under the model.")
    commands = parser.add_subparsers(dest="command", metavar="COMMAND")

    check = commands.add_parser(
        "check", help="parse and check PPDDL files",
        description="Parse every file (folders are searched for *.pddl and *.ppddl) and "
                    "check each problem against the domain it names.")
    check.add_argument("paths", nargs="+", type=Path, metavar="PATH")
    check.add_argument("-v", "--verbose", action="store_true", help="also print warnings")
    check.set_defaults(run=_check)

    solve = commands.add_parser(
        "solve", help="ground a model to an MDP and solve it exactly",
        description="Ground DOMAIN (with PROBLEM, or the problem in DOMAIN's file) to an MDP, "
                    "solve it, and print the optimal policy.")
    _model_arguments(solve)
    solve.add_argument("--json", type=Path, metavar="FILE",
                       help="write the policy table as JSON")
    solve.add_argument("--stop-after", choices=("ground", "mdp"),
                       help="print that stage as canonical text and stop")
    solve.set_defaults(run=_solve)

    compile_ = commands.add_parser(
        "compile", help="compile a model into a verified, compact behavior tree",
        description="Ground, solve, minimize and build the smallest tree found that "
                    "implements an optimal policy; the tree is verified in every state "
                    "before it is written.")
    _model_arguments(compile_)
    compile_.add_argument("-o", "--output", type=Path, metavar="OUT",
                          help="the tree file to write")
    compile_.add_argument("--format", choices=("xml", "tree", "dot"),
                          help="BT.CPP v4 XML (default, or from OUT's suffix), the "
                               "reference's .tree, or Graphviz DOT")
    compile_.add_argument("--report", type=Path, metavar="FILE",
                          help="write the summary and per-state table as JSON")
    compile_.add_argument("--no-ties", action="store_true",
                          help="keep the solver's action in every state (no tie freedom)")
    compile_.add_argument("--no-reorder", action="store_true",
                          help="keep the root's children in action order")
    compile_.add_argument("--orders", type=_positive(int), default=MAX_ORDERS, metavar="N",
                          help="orders of the root's children to try when there are too "
                               f"many to try all (default {MAX_ORDERS}; more may find a "
                               "smaller tree, slower)")
    compile_.add_argument("--reactive", action="store_true",
                          help="build of ReactiveFallback / ReactiveSequence: conditions "
                               "re-checked every tick, a RUNNING action that no longer "
                               "applies halted")
    compile_.add_argument("--stop-after", choices=("ground", "mdp", "simplify", "tree"),
                          help="print that stage as canonical text and stop")
    compile_.set_defaults(run=_compile)

    render = commands.add_parser(
        "render", help="draw a tree as SVG, PNG or DOT",
        description="Draw TREE (.xml or .tree) with the conventions BT users know; with "
                    "--state, colour the tick in that state (green succeeded, red failed, "
                    "blue running, white not ticked).")
    render.add_argument("tree", type=Path, metavar="TREE")
    render.add_argument("-o", "--output", type=Path, required=True, metavar="OUT",
                        help="OUT.svg, OUT.png or OUT.dot")
    render.add_argument("--labels", type=Path, metavar="FILE",
                        help="label map: abbreviation and PPDDL form per line, or JSON")
    render.add_argument("--state", metavar="ATOMS",
                        help='the true atoms, comma-separated: "(a b),(c)"')
    render.add_argument("--title", help="a caption above the tree")
    render.set_defaults(run=_render)

    diff = commands.add_parser(
        "diff", help="compare two trees: structure, and behaviour under a model",
        description="Compare trees A and B: node counts and tree edit distance with its "
                    "mapping; given --domain, the action each picks in every state, whether "
                    "it is optimal, its loss, and each tree's value.")
    diff.add_argument("a", type=Path, metavar="A")
    diff.add_argument("b", type=Path, metavar="B")
    diff.add_argument("--domain", type=Path)
    diff.add_argument("--problem", type=Path)
    diff.add_argument("--labels", type=Path, metavar="FILE",
                      help="label map for abbreviated leaves (as for render)")
    diff.add_argument("--states", choices=("valid", "reachable"), default="valid")
    diff.add_argument("--discount", type=float, default=0.96, metavar="GAMMA")
    diff.add_argument("--semantics", choices=("default", "reference"), default="default")
    diff.add_argument("--json", type=Path, metavar="FILE")
    diff.add_argument("--svg", type=Path, metavar="FILE",
                      help="both trees side by side: inserted green, deleted red, "
                           "relabelled yellow")
    diff.set_defaults(run=_diff)

    convert = commands.add_parser(
        "convert", help="convert a tree between .xml, .tree, .dot, .svg and .png",
        description="Read IN (.xml or .tree) and write OUT in the format its suffix names.")
    convert.add_argument("input", type=Path, metavar="IN")
    convert.add_argument("output", type=Path, metavar="OUT")
    convert.add_argument("--labels", type=Path, metavar="FILE")
    convert.set_defaults(run=_convert)

    simulate = commands.add_parser(
        "simulate", help="run a tree against a mock world, with BT.CPP's semantics",
        description="Tick TREE (.xml or .tree) once per step against a mock and print the "
                    "actions ticked at each step. --mock table replays world states from "
                    "--states FILE: JSON lines {\"true_atoms\": [\"(atom ...)\", ...]}, "
                    "the JSON that --json writes, or CSV with a column per atom.")
    simulate.add_argument("tree", type=Path, metavar="TREE")
    simulate.add_argument("--mock", choices=("table",), required=True)
    simulate.add_argument("--states", type=Path, metavar="FILE",
                          help="the world states, one per tick (for --mock table)")
    simulate.add_argument("--hz", type=_positive(float), default=10.0,
                          help="tick rate of the simulated clock (default 10)")
    simulate.add_argument("--action-ticks", type=_positive(int), default=1, metavar="K",
                          help="ticks each action runs: RUNNING K-1 times, then SUCCESS "
                               "(default 1)")
    simulate.add_argument("--trace", action="store_true",
                          help="also print the status of every node ticked")
    simulate.add_argument("--labels", type=Path, metavar="FILE",
                          help="label map for abbreviated leaves (as for render)")
    simulate.add_argument("--json", type=Path, metavar="FILE",
                          help='write {"steps": [{"tick", "true_atoms", "actions", '
                               '"status"}]}')
    simulate.add_argument("--svg", type=Path, metavar="FILE",
                          help="draw the run as a timeline: atoms true, actions ticked, "
                               "the tree's status")
    simulate.add_argument("--title", help="a caption above the timeline")
    simulate.set_defaults(run=_simulate)
    return parser


def _positive(kind: type[int] | type[float]) -> Callable[[str], float]:
    def parse(text: str) -> float:
        try:
            value = kind(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"not a number: {text}") from None
        if not value > 0:
            raise argparse.ArgumentTypeError(f"must be positive, not {text}")
        return value

    return parse


def _model_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("domain", type=Path, metavar="DOMAIN")
    parser.add_argument("problem", type=Path, nargs="?", metavar="PROBLEM")
    parser.add_argument("--states", choices=("valid", "reachable"), default="valid",
                        help="every assignment that respects the functional groups "
                             "(default), or only what :init reaches")
    parser.add_argument("--max-states", type=int, default=MAX_STATES, metavar="N",
                        help=f"refuse state spaces larger than N (default {MAX_STATES:,})")
    parser.add_argument("--discount", type=float, default=0.96, metavar="GAMMA",
                        help="discount factor (default 0.96, as the reference)")
    parser.add_argument("--goal", choices=("terminal", "ignore"),
                        help="override: goal states absorbing, or the goal ignored (default: "
                             "terminal when the problem has :goal-reward or :metric)")
    parser.add_argument("--semantics", choices=("default", "reference"), default="default",
                        help="DESIGN.md §3, or the reference implementation's (§5)")
    parser.add_argument("--solver", choices=SOLVERS, default="mpi",
                        help="modified policy iteration (default), value iteration, policy "
                             "iteration, or pymdptoolbox")
    parser.add_argument("--epsilon", type=float, default=1e-6,
                        help="sup-norm loss bound of the policy before the exact polish")


# ---------------------------------------------------------------- check


@dataclass
class _File:
    path: Path
    text: str = ""
    definitions: tuple[Definition, ...] = ()
    error: Diagnostic | None = None
    diagnostics: list[Diagnostic] = field(default_factory=list)


class _Library:
    """The files of one `check` run, and the domains they (and their folders) define."""

    def __init__(self, files: list[_File]) -> None:
        self.files = {f.path.resolve(): f for f in files}
        self.domains: dict[str, list[tuple[Domain, _File]]] = {}
        self.broken: dict[str, list[_File]] = {}  # domain name → files that fail to parse
        self.searched: set[Path] = set()
        for f in files:
            self._register(f)

    def _register(self, f: _File) -> None:
        for d in f.definitions:
            if isinstance(d, Domain):
                self.domains.setdefault(d.name, []).append((d, f))
        if f.error is not None:
            for name in _DOMAIN_NAME.findall(f.text):
                self.broken.setdefault(name.casefold(), []).append(f)

    def candidates(self, problem: Problem, own: _File) -> list[tuple[Domain, _File]]:
        """The domains `problem` may mean: in its own file, the given files, its folder."""
        local = [(d, own) for d in own.definitions if isinstance(d, Domain)]
        if problem.domain is None:
            if local:
                return local
            every = [c for cs in self.domains.values() for c in cs]
            return every if len(every) == 1 else []
        named = [c for c in local if c[0].name == problem.domain]
        if named:
            return named
        self._search(own.path.resolve().parent)
        return self.domains.get(problem.domain, [])

    def _search(self, folder: Path) -> None:
        if folder in self.searched:
            return
        self.searched.add(folder)
        for path in sorted(folder.iterdir()):
            if path.suffix.lower() in PPDDL_SUFFIXES and path.resolve() not in self.files:
                sibling = _read(path)
                self.files[path.resolve()] = sibling
                self._register(sibling)

    def names_in(self, folder: Path) -> list[str]:
        return sorted({d.name for cs in self.domains.values() for d, f in cs
                       if f.path.resolve().parent == folder})


_DOMAIN_NAME = re.compile(r"\(\s*define\s*\(\s*domain\s+([^\s()]+)", re.IGNORECASE)


def _read(path: Path) -> _File:
    f = _File(path)
    try:
        f.text = decode(path.read_bytes())
    except OSError as error:
        f.error = Diagnostic("error", f"cannot read: {error.strerror}", None)
        return f
    try:
        f.definitions = parse(f.text, str(path))
    except PPDDLError as error:
        f.error = Diagnostic("error", error.message, error.span)
    return f


def _expand(paths: list[Path]) -> Iterator[Path]:
    for path in paths:
        if path.is_dir():
            yield from sorted(p for p in path.rglob("*")
                              if p.is_file() and p.suffix.lower() in PPDDL_SUFFIXES)
        elif path.exists():
            yield path
        else:
            raise BtsynthError(f"{path}: no such file or folder")


def _check(args: argparse.Namespace) -> int:
    paths = list(dict.fromkeys(_expand(args.paths)))
    if not paths:
        raise BtsynthError("no PPDDL files (*.pddl, *.ppddl) found")
    progress = _Progress(len(paths), sys.stderr)
    files = []
    for path in paths:
        progress.step(path)
        files.append(_read(path))
    library = _Library(files)
    for f in files:
        progress.step(f.path)
        _check_file(f, library)
    progress.done()

    detailed = len(files) <= 2
    failed = 0
    for f in files:
        errors = [f.error] if f.error else [d for d in f.diagnostics if d.severity == "error"]
        if errors:
            failed += 1
            print(errors[0].render(str(f.path), f.text if detailed else None))
        else:
            print(f"{f.path}: ok")
        if args.verbose:
            for w in (d for d in f.diagnostics if d.severity == "warning"):
                print(w.render(str(f.path), f.text if detailed else None))
    if len(files) <= 2 and not failed:
        _print_summary(files)
    print(f"{len(files) - failed} passed, {failed} failed")
    return 1 if failed else 0


def _check_file(f: _File, library: _Library) -> None:
    if f.error:
        return
    for d in f.definitions:
        if isinstance(d, Domain):
            f.diagnostics.extend(check_domain(d).diagnostics)
            continue
        report = _check_against_domain(d, f, library)
        if isinstance(report, Diagnostic):
            f.diagnostics.append(report)
        else:
            f.diagnostics.extend(report.diagnostics)


def _check_against_domain(problem: Problem, f: _File, library: _Library) -> Report | Diagnostic:
    """Check `problem` against the first domain of its name it agrees with."""
    where = problem.domain_span or problem.span
    name = f"'{problem.domain}'" if problem.domain else "for this problem"
    first: Report | None = None
    broken: list[Path] = []
    for domain, domain_file in library.candidates(problem, f):
        if any(x.severity == "error" for x in check_domain(domain).diagnostics):
            broken.append(domain_file.path)
            continue
        report = check_problem(problem, domain)
        if not report.errors:
            return report
        first = first or report
    if first is not None:
        return first
    broken += [b.path for b in library.broken.get(problem.domain or "", [])]
    if broken:
        return Diagnostic("error", f"its domain {name} ({broken[0]}) has errors", where)
    others = library.names_in(f.path.resolve().parent)
    hint = f"; this folder defines {', '.join(repr(o) for o in others)}" if others else ""
    return Diagnostic("error", f"domain {name} not found in this file, the files given "
                      f"or the problem's folder{hint}", where)


def _print_summary(files: list[_File]) -> None:
    domains = [d for f in files for d in f.definitions if isinstance(d, Domain)]
    problems = [d for f in files for d in f.definitions if isinstance(d, Problem)]
    if len(domains) != 1 or len(problems) > 1:
        return
    domain = domains[0]
    problem = problems[0] if problems else None
    report = check_domain(domain) if problem is None else check_problem(problem, domain)
    used = sorted(set(check_domain(domain).used) | set(report.used))
    declared = sorted(set(domain.requirements) | set(problem.requirements if problem else ()))
    print(f"domain {domain.name}: {len(domain.types)} types, {len(domain.constants)} "
          f"constants, {len(domain.predicates)} predicates, {len(domain.actions)} actions")
    if domain.types:
        print("  types:      " + " ".join(t.name for t in domain.types))
    print("  predicates: " + " ".join(f"{p.name}/{len(p.parameters)}"
                                      for p in domain.predicates))
    print("  actions:    " + " ".join(a.name for a in domain.actions))
    if problem is not None:
        print(f"problem {problem.name}: {len(problem.objects)} objects, "
              f"{len(problem.init)} facts in :init, goal {'yes' if problem.goal else 'no'}")
        if problem.objects:
            names = [o.name for o in problem.objects]
            shown = " ".join(names[:12]) + (f" … ({len(names) - 12} more)" if len(names) > 12
                                             else "")
            print("  objects:    " + shown)
    print("  requirements declared: " + (" ".join(declared) or "none"))
    have = expand_requirements(declared)
    print("  requirements used:     " + (" ".join(
        u + ("" if u in have else " (undeclared)") for u in used) or "none"))


class _Progress:
    """`checking 12/829` on stderr, only when stderr is a terminal."""

    def __init__(self, total: int, stream: TextIO) -> None:
        self.total = total * 2
        self.count = 0
        self.stream = stream
        self.live = stream.isatty() and total > 20

    def step(self, path: Path) -> None:
        self.count += 1
        if self.live and self.count % 10 == 0:
            self.stream.write(f"\rchecking {self.count // 2}/{self.total // 2} ")
            self.stream.flush()

    def done(self) -> None:
        if self.live:
            self.stream.write("\r\033[K")
            self.stream.flush()


# ---------------------------------------------------------------- solve


@dataclass
class _Clock:
    """Wall time per stage, for the summaries."""

    stages: dict[str, float] = field(default_factory=dict)
    last: float = field(default_factory=time.perf_counter)

    def lap(self, stage: str) -> None:
        now = time.perf_counter()
        self.stages[stage] = self.stages.get(stage, 0.0) + now - self.last
        self.last = now

    def text(self) -> str:
        return ", ".join(f"{k} {v:.3f} s" for k, v in self.stages.items())


def _read_definitions(path: Path, texts: dict[str, str]) -> tuple[Definition, ...]:
    try:
        data = path.read_bytes()
    except OSError as error:
        raise BtsynthError(f"{path}: cannot read: {error.strerror}") from None
    texts[str(path)] = decode(data)
    return parse(texts[str(path)], str(path))


def _load_model(args: argparse.Namespace) -> tuple[Domain, Problem | None]:
    """Parse and check DOMAIN [PROBLEM]; the problem may sit in the domain's file."""
    texts: dict[str, str] = {}
    definitions = list(_read_definitions(args.domain, texts))
    if args.problem is not None:
        definitions += _read_definitions(args.problem, texts)
    domains = [d for d in definitions if isinstance(d, Domain)]
    problems = [d for d in definitions if isinstance(d, Problem)]
    if not domains and len(problems) == 1 and problems[0].domain is not None:
        domains = _domains_beside(args.problem or args.domain, problems[0].domain, texts)
    if not domains:
        raise BtsynthError(f"{args.domain}: no (define (domain …)) here")
    if len(problems) > 1:
        raise BtsynthError(f"{len(problems)} problems given; name one file with one problem")
    problem = problems[0] if problems else None
    domain = domains[0]
    if problem is not None and problem.domain is not None:
        named = [d for d in domains if d.name == problem.domain]
        if named:
            domain = named[0]
        elif len(domains) > 1:
            raise PPDDLError(f"domain '{problem.domain}' not found among the files given",
                             problem.domain_span, problem.path)
        else:  # the user paired them explicitly, as the reference does
            print(f"warning: {problem.path}: the problem names domain '{problem.domain}'; "
                  f"using domain '{domain.name}' from {domain.path}", file=sys.stderr)
    if problem is not None and args.semantics == "reference" and problem.goal is not None:
        problem = replace(problem, goal=None)  # the reference ignores :goal; so does its check
    try:
        found = load(domain, problem)
    except PPDDLError as error:
        raise error.located(error.path, texts.get(error.path)) from None
    if found:
        files = " ".join(dict.fromkeys(str(p) for p in (args.domain, args.problem) if p))
        print(f"{len(found)} warning{'s' if len(found) > 1 else ''} "
              f"(btsynth check -v {files} shows them)", file=sys.stderr)
    return domain, problem


def _domains_beside(path: Path, name: str, texts: dict[str, str]) -> list[Domain]:
    """The domain called `name` in the folder of `path`, as `btsynth check` finds it."""
    for sibling in sorted(path.resolve().parent.iterdir()):
        if sibling.suffix.lower() in PPDDL_SUFFIXES and sibling.resolve() != path.resolve():
            try:
                found = _read_definitions(sibling, texts)
            except BtsynthError:
                continue
            named = [d for d in found if isinstance(d, Domain) and d.name == name]
            if named:
                return named
    return []


def _solved(args: argparse.Namespace, clock: _Clock
            ) -> tuple[Domain, mdps.MDP, Solution] | None:
    """Parse, check, ground, build and solve, the stages `solve` and `compile` share; None
    after printing the stage `--stop-after` names."""
    domain, problem = _load_model(args)
    clock.lap("parse")
    g = grounding.ground(domain, problem, grounding.Options(args.semantics, args.goal))
    clock.lap("ground")
    if args.stop_after == "ground":
        sys.stdout.write(grounding.describe(g))
        return None
    progress = _Meter(sys.stderr)
    mdp = mdps.build(g, args.states, args.max_states, progress.states)
    progress.done()
    clock.lap("mdp")
    if args.stop_after == "mdp":
        sys.stdout.write(mdps.describe(mdp))
        return None
    solution = solve(mdp, args.discount, args.epsilon, args.solver, progress.sweep)
    progress.done()
    clock.lap("solve")
    return domain, mdp, solution


def _solve(args: argparse.Namespace) -> int:
    clock = _Clock()
    solved = _solved(args, clock)
    if solved is None:
        return 0
    _, mdp, solution = solved
    _print_solution(mdp, solution, clock)
    if args.json is not None:
        _write_json(args.json, policy_table(mdp, solution))
    return 0


def _compile(args: argparse.Namespace) -> int:
    clock = _Clock()
    solved = _solved(args, clock)
    if solved is None:
        return 0
    domain, mdp, solution = solved
    tree_id = model_id(domain.name)
    meter = _Meter(sys.stderr)
    synthesis = synthesize(mdp, solution, ties=not args.no_ties, reorder=not args.no_reorder,
                           tree_id=tree_id, budget=int(args.orders), reactive=args.reactive,
                           progress=meter.orders)
    meter.done()
    clock.stages["simplify+tree"] = synthesis.seconds["search"]
    clock.stages["verify"] = synthesis.seconds["verify"]
    clock.last = time.perf_counter()
    if args.stop_after == "simplify":
        sys.stdout.write(describe_decisions(mdp, synthesis))
        return 0
    if args.stop_after == "tree":
        sys.stdout.write(to_tree_text(synthesis.tree))
        return 0
    if args.output is None and args.report is None:
        raise BtsynthError("name the tree file with -o OUT (or a --report FILE)")
    _print_compiled(mdp, solution, synthesis, clock)
    if args.output is not None:
        kind = args.format or {".tree": "tree", ".dot": "dot"}.get(args.output.suffix, "xml")
        text = {"xml": to_xml, "tree": to_tree_text, "dot": to_dot}[kind](synthesis.tree)
        _write_atomically(args.output, text)
        print(f"wrote {args.output}")
    if args.report is not None:
        report = policy_table(mdp, solution)
        report.update({
            "nodes": synthesis.nodes,
            "node_counts": synthesis.tree.counts(),
            "children": [mdp.grounding.actions[c.action].text for c in synthesis.children],
            "ties_used": [mdp.true_atoms(s) for s in synthesis.ties_used],
            "verified": True,
            "assumes": _assumption(synthesis),
            "goal": _goal_mode(mdp),
        })  # no timings: the same input gives a byte-identical report
        _write_json(args.report, report)
    return 0


def _assumption(synthesis: Synthesis) -> str:
    if synthesis.tree.root.tag.startswith("Reactive"):
        return ("the tree assumes its actions report RUNNING or SUCCESS, never FAILURE; it "
                "re-checks its conditions every tick and halts a RUNNING action that no "
                "longer applies")
    return ("the tree assumes its actions report RUNNING or SUCCESS, never FAILURE; a "
            "RUNNING action runs until it finishes before the tree decides again "
            "(--reactive re-decides every tick)")


def _goal_mode(mdp: mdps.MDP) -> str:
    g = mdp.grounding
    if g.goal is None:
        return "none" if g.problem is None or g.problem.goal is None else "ignored"
    return "terminal" if g.terminal_goal else "continuing"


def _print_compiled(mdp: mdps.MDP, solution: Solution, synthesis: Synthesis,
                    clock: _Clock) -> None:
    g = mdp.grounding
    name = g.domain.name + (f" / {g.problem.name}" if g.problem else "")
    acting = int((~(mdp.terminal | mdp.dead_end)).sum())
    print(f"{name}: {mdp.n_states:,} states ({mdp.mode}), {len(g.actions)} ground actions, "
          f"{len(g.atoms)} state variables; semantics {mdp.semantics}")
    for note in g.notes:
        print(f"note: {note}")
    if mdp.initial is not None:
        print(f"value of the initial state: {solution.values[mdp.initial]:.6g}")
    counts = synthesis.tree.counts()
    kinds = ", ".join(f"{v} {k}" for k, v in sorted(counts.items()) if k != "total")
    print(f"tree: {synthesis.nodes} nodes ({kinds}); {len(synthesis.children)} children of "
          f"the root")
    if not synthesis.children:
        print("note: the policy acts in no state (every state is terminal or a dead end): "
              "the tree is a Fallback over AlwaysFailure")
    print(f"states with several optimal actions: {len(solution.ties)}; ties used to shrink "
          f"the tree: {len(synthesis.ties_used)}")
    print(f"verified: in all {acting:,} states where the policy acts, the tree selects an "
          f"optimal action")
    print(f"note: {_assumption(synthesis)}")
    print(f"time: {clock.text()}")


def _print_solution(mdp: mdps.MDP, solution: Solution, clock: _Clock) -> None:
    g = mdp.grounding
    name = g.domain.name + (f" / {g.problem.name}" if g.problem else "")
    print(f"{name}: {len(g.atoms)} state variables ({len(g.static)} static atoms true), "
          f"{len(g.groups)} functional groups, {len(g.actions)} ground actions")
    print(f"states: {mdp.n_states:,} ({mdp.mode}), {int(mdp.terminal.sum())} terminal, "
          f"{int(mdp.dead_end.sum())} dead ends; semantics {mdp.semantics}")
    for note in g.notes:
        print(f"note: {note}")
    residual = "" if solution.residual != solution.residual else \
        f", residual {solution.residual:.3g}"
    print(f"solver {solution.solver}: {solution.iterations} iterations{residual}, "
          f"discount {solution.discount:g}, epsilon {solution.epsilon:g}")
    if mdp.initial is not None:
        print(f"value of the initial state: {solution.values[mdp.initial]:.6g}")
    ties = solution.ties
    print(f"states with several optimal actions: {len(ties)}")
    print(f"time: {clock.text()}")
    if mdp.n_states <= 64:
        _print_table(mdp, solution)


def _print_table(mdp: mdps.MDP, solution: Solution) -> None:
    names = [a.text for a in mdp.grounding.actions]
    rows = []
    for s in range(mdp.n_states):
        chosen = int(solution.policy[s])
        what = names[chosen] if chosen >= 0 else \
            ("(terminal)" if mdp.terminal[s] else "(dead end)")
        rows.append((" ".join(mdp.true_atoms(s)) or "(nothing true)", what,
                     f"{solution.values[s]:.4f}", str(len(solution.optimal[s]))))
    widths = [max(len(r[k]) for r in rows + [("state", "action", "value", "optimal")])
              for k in range(4)]
    header = ("state", "action", "value", "optimal")
    print()
    print("  ".join(h.ljust(w) for h, w in zip(header, widths, strict=True)).rstrip())
    for r in rows:
        print("  ".join((r[0].ljust(widths[0]), r[1].ljust(widths[1]),
                         r[2].rjust(widths[2]), r[3].rjust(widths[3]))).rstrip())


def _write_json(path: Path, data: object) -> None:
    _write_atomically(path, json.dumps(data, indent=1) + "\n")


def _write_bytes_atomically(path: Path, data: bytes) -> None:
    path = path.resolve()
    try:
        with tempfile.NamedTemporaryFile("wb", dir=path.parent, prefix=f".{path.name}.",
                                         delete=False) as handle:
            handle.write(data)
            temporary = Path(handle.name)
        mask = os.umask(0)
        os.umask(mask)
        os.chmod(temporary, 0o666 & ~mask)  # a temporary file is private; the result is not
        os.replace(temporary, path)
    except OSError as error:
        raise BtsynthError(f"{path}: cannot write: {error.strerror}") from None


def _write_atomically(path: Path, text: str) -> None:
    """Write to a temporary file beside `path`, then rename: never a half-written file."""
    _write_bytes_atomically(path, text.encode("utf-8"))


class _Meter:
    """Progress of long stages on stderr, only when stderr is a terminal."""

    def __init__(self, stream: TextIO) -> None:
        self.stream = stream
        self.live = stream.isatty()
        self.shown = False

    def states(self, count: int) -> None:
        self._show(f"states: {count:,}")

    def sweep(self, iteration: int, residual: float) -> None:
        if iteration % 5 == 0:
            self._show(f"solving: iteration {iteration}, residual {residual:.3g}")

    def orders(self, tried: int, budget: int) -> None:
        if tried % 10 == 0:
            self._show(f"searching the tree: {tried} orders of its children tried")

    def _show(self, text: str) -> None:
        if self.live:
            self.stream.write(f"\r\033[K{text}")
            self.stream.flush()
            self.shown = True

    def done(self) -> None:
        if self.shown:
            self.stream.write("\r\033[K")
            self.stream.flush()
            self.shown = False


# ---------------------------------------------------------------- trees: read, draw, compare


def _read_tree(path: Path, forms: dict[str, str] | None = None) -> Tree:
    """Read a .xml or .tree file; `forms` maps abbreviated leaf names to PPDDL forms."""
    try:
        text = decode(path.read_bytes())
    except OSError as error:
        raise BtsynthError(f"{path}: cannot read: {error.strerror}") from None
    suffix = path.suffix.lower()
    if suffix == ".tree":
        tree = from_tree_text(text, str(path))
    elif suffix == ".xml":
        tree = from_xml(text, str(path))
    else:
        raise BtsynthError(f"{path}: read trees from .xml (BT.CPP) or .tree (the reference's)")
    return _rename_leaves(tree, forms) if forms else tree


def _rename_leaves(tree: Tree, forms: dict[str, str]) -> Tree:
    def rename(node: Node) -> Node:
        name = forms.get(node.name, node.name) if node.is_leaf else node.name
        return Node(node.tag, node.kind, name, tuple(rename(c) for c in node.children),
                    node.attributes, node.line)

    return Tree(tuple((i, rename(n)) for i, n in tree.trees), tree.main, tree.models)


def _read_labels(path: Path | None) -> dict[str, str]:
    """A label map, abbreviation → PPDDL form: JSON, or `ABBR (form …)` per line."""
    if path is None:
        return {}
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as error:
        raise BtsynthError(f"{path}: cannot read: {error.strerror}") from None
    if text.lstrip().startswith("{"):
        try:
            data = json.loads(text)
        except json.JSONDecodeError as error:
            raise BtsynthError(f"{path}:{error.lineno}: error: not JSON: {error.msg}") from None
        if not all(isinstance(k, str) and isinstance(v, str) for k, v in data.items()):
            raise BtsynthError(f"{path}: a label map maps strings to strings")
        return dict(data)
    labels: dict[str, str] = {}
    for number, line in enumerate(text.splitlines(), 1):
        line = line.split(";", 1)[0].strip()
        if not line:
            continue
        parts = line.split(None, 1)
        if len(parts) != 2:
            raise BtsynthError(f"{path}:{number}: error: expected a label and a PPDDL form")
        labels[parts[0]] = parts[1].strip()
    return labels


def _write_picture(path: Path, dot: str) -> None:
    suffix = path.suffix.lower()
    if suffix == ".dot":
        _write_atomically(path, dot)
    elif suffix in (".svg", ".png"):
        _write_bytes_atomically(path, run_dot(dot, suffix[1:]))
    else:
        raise BtsynthError(f"{path}: write .svg, .png or .dot")


def _render(args: argparse.Namespace) -> int:
    labels = _read_labels(args.labels)
    tree = _read_tree(args.tree, labels)
    status: dict[int, str] = {}
    if args.state is not None:
        true = {a.strip() for a in re.findall(r"\([^()]*\)|[^,()]+", args.state)
                if a.strip()}
        true = {labels.get(a, a if a.startswith("(") else f"({a})") for a in true}
        _, _, status = select(tree.root, lambda node: node.name in true)
    shown = {form: abbreviation for abbreviation, form in labels.items()}
    _write_picture(args.output, to_dot(tree, shown, status, args.title))
    print(f"wrote {args.output} ({tree.counts()['total']} nodes)")
    return 0


def _convert(args: argparse.Namespace) -> int:
    labels = _read_labels(args.labels)
    tree = _read_tree(args.input, labels)
    suffix = args.output.suffix.lower()
    if suffix == ".xml":
        _write_atomically(args.output, to_xml(tree))
    elif suffix == ".tree":
        _write_atomically(args.output, to_tree_text(tree))
    else:
        shown = {form: abbreviation for abbreviation, form in labels.items()}
        _write_picture(args.output, to_dot(tree, shown))
    print(f"wrote {args.output}")
    return 0


def _simulate(args: argparse.Namespace) -> int:
    tree = _read_tree(args.tree, _read_labels(args.labels))
    if args.states is None:
        raise BtsynthError("btsynth simulate --mock table needs --states FILE")
    try:
        text = decode(args.states.read_bytes())
    except OSError as error:
        raise BtsynthError(f"{args.states}: cannot read: {error.strerror}") from None
    mock = TableMock(read_states(text, str(args.states)), args.action_ticks)
    engine = Engine(tree, mock.registry(tree), hz=args.hz, path=str(args.tree))
    unknown = mock.unknown(tree)
    if unknown:
        shown = ", ".join(unknown[:5]) + (f" and {len(unknown) - 5} more"
                                          if len(unknown) > 5 else "")
        print(f"{args.states}: warning: no condition of the tree reads the predicate of "
              f"{shown} (misspelt?)", file=sys.stderr)
    steps = run_mock(engine, mock)
    width = max(4, len(str(len(steps) - 1)))
    print(f"{'tick':>{width}}  {'time':>7}  {'status':<7}  actions")
    for step in steps:
        actions = " ".join(step.actions) or "-"
        print(f"{step.tick:>{width}}  {step.time:>5.1f} s  {step.status!s:<7}  {actions}")
        if args.trace:
            for line in describe_tick(step.record, engine.nodes):
                print("    " + line)
    counts: dict[str, int] = {}
    for step in steps:
        for action in step.actions:
            counts[action] = counts.get(action, 0) + 1
    summary = ", ".join(f"{a} ×{n}" for a, n in sorted(counts.items(), key=lambda x: -x[1]))
    print(f"{len(steps)} ticks at {args.hz:g} Hz; {summary or 'no action ticked'}")
    if args.json:
        _write_json(args.json, {"steps": [step.as_json() for step in steps]})
    if args.svg:
        if args.svg.suffix.lower() != ".svg":
            raise BtsynthError(f"{args.svg}: the timeline is an .svg file")
        _write_atomically(args.svg, timeline(steps, args.title or ""))
    return 0


def _diff(args: argparse.Namespace) -> int:
    labels = _read_labels(args.labels)
    a, b = _read_tree(args.a, labels), _read_tree(args.b, labels)
    distance, edits = diffs.edit_distance(a.root, b.root)
    counts = (a.counts(), b.counts())
    kinds = sorted(set(counts[0]) | set(counts[1]))
    print(f"structure: A {counts[0]['total']} nodes, B {counts[1]['total']} nodes; "
          f"tree edit distance {distance}")
    for kind in kinds:
        if kind != "total":
            print(f"  {kind:<12} {counts[0].get(kind, 0):>4} {counts[1].get(kind, 0):>4}")
    tally = {k: sum(1 for e in edits if e.kind == k) for k in ("match", "relabel", "insert",
                                                                "delete")}
    print("  edits: " + ", ".join(f"{v} {k}" for k, v in tally.items()))
    result: dict[str, object] = {"structure": {
        "nodes": [counts[0]["total"], counts[1]["total"]],
        "counts": [counts[0], counts[1]],
        "distance": distance,
        "edits": [{"kind": e.kind, "a": e.a, "b": e.b, "a_label": e.a_label,
                   "b_label": e.b_label} for e in edits if e.kind != "match"]}}
    if args.domain is not None:
        model = argparse.Namespace(domain=args.domain, problem=args.problem,
                                   semantics=args.semantics)
        domain, problem = _load_model(model)
        g = grounding.ground(domain, problem, grounding.Options(args.semantics))
        mdp = mdps.build(g, args.states)
        solution = solve(mdp, args.discount)
        found = diffs.behaviour(a, b, mdp, solution)
        _print_behaviour(found, mdp)
        result["behaviour"] = {
            "states": found.states, "value_a": found.value_a, "value_b": found.value_b,
            "value_optimal": found.value_optimal, "percent_a": found.percent_a,
            "percent_b": found.percent_b, "initial_value_a": found.initial_a,
            "initial_value_b": found.initial_b, "initial_value_optimal": found.initial_optimal,
            "unknown_leaves": found.unknown}
    if args.json is not None:
        _write_json(args.json, result)
    if args.svg is not None:
        shown = {form: abbreviation for abbreviation, form in labels.items()}
        dot = diffs.side_by_side(a, b, edits, (f"A: {args.a.name}", f"B: {args.b.name}"),
                                 shown)
        _write_picture(args.svg, dot)
    return 0


def _print_behaviour(found: diffs.Behaviour, mdp: mdps.MDP) -> None:
    for tree, names in sorted(found.unknown.items()):
        print(f"note: tree {tree.upper()} has leaves the model lacks: {', '.join(names)}")
    rows = [("state", "A", "B", "", "A loss", "B loss")]
    for row in found.states:
        def show(side: str) -> str:
            action = row[side]
            if action is None:
                return "(none)"
            mark = "" if row[f"{side}_optimal"] else \
                (" (not available)" if not row[f"{side}_available"] else " (not optimal)")
            return f"{action}{mark}"

        def loss(side: str) -> str:
            value = row[f"{side}_loss"]
            return "–" if value is None else f"{value:.4g}"

        same = "=" if row["a"] == row["b"] else "≠"
        rows.append((" ".join(row["true_atoms"]) or "(nothing true)",  # type: ignore[arg-type]
                     show("a"), show("b"), same, loss("a"), loss("b")))
    widths = [max(len(r[k]) for r in rows) for k in range(6)]
    print()
    for r in rows:
        print("  ".join(cell.ljust(w) for cell, w in zip(r, widths, strict=True)).rstrip())
    print()

    def percent(p: float | None) -> str:
        return "n/a" if p is None else f"{p:.1f} % of optimal"

    print(f"value, averaged over the {mdp.n_states} states: A {found.value_a:.4f} "
          f"({percent(found.percent_a)}), B {found.value_b:.4f} ({percent(found.percent_b)}), "
          f"optimal {found.value_optimal:.4f}")
    if found.initial_optimal is not None:
        print(f"value from the initial state: A {found.initial_a:.4f}, B {found.initial_b:.4f}, "
              f"optimal {found.initial_optimal:.4f}")


if __name__ == "__main__":
    warnings.simplefilter("default")
    sys.exit(main())
