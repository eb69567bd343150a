"""The GoBot loop's figure and report.md, from results.json's data (`bt_study.gobot_loop`).

The figure has six panels: the held-out child–robot distance per tree (refit after N
sessions, the trees of the world's numbers, beside the S-BT, the M-BT and the inactive
robot); the trees' sizes; the fitted numbers against the world's; how far the fitted and the
written numbers are from the world's as N grows; the model's own reward measured in the
world; and how far apart the world's successor distributions of one (state, action) are
under two policies (a Markov state would make them equal).  The report states what
happens, why, and what it depends on, with the numbers.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

from bt_study.errors import StudyError
from bt_study.figures import STYLE, Rendered, render
from bt_study.gobot import CONTROL, MANUAL, SYNTHESIZED, results_json
from bt_study.gobot_loop import (
    ACTION_SHORT,
    EXPLORED,
    LIMIT,
    RANDOM,
    STUDY_LIMIT,
    WRITTEN,
    LoopRun,
    refit_name,
    robust_name,
)
from bt_study.gobot_loop_results import (
    RANDOM_ROBOT,
    STUDY_TREES,
    Expected,
    FitResult,
    LoopResult,
    Markov,
    Paired,
    RefitTree,
)
from bt_study.report import format_number, format_p, format_p_value

_INK, _GREY = "#222222", "#9e9e9e"
_REFIT = "#43a047"  # every refit-N tree
_ROBUST = "#fb8c00"  # every robust-N tree
_COLOURS = {CONTROL: "#9e9e9e", MANUAL: "#1e88e5", SYNTHESIZED: "#e53935",
            WRITTEN: "#6d4c41", STUDY_LIMIT: "#2e7d32", EXPLORED: "#8e24aa"}
_WORLDS = {STUDY_TREES: "world under the study's trees",
           RANDOM_ROBOT: "world under a random robot"}
_MEASURES = {"mean_distance": ("child–robot distance", "m", 2),
             "ambulatory": ("ambulatory movement", "m", 1),
             "steps": ("steps", "steps", 0),
             "time_near": ("time near (≤ 1.83 m)", "s", 1),
             "approach": ("approach per decision (the model's reward)", "", 3)}


def files(run: LoopRun, models: bool = True) -> dict[str, bytes]:
    """Every output file by name: results.json, the figure, report.md, the fitted models
    and their fit reports (unless not `models`) and the trees."""
    drawn = figure(run.results)
    out = {"results.json": results_json(run.results.as_json()).encode("utf-8"),
           "gobot_loop.svg": drawn.svg, "gobot_loop.png": drawn.png,
           "report.md": report(run.results).encode("utf-8")}
    for key, text in run.fitted.items() if models else ():
        out[f"gobot_fitted_{key}.ppddl"] = text.encode("utf-8")
    for key, text in run.reports.items() if models else ():
        out[f"gobot_fit_{key}.json"] = text.encode("utf-8")
    for name, xml in run.trees.items():
        if name != SYNTHESIZED:
            out[f"gobot_{name.replace('-', '_')}.xml"] = xml.encode("utf-8")
    return out


PAPER_MODEL = "gobot.ppddl"
"""The paper's model (domains/gobot.ppddl), whose reward is the approach per decision."""


def _paper(results: LoopResult) -> bool:
    """Whether the loop ran on the paper's model (its reward: the approach per decision)."""
    return results.study.domain.replace("\\", "/").rsplit("/", 1)[-1] == PAPER_MODEL


def _reward_word(results: LoopResult) -> str:
    return "the model's reward" if _paper(results) else "the paper model's reward"


def _refits(results: LoopResult) -> list[str]:
    return [refit_name(n) for n in results.study.sessions]


def _robusts(results: LoopResult) -> list[str]:
    return [robust_name(n) for n in results.study.sessions]


def _labels(results: LoopResult) -> list[str]:
    return [str(n) for n in results.study.sessions] + [LIMIT, RANDOM]


def _trees(results: LoopResult) -> list[RefitTree]:
    """The refit trees' data in plotting order (N…, the limit, the random robot's)."""
    return [f.tree for f in results.fits] + [results.limits.limit, results.limits.random]


# ---------------------------------------------------------------- the figure


def figure(results: LoopResult) -> Rendered:
    """The six panels as SVG and PNG bytes."""
    from matplotlib import rc_context
    from matplotlib.figure import Figure

    with rc_context(STYLE):
        fig = Figure(figsize=(14.0, 8.2), dpi=150, layout="constrained")
        axes = fig.subplots(2, 3)
        _distance(axes[0][0], results)
        _sizes(axes[0][1], results)
        _scatter(axes[0][2], results)
        _errors(axes[1][0], results)
        _approach(axes[1][1], results)
        _markov(axes[1][2], results)
    return render(fig)


def _held(ax: Any, results: LoopResult, measure: str, title: str, unit: str) -> None:
    """Mean ± 95 % interval over the held-out children for each refit tree, with the
    reference trees as lines."""
    held = results.held_out
    labels = _labels(results)
    names = _refits(results) + [STUDY_LIMIT, EXPLORED]
    x = list(range(len(names)))
    means, halves = [], []
    for name in names:
        d = held.summary[name].measures[measure]
        means.append(d.mean if d else math.nan)
        halves.append(1.96 * d.sd / math.sqrt(d.n) if d and d.sd else 0.0)
    colours = [_REFIT] * (len(names) - 2) + [_COLOURS[STUDY_LIMIT],
                                                        _COLOURS[EXPLORED]]
    for i, (m, h, c) in enumerate(zip(means, halves, colours)):
        ax.errorbar([i], [m], yerr=[h], fmt="o", color=c, capsize=3, markersize=5,
                    gid=f"{measure}-refit-{labels[i]}",
                    label="point refit" if i == 0 else None)
    for i, name in enumerate(_robusts(results)):
        d = held.summary[name].measures[measure]
        if d is None:
            continue
        h = 1.96 * d.sd / math.sqrt(d.n) if d.sd else 0.0
        ax.errorbar([i + 0.28], [d.mean], yerr=[h], fmt="s", color=_ROBUST, capsize=3,
                    markersize=5, gid=f"{measure}-robust-{labels[i]}",
                    label="robust refit" if i == 0 else None)
    lines = [(SYNTHESIZED, "-"), (MANUAL, "--"), (CONTROL, ":")]
    if WRITTEN in held.conditions:
        lines.append((WRITTEN, "-."))
    for name, style in lines:
        d = held.summary[name].measures[measure]
        if d is not None:
            ax.axhline(d.mean, color=_COLOURS[name], linestyle=style, linewidth=1.1,
                       label=name if name != CONTROL else "inactive robot",
                       gid=f"{measure}-{name}")
    ax.set_xticks(x, labels)
    ax.set_xlabel("refit on N sessions · the world's numbers")
    ax.set_ylabel(unit)
    ax.set_title(title)
    ax.legend(fontsize=7, frameon=False, loc="best")


