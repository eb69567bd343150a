"""`btsynth solve` and `btsynth compile`, and running the pipeline for any command."""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path
from typing import TYPE_CHECKING, Literal, overload

from btsynth.cli.arguments import files_of, model_arguments, options_of, tree_arguments
from btsynth.cli.commands import Commands
from btsynth.cli.files import STDOUT, read_text, write, write_bytes, write_json
from btsynth.cli.progress import Meter
from btsynth.errors import BtsynthError

if TYPE_CHECKING:
    from bt_synth.pipeline import Compiled, Grounded, Run, Solved, Stage
    from bt_synth.robust import Report

OBJECTIVE_CHECK_STATES = 100_000
"""`solve` also solves under the other objective (γ = 1 or 0.96) up to this many states."""


TREE_SUFFIXES = (".xml", ".tree", ".dot")
"""What `compile -o` writes, by suffix (anything else needs --format)."""


def register(commands: Commands) -> None:
    solve_parser = commands.add_parser(
        "solve", help="ground a model to an MDP and solve it exactly",
        description="Ground DOMAIN (with PROBLEM, or the problem in DOMAIN's file) to an MDP, "
                    "solve it, and print the optimal policy.")
    model_arguments(solve_parser, positional=True)
    solve_parser.add_argument("--json", type=Path, metavar="FILE",
                              help="write the policy table as JSON")
    solve_parser.add_argument("--all", action="store_true",
                              help="print the policy table however many states there are")
    solve_parser.add_argument("--stop-after", choices=("ground", "mdp"),
                              help="print that stage as canonical text and stop")
    solve_parser.add_argument("--export", type=Path, action="append", default=[],
                              metavar="FILE",
                              help="write the MDP for other tools, in the format FILE's suffix "
                                   "names: .npz (NumPy), .mat (MATLAB), .drn (Storm), .prism "
                                   "(PRISM, Storm); repeatable; with --stop-after mdp, without "
                                   "solving (docs/export.md)")
    solve_parser.add_argument("--export-for", choices=("exact", "mdptoolbox"), default="exact",
                              help=".npz/.mat: rows where an action cannot be taken empty "
                                   "(exact, default) or self-loops that pymdptoolbox accepts "
                                   "(a penalty where unavailable, 0 where absorbing)")
    solve_parser.set_defaults(run=solve)

    compile_parser = commands.add_parser(
        "compile", help="compile a model into a verified, compact behavior tree",
        description="Ground, solve, minimize and build the smallest tree found that "
                    "implements an optimal policy; the tree is verified in every state "
                    "before it is written.")
    model_arguments(compile_parser, positional=True)
    compile_parser.add_argument("-o", "--output", type=Path, metavar="OUT",
                                help="the tree file to write")
    compile_parser.add_argument("--format", choices=("xml", "tree", "dot"),
                                help="BT.CPP v4 XML (default, or from OUT's suffix), the "
                                     "reference's .tree, or Graphviz DOT")
    compile_parser.add_argument("--report", type=Path, metavar="FILE",
                                help="write the summary and per-state table as JSON")
    compile_parser.add_argument("--robust", type=Path, metavar="REPORT",
                                help="the tree optimal for the worst case over the 95 %% "
                                     "intervals of REPORT (btsynth fit ... --report "
                                     "REPORT.json, of this model or of the file fit wrote); "
                                     "the summary and --report state the guarantee")
    tree_arguments(compile_parser)
    compile_parser.add_argument("--stop-after", choices=("ground", "mdp", "simplify", "tree"),
                                help="print that stage as canonical text and stop")
    compile_parser.set_defaults(run=compile_)


@overload
def run_model(args: argparse.Namespace, until: Literal[Stage.GROUND], domain: Path,
              problem: Path | None) -> tuple[Grounded, str]: ...
@overload
def run_model(args: argparse.Namespace, until: Literal[Stage.SOLVE], domain: Path,
              problem: Path | None) -> tuple[Solved, str]: ...
@overload
def run_model(args: argparse.Namespace, until: Literal[Stage.TREE], domain: Path,
              problem: Path | None) -> tuple[Compiled, str]: ...
@overload
def run_model(args: argparse.Namespace, until: Stage, domain: Path, problem: Path | None
              ) -> tuple[Run, str]: ...


def run_model(args: argparse.Namespace, until: Stage, domain: Path, problem: Path | None
              ) -> tuple[Run, str]:
    """Find the model's files, then run the pipeline on it up to `until`; return the run
    and its timing line."""
    from bt_synth import pipeline
    from ppddl.errors import PPDDLError
    from ppddl.parser import reporting
    from ppddl.resolve import Library
    started = time.perf_counter()
    options = options_of(args)
    robust = _robust_report(args)
    library = Library(files_of(args), options.dialect)
    meter = Meter()
    try:
        with reporting(meter.reading):
            resolved = library.model(str(domain), str(problem) if problem else None,
                                     as_given=options.semantics.pairs_as_given)
        meter.done()
        parsed = time.perf_counter() - started
        result = pipeline.run(resolved.domain, resolved.problem, options, until=until,
                              progress=meter, robust=robust)
    except PPDDLError as error:
        raise library.locate(error) from None
    for warning in resolved.warnings:
        print(f"warning: {warning}", file=sys.stderr)
    for note in resolved.notes:
        print(f"note: {note}", file=sys.stderr)
    found = result.model.warnings
    if found:
        problem_path = resolved.problem.path if resolved.problem else None
        files = " ".join(dict.fromkeys(str(p) for p in (domain, problem or problem_path) if p))
        print(f"{len(found)} warning{'s' if len(found) > 1 else ''} "
              f"(btsynth check -v {files} shows them)", file=sys.stderr)
    from bt_synth.summary import timing
    return result, timing({"parse": parsed, **result.seconds})


