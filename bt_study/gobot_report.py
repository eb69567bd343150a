"""The GoBot study's Fig. 9 and its results section, from results.json's data.

Fig. 9 (GoBot paper §5) has four panels: ankle movements, ambulatory movement, child-robot
distance, engagement.  Two of them can be simulated as the paper measured them (ambulatory
movement and distance, from the overhead tracker's centroids); two cannot — the ActiGraph's
ankle movements (no inertial signal) and the parents' engagement rating (no parent) — and
their places hold the child's steps and the time it spent at social-interaction distance or
closer.  Boxes follow Fig. 9's conventions (`bt_study.figures`); brackets mark significant
Tukey pairs among the paper's three conditions, after a significant RM-ANOVA.  Extra
conditions get a box of their own to the right, never a bracket.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

from bt_study.figures import Rendered, box_figure, panel, significant_brackets
from bt_study.gobot import (
    CONTROL,
    COUNTS,
    MEASURES,
    PAPER_CONDITIONS,
    PAPER_RESULTS,
    TITLES,
    UNITS,
    StudyRun,
    results_json,
)
from bt_study.report import (
    descriptives_table,
    format_anova,
    format_number,
    format_p,
    measure_paragraph,
    summary_table,
)
from bt_study.stats import Analysis, PairedCount, Relation, describe_all


def _data(results: Mapping[str, Any], measure: str,
          conditions: Sequence[str]) -> dict[str, list[float]]:
    return {c: [float(p["phases"][c][measure]) for p in results["participants"]]
            for c in conditions}


def _count(data: Mapping[str, Any]) -> PairedCount:
    return PairedCount(data["a"], data["b"], Relation(data["relation"]), data["count"],
                       data["ties"], data["n"])


def files(run: StudyRun) -> dict[str, bytes]:
    """The study's output files by name: results.json, fig9.svg, fig9.png, report.md (the
    command line writes them into --out)."""
    drawn = figure(run.results, run.analyses)
    return {"results.json": results_json(run.results).encode("utf-8"), "fig9.svg": drawn.svg,
            "fig9.png": drawn.png, "report.md": report(run.results, run.analyses).encode("utf-8")}


def figure(results: Mapping[str, Any], analyses: Mapping[str, Analysis]) -> Rendered:
    """Fig. 9 as SVG and PNG bytes: four panels, every condition a box."""
    conditions = results["study"]["conditions"]
    panels = []
    for measure, (title, unit) in TITLES.items():
        brackets = significant_brackets(analyses[measure]) if measure in analyses else ()
        panels.append(panel(title, unit, _data(results, measure, conditions), conditions,
                            brackets))
    return box_figure(panels, columns=4, size=(2.2 + 0.35 * len(conditions), 3.0))


def report(results: Mapping[str, Any], analyses: Mapping[str, Analysis]) -> str:
    """report.md: the study's results section, as the paper's §5 reads, with the numbers."""
    study = results["study"]
    n, names = study["participants"], study["conditions"]
    extra = study["extra_conditions"]
    minutes = study["phase_seconds"] / 60
    ages = [p["age"] for p in results["participants"]]
    mean_age = sum(ages) / len(ages)
    lines = [f"# GoBot study, simulated: {n} children, seed {study['seed']}", ""]
    lines += [f"{n} simulated children (ages {min(ages):.1f} to {max(ages):.1f} years, M = "
              f"{mean_age:.1f}) each played through the phases {', '.join(PAPER_CONDITIONS)} "
              f"for {format_number(minutes, 1)} min each at {study['hz']:g} Hz ("
              f"{study['session']}), in orders balanced by a Latin square: "
              f"{_orders(results)}."]
    if extra:
        lines[-1] += (f"  Then, for every child, {_join(extra)} — reported beside the "
                      f"analysis, not in it.")
    trees = study["trees"]
    lines += ["", "Trees: " + "; ".join(
        f"{name} {info['source']}" + (f" ({info['nodes']} nodes)" if info["nodes"] else "")
        for name, info in trees.items() if name != CONTROL) + "."]
    lines += ["", "## Data collection results", "",
              "All simulated participants completed the protocol.  As in the paper, "
              "we report the trends within participants (how many had a lower or higher value "
              "in each robot phase than in control) and an RM-ANOVA over the three phases with "
              "Tukey's HSD after a significant main effect; Mauchly's test and the "
              "Greenhouse–Geisser correction are reported, not applied.", ""]
    for measure in ("steps", "ambulatory", "mean_distance", "time_near"):
        lines += [_paragraph(results, analyses, measure).rstrip("\n"), ""]
    if analyses:
        lines += ["### Summary of the RM-ANOVAs (control, M-BT, S-BT)", "",
                  summary_table({TITLES[m][0]: analyses[m] for m in MEASURES if m in analyses})]
    lines += ["### Descriptives (every condition)", ""]
    for measure in MEASURES:
        data = _data(results, measure, names)
        lines += [f"**{TITLES[measure][0]}**", "",
                  descriptives_table(describe_all(data, names), 2, UNITS[measure])]
    if extra:
        lines += ["## Beside the analysis: extra conditions", ""]
        for name in extra:
            lines += [_beside(results, name).rstrip("\n"), ""]
    lines += ["## Compared with the paper", "", _comparison(results, analyses),
              "## What is simulated, and what is not", "",
              "Ambulatory movement and child–robot distance are computed from the simulated "
              "overhead tracker's centroids exactly as the paper computes them (§4.4: "
              "frame-to-frame changes, ignoring those under 0.02 m and over 0.15 m; the mean "
              "Euclidean distance per phase).  The ActiGraph's ankle movements cannot be "
              "simulated (there is no inertial signal): the child's step count stands in.  "
              "The parents' engagement rating cannot be simulated (there is no parent): the "
              "time at social-interaction distance or closer (≤ 1.83 m) stands in.  The "
              "children, the robot's actions and the room are the world's documented choices "
              "(`bt_runtime/mocks/gobot_world.toml`); none is tuned per tree or condition.", ""]
    return "\n".join(lines).rstrip("\n") + "\n"


def _orders(results: Mapping[str, Any]) -> str:
    tally: dict[tuple[str, ...], int] = {}
    for p in results["participants"]:
        key = tuple(c for c in p["order"] if c in PAPER_CONDITIONS)
        tally[key] = tally.get(key, 0) + 1
    return "; ".join(f"{' → '.join(order)} ×{count}" for order, count in sorted(tally.items()))


def _join(names: Sequence[str]) -> str:
    return names[0] if len(names) == 1 else ", ".join(names[:-1]) + " and " + names[-1]


def _paragraph(results: Mapping[str, Any], analyses: Mapping[str, Analysis],
               measure: str) -> str:
    title = TITLES[measure][0]
    phrase = COUNTS[measure][1]
    counts = [_count(results["counts"][measure][c]) for c in PAPER_CONDITIONS[1:]]
    if measure in analyses:
        return measure_paragraph(title, analyses[measure], counts, UNITS[measure], "children",
                                 phrase) + "\n"
    said = "; ".join(f"{c.count} of {c.n} children {phrase} in {c.a} than in {c.b}"
                     for c in counts)
    note = results["tests"][measure]["note"]
    return f"**{title}.** Within participants, {said}.  No RM-ANOVA: {note}.\n\n"


def _beside(results: Mapping[str, Any], name: str) -> str:
    parts = []
    for measure in ("steps", "ambulatory", "mean_distance", "time_near"):
        entry = results["extra"][name][measure]
        d, vs = entry["descriptives"], entry["vs_control"]
        count, test = vs["count"], vs["signed_rank"]
        parts.append(f"{TITLES[measure][0].lower()} M = {format_number(d['mean'])} "
                     f"{UNITS[measure]} (SD = {format_number(d['sd'])}); {count['count']} of "
                     f"{count['n']} children {COUNTS[measure][1]} than in control (Wilcoxon "
                     f"signed-rank vs control: T = {format_number(test['statistic'], 1)}, "
                     f"{format_p(test['p'])})")
    text = "; ".join(parts)
    return f"**{name}.** {text[:1].upper()}{text[1:]}.\n"


def _comparison(results: Mapping[str, Any], analyses: Mapping[str, Analysis]) -> str:
    rows = ["Counts: children with a lower distance, or a higher value of the others (steps: "
            "equal or higher), in M-BT and in S-BT than in control.", "",
            "| Measure | paper (11 children) | this simulation |", "|:---|:---|:---|"]
    names = {"steps": "Ankle movements → steps", "ambulatory": "Ambulatory movement",
             "mean_distance": "Child–robot distance",
             "time_near": "Engagement → time near"}
    for measure in ("steps", "ambulatory", "mean_distance", "time_near"):
        paper = PAPER_RESULTS[measure]
        said = (f"F(2, 20) = {paper['F']}, " if paper["F"] else "") + paper["p"] + \
            (f", η² = {paper['eta2']}" if paper["eta2"] else "") + \
            f"; {paper['counts'][0]} and {paper['counts'][1]} of 11" + \
            (f"; Tukey: {paper['tukey']}" if "tukey" in paper else "")
        counts = results["counts"][measure]
        ours = (format_anova(analyses[measure].anova) if measure in analyses
                else "no RM-ANOVA") + \
            f"; {counts['M-BT']['count']} and {counts['S-BT']['count']} of " \
            f"{counts['M-BT']['n']}"
        if measure in analyses and analyses[measure].anova.significant():
            pairs = analyses[measure].significant_pairs()
            ours += "; Tukey: " + (", ".join(f"{p.a}–{p.b}" for p in pairs) or "none") + \
                " significant"
        rows.append(f"| {names[measure]} | {said} | {ours} |")
    return "\n".join(rows) + "\n"