def _distance(ax: Any, results: LoopResult) -> None:
    n = results.study.held_out_children
    _held(ax, results, "mean_distance", f"Child–robot distance, {n} held-out children",
          "mean distance (m)")


def _approach(ax: Any, results: LoopResult) -> None:
    _held(ax, results, "approach", f"{_reward_word(results).capitalize()}, measured in "
          "the world",
          "(toward − away) per decision")
    expected = results.held_out.expected
    names = _refits(results) + [STUDY_LIMIT, EXPLORED]
    ax.plot(range(len(names)), [expected[n].mean for n in names], linestyle="none",
            marker="_", markersize=14, color=_INK, label="expected by its own model",
            gid="approach-expected")
    robusts = _robusts(results)
    ax.plot([i + 0.28 for i in range(len(robusts))], [expected[n].mean for n in robusts],
            linestyle="none", marker="_", markersize=10, color=_INK,
            gid="approach-expected-robust")
    ax.axhline(0.0, color=_GREY, linewidth=0.6)
    ax.legend(fontsize=7, frameon=False, loc="best")


def _sizes(ax: Any, results: LoopResult) -> None:
    trees = _trees(results)
    labels = _labels(results)
    x = list(range(len(trees)))
    k = len(results.fits)
    shift = [-0.17] * k + [0.0, 0.0]
    ax.bar([i + d for i, d in zip(x, shift)], [t.nodes for t in trees],
           color=[_REFIT] * k + [_COLOURS[STUDY_LIMIT], _COLOURS[EXPLORED]],
           width=[0.34] * k + [0.6, 0.6], gid="tree-nodes")
    robust = [f.robust.tree for f in results.fits]
    ax.bar([i + 0.17 for i in range(k)], [t.nodes for t in robust], color=_ROBUST,
           width=0.34, gid="tree-nodes-robust", label="robust refit")
    for i, t in enumerate(trees):
        ax.text(i + shift[i], t.nodes + 0.4, f"{t.changed}", ha="center",
                va="bottom", fontsize=7)
    for i, t in enumerate(robust):
        ax.text(i + 0.17, t.nodes + 0.4, f"{t.changed}", ha="center", va="bottom",
                fontsize=7)
    sbt, mbt = results.study.synthesized.nodes, results.study.manual.nodes
    ax.axhline(sbt, color=_COLOURS[SYNTHESIZED], linewidth=1.1,
               label=f"S-BT ({sbt})", gid="nodes-sbt")
    ax.axhline(mbt, color=_COLOURS[MANUAL], linestyle="--", linewidth=1.1,
               label=f"M-BT ({mbt})", gid="nodes-mbt")
    ax.set_xticks(x, labels)
    ax.set_xlabel("refit on N sessions · the world's numbers")
    ax.set_ylabel("nodes")
    ax.set_title("Tree size: point (green) and robust (orange) refits\n(above: states "
                 "whose action is not the S-BT's)")
    ax.legend(fontsize=7, frameon=False, loc="upper left")


def _scatter(ax: Any, results: LoopResult) -> None:
    from matplotlib import colormaps

    fits = results.fits
    cmap = colormaps["Greens"]
    ax.plot([0, 1], [0, 1], color=_GREY, linewidth=0.8, gid="diagonal")
    written_x, written_y = [], []
    for k, fitted in enumerate(fits):
        xs, ys, lows, highs = [], [], [], []
        for node in fitted.branches:
            if not node.observations:
                continue
            for b in node.branches:
                w = b.world.study_trees
                if w is None:
                    continue
                low, high = b.interval
                xs.append(w.frequency)
                ys.append(b.estimate)
                lows.append(b.estimate - (low or b.estimate))
                highs.append((high or b.estimate) - b.estimate)
                if k == 0:
                    written_x.append(w.frequency)
                    written_y.append(b.written_value)
        colour = cmap(0.35 + 0.65 * (k + 1) / len(fits))
        last = k == len(fits) - 1
        ax.errorbar(xs, ys, yerr=[lows, highs] if last else None, fmt="o", markersize=3.5,
                    color=colour, elinewidth=0.7, capsize=0,
                    label=f"fitted, {_sessions(fitted.sessions)}"
                    + (" (95 % intervals)" if last else ""),
                    gid=f"fitted-{fitted.sessions}")
    ax.plot(written_x, written_y, linestyle="none", marker="x", color=_INK, markersize=5,
            label="as written", gid="written")
    ax.set_xlim(-0.02, 1.02)
    ax.set_ylim(-0.02, 1.02)
    ax.set_xlabel("the world's frequency (study's trees, large sample)")
    ax.set_ylabel("probability in the model")
    ax.set_title("Fitted and written vs the world's numbers")
    ax.legend(fontsize=7, frameon=False, loc="upper left")


def _sessions(n: int) -> str:
    return f"{n} session" + ("" if n == 1 else "s")


def _errors(ax: Any, results: LoopResult) -> None:
    fits = results.fits
    n = [f.sessions for f in fits]
    for k, (name, style) in enumerate(((STUDY_TREES, "-"), (RANDOM_ROBOT, "--"))):
        mae = [f.errors.values()[k].mae_fitted for f in fits]
        ax.plot(n, mae, marker="o", markersize=4, linestyle=style, color=_REFIT,
                label=f"fitted vs the {_WORLDS[name]}", gid=f"mae-{name}")
        written = fits[0].errors.values()[k].mae_written
        if written is not None:
            ax.axhline(written, color=_INK, linestyle=style, linewidth=0.9,
                       label=f"written vs the {_WORLDS[name]}", gid=f"mae-written-{name}")
    first = fits[0].errors.study_trees.mae_fitted
    if first is not None:
        ax.plot(n, [first * math.sqrt(n[0] / k) for k in n], color=_GREY, linewidth=0.8,
                linestyle=":", label="1/√N from the first point", gid="mae-guide")
    ax.set_xscale("log")
    ax.set_xticks(n, [str(k) for k in n])
    ax.minorticks_off()
    ax.set_ylim(0, ax.get_ylim()[1] * 2.0)  # room for the legend above the lines
    ax.set_xlabel("sessions fitted to")
    ax.set_ylabel("mean |model − world| over branches with data")
    ax.set_title("How far the numbers are from the world's")
    ax.legend(fontsize=7, frameon=False, loc="upper right")


