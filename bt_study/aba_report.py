"""The ABA study's figure and report: accuracy against sessions, the fitted child, Table II.

`figure(results)` draws three panels from the study's typed results (`bt_study.aba.Results`,
its parts in `bt_study.aba_results`): the accuracy of each predictor on the held-out tuples
against the number of sessions (the paper's 43.48 % as a line), the fitted child-response
numbers' mean absolute error against the simulated child's (with the written model's
error, and a 1/√n guide), and the main run's confusion matrix laid out as Table II.
Deterministic bytes (`bt_study.figures.render`).  `report(results)` is report.md; `files`
is every file the study writes.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from bt_runtime.mocks.aba import World
from bt_runtime.spec import to_xml
from bt_study.aba import LABELS, PAPER_ACCURACY, PREDICTORS, Results, Study
from bt_study.aba_results import Confusion, Spread, StyleResult
from bt_study.figures import STYLE, Rendered, render
from bt_synth.fit import rewrite
from bt_synth.options import discount_text
from btsynth.precision import json_text

NAMES = {
    "tree": "refit tree",
    "written_tree": "written model's tree",
    "majority": "most frequent behaviour",
    "lookup_utterance": "lookup (last behaviour, child's words)",
    "lookup_state": "lookup (model state)",
}
_COLOURS = {"tree": "#c0392b", "written_tree": "#e67e22", "majority": "#7f8c8d",
            "lookup_utterance": "#2c7fb8", "lookup_state": "#41ab5d"}


def files(study: Study, results: Results, text: str) -> dict[str, bytes]:
    """Every output file by name: results.json, the figure, report.md, the main run's
    tuples (the JSON lines `btsynth fit` reads, the paper's tuple fields beside), the
    fitted model (`text` with the main run's numbers: the model as read from
    `results.domain`) and its tree."""
    main = study.main
    drawn = figure(results)
    tuples = {name: "".join(json_text(s.as_json(), indent=None) + "\n" for s in found)
              for name, found in (("train.jsonl", main.training), ("test.jsonl", main.test))}
    return {"results.json": (json_text(results.as_json()) + "\n").encode("utf-8"),
            "aba.svg": drawn.svg, "aba.png": drawn.png,
            "report.md": report(results).encode("utf-8"),
            **{name: lines.encode("utf-8") for name, lines in tuples.items()},
            "fitted.ppddl": rewrite(text, results.domain, main.fit).encode("utf-8"),
            "tree.xml": to_xml(main.model.tree).encode("utf-8")}


def figure(results: Results) -> Rendered:
    """The study's three panels as SVG and PNG bytes."""
    from matplotlib import rc_context
    from matplotlib.figure import Figure

    sweep = results.sweep or (results.main,)
    sessions = [a.sessions for a in sweep]
    with rc_context(STYLE):
        fig = Figure(figsize=(13.5, 4.2), dpi=150, layout="constrained")
        axes = fig.subplots(1, 3, width_ratios=(1.0, 1.0, 1.15))
        ax = axes[0]
        for name in PREDICTORS:
            values = [a.scores[name].accuracy for a in sweep]
            ax.plot(sessions, values, marker="o", markersize=3.5, linewidth=1.2,
                    linestyle="--" if name == "written_tree" else "-",
                    color=_COLOURS[name], label=NAMES[name], gid=f"accuracy-{name}")
        ax.axhline(PAPER_ACCURACY, color="#222222", linestyle="--", linewidth=0.9,
                   gid="paper-accuracy")
        ax.text(sessions[0], PAPER_ACCURACY + 0.015, "paper's DNN, 43.48 %", fontsize=7.5)
        _log_axis(ax, sessions)
        ax.set_ylim(0, 1.02)
        ax.set_ylabel("accuracy on held-out tuples")
        ax.set_title("Next behaviour, held-out tuples")
        ax.legend(fontsize=7, loc="lower right", frameon=False)

        ax = axes[1]
        mae = [a.child.mae for a in sweep]
        ax.plot(sessions, mae, marker="o", markersize=3.5, color=_COLOURS["tree"],
                label="fitted from the training tuples", gid="mae-fitted")
        written = sweep[0].child.mae_written
        if written is not None:
            ax.axhline(written, color=_COLOURS["written_tree"], linestyle=":",
                       label="numbers as written", gid="mae-written")
        if mae and mae[0] is not None:
            guide = [mae[0] * math.sqrt(sessions[0] / n) for n in sessions]
            ax.plot(sessions, guide, color="#999999", linewidth=0.8, linestyle="--",
                    label="1/√n from the first point", gid="mae-guide")
        _log_axis(ax, sessions)
        ax.set_yscale("log")
        ax.set_ylabel("mean |fitted − simulated child|")
        ax.set_title("Child-response probabilities")
        ax.legend(fontsize=7, loc="upper right", frameon=False)

        ax = axes[2]
        confusion = results.main.scores["tree"].confusion
        matrix = confusion.matrix
        rows = confusion.rows
        top = max(1, max(max(r) for r in matrix))
        ax.imshow(matrix, cmap="Reds", vmin=0, vmax=top, aspect="auto")
        for i, row in enumerate(matrix):
            for j, value in enumerate(row):
                ax.text(j, i, str(value), ha="center", va="center", fontsize=7.5,
                        color="white" if value > top * 0.6 else "#222222")
        ax.set_xticks(range(len(LABELS)), [_short(c) for c in LABELS], rotation=45,
                      ha="right")
        ax.set_yticks(range(len(rows)), [_short(r) for r in rows])
        ax.set_xlabel("actual (therapist)")
        ax.set_ylabel("predicted (refit tree)")
        main = results.main
        ax.set_title(f"Table II layout: {main.test} held-out tuples, "
                     f"{main.sessions} sessions")
        for spine in ax.spines.values():
            spine.set_visible(False)
    return render(fig)


def _short(name: str) -> str:
    return {"Social Praise": "Praise"}.get(name, name)


def _log_axis(ax: Any, sessions: Sequence[int]) -> None:
    ax.set_xscale("log")
    ax.set_xticks(list(sessions), [str(n) for n in sessions])
    ax.minorticks_off()
    ax.set_xlabel("sessions simulated (9 trials each)")


def percent(x: float | None) -> str:
    """`x` in percent at one decimal (`–`: none)."""
    return "–" if x is None else f"{100 * x:.1f} %"


def _table(header: Sequence[str], rows: Sequence[Sequence[str]]) -> str:
    lines = ["| " + " | ".join(header) + " |",
             "|" + "|".join(["---"] + ["---:"] * (len(header) - 1)) + "|"]
    return "\n".join(lines + ["| " + " | ".join(r) + " |" for r in rows]) + "\n"


def report(results: Results, figure_name: str = "aba.svg") -> str:
    """report.md: what was run, Table I, the accuracies beside the paper's, the convergence
    of the fitted numbers, and what this does and does not show."""
    settings, main = results.settings, results.main
    scores = main.scores
    out = ["# ABA emotion-recognition trial: learning from simulated demonstrations\n",
           "Synthetic data (`btsynth study aba`): a simulated therapist, who follows the "
           "model's rules with documented slips, and a simulated child; the accuracies are "
           "not comparable with the paper's DNN on real sessions.\n",
           f"Model `{results.domain}` (written tree {results.written_nodes} "
           f"nodes), objective "
           + ("expected total reward (`--discount 1`)" if settings.discount == 1 else
              f"discount {discount_text(settings.discount)}")
           + f"; seed {settings.seed}; Dirichlet({settings.prior:g}) prior for `fit`.\n",
           f"![accuracy, convergence, confusion]({figure_name})\n",
           "## Table I from the compiled tree\n",
           "Each tuple of the paper's Table I, in every state of the model it describes "
           "(every trial and prompt count in which the trial goes on):\n"]
    out.append(_table(
        ["Sample", "Last therapist behaviour", "Child", "Target", "Therapist (paper)",
         "Tree", "States"],
        [[str(r.sample), r.last, r.child, r.target, r.expected,
          ", ".join(f"{k} ×{v}" for k, v in r.tree.items())
          + ("" if r.reproduced else " **differs**"), str(r.states)]
         for r in results.table_i]))
    reproduced = sum(r.reproduced for r in results.table_i)
    out.append(f"\n{reproduced} of 6 tuples reproduced.\n")
    out.append("## The paper's protocol\n")
    keep = settings.keep
    kept = "all tuples" if keep is None else \
        f"{keep} tuples drawn at random (the paper kept 100)"
    out.append(f"{main.sessions} simulated sessions (the paper: 8 therapists, one "
               f"session each, 72 trials); {kept}"
               f", {main.train} to fit the child's numbers, {main.test} held out "
               f"(the paper: 75 and 25).  The refit model's tree "
               + ("is the written model's (the optimal action sets are the same in every "
                  "state)" if main.refit_tree.reused else
                  f"was searched again ({main.refit_tree.nodes} nodes)") + ".\n")
    out.append(_table(["Predictor", "Accuracy", "Correct / held out"],
                      [[NAMES[n], percent(scores[n].accuracy),
                        f"{scores[n].correct} / {scores[n].tuples}"]
                       for n in PREDICTORS]
                      + [["the paper's DNN (§V)", percent(PAPER_ACCURACY),
                          "10 / 23 (Table II holds 22)"]]))
    out.append("\nPer behaviour (refit tree): held-out tuples and recall.\n")
    per = scores["tree"].per_behaviour
    out.append(_table(["Behaviour"] + list(LABELS),
                      [["held out"] + [str(per[c].held_out) for c in LABELS],
                       ["recall"] + [percent(per[c].recall) for c in LABELS]]))
    out.append("\nConfusion matrix of the refit tree, laid out as Table II (rows "
               "predicted, columns actual):\n")
    out.append(_confusion_table(scores["tree"].confusion))
    out.append("\n## More sessions\n")
    out.append("Every tuple of N sessions, split 3 : 1.  `MAE` is the mean absolute "
               "difference between the fitted child-response probabilities and the simulated "
               "child's (over the branches of every response node with data); `coverage` "
               "the share of them whose 95 % credible interval holds the truth.\n")
    rows = []
    for a in results.sweep:
        rows.append([str(a.sessions), f"{a.train} / {a.test}",
                     _fmt(a.child.mae), percent(a.child.coverage)]
                    + [percent(a.scores[n].accuracy) for n in PREDICTORS])
    out.append(_table(["Sessions", "Train / test", "MAE", "Coverage"]
                      + [NAMES[n] for n in PREDICTORS], rows))
    written = main.child.mae_written
    out.append(f"\nThe numbers as written in the model are {_fmt(written)} from the "
               "simulated child on the same measure.\n")
    out.append(HONEST.format(learning=_learning(results)))
    if results.styles:
        out.append(styles_report(results.styles, results.world))
    return "\n".join(out)


def _confusion_table(confusion: Confusion) -> str:
    return _table(["Predicted \\ Actual"] + list(LABELS),
                  [[r] + [str(v) for v in row]
                   for r, row in zip(confusion.rows, confusion.matrix)])


STYLE_NAMES = {"learned_tree": "learned tree", "model_tree": "model's tree",
               "most_frequent": "most frequent", "lookup": "lookup table"}


def _range(spread: Spread) -> str:
    if spread.mean is None or spread.min is None or spread.max is None:
        return "–"
    return (f"{100 * spread.mean:.1f} % ({100 * spread.min:.1f}–"
            f"{100 * spread.max:.1f})")


def styles_report(styles: Sequence[StyleResult], world: World | None = None) -> str:
    """The section on the therapists' styles: per style, held-out agreement of the learned
    tree and of the model's tree over the runs, the baselines, sizes, the value of the
    learned tree under the model, and Table II per style; the therapists' slips from
    `world`, where given."""
    first = styles[0]
    out = ["\n## Therapists' styles: learning what a therapist does\n",
           "The paper learns the therapist's own behaviour (§I, §IV).  Here simulated "
           "therapists of different styles (`bt_runtime/mocks/aba_world.toml`, with their "
           "sources; `rules` is the model's own rule, the control) each demonstrate "
           f"{first.sessions} sessions of 9 trials, {len(first.runs)} times with independent "
           f"seeds; every run is scored by {first.folds}-fold cross-validation over "
           "sessions.  The learned tree is `btsynth learn`'s, from the other sessions "
           "(majority per state, undemonstrated states don't-cares, verified, no action "
           "where the model's task is over); the model's tree is "
           "domains/aba_trial.ppddl compiled, the same for every style.  Agreement is with "
           "the therapist's behaviour in each held-out demonstration, slips included"
           + (f" ({100 * world.missed_praise:g} % of praises missed, "
              f"{100 * world.praise_error:g} % of prompts given as praise, "
              f"{100 * world.wrong_prompt_rate:g} % as another emotion's prompt)"
              if world else "")
           + ": no tree can predict a slip.  Mean over the runs, (min–max):\n"]
    rows = []
    for st in styles:
        acc = st.accuracy
        learned, model = acc["learned_tree"].mean, acc["model_tree"].mean
        gap = "–" if learned is None or model is None else \
            f"{100 * (learned - model):+.1f} points"
        shares = [p for p in st.percent_of_optimal if p is not None]
        rows.append([f"`{st.style.name}`", _range(acc["learned_tree"]),
                     _range(acc["model_tree"]), gap, _range(acc["most_frequent"]),
                     _range(acc["lookup"]),
                     f"{min(st.nodes)}–{max(st.nodes)}",
                     f"{np.mean(shares):.1f} %" if shares else "–"])
    out.append(_table(["Style", "Learned tree", "Model's tree", "Learned − model",
                       "Most frequent", "Lookup table", "Nodes (all sessions)",
                       "Learned tree's value under the model"], rows))
    out.append("\n" + "".join(f"- `{st.style.name}`: {st.style.summary}.\n" for st in styles))
    unseen = []
    for st in styles:
        held = sum(r.held_out for r in st.runs)
        new = sum(r.held_out_unseen_states for r in st.runs)
        tree = [v for v in (r.accuracy_unseen_states["learned_tree"] for r in st.runs)
                if v is not None]
        lookup = [v for v in (r.accuracy_unseen_states["lookup"] for r in st.runs)
                  if v is not None]
        unseen.append([f"`{st.style.name}`", f"{new} of {held}",
                       percent(float(np.mean(tree)) if tree else None),
                       percent(float(np.mean(lookup)) if lookup else None)])
    out.append("\nHeld-out demonstrations in states the training sessions never showed "
               "(where only generalization helps; a lookup table falls back to the most "
               "frequent action):\n")
    out.append(_table(["Style", "Unseen states", "Learned tree", "Lookup table"], unseen))
    out.append("\nUnder the model, the tree learned from all sessions of a run leaves the "
               "model's optimal actions where the style departs from the model's rule; "
               "where the style's action is one the model does not allow there (a second "
               "SD, the next SD before the third prompt), the model counts the robot as "
               "stopping.  Per style, over the runs: states (of those where the task goes "
               "on) where the learned tree is not optimal, and of those, where its action "
               "is not available in the model:\n")
    rows = []
    for st in styles:
        against = [r.against_model for r in st.runs]
        not_optimal = [a.not_optimal for a in against]
        unavailable = [a.not_available for a in against]
        rows.append([f"`{st.style.name}`", f"{against[0].acting}",
                     f"{min(not_optimal)}–{max(not_optimal)}",
                     f"{min(unavailable)}–{max(unavailable)}"])
    out.append(_table(["Style", "States where the task goes on", "Not optimal",
                       "Not available"], rows))
    for st in styles:
        for name in ("learned_tree", "model_tree"):
            table = st.tables[name]
            out.append(f"\n`{st.style.name}`, {STYLE_NAMES[name]}: Table II over the "
                       f"{table.tuples} held-out demonstrations of the {len(st.runs)} runs "
                       f"(rows predicted, columns actual), {percent(table.accuracy)} "
                       "agree:\n")
            out.append(_confusion_table(table.confusion))
    return "\n".join(out)


def _learning(results: Results) -> str:
    """The bullet on what fitting changed, from the runs' own numbers."""
    runs = (results.main, *results.sweep)
    reused = sum(r.refit_tree.reused for r in runs)
    main = results.main.child
    if reused == len(runs):
        choices = ("but in all {n} runs the refit model's optimal actions were the written "
                   "model's in every state, so the refit tree is the written one: under "
                   "these rewards the choices do not depend on the child's numbers (the "
                   "model's comments say why).").format(n=len(runs))
    else:
        choices = (f"and in {len(runs) - reused} of {len(runs)} runs the refit model's "
                   "optimal actions changed, so its tree was searched again.")
    sentence = ""
    if main.mae is not None and main.mae_written is not None:
        better = [a.sessions for a in results.sweep
                  if a.child.mae is not None and a.child.mae < main.mae_written]
        sentence = (f"  With the main run's {results.main.train} training tuples the "
                    f"fitted numbers are {main.mae:.3f} from the child's against "
                    f"{main.mae_written:.3f} for the numbers as written"
                    + (" (the uniform prior weighs as much as the few observations of each "
                       "emotion)" if main.mae > main.mae_written else "")
                    + (f"; fitted beats written from {better[0]} sessions on."
                       if better else "."))
    return ("- **Learning moves the numbers.**  `fit` moves the child-response "
            "probabilities towards the simulated child's, " + choices + sentence + "\n")


def _fmt(x: float | None) -> str:
    return "–" if x is None else f"{x:.3f}"


HONEST = """
## What this shows, and what it does not

- **Not comparable with the paper's 43.48 %.**  The paper's network read the child's
  audio spectrogram, recorded in a classroom with other therapies going on (§III), and
  had to learn from 75 tuples what the therapist's behaviour clusters mean.  Here the input
  is symbolic: the child's response as the therapist judges it, and the trial's target
  emotion, which the paper's network was not given (§IV.C: its inputs are the last
  behaviour and the spectrogram).  Speech recognition, the clustering of the therapist's
  utterances, noise and the children's unclear speech are not modelled at all.
- **High accuracy is largely by construction.**  The simulated therapist follows the same
  ABA rules (§III.A) the model's rewards encode; the tree misses exactly where the
  therapist slips (at the rates in aba_world.toml), so its accuracy measures the slip
  rate, not a learning achievement.  What the tree adds is that it needs no examples of
  a behaviour to choose it: the rules and the target emotion fix the prompt, which is what
  the paper's network could not learn from few, unbalanced tuples (§V).
{learning}- **The lookup table on the paper's inputs** (last behaviour, the child's words) shows why
  prompts are hard without the target: after the SD, a wrong word does not say which
  emotion to prompt.  The lookup on the model's full state has too many cells for a few
  sessions.  Neither is the paper's DNN.
- **The simulated child is one profile** (per-emotion answer rates assumed from the
  emotion-recognition literature: aba_world.toml); the paper's four children, their
  learning during a session and the therapists' random engagement instructions are not
  simulated.
"""
