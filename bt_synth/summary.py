"""What `solve`, `compile` and `diff` print: summaries and tables of a run, as text.

Each function returns the text; the command line prints it.  Timings come in as a
finished line, because they are the one part of the output that differs between runs.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from bt_synth.options import discount_text
from bt_synth.pipeline import Compiled, RobustCompiled, Run, assumption

if TYPE_CHECKING:
    from bt_synth.diff import Behaviour, Choice, Edit
    from bt_synth.mdp import MDP
    from bt_synth.solve import Solution

TABLE_STATES = 64
"""`solve` prints its policy table up to this many states (`--all` for every one)."""


def timing(seconds: dict[str, float]) -> str:
    """`time: parse 0.010 s, ground 0.002 s, …`"""
    return "time: " + ", ".join(f"{k} {v:.3f} s" for k, v in seconds.items())


def _name(run: Run) -> str:
    g = run.model
    return g.domain.name + (f" / {g.problem.name}" if g.problem else "")


def objective(discount: float) -> str:
    """The objective a discount stands for, in words."""
    if discount == 1:
        return "expected total reward (discount 1: every policy ends)"
    return f"expected discounted reward, discount {discount_text(discount)}"


def solution(run: Run, mdp: MDP, solved: Solution, time: str, every_state: bool = False,
             other: tuple[float, list[int]] | None = None) -> str:
    """The summary `btsynth solve` prints, then the policy table; `other` is what the
    other objective would change (`solve.other_objective`)."""
    g = mdp.grounding
    lines = [f"{_name(run)}: {len(g.atoms)} state variables ({len(g.static)} static atoms "
             f"true), {len(g.groups)} functional groups, {len(g.actions)} ground actions",
             f"states: {mdp.n_states:,} ({mdp.mode.value}), {int(mdp.terminal.sum())} "
             f"terminal, {int(mdp.dead_end.sum())} dead ends; semantics {mdp.semantics.name}"]
    lines += [f"note: {note}" for note in g.notes]
    residual = "" if solved.residual != solved.residual else \
        f", residual {solved.residual:.3g}"
    lines.append(f"solver {solved.solver}: {solved.iterations} iterations{residual}, "
                 f"discount {discount_text(solved.discount)}, epsilon {solved.epsilon:g}")
    lines.append(f"objective: {objective(solved.discount)}")
    if other is not None:
        discount, flips = other
        if flips:
            s = flips[0]
            names = [a.text for a in g.actions]
            lines.append(
                f"note: the objective decides the answer: under the {objective(discount)} the "
                f"optimal action changes in {len(flips)} of {mdp.n_states} states, e.g. in "
                f"{' '.join(mdp.true_atoms(s)) or '(nothing true)'} from "
                f"{names[int(solved.policy[s])]} (--discount {discount_text(discount)} to see it)")
        else:
            lines.append(f"note: under the {objective(discount)} the same actions are optimal")
    if mdp.initial is not None:
        lines.append(f"value of the initial state: {solved.values[mdp.initial]:.6g}")
    lines.append(f"states with several optimal actions: {len(solved.ties)}")
    lines.append(time)
    if mdp.n_states > TABLE_STATES and not every_state:
        lines.append(f"the policy table of the {mdp.n_states:,} states is left out: --all "
                     "prints it, --json writes it")
    text = "\n".join(lines) + "\n"
    if mdp.n_states <= TABLE_STATES or every_state:
        text += "\n" + policy_table(mdp, solved)
    return text


def policy_table(mdp: MDP, solved: Solution) -> str:
    """One row per state: its true atoms, the chosen action, its value, how many optimal."""
    names = [a.text for a in mdp.grounding.actions]
    header = ("state", "action", "value", "optimal")
    rows = []
    for s in range(mdp.n_states):
        chosen = int(solved.policy[s])
        what = names[chosen] if chosen >= 0 else \
            ("(terminal)" if mdp.terminal[s] else "(dead end)")
        rows.append((" ".join(mdp.true_atoms(s)) or "(nothing true)", what,
                     f"{solved.values[s]:.4f}", str(len(solved.optimal[s]))))
    widths = [max(len(r[k]) for r in [*rows, header]) for k in range(4)]
    lines = ["  ".join(h.ljust(w) for h, w in zip(header, widths, strict=True)).rstrip()]
    for r in rows:
        lines.append("  ".join((r[0].ljust(widths[0]), r[1].ljust(widths[1]),
                                r[2].rjust(widths[2]), r[3].rjust(widths[3]))).rstrip())
    return "\n".join(lines) + "\n"


def compiled(run: Compiled, time: str) -> str:
    """The summary `btsynth compile` prints: the model, the tree, its verification."""
    mdp, solved, synthesis = run.mdp, run.solution, run.synthesis
    g = mdp.grounding
    acting = int((solved.policy >= 0).sum())
    lines = [f"{_name(run)}: {mdp.n_states:,} states ({mdp.mode.value}), {len(g.actions)} "
             f"ground actions, {len(g.atoms)} state variables; semantics {mdp.semantics.name}"]
    lines += [f"note: {note}" for note in g.notes]
    if mdp.initial is not None:
        lines.append(f"value of the initial state: {solved.values[mdp.initial]:.6g}")
    counts = synthesis.tree.counts()
    kinds = ", ".join(f"{v} {k}" for k, v in sorted(counts.items()) if k != "total")
    lines.append(f"tree: {synthesis.nodes} nodes ({kinds}); {len(synthesis.children)} "
                 "children of the root")
    if not acting:
        lines.append("note: the policy acts in no state (every state is terminal or a dead "
                     "end): the tree does nothing")
    lines.append(f"states with several optimal actions: {len(solved.ties)}; ties used to "
                 f"shrink the tree: {len(synthesis.ties_used)}")
    lines.append(f"verified: in all {acting:,} states where the policy acts, the tree selects "
                 "an optimal action")
    over = mdp.n_states - acting
    if synthesis.stop_states:
        lines.append(f"verified: in all {synthesis.stop_states:,} states where the task is over "
                     "(terminal, dead end), the tree ticks no action and returns SUCCESS")
    elif over:
        lines.append(f"note: --terminal dont-care: in the {over:,} states where the task is over "
                     "the tree may act")
    lines.append(f"note: {assumption(synthesis)}")
    if isinstance(run, RobustCompiled):
        lines += robust_lines(run)
    lines.append(time)
    return "\n".join(lines) + "\n"


def robust_lines(run: RobustCompiled) -> list[str]:
    """What `compile --robust` adds to the summary: the guarantee and what moved."""
    g, u = run.guarantee, run.uncertainty
    names = [a.text for a in run.mdp.grounding.actions]
    lines = [(f"robust: the worst case over the intervals of {u.source} ({u.observed} "
              f"probabilistic{'s' if u.observed != 1 else ''} from data, "
              f"{u.from_prior} without data given the prior's interval, "
              f"{u.as_written} taken as written; (s,a)-rectangular)"),
             (f"robust: under every model in those intervals the tree earns at least "
              f"{g.tree_worst_case:.6g} from the initial state (robust optimum "
              f"{g.robust_value:.6g}); in the point model it earns {g.tree_point_value:.6g} "
              f"(point optimum {g.point_optimal:.6g})"),
             (f"robust: {len(g.moved)} state{'s' if len(g.moved) != 1 else ''} where the "
              "tree's action is not optimal in the point model")]
    for s in g.moved[:5]:
        action = run.tree_actions[s]
        lines.append(f"  {' '.join(run.mdp.true_atoms(s)) or '(nothing true)'}: "
                     f"{names[action] if action is not None else '-'}")
    if g.outside:
        lines.append(f"note: {g.outside} numbers of the file compiled lie outside their "
                     "intervals: the data disagree with them")
    return lines


def structure(counts: tuple[dict[str, int], dict[str, int]], distance: int,
              edits: list[Edit]) -> str:
    """The structural half of `btsynth diff`: node counts by kind, the edit distance."""
    lines = [f"structure: A {counts[0]['total']} nodes, B {counts[1]['total']} nodes; "
             f"tree edit distance {distance}"]
    for kind in sorted(set(counts[0]) | set(counts[1])):
        if kind != "total":
            lines.append(f"  {kind:<12} {counts[0].get(kind, 0):>4} {counts[1].get(kind, 0):>4}")
    tally = {k: sum(1 for e in edits if e.kind == k)
             for k in ("match", "relabel", "insert", "delete")}
    lines.append("  edits: " + ", ".join(f"{v} {k}" for k, v in tally.items()))
    return "\n".join(lines) + "\n"


def behaviour(found: Behaviour, mdp: MDP, only_differences: bool = False) -> str:
    """The behavioural half of `btsynth diff`: per state what each tree does, and values.
    Where the task is over, doing nothing is right; acting there is marked."""
    lines = [f"note: tree {tree.upper()} has leaves the model lacks: {', '.join(names)}"
             for tree, names in sorted(found.unknown.items())]
    rows = [("state", "A", "B", "", "A loss", "B loss")]
    shown = 0
    for row in found.states:
        def show(choice: Choice) -> str:
            if choice.action is None:
                return "(none)"
            if row.over:
                return f"{choice.action} (acts where the task is over)"
            mark = "" if choice.optimal else \
                (" (not available)" if not choice.available else " (not optimal)")
            return f"{choice.action}{mark}"

        def loss(choice: Choice) -> str:
            return "–" if choice.loss is None else f"{choice.loss:.4g}"

        same = row.a.action == row.b.action
        if only_differences and same:
            continue
        shown += 1
        state = " ".join(row.true_atoms) or "(nothing true)"
        if row.over:
            state += " [over]"
        rows.append((state, show(row.a), show(row.b), "=" if same else "≠", loss(row.a),
                     loss(row.b)))
    widths = [max(len(r[k]) for r in rows) for k in range(6)]
    lines.append("")
    if shown:
        for r in rows:
            lines.append("  ".join(cell.ljust(w) for cell, w in zip(r, widths, strict=True))
                         .rstrip())
    else:
        lines.append("the two trees do the same in every state")
    if only_differences:
        lines.append(f"({shown} of {len(found.states)} states differ)")
    lines.append("")

    def percent(p: float | None) -> str:
        return "n/a" if p is None else f"{p:.1f} % of optimal"

    lines.append(f"value, averaged over the {mdp.n_states} states: A {found.value_a:.4f} "
                 f"({percent(found.percent_a)}), B {found.value_b:.4f} "
                 f"({percent(found.percent_b)}), optimal {found.value_optimal:.4f}")
    if found.initial_optimal is not None:
        lines.append(f"value from the initial state: A {found.initial_a:.4f}, B "
                     f"{found.initial_b:.4f}, optimal {found.initial_optimal:.4f}")
    return "\n".join(lines) + "\n"