def _markov(ax: Any, results: LoopResult) -> None:
    m = results.markov
    pairs = sorted(m.pairs, key=lambda r: -r.tv)
    labels = [f"{r.state} {ACTION_SHORT.get(r.action, r.action)}" for r in pairs]
    y = list(range(len(pairs)))
    ax.barh(y, [r.tv for r in pairs], color=[_ACCENT if r.p < 0.05 else _GREY
                                             for r in pairs], gid="markov-tv")
    ax.set_yticks(y, labels, fontsize=7)
    ax.invert_yaxis()
    if not pairs:
        ax.text(0.5, 0.5, "no (state, action) with enough decisions in both samples",
                ha="center", va="center", transform=ax.transAxes, fontsize=8)
    ax.set_xlabel("total variation, study's trees vs random robot")
    ax.set_title(f"Same (state, action), two policies:\n{m.different} of {m.compared} "
                 "differ (red: χ² p < .05)")


_ACCENT = "#c0392b"


# ---------------------------------------------------------------- the report


def report(results: LoopResult) -> str:
    """report.md: what was run, what happens, why, and the tables."""
    s = results.study
    parts = [f"# Closing GoBot's loop: fit, recompile, held out (seed {s.seed})\n",
             "Synthetic data (`btsynth study gobot-loop`): simulated children in the "
             "simulated GoBot world, fitted and held out there; nothing here was measured on "
             "children, and the numbers are not comparable with the paper's.\n",
             _what_was_run(results), "## What happens\n", _findings(results),
             "## Why\n", _why(results), "## What it depends on\n", _depends(results),
             "## The numbers\n", _numbers_table(results), _branch_table(results),
             "## The trees\n", _trees_table(results),
             "## Held out\n", _held_table(results),
             "## Is the model's state Markov in this world?\n", _markov_table(results)]
    return "\n".join(p.rstrip("\n") + "\n" for p in parts)


def _what_was_run(r: LoopResult) -> str:
    s = r.study
    most = r.fits[-1]
    minutes = s.phase_seconds / 60
    w = r.world
    sessions = ", ".join(str(n) for n in s.sessions)
    return (
        f"Sessions as the GoBot paper ran them (§4): each simulated child plays control, "
        f"M-BT and S-BT phases of {format_number(minutes, 1)} min back to back at "
        f"{format_number(s.hz, 0)} Hz, in Latin-square orders — the sessions of `btsynth "
        f"study gobot --no-lidar --seed {s.seed}`.  The logs of the M-BT and S-BT phases "
        f"became transitions as `btsynth fit` reads them (one per decision: from the atoms "
        f"when an action started to those after it ended); the control phase ticks no "
        f"action and gives none.  For N = {sessions} (the first N sessions of one stream: "
        f"more data only adds), the probabilities of `{s.domain}` were fitted "
        f"(Dirichlet({format_number(s.prior, 2)}) prior; `gobot_fitted_N.ppddl`, only "
        f"the numbers changed), recompiled (`gobot_refit_N.xml`), and compiled again for "
        f"the worst case over the fit's 95 % intervals — `btsynth compile "
        f"gobot_fitted_N.ppddl --robust gobot_fit_N.json` (`gobot_robust_N.xml`), a "
        f"`probabilistic` without data at the prior's interval — and both trees were run "
        f"on {s.held_out_children} held-out children beside the S-BT "
        f"({s.synthesized.nodes} nodes), the M-BT ({s.manual.nodes} nodes) and the "
        f"inactive robot.  "
        f"{most.sessions} sessions gave {most.transitions:,} transitions, "
        f"{most.explained:,} of which the model can explain.\n\n"
        f"The world's numbers — what `fit` estimates, measured on a large sample: "
        f"{w.study_trees.how} ({w.study_trees.transitions:,} transitions: the "
        f"limit the refit numbers approach, `gobot_fitted_limit.ppddl`), and "
        f"{w.random_robot.how} ({w.random_robot.transitions:,} transitions: every "
        f"branch measured, `gobot_fitted_random.ppddl`).  Their trees are held out too "
        f"(`refit-limit`, `refit-random`).  Held-out children meet every tree in a fresh "
        f"phase with the same random stream (common random numbers), so the paired "
        f"differences come from the trees.  Figure: `gobot_loop.svg`.\n")


def _vs(r: LoopResult, name: str, measure: str) -> Paired | None:
    return r.held_out.versus(name, measure)


def _paired(r: LoopResult, name: str, measure: str) -> Paired:
    found = r.held_out.versus(name, measure)
    if found is None:
        raise StudyError(f"no comparison of {name} with the S-BT on {measure}: fewer than "
                         f"3 children with a value in both")
    return found


def _mean(r: LoopResult, name: str, measure: str) -> float | None:
    return r.held_out.mean(name, measure)


def _diff_text(v: Paired, unit: str, decimals: int) -> str:
    t = v.paired_t
    low, high = v.ci95
    return (f"{'+' if t.diff >= 0 else '−'}{format_number(abs(t.diff), decimals)}"
            f"{(' ' + unit) if unit else ''} [{format_number(low, decimals)}, "
            f"{format_number(high, decimals)}], {format_p(t.p)}")


def _verdict(r: LoopResult, names: Sequence[str]) -> tuple[list[str], list[str]]:
    """Which trees keep children significantly closer / farther than the S-BT."""
    closer: list[str] = []
    farther: list[str] = []
    for name in names:
        v = _vs(r, name, "mean_distance")
        if v is None:
            continue
        if v.paired_t.p < 0.05:
            (closer if v.paired_t.diff < 0 else farther).append(name)
    return closer, farther


