"""`btsynth render`, `convert` and `diff`: trees as pictures, in other formats, compared."""

from __future__ import annotations

import argparse
import os
import re
import sys
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING

from bt_synth.options import MAX_EDIT_WORK
from btsynth.cli.arguments import model_arguments, positive
from btsynth.cli.commands import Commands
from btsynth.cli.commands.model import run_model
from btsynth.cli.files import read_labels, read_tree, write, write_json, write_picture
from btsynth.errors import BtsynthError

if TYPE_CHECKING:
    from bt_runtime.spec import Tree


def picture_arguments(parser: argparse.ArgumentParser) -> None:
    """How a tree picture is laid out (render, convert, diff)."""
    parser.add_argument("--layout", choices=["auto", "tidy", "indented"], default="auto",
                        help="tidy: levels in rows; indented: children listed below their "
                             "parent; auto (default): tidy unless wider than --max-width")
    parser.add_argument("--max-width", type=positive(float, 1e6), default=2000.0, metavar="PX",
                        help="the widest picture auto draws tidy (default 2000 px)")


def register(commands: Commands) -> None:
    render_parser = commands.add_parser(
        "render", help="draw a tree as SVG, PNG, PDF or DOT",
        description="Draw TREE (.xml or .tree) with the conventions BT users know, ports "
                    "and pre/post conditions in small type, leaves of undeclared kind "
                    "dashed; with --state, colour the tick in that state (green succeeded, "
                    "red failed, blue running, white not ticked).")
    render_parser.add_argument("tree", type=Path, metavar="TREE")
    render_parser.add_argument("-o", "--output", type=Path, required=True, metavar="OUT",
                               help="OUT.svg, OUT.png, OUT.pdf or OUT.dot")
    render_parser.add_argument("--labels", type=Path, metavar="FILE",
                               help="label map: abbreviation and PPDDL form per line, or JSON")
    render_parser.add_argument("--state", metavar="ATOMS",
                               help='the true atoms, comma-separated: "(a b),(c)"')
    render_parser.add_argument("--title", help="a caption above the tree")
    picture_arguments(render_parser)
    render_parser.set_defaults(run=render)

    diff_parser = commands.add_parser(
        "diff", help="compare two trees: structure, and behaviour under a model",
        description="Compare trees A and B: node counts and tree edit distance with its "
                    "mapping; given --domain, the action each picks in every state, whether "
                    "it is optimal, its loss, and each tree's value.")
    diff_parser.add_argument("a", type=Path, metavar="A")
    diff_parser.add_argument("b", type=Path, metavar="B")
    model_arguments(diff_parser, positional=False,
                    domain_help="the model to compare the trees under")
    diff_parser.add_argument("--labels", type=Path, metavar="FILE",
                             help="label map for abbreviated leaves (as for render)")
    diff_parser.add_argument("--only-differences", action="store_true",
                             help="list only the states where the trees do different things")
    diff_parser.add_argument("--json", type=Path, metavar="FILE")
    diff_parser.add_argument("--max-edit-work", type=positive(int), default=MAX_EDIT_WORK,
                             metavar="N",
                             help="refuse a tree edit distance of more than N steps, counted "
                                  f"before any work (default {MAX_EDIT_WORK:,}, about 7 s)")
    diff_parser.add_argument("--svg", type=Path, metavar="FILE",
                             help="both trees side by side (.svg, .png, .pdf or .dot): "
                                  "inserted green, deleted red, relabelled yellow")
    picture_arguments(diff_parser)
    diff_parser.set_defaults(run=diff)

    convert_parser = commands.add_parser(
        "convert", help="convert a tree between .xml, .tree, .dot, .svg, .png and .pdf",
        description="Read IN (.xml or .tree) and write OUT in the format its suffix names. "
                    "XML is written as it was read (every attribute, the TreeNodesModel, "
                    "includes); .tree keeps names, model IDs and the tree's ID, and refuses "
                    "what it cannot hold (a port, a node type it has no symbol for).")
    convert_parser.add_argument("input", type=Path, metavar="IN")
    convert_parser.add_argument("output", type=Path, metavar="OUT")
    convert_parser.add_argument("--labels", type=Path, metavar="FILE")
    picture_arguments(convert_parser)
    convert_parser.set_defaults(run=convert)


