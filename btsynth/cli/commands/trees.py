"""`btsynth render`, `convert` and `diff`: trees as pictures, in other formats, compared."""

from __future__ import annotations

import argparse
import re
import sys
from pathlib import Path

from btsynth.cli.arguments import model_arguments
from btsynth.cli.commands import Commands
from btsynth.cli.commands.model import need, run_model
from btsynth.cli.files import read_labels, read_tree, write, write_json, write_picture
from btsynth.errors import BtsynthError


def register(commands: Commands) -> None:
    render_parser = commands.add_parser(
        "render", help="draw a tree as SVG, PNG or DOT",
        description="Draw TREE (.xml or .tree) with the conventions BT users know; with "
                    "--state, colour the tick in that state (green succeeded, red failed, "
                    "blue running, white not ticked).")
    render_parser.add_argument("tree", type=Path, metavar="TREE")
    render_parser.add_argument("-o", "--output", type=Path, required=True, metavar="OUT",
                               help="OUT.svg, OUT.png or OUT.dot")
    render_parser.add_argument("--labels", type=Path, metavar="FILE",
                               help="label map: abbreviation and PPDDL form per line, or JSON")
    render_parser.add_argument("--state", metavar="ATOMS",
                               help='the true atoms, comma-separated: "(a b),(c)"')
    render_parser.add_argument("--title", help="a caption above the tree")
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
    diff_parser.add_argument("--svg", type=Path, metavar="FILE",
                             help="both trees side by side (.svg, .png or .dot): inserted green, "
                                  "deleted red, relabelled yellow")
    diff_parser.set_defaults(run=diff)

    convert_parser = commands.add_parser(
        "convert", help="convert a tree between .xml, .tree, .dot, .svg and .png",
        description="Read IN (.xml or .tree) and write OUT in the format its suffix names.")
    convert_parser.add_argument("input", type=Path, metavar="IN")
    convert_parser.add_argument("output", type=Path, metavar="OUT")
    convert_parser.add_argument("--labels", type=Path, metavar="FILE")
    convert_parser.set_defaults(run=convert)


def render(args: argparse.Namespace) -> int:
    from bt_runtime.dot import to_dot
    from bt_runtime.draw import tree_svg
    from bt_runtime.labels import shown
    from bt_runtime.spec import Status, select
    labels = read_labels(args.labels)
    tree = read_tree(args.tree, labels)
    status: dict[int, Status] = {}
    if args.state is not None:
        true = {a.strip() for a in re.findall(r"\([^()]*\)|[^,()]+", args.state)
                if a.strip()}
        true = {labels.get(a, a if a.startswith("(") else f"({a})") for a in true}
        _, _, status = select(tree.root, lambda node: node.name in true)
    short = shown(labels)
    write_picture(args.output, lambda: tree_svg(tree, short, status, args.title),
                   lambda: to_dot(tree, short, status, args.title))
    print(f"wrote {args.output} ({tree.counts()['total']} nodes)")
    return 0


def convert(args: argparse.Namespace) -> int:
    from bt_runtime.dot import to_dot
    from bt_runtime.draw import tree_svg
    from bt_runtime.labels import shown
    from bt_runtime.spec import to_tree_text, to_xml
    labels = read_labels(args.labels)
    tree = read_tree(args.input, labels)
    suffix = args.output.suffix.lower()
    if suffix == ".xml":
        write(args.output, to_xml(tree))
    elif suffix == ".tree":
        write(args.output, to_tree_text(tree))
    else:
        short = shown(labels)
        write_picture(args.output, lambda: tree_svg(tree, short), lambda: to_dot(tree, short))
    print(f"wrote {args.output}")
    return 0


def diff(args: argparse.Namespace) -> int:
    from bt_runtime.dot import side_by_side
    from bt_runtime.draw import EDIT_COLOURS, side_by_side_svg
    from bt_runtime.labels import shown
    from bt_synth import diff, summary
    labels = read_labels(args.labels)
    a, b = read_tree(args.a, labels), read_tree(args.b, labels)
    distance, edits = diff.edit_distance(a.root, b.root)
    counts = (a.counts(), b.counts())
    sys.stdout.write(summary.structure(counts, distance, edits))
    result: dict[str, object] = {"structure": {
        "nodes": [counts[0]["total"], counts[1]["total"]], "counts": [counts[0], counts[1]],
        "distance": distance,
        "edits": [{"kind": e.kind, "a": e.a, "b": e.b, "a_label": e.a_label,
                   "b_label": e.b_label} for e in edits if e.kind != "match"]}}
    if args.domain is not None:
        from bt_synth.pipeline import Stage
        solved, _ = run_model(args, Stage.SOLVE, args.domain, args.problem)
        model = need(solved.mdp)
        found = diff.behaviour(a, b, model, need(solved.solution))
        sys.stdout.write(summary.behaviour(found, model, args.only_differences))
        result["behaviour"] = found.as_json()
    elif args.problem is not None:
        raise BtsynthError("--problem needs --domain")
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
        write_picture(args.svg,
                       lambda: side_by_side_svg(a, b, *colours, titles, short, legend),
                       lambda: side_by_side(a, b, colours, titles, short))
    return 0