def _findings(r: LoopResult) -> str:
    fits = r.fits
    first, last = fits[0], fits[-1]
    refits = _refits(r)
    total = len(last.branches)
    with_data = last.nodes_with_data
    e0, e1 = first.errors.study_trees, last.errors.study_trees
    closer, farther = _verdict(r, refits)
    sbt = _mean(r, SYNTHESIZED, "mean_distance")
    lines = []
    lines.append(
        f"- **The numbers move far, and toward the world's, only where the study's trees "
        f"give data.**  Of the {total} `probabilistic`s of the model, {with_data} get data at "
        f"any N — the ones that decide the (state, action) pairs the M-BT and the S-BT take; "
        f"the other {total - with_data} keep their written numbers however many sessions "
        f"are fitted.  Over the branches with data the written numbers are "
        f"{format_number(e0.mae_written, 3)} from the world's on average; the fitted ones "
        f"{format_number(e0.mae_fitted, 3)} after {_sessions(first.sessions)} and "
        f"{format_number(e1.mae_fitted, 3)} after {last.sessions}.  "
        + _biggest_move(last))
    changed = [f"{f.tree.changed}" for f in fits]
    sizes = ", ".join(f"{f.tree.nodes}" for f in fits)
    lines.append(
        f"- **The tree changes at once.**  The refit trees have {sizes} nodes (N = "
        f"{', '.join(str(f.sessions) for f in fits)}; the S-BT {r.study.synthesized.nodes}) "
        f"and take another action than the S-BT in {', '.join(changed)} of "
        f"{len(last.tree.states)} states." + _consecutive(r) + "  " + _untested(r))
    parts = []
    for name in refits:
        v = _vs(r, name, "mean_distance")
        if v is not None:
            parts.append(f"{name} {format_number(v.mean_a, 2)} m "
                         f"({_diff_text(v, 'm', 2)})")
    verdict = ("no point refit tree keeps children closer than the S-BT" if not closer else
               f"{', '.join(closer)} keep children closer than the S-BT")
    if farther:
        verdict += f"; {', '.join(farther)} keep them farther"
    lines.append(
        f"- **Held out, {verdict}** (paired t, p < .05).  Mean child–robot "
        f"distance: S-BT {format_number(sbt, 2)} m, M-BT "
        f"{format_number(_mean(r, MANUAL, 'mean_distance'), 2)} m, inactive robot "
        f"{format_number(_mean(r, CONTROL, 'mean_distance'), 2)} m; " + "; ".join(parts)
        + f".  The trees of the world's own numbers: refit-limit "
        f"{_diff_text(_paired(r, STUDY_LIMIT, 'mean_distance'), 'm', 2)}, refit-random "
        f"{_diff_text(_paired(r, EXPLORED, 'mean_distance'), 'm', 2)} against the S-BT."
        + _idle_robot(r))
    approach = [(name, _vs(r, name, "approach")) for name in refits + [STUDY_LIMIT, EXPLORED]]
    gained = [n for n, v in approach if v is not None and v.paired_t.p < 0.05
              and v.paired_t.diff > 0]
    lost = [n for n, v in approach if v is not None and v.paired_t.p < 0.05
            and v.paired_t.diff < 0]
    expected = r.held_out.expected
    shown = [SYNTHESIZED, MANUAL] + refits + [STUDY_LIMIT, EXPLORED]
    lines.append(
        ("- **What the model promises is not what the world pays.**  The model's reward is "
         "the share of decisions after which the child moves toward the robot, less the "
         "share after which it moves away." if _paper(r) else
         "- **The approach per decision (the paper model's reward, not this model's).**  "
         "The share of decisions after which the child moves toward the robot, less the "
         "share after which it moves away.")
        + "  Of the decisions each tree took held out, its "
        "own model (the written one for the S-BT and M-BT, the fitted one for a refit tree) "
        "expected, and the world gave: "
        + "; ".join(f"{n} {format_number(expected[n].mean, 3)} → "
                    f"{format_number(_mean(r, n, 'approach'), 3)}" for n in shown)
        + ".  " + (f"Significantly more than the S-BT's for {', '.join(gained)}"
                   if gained else "No refit tree earns significantly more of it than the "
                   "S-BT")
        + (f"; significantly less for {', '.join(lost)}." if lost else ".")
        + _gap(r, expected)
        + "  (Under its own model each refit tree is worth more than the S-BT: "
        + ", ".join(f"N = {f.sessions}: {format_number(f.tree.fitted_model.refit, 2)} "
                    f"against {format_number(f.tree.fitted_model.sbt, 2)}" for f in fits)
        + ", mean discounted value over the states.)")
    lines.append(_robust_finding(r))
    better = bool(closer) and not farther
    robust_closer, robust_farther = _verdict(r, _robusts(r))
    both = [n for n in _robusts(r) if _beats_both(r, n)]
    lines.append(
        "- **So, by the paper's measures, point refitting to the world's own dynamics "
        + ("makes the tree better here"
           if better else "does not make the tree better here") + "; "
        + ("robust refitting does" if robust_closer and not robust_farther else
           "robust refitting does not either" if not better else
           "robust refitting does not")
        + (f" ({', '.join(both)} keep children closer than both the S-BT and the M-BT)"
           if both else "") + ".**  "
        + _time_near(r, refits + _robusts(r)))
    return "\n".join(lines) + "\n"


def _robust_finding(r: LoopResult) -> str:
    """The robust refits: held out against the S-BT (the issue's acceptance: never
    significantly worse) and the M-BT, what they changed, and their worst cases."""
    fits = r.fits
    robusts = _robusts(r)
    parts: list[str] = []
    worse: list[str] = []
    better: list[str] = []
    for name in robusts:
        v = _vs(r, name, "mean_distance")
        if v is None:
            continue
        parts.append(f"{name} {format_number(v.mean_a, 2)} m ({_diff_text(v, 'm', 2)})")
        if v.paired_t.p < 0.05:
            (worse if v.paired_t.diff > 0 else better).append(name)
    verdict = ("no robust refit tree keeps children significantly farther than the S-BT"
               if not worse else f"{', '.join(worse)} keep children significantly farther "
               "than the S-BT")
    if better:
        verdict += f"; {', '.join(better)} keep them closer"
    changed = ", ".join(str(f.robust.tree.changed) for f in fits)
    untried = ", ".join(str(len(f.robust.untried)) for f in fits)
    prior = ", ".join(f"{f.robust.from_data}/{f.robust.from_prior}" for f in fits)
    worst = "; ".join(f"N = {f.sessions}: {format_number(f.robust.tree_worst_case, 2)} "
                      f"against {format_number(f.robust.sbt_worst_case, 2)} and "
                      f"{format_number(f.robust.refit_worst_case, 2)}" for f in fits)
    return (f"- **Robust refits: {verdict}** (paired t, p < .05).  Mean child–robot "
            f"distance held out: " + "; ".join(parts) + ".  The robust trees take another "
            f"action than the S-BT in {changed} of {len(fits[-1].robust.tree.states)} states "
            f"(N = {', '.join(str(f.sessions) for f in fits)}), an action no data of that N "
            f"tried in that state in {untried} of them; `probabilistic`s with data / at the "
            f"prior's interval: {prior}.  Worst case over the intervals from the initial "
            f"state (the guarantee), the robust tree against the S-BT and the point refit "
            f"tree: {worst}.  Held out, the robust trees back away from the child (KA, KA+B) "
            f"in {', '.join(_drives_away(r, n) for n in robusts)} of their decisions, the "
            f"point refits in {', '.join(_drives_away(r, n) for n in _refits(r))}, the S-BT "
            f"in {_drives_away(r, SYNTHESIZED)}." + _why_robust(r))