def read_checked(path: Path, labels: dict[str, str]) -> Tree:
    """The tree in `path`, refused (a located error) where BT.CPP could not build it
    whatever its leaves are (`bt_runtime.engine.check`).  A SubTree naming a tree no file
    read defines is a note: BT.CPP builds it when another file registered with the same
    factory defines it (its tutorial 7 loads a tree and its SubTrees from three files)."""
    from bt_runtime.engine import check
    tree = read_tree(path, labels)
    for ident, line in check(tree, str(path)):
        print(f"note: {path}:{line}: SubTree '{ident}' names no tree of this file or the "
              "files it includes; BT.CPP builds it only where another file registered with "
              "the same factory defines it", file=sys.stderr)
    return tree


def _max_width(args: argparse.Namespace) -> float:
    if not args.max_width > 0:
        raise BtsynthError(f"--max-width must be positive, not {args.max_width:g}")
    return float(args.max_width)


def render(args: argparse.Namespace) -> int:
    from bt_runtime.dot import to_dot
    from bt_runtime.draw import Arrangement, tree_svg
    from bt_runtime.labels import shown
    from bt_runtime.spec import Status, TreeError, select
    labels = read_labels(args.labels)
    tree = read_checked(args.tree, labels)
    status: dict[int, Status] = {}
    if args.state is not None:
        true = {a.strip() for a in re.findall(r"\([^()]*\)|[^,()]+", args.state)
                if a.strip()}
        true = {labels.get(a, a if a.startswith("(") else f"({a})") for a in true}
        if args.state.count("(") != args.state.count(")"):
            raise BtsynthError(f'--state {args.state}: the parentheses do not pair; write '
                               'the true atoms as "(a b),(c)"')
        try:
            _, _, status = select(tree.root, lambda node: node.name in true)
        except TreeError as error:  # located in this file (the picture is of its main tree)
            raise TreeError(error.message, str(args.tree), error.line) from None
        named = {n.name for _, root in tree.trees for n in root.walk() if n.is_leaf}
        unknown = sorted(true - named)
        if unknown:
            print(f"note: --state: {', '.join(unknown[:5])}"
                  + (f" and {len(unknown) - 5} more" if len(unknown) > 5 else "")
                  + " names no leaf of this tree (it holds, but nothing here reads it)",
                  file=sys.stderr)
    short = shown(labels)
    arrangement = Arrangement(args.layout)
    width = _max_width(args)
    write_picture(args.output,
                  lambda: tree_svg(tree, short, status, args.title, arrangement, width),
                  lambda: to_dot(tree, short, status, args.title))
    total = tree.counts()['total']
    print(f"wrote {args.output} ({total} node{'' if total == 1 else 's'})")
    return 0


def convert(args: argparse.Namespace) -> int:
    from bt_runtime.dot import to_dot
    from bt_runtime.draw import Arrangement, tree_svg
    from bt_runtime.labels import shown
    from bt_runtime.spec import TreeError, to_tree_text, to_xml
    labels = read_labels(args.labels)
    tree = read_checked(args.input, labels)
    suffix = args.output.suffix.lower()
    if suffix == ".xml":
        from bt_runtime.spec import with_include_paths
        write(args.output, to_xml(with_include_paths(tree, _rebased(args.input, args.output))))
    elif suffix == ".tree":
        try:
            text = to_tree_text(tree, exact=True)
        except TreeError as error:  # where in IN the node .tree cannot hold is
            raise TreeError(error.message, str(args.input), error.line) from None
        write(args.output, text)
    else:
        short = shown(labels)
        arrangement, width = Arrangement(args.layout), _max_width(args)
        write_picture(args.output, lambda: tree_svg(tree, short, None, None, arrangement,
                                                    width),
                      lambda: to_dot(tree, short))
    print(f"wrote {args.output}")
    return 0