def _robust_report(args: argparse.Namespace) -> Report | None:
    """The fit report `--robust` names, parsed (its structure is checked against the model
    later, by `bt_synth.robust.from_report`)."""
    path = getattr(args, "robust", None)
    if path is None:
        return None
    from bt_synth.robust import Report
    from btsynth.precision import JSONInputError, read_json
    if args.semantics != "default" or args.discount >= 1 or args.solver == "mdptoolbox":
        raise BtsynthError("--robust solves the interval model with btsynth's semantics, a "
                           "discount below 1 and its own robust policy iteration (not "
                           "--semantics reference, --discount 1 or --solver mdptoolbox)")
    try:
        data = read_json(read_text(path))
    except JSONInputError as error:
        where = ":".join(str(n) for n in (error.line, error.column) if n is not None)
        raise BtsynthError(f"{path}{':' + where if where else ''}: {error.message} "
                           "(--robust reads the report of btsynth fit ... --report "
                           "FILE.json)") from None
    return Report(data, str(path))


def stage(name: str | None, default: Stage) -> Stage:
    from bt_synth.pipeline import Stage
    return {"ground": Stage.GROUND, "mdp": Stage.MDP}.get(name or "", default)


def solve(args: argparse.Namespace) -> int:
    from bt_synth import ground, mdp, solve, summary
    from bt_synth.pipeline import Built, Grounded, Solved, Stage
    _check_exports(args)
    result, time_line = run_model(args, stage(args.stop_after, Stage.SOLVE), args.domain,
                                  args.problem)
    if not isinstance(result, Built):
        if isinstance(result, Grounded):
            sys.stdout.write(ground.describe(result.grounding))
    elif not isinstance(result, Solved):
        sys.stdout.write(mdp.describe(result.mdp))
    else:
        model, solution = result.mdp, result.solution
        other = None
        if not model.semantics.toolbox_policy and model.n_states <= OBJECTIVE_CHECK_STATES:
            other = solve.other_objective(model, solution)
        sys.stdout.write(summary.solution(result, model, solution, time_line, args.all,
                                          other))
        if args.json is not None:
            write_json(args.json, solve.policy_table(model, solution))
    _write_exports(args, result)
    return 0


def _check_exports(args: argparse.Namespace) -> None:
    """Refuse an export the command cannot make before any work is done."""
    from bt_synth.export import SUFFIXES
    for path in args.export:
        if path.suffix.lower() not in SUFFIXES:
            raise BtsynthError(f"{path}: export to {', '.join(SUFFIXES)} (the suffix names "
                               "the format)")
    if args.export and args.stop_after == "ground":
        raise BtsynthError("--export needs the MDP: --stop-after mdp at the earliest")


def _write_exports(args: argparse.Namespace, result: Run) -> None:
    from bt_synth.export import PRISM_LARGE, Flavour, choices, export
    from bt_synth.pipeline import Built, Solved
    if not args.export or not isinstance(result, Built):
        return
    model = result.mdp
    solution = result.solution if isinstance(result, Solved) else None
    for path in args.export:
        write_bytes(path, export(model, result.options.discount, path.suffix,
                                 flavour=Flavour(args.export_for), solution=solution))
        print(f"wrote {path}", file=sys.stderr if args.stop_after else sys.stdout)
        if path.suffix.lower() == ".prism" and choices(model) > PRISM_LARGE:
            print(f"note: {path} has {choices(model):,} commands, one per state and action; "
                  "Storm and PRISM check every guard in every state, which takes minutes at "
                  "this size (Storm reads a .drn export in seconds)", file=sys.stderr)


def compile_(args: argparse.Namespace) -> int:
    from bt_runtime.spec import to_tree_text, to_xml
    from bt_synth import build, ground, mdp, pipeline, summary
    if args.stop_after is None and args.output is None and args.report is None:
        raise BtsynthError("name the tree file with -o OUT (or a --report FILE)")
    written = args.output.suffix.lower() if args.output is not None else ""
    if args.output is not None and args.output != STDOUT and args.format is None \
            and written not in TREE_SUFFIXES:
        raise BtsynthError(f"{args.output}: compile writes a tree as .xml (BT.CPP 4), .tree "
                           "or .dot, by the file's suffix or --format; `btsynth render` "
                           "draws it as .svg, .png or .pdf")
    result, time_line = run_model(args, stage(args.stop_after, pipeline.Stage.TREE),
                                  args.domain, args.problem)
    if not isinstance(result, pipeline.Compiled):
        if isinstance(result, pipeline.Built):
            sys.stdout.write(mdp.describe(result.mdp))
        elif isinstance(result, pipeline.Grounded):
            sys.stdout.write(ground.describe(result.grounding))
        return 0
    synthesis = result.synthesis
    if args.stop_after == "simplify":
        sys.stdout.write(build.describe(result.mdp, synthesis))
        return 0
    if args.stop_after == "tree":
        sys.stdout.write(to_tree_text(synthesis.tree))
        return 0
    sys.stdout.write(summary.compiled(result, time_line))
    if args.output is not None:
        kind = args.format or {".tree": "tree", ".dot": "dot"}.get(written, "xml")
        if kind == "dot":
            from bt_runtime.dot import to_dot  # draws: only for DOT
            text = to_dot(synthesis.tree)
        else:
            text = {"xml": to_xml, "tree": to_tree_text}[kind](synthesis.tree)
        write(args.output, text)
        print(f"wrote {args.output}")
    if args.report is not None:
        write_json(args.report, pipeline.report(result))
    return 0