def _why_robust(r: LoopResult) -> str:
    """Where the robust trees back away less than every point refit: why."""
    def share(name: str) -> float:
        return sum(r.held_out.summary[name].actions.get(a, 0.0) for a in _AWAY_ACTIONS)

    if max(share(n) for n in _robusts(r)) >= min(share(n) for n in _refits(r)):
        return ""
    return ("  An action no data tried is worth its worst case under the prior, so the "
            "robust trees do not move to the untried keep-away the point refits choose; a "
            "robot that does not back away keeps a child nearer (the distance the paper "
            "measures), whatever the model's reward says.")


def _written_tree(r: LoopResult) -> str:
    """Where the S-BT is another model's: what the written model's own tree (fitted to no
    data) does held out, beside the refits."""
    if WRITTEN not in r.held_out.conditions:
        return ""
    v = _vs(r, WRITTEN, "mean_distance")
    m = r.held_out.versus(WRITTEN, "mean_distance", MANUAL)
    if v is None or m is None:
        return ""
    last = r.fits[-1]
    same = sum(st.refit == w.refit for st, w in zip(last.tree.states, r.written.states)) \
        if r.written is not None else None
    return (f"  The model's own tree as written (`{WRITTEN}`, fitted to no data) already "
            f"keeps children at {format_number(v.mean_a, 2)} m ({_diff_text(v, 'm', 2)} "
            f"against the S-BT, {_diff_text(m, 'm', 2)} against the M-BT)"
            + (f"; refit-{last.sessions} takes its action in {same} of "
               f"{len(last.tree.states)} states" if same is not None else "")
            + ": most of what the point refits gain here is the reward and the written "
              "guesses, not the data." if v.paired_t.p < 0.05 and v.paired_t.diff < 0 else
            f"  The model's own tree as written (`{WRITTEN}`, fitted to no data) keeps "
            f"children at {format_number(v.mean_a, 2)} m ({_diff_text(v, 'm', 2)} against "
            f"the S-BT, {_diff_text(m, 'm', 2)} against the M-BT).")


def _beats_both(r: LoopResult, name: str) -> bool:
    """`name` keeps children closer than the S-BT and the M-BT (paired t, p < .05 each)."""
    for against in (SYNTHESIZED, MANUAL):
        v = r.held_out.versus(name, "mean_distance", against)
        if v is None or not (v.paired_t.p < 0.05 and v.paired_t.diff < 0):
            return False
    return True


_AWAY_ACTIONS = ("(keep-away)", "(keep-away-bubbles)")


def _drives_away(r: LoopResult, name: str) -> str:
    share = sum(r.held_out.summary[name].actions.get(a, 0.0) for a in _AWAY_ACTIONS)
    return f"{100 * share:.0f} %"


def _biggest_move(fitted: FitResult) -> str:
    """The node with the most data, as written, fitted and in the world."""
    nodes = [n for n in fitted.branches if n.observations]
    if not nodes:
        return ""
    node = max(nodes, key=lambda n: n.observations)
    parts = []
    still = []
    for b in node.branches:
        w = b.world.study_trees
        world = "–" if w is None else format_number(w.frequency, 2)
        parts.append(f"{b.outcome or 'no change'} {b.written} → "
                     f"{format_number(b.estimate, 2)} (world {world})")
        if b.outcome.startswith("S") and w is not None:
            still.append(w.frequency)
    where = "; ".join(f"{t} in {', '.join(_short_pairs(p))}"
                      for t, p in sorted(node.data_from.items()))
    return (f"The node with the most data ({node.action} at {node.node}, taken by the "
            f"{where}): " + "; ".join(parts) + "."
            + ("  In this world a child is mostly standing when an action ends (it walks in "
               "short bouts, `gobot_world.toml` [population]), whatever the robot did."
               if still and max(still) > 0.5 else ""))


def _untested(r: LoopResult) -> str:
    """Where the refit trees leave the S-BT's action: how often for one whose numbers in
    that state no data touched."""
    informed = r.coverage.informed
    changed = 0
    untested: dict[str, list[str]] = {}
    for f in r.fits:
        for st in f.tree.states:
            if not st.changed or st.refit is None:
                continue
            changed += 1
            pair = f"{st.state} {st.refit}"
            if pair not in informed:
                untested.setdefault(pair, []).append(str(f.sessions))
    if not changed:
        return ""
    count = sum(len(ns) for ns in untested.values())
    shown = "; ".join(f"{pair} (N = {', '.join(ns)})" for pair, ns in sorted(untested.items()))
    text = (f"Of the {changed} (state, N) where a refit tree leaves the S-BT's action, {count} "
            f"take an action whose numbers in that state no data touched")
    if not count:
        return text + "."
    return (text + f" — {shown}: the written guesses still.  The data showed that the "
            f"actions tried do less than written and said nothing of the others, so the "
            f"optimum moves to those.")


def _consecutive(r: LoopResult) -> str:
    fits = r.fits
    steps = []
    for a, b in zip(fits, fits[1:]):
        n = sum(x.refit != y.refit for x, y in zip(a.tree.states, b.tree.states))
        steps.append(f"{a.sessions} → {b.sessions}: {n}")
    return ("  States whose action changes from one N to the next: " + ", ".join(steps)
            + ".") if steps else ""