def _rebased(source: Path, target: Path) -> Callable[[str], str]:
    """An `<include>` path written in `source`, as written if `target` is in the same
    folder, else from `target`'s folder to the same file (BT.CPP reads it from there)."""
    here = os.path.dirname(os.path.abspath(source))
    there = os.path.dirname(os.path.abspath(target))

    def path(written: str) -> str:
        if here == there or os.path.isabs(written):
            return written
        target_file = os.path.normpath(os.path.join(here, written))
        try:
            return Path(os.path.relpath(target_file, there)).as_posix()
        except ValueError:  # another drive
            return target_file
    return path


def diff(args: argparse.Namespace) -> int:
    from bt_runtime.dot import side_by_side
    from bt_runtime.draw import EDIT_COLOURS, Arrangement, side_by_side_svg
    from bt_runtime.labels import shown
    from bt_synth import diff, summary
    labels = read_labels(args.labels)
    a, b = read_checked(args.a, labels), read_checked(args.b, labels)
    diff.check_edit_work(a.root, b.root, args.max_edit_work)  # before any work
    solved = None
    if args.domain is not None:  # the trees' leaves bound as `simulate model` binds them
        from bt_runtime.engine import SUCCESS
        from bt_runtime.mocks.model import registration_of
        from bt_runtime.spec import check_one_tick, expanded
        from bt_runtime.world import bind
        from bt_synth.ground import atom_text
        from bt_synth.pipeline import Stage
        for tree, path in ((a, args.a), (b, args.b)):
            check_one_tick(expanded(tree, str(path)), str(path))
        solved, _ = run_model(args, Stage.SOLVE, args.domain, args.problem)
        g = solved.mdp.grounding
        atoms = [atom_text(x) for x in (*g.atoms, *g.static)]
        registration = registration_of(atoms, [x.text for x in g.actions])
        # A leaf the model lacks keeps the kind it declares (the behaviour says so below);
        # undeclared, it is a condition if it reads as an atom of the model's predicates.
        registration.any_condition(lambda leaf: False, {a.strip("()").split()[0] for a in atoms
                                                        if a.strip("()")})
        registration.any_action(lambda leaf: SUCCESS, lambda leaf: SUCCESS)
        a, b = bind(a, registration, str(args.a))[0], bind(b, registration, str(args.b))[0]
    elif args.problem is not None:
        raise BtsynthError("--problem needs --domain")
    distance, edits = diff.edit_distance(a.root, b.root, args.max_edit_work)
    counts = (a.counts(), b.counts())
    sys.stdout.write(summary.structure(counts, distance, edits))
    result: dict[str, object] = {"structure": {
        "nodes": [counts[0]["total"], counts[1]["total"]], "counts": [counts[0], counts[1]],
        "distance": distance,
        "edits": [{"kind": e.kind, "a": e.a, "b": e.b, "a_label": e.a_label,
                   "b_label": e.b_label} for e in edits if e.kind != "match"]}}
    if solved is not None:
        found = diff.behaviour(a, b, solved.mdp, solved.solution,
                               (str(args.a), str(args.b)))
        sys.stdout.write(summary.behaviour(found, solved.mdp, args.only_differences))
        result["behaviour"] = found.as_json()
    if args.json is not None:
        write_json(args.json, result)
    if args.svg is not None:
        kinds = diff.edited(edits)
        colours = ({k: EDIT_COLOURS[v] for k, v in kinds[0].items()},
                   {k: EDIT_COLOURS[v] for k, v in kinds[1].items()})
        titles = (f"A: {args.a.name}", f"B: {args.b.name}")
        legend = [("inserted in B", EDIT_COLOURS["insert"]),
                  ("deleted from A", EDIT_COLOURS["delete"]),
                  ("relabelled", EDIT_COLOURS["relabel"]), ("matched", "white")]
        short = shown(labels)
        arrangement, width = Arrangement(args.layout), _max_width(args)
        write_picture(args.svg,
                      lambda: side_by_side_svg(a, b, *colours, titles, short, legend,
                                               arrangement, width),
                      lambda: side_by_side(a, b, colours, titles, short))
    return 0