def _keep_away(r: LoopResult) -> str:
    """The refit tree that earns the most of the model's reward, and the distance it keeps;
    and the one that keeps away most."""
    held = r.held_out
    names = _refits(r) + [STUDY_LIMIT, EXPLORED]
    text = ""
    best = max(names, key=lambda n: _mean(r, n, "approach") or -math.inf)
    d, a = _vs(r, best, "mean_distance"), _vs(r, best, "approach")
    if d is not None and a is not None:
        text += (f"  Held out, the tree that earns the most of {_reward_word(r)} is {best} "
                 f"({_diff_text(a, '', 3)} per decision against the S-BT), and with it the "
                 f"child–robot distance changes by {_diff_text(d, 'm', 2)}.")
    share, name = max((held.summary[n].actions.get("(keep-away)", 0.0), n)
                      for n in _refits(r))
    d, a = _vs(r, name, "mean_distance"), _vs(r, name, "approach")
    if share >= 0.25 and d is not None and a is not None:
        text += (f"  {name} keeps away in {100 * share:.0f} % of its decisions: the distance "
                 f"changes by {_diff_text(d, 'm', 2)}, {_reward_word(r)} per decision by "
                 f"{_diff_text(a, '', 3)}.")
    return text


def _gap(r: LoopResult, expected: Mapping[str, Expected]) -> str:
    """How much of the promise comes from untested branches: the random robot's model
    measured every branch, the limit's model has the world's numbers where the study's
    trees give data and the written ones elsewhere."""
    le, lm = expected[STUDY_LIMIT].mean, _mean(r, STUDY_LIMIT, "approach")
    ee, em = expected[EXPLORED].mean, _mean(r, EXPLORED, "approach")
    if le is None or lm is None or ee is None or em is None:
        return ""
    lead = ("Most of the gap is the untested branches" if abs(le - lm) > 2 * abs(ee - em)
            else "The untested branches are not what makes the gap")
    return (f"  {lead}: refit-limit's model has the world's "
            f"numbers wherever the study's trees give data and the written ones elsewhere, "
            f"and promises {format_number(le, 3)} for {format_number(lm, 3)}; refit-random's "
            f"model measured every branch and promises {format_number(ee, 3)} for "
            f"{format_number(em, 3)}.")


def _idle_robot(r: LoopResult) -> str:
    control = _mean(r, CONTROL, "mean_distance")
    trees = [_mean(r, n, "mean_distance") for n in r.held_out.conditions if n != CONTROL]
    if control is None or any(t is None or t < control for t in trees):
        return ""
    return ("  No tree keeps children closer than the robot that does nothing: in these fresh "
            "phases it stays where each phase starts it, mid-floor, and children play around "
            "it.")


def _time_near(r: LoopResult, refits: Sequence[str]) -> str:
    sbt = _mean(r, SYNTHESIZED, "time_near")
    parts = [f"{n} {format_number(_mean(r, n, 'time_near'), 1)} s" for n in refits]
    return (f"Time within 1.83 m of the robot: S-BT {format_number(sbt, 1)} s, "
            + ", ".join(parts) + f" (of {format_number(r.study.phase_seconds, 0)} s).")


def _why(r: LoopResult) -> str:
    m = r.markov
    study = r.world.study_trees
    cov = r.fits[-1].errors.study_trees.coverage
    explained = study.explained / study.transitions if study.transitions else 0.0
    first = (
        "1. **The model's reward is locomotion toward the robot, not proximity.**  "
        f"The model (`{r.study.domain}`) pays +1 for a decision after which the child "
        "moves toward the "
        "robot and −1 for one after which it moves away, whatever the distance; the paper "
        "measures where the child is.  A tree that keeps away from a standing child "
        "(inviting it to follow) can earn the reward while the distance grows, and one that "
        "parks beside a child that plays in place earns nothing for it.  Refitting sharpens "
        "the model's own objective; it cannot make that objective the paper's."
        if _paper(r) else
        f"1. **The model's reward is what its file says** (`{r.study.domain}`; "
        "domains/gobot_variant.ppddl pays for where the child ends up and whether it walks "
        "— what the paper measures — not for the approach per decision); the approach is "
        "measured beside it as the paper model's reward." + _written_tree(r))
    return (
        first + _keep_away(r) + "\n"
        "2. **Untested branches keep the written numbers.**  The data come from two trees "
        "that take one action per state: every other action keeps its prior guess, and a "
        "fit that lowers what was tried makes what was not tried look best (optimism under "
        "missing data).  The compiler's guarantee — optimal in the model — then holds in a "
        "model that is partly data and partly guess.  The robust refits give those "
        "branches the prior's interval instead (a Dirichlet(α)'s central 95 % for each "
        "category), so an untried action is worth its worst case under ignorance; they "
        "still optimize the model's reward in the model's state (points 1 and 3).\n"
        f"3. **{_markov_heading(m)}**  " + _markov_text(m)
        + (f"  What happens next depends on what the three atoms do not hold — the exact "
           f"distance, whether the child is mid-bout or resting, where the robot faces, how "
           f"habituated the child is, what the robot did before — and how those are "
           if _paper(r) else
           f"  What happens next depends on what its atoms do not hold — how habituated the "
           f"child is to bubbles (set by the robot's cues over the last minutes: the study's "
           f"trees keep bubbles on longer than a random robot), where the child's bout goes, "
           f"where the robot faces, the exact distance — and how those are ")
        + f"distributed in a state depends on the policy that led there.  So the fitted "
        f"numbers are averages over the hidden situations the data-collecting trees "
        f"produced; a refit tree changes that mix the moment it runs, and the numbers it "
        f"was optimized for no longer describe what it meets (even the limit of infinitely "
        f"many sessions, `refit-limit`, is fitted to the study's trees, not to itself).  "
        f"Optimal in the MDP is not optimal in the world, and no amount of data fixes that; "
        + (f"a richer state (the distance in finer steps, the child's bout, the last action) "
           f"or re-collecting with each new tree could.\n" if _paper(r) else
           f"more state of the same kind splits the data into pairs too small to test or to "
           f"fit (bench/RESULTS.md, the candidate states); re-collecting with each new tree "
           f"could.\n")
        + (f"4. **The fit keeps the model's structure.**  Only "
           f"{format_number(100 * explained, 0)} % of the world's transitions under the "
           f"study's trees are ones the model can explain; the rest (a zone change after "
           f"bubbles, a child who leaves the zone the model says follow brings it to) are "
           f"counted as mismatches and left out.  `fit` re-weights the branches that are "
           f"written; it cannot add the ones that are missing, and what it estimates is each "
           f"branch's share among the transitions the structure allows.\n"
           if explained < 0.995 else
           f"4. **The model's structure allows what the world does.**  "
           f"{format_number(100 * explained, 0)} % of the world's transitions under the "
           f"study's trees are ones the model can explain (every successor is a branch), so "
           f"the fitted numbers are the world's frequencies among all transitions.\n")
        + 
        f"5. **The intervals{' are too narrow' if cov is not None and cov < 0.85 else ''}.**"
        f"  The Dirichlet posterior treats every decision as an independent draw; decisions "
        f"of one session share a child (its interest in each cue, its pace) and follow one "
        f"another.  After {r.fits[-1].sessions} sessions the 95 % intervals hold the "
        f"world's number for {_percent(cov)} of the branches with data.\n")


def _markov_heading(m: Markov) -> str:
    """What the Markov comparison found, as the point's heading."""
    if not m.compared:
        return "Whether the discretized state is Markov here, the samples cannot tell."
    if not m.different:
        return ("The discretized state looked Markov in these samples, but the fit still "
                "averages over what it does not hold.")
    return "The discretized state is not Markov in this world."


def _markov_text(m: Markov) -> str:
    if not m.compared:
        return (f"(No (state, action) had {m.at_least} decisions in both samples here: "
                f"larger samples measure it.)")
    return (f"The same (state, action) leads to different successors under the study's "
            f"trees and under a random robot: of {m.compared} pairs with at least "
            f"{m.at_least} decisions in both, {m.different} differ (χ² p < .05; "
            f"{m.different_holm} after Holm's correction over the {m.compared}), total "
            f"variation {format_number(m.mean_tv, 3)} on average, up to "
            f"{format_number(m.max_tv, 3)}.")


def _depends(r: LoopResult) -> str:
    return (
        "- **Which trees collected the data.**  Only the (state, action) pairs the M-BT "
        "and the S-BT take are ever measured (the coverage table below); a second round "
        "that runs the refit tree and fits again would test its choices — the loop the "
        "paper proposes has to be run more than once.\n"
        "- **The prior**: in the point refits an untested branch keeps its written number "
        "whatever α, and α only weighs the first sessions' counts against a uniform guess; "
        "in the robust refits an untested branch's interval is the prior's, so α sets how "
        "bad an untried action may be (α = 1: Beta(1, K − 1) per category).\n"
        "- **The uncertainty set**: the (s,a)-rectangular relaxation of `compile --robust` "
        "(each outcome within the products of its branches' bounds) and intervals that "
        "treat decisions as independent draws (point 5).\n"
        "- **The world's documented choices** (`bt_runtime/mocks/gobot_world.toml`): how far "
        "keep-away backs off (`robot.keep_away_range`, 1.83 m), how long an action runs "
        "before the tree decides again (`[durations]`, 2–4 s), how much children walk "
        "(`population.steps_per_hour`), how motion is sensed (one 0.1 s frame against a "
        "0.02 m floor).  bench/RESULTS.md (\"How the result depends on each parameter\") "
        "shows how the S-BT and the M-BT move with each; the refit trees inherit that.\n"
        + ("- **The model's structure**: its three zones and three motions, its reward "
           "(locomotion, not distance), and the outcomes it allows per action.\n"
           if _paper(r) else
           "- **The model's structure**: its state (the atoms it holds), its reward, and "
           "the outcomes it allows per action (see its file's header).\n") +
        "- **The held-out design**: fresh phases with common random numbers (no carry-over "
        "between trees); the sessions themselves run back to back as the paper's.\n")


# ---------------------------------------------------------------- tables


def _line(cells: Sequence[str]) -> str:
    return "| " + " | ".join(cells) + " |"


def _table(header: Sequence[str], align: str, rows: Sequence[Sequence[str]]) -> str:
    """A markdown table; `align` has a letter per column: l, r or c."""
    marks = {"l": ":---", "r": "---:", "c": ":---:"}
    lines = [_line(header), "|" + "|".join(marks[a] for a in align) + "|"]
    lines += [_line(row) for row in rows]
    return "\n".join(lines) + "\n"


def _numbers_table(r: LoopResult) -> str:
    rows = []
    for f in r.fits:
        e, x = f.errors.study_trees, f.errors.random_robot
        v = f.tree
        rows.append([str(f.sessions), f"{f.transitions:,}", f"{f.explained:,}",
                     f"{f.nodes_with_data}/{len(f.branches)}",
                     format_number(e.mae_written, 3), format_number(e.mae_fitted, 3),
                     _percent(e.coverage), format_number(x.mae_fitted, 3),
                     f"{format_number(v.fitted_model.sbt, 2)} / "
                     f"{format_number(v.fitted_model.refit, 2)}",
                     f"{format_number(v.explored_model.sbt, 2)} / "
                     f"{format_number(v.explored_model.refit, 2)}"])
    return ("Per N: transitions (explained by the model), `probabilistic`s with data, mean "
            "|model − world| over their branches (world: the study's trees, large sample; "
            "last: against the random robot's numbers), how often the fitted 95 % interval "
            "holds the world's number, and the S-BT's / the refit tree's value (mean "
            f"discounted value over the {len(r.fits[0].tree.states)} states) under the "
            "fitted model and under the "
            "random robot's model.\n\n"
            + _table(("N", "transitions", "explained", "with data", "written vs world",
                      "fitted vs world", "95 % holds", "fitted vs random robot",
                      "value, fitted model", "value, random robot's model"),
                     "r" * 10, rows))


def _percent(x: float | None) -> str:
    return "–" if x is None else f"{100 * x:.0f} %"


def _branch_table(r: LoopResult) -> str:
    fits = r.fits
    last = fits[-1]
    by_n = [{(n.node, b.line, b.col): b for n in f.branches for b in n.branches}
            for f in fits]
    rows = []
    for node in last.branches:
        if not node.observations:
            continue
        where = ", ".join(f"{t} {', '.join(_short_pairs(p))}"
                          for t, p in sorted(node.data_from.items()))
        for b in node.branches:
            key = (node.node, b.line, b.col)
            fitted = " / ".join(format_number(m[key].estimate, 2) for m in by_n)
            low, high = b.interval
            rows.append([f"{node.action} {node.node}", where, b.outcome, b.written,
                         fitted, f"[{format_number(low, 2)}, {format_number(high, 2)}]",
                         *("–" if w is None else format_number(w.frequency, 2)
                           for w in b.world.values())])
    ns = " / ".join(str(f.sessions) for f in fits)
    missing = [n for n in last.branches if not n.observations]
    return ("\nThe branches with data (fitted after N = " + ns + " sessions; the interval "
            f"after {last.sessions}; the world's frequencies):\n\n"
            + _table(("node", "data from", "outcome", "written", f"fitted ({ns})",
                      "95 % interval", "world, study's trees", "world, random robot"),
                     "lllrrrrr", rows)
            + f"\nNo data at any N ({len(missing)} `probabilistic`s, numbers as written): "
            + ", ".join(f"{n.action} {n.node}" for n in missing) + ".\n")


def _short_pairs(pairs: Sequence[str]) -> list[str]:
    return [p.split(" ")[0] for p in pairs]


def _trees_table(r: LoopResult) -> str:
    trees = [f.tree for f in r.fits] + [f.robust.tree for f in r.fits] \
        + [r.limits.limit, r.limits.random]
    labels = _refits(r) + _robusts(r) + [STUDY_LIMIT, EXPLORED]
    states = [s.state for s in trees[0].states]
    mbt = dict((p.split(" ")[0], p.split(" ")[1]) for p in r.coverage.pairs[MANUAL])
    rows: list[Sequence[str]] = []
    for i, state in enumerate(states):
        sbt = trees[0].states[i].sbt
        row = [state, _act(mbt.get(state)), _act(sbt)]
        for t in trees:
            a = t.states[i].refit
            row.append(_act(a) + ("" if a == sbt else " ✱"))
        rows.append(row)
    rows.append(("nodes", str(r.study.manual.nodes), str(r.study.synthesized.nodes),
                 *(str(t.nodes) for t in trees)))
    rows.append(("edit distance to the S-BT", "", "0", *(str(t.edit_distance) for t in trees)))
    return ("The action each tree takes in every state (✱: not the S-BT's), the paper's "
            "abbreviations (F follow, KA keep-away, B bubbles, L lights, S sounds).\n\n"
            + _table(("state", MANUAL, SYNTHESIZED, *labels), "l" + "c" * (2 + len(trees)),
                     rows))


def _act(action: str | None) -> str:
    return "–" if action is None else ACTION_SHORT.get(action, action)


def _held_table(r: LoopResult) -> str:
    held = r.held_out
    out = [f"{r.study.held_out_children} held-out children, every condition in a fresh "
           "phase with the child's own random stream; mean (SD), and against the S-BT the "
           "paired mean difference [95 % CI] with the paired t test's p (Tukey with two "
           "conditions), the Wilcoxon signed-rank p, and the paper's count (closer, or more).  "
           "p-values are not corrected for the several comparisons.\n"]
    for measure, (title, unit, decimals) in _MEASURES.items():
        if measure == "approach" and not _paper(r):
            title = title.replace("the model's reward", "the paper model's reward")
        rows = []
        for name in held.conditions:
            d = held.summary[name].measures[measure]
            if d is None:
                rows.append([name, "–", "", "", "", ""])
                continue
            cell = f"{format_number(d.mean, decimals)} ({format_number(d.sd, decimals)})"
            v = held.vs_sbt.get(name, {}).get(measure)
            if not isinstance(v, Paired):
                rows.append([name, cell, "", "", "", ""])
                continue
            low, high = v.ci95
            rows.append([name, cell,
                         f"{format_number(v.paired_t.diff, decimals)} "
                         f"[{format_number(low, decimals)}, {format_number(high, decimals)}]",
                         format_p_value(v.paired_t.p),
                         format_p_value(v.signed_rank.p),
                         f"{v.count.count}/{v.count.n}"])
        out.append(f"**{title.capitalize()}**" + (f" ({unit})" if unit else "") + "\n\n"
                   + _table(("condition", "mean (SD)", "vs S-BT", "p (t)", "p (Wilcoxon)",
                             "count"), "lrrrrr", rows))
    shares = []
    for name in held.conditions:
        acts = held.summary[name].actions
        if acts:
            shares.append([name, ", ".join(f"{_act(a)} {100 * x:.0f} %"
                                           for a, x in sorted(acts.items(),
                                                              key=lambda kv: -kv[1]))])
    out.append(_learned_table(r))
    out.append("What each tree did (share of its decisions):\n\n"
               + _table(("condition", "actions"), "ll", shares))
    return "\n".join(out)


def _learned_table(r: LoopResult) -> str:
    """Per N, the point and the robust refit tree against the S-BT and the M-BT on the
    child–robot distance: the paired difference [95 % CI], p; 'beats both' where it keeps
    children closer than both (p < .05 each)."""
    held = r.held_out
    rows = []
    pairs = [(0, WRITTEN)] if WRITTEN in held.conditions else []
    pairs += [(f.sessions, name) for f in r.fits
              for name in (refit_name(f.sessions), robust_name(f.sessions))]
    for n, name in pairs:
        cells = [str(n), name.split("-")[0]]
        wins = []
        for against in (SYNTHESIZED, MANUAL):
            v = held.versus(name, "mean_distance", against)
            if v is None:
                cells.append("–")
                wins.append(False)
                continue
            cells.append(_diff_text(v, "m", 2))
            wins.append(v.paired_t.p < 0.05 and v.paired_t.diff < 0)
        cells.append("yes" if all(wins) else "no")
        rows.append(cells)
    return ("**The learned trees against the S-BT and the M-BT** (child–robot distance, "
            "learned − reference, m: paired mean difference [95 % CI], paired t p; "
            "negative is closer)\n\n"
            + _table(("N", "refit", "vs S-BT", "vs M-BT", "closer than both"), "rlrrc",
                     rows))


def _markov_table(r: LoopResult) -> str:
    m = r.markov
    rows = [[p.state, _act(p.action), f"{p.n[0]:,} / {p.n[1]:,}",
             format_number(p.tv, 3), format_p_value(p.p)]
            for p in sorted(m.pairs, key=lambda p: -p.tv)]
    actions = sorted({row.action for s in r.world.values() for row in s.structure})
    share_rows = []
    for a in actions:
        cells = []
        for sample in r.world.values():
            rows_a = [row for row in sample.structure if row.action == a]
            n = sum(row.n for row in rows_a)
            ok = sum(row.explained * row.n for row in rows_a)
            cells.append("–" if not n else f"{100 * ok / n:.0f} % of {n:,}")
        share_rows.append([_act(a), *cells])
    return ("The successor distribution of each (state, action) with at least "
            f"{m.at_least} decisions in both samples: the world's sessions under the "
            "study's trees against the random robot's phases (total variation, χ² test of "
            "homogeneity).  If the model's atoms were the world's state, both would be the "
            "same.\n\n"
            + _table(("state", "action", "decisions", "total variation", "p"), "llrrr", rows)
            + "\nShare of the world's transitions the model's structure can explain, per "
              "action:\n\n"
            + _table(("action", "study's trees", "random robot"), "lrr",
                     share_rows))
