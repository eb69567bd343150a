"""The GoBot study's Fig. 9 and its results section.

Fig. 9 (GoBot paper §5) has four panels: ankle movements, ambulatory movement, child-robot
distance, engagement.  Two of them can be simulated as the paper measured them (ambulatory
movement and distance, from the overhead tracker's centroids); two cannot — the ActiGraph's
ankle movements (no inertial signal) and the parents' engagement rating (no parent) — and
their places hold the child's steps and the time it spent at social-interaction distance or
closer.  Boxes follow Fig. 9's conventions (`bt_study.figures`); brackets mark significant
Tukey pairs among the paper's three conditions, after a significant RM-ANOVA.  The other
conditions get a box of their own, never a bracket.  Reads the typed result
(`bt_study.within.WithinResult`), never results.json's dict.
"""

from __future__ import annotations

from collections.abc import Sequence

from bt_runtime.mocks.gobot_population import Child
from bt_study.figures import Rendered, box_figure, panel, significant_brackets
from bt_study.gobot import (
    CONTROL,
    COUNTS,
    MEASURES,
    PAPER_CONDITIONS,
    PAPER_RESULTS,
    TITLES,
    UNITS,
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
from bt_study.stats import Analysis, describe_all
from bt_study.within import WithinResult

Result = WithinResult[Child]


def _analyses(result: Result) -> dict[str, Analysis]:
    return {m: r.analysis for m, r in result.measures.items()
            if isinstance(r.analysis, Analysis)}


def files(result: Result) -> dict[str, bytes]:
    """The study's output files by name: results.json, fig9.svg, fig9.png, report.md (the
    command line writes them into --out)."""
    drawn = figure(result)
    return {"results.json": results_json(result.as_json()).encode("utf-8"),
            "fig9.svg": drawn.svg, "fig9.png": drawn.png,
            "report.md": report(result).encode("utf-8")}


def figure(result: Result) -> Rendered:
    """Fig. 9 as SVG and PNG bytes: four panels, every condition a box."""
    conditions = result.design.names
    analyses = _analyses(result)
    panels = []
    for measure, (title, unit) in TITLES.items():
        brackets = significant_brackets(analyses[measure]) if measure in analyses else ()
        panels.append(panel(title, unit, result.data(measure), conditions, brackets))
    return box_figure(panels, columns=4, size=(2.2 + 0.35 * len(conditions), 3.0))


def report(result: Result) -> str:
    """report.md: the study's results section, as the paper's §5 reads, with the numbers."""
    design, analyses = result.design, _analyses(result)
    n, names, beside = design.participants, design.names, design.beside
    minutes = design.phase_seconds / 60
    ages = [p.person.age for p in result.participants]
    mean_age = sum(ages) / len(ages)
    lines = [f"# GoBot study, simulated: {n} children, seed {result.seed}", "",
             "Synthetic data: simulated children in a simulated room "
             "(`btsynth study gobot`); not comparable with the paper's children except where "
             "the comparison below says so.", ""]
    lines += [f"{n} simulated children (ages {min(ages):.1f} to {max(ages):.1f} years, M = "
              f"{mean_age:.1f}) each played through the phases {_join(names)} for "
              f"{format_number(minutes, 1)} min each at {design.hz:g} Hz "
              f"({result.meta['session']}), in orders balanced over every condition by a "
              f"Williams design: {_orders(result)}."]
    if beside:
        lines[-1] += (f"  {_join(beside)} {'is' if len(beside) == 1 else 'are'} "
                      "counterbalanced with the paper's three and reported beside the "
                      "analysis, not in it.")
    lines += ["", "Trees: " + "; ".join(
        f"{c.name} {c.source}" + (f" ({c.nodes} nodes)" if c.nodes else "")
        for c in design.conditions if c.name != CONTROL) + "."]
    lines += ["", "## Data collection results", "",
              "All simulated participants completed the protocol.  As in the paper, "
              "we report the trends within participants (how many had a lower or higher value "
              "in each robot phase than in control) and an RM-ANOVA over the three phases with "
              "Tukey's HSD after a significant main effect; Mauchly's test and the "
              "Greenhouse–Geisser correction are reported, not applied.  Steps and time near "
              "are computed from the same tracked positions as distance and movement: they "
              "are not independent evidence.", ""]
    for measure in ("steps", "ambulatory", "mean_distance", "time_near"):
        lines += [_paragraph(result, measure).rstrip("\n"), ""]
    if analyses:
        lines += ["### Summary of the RM-ANOVAs (control, M-BT, S-BT)", "",
                  summary_table({TITLES[m][0]: analyses[m] for m in MEASURES if m in analyses})]
    lines += ["### Descriptives (every condition)", ""]
    for measure in MEASURES:
        lines += [f"**{TITLES[measure][0]}**", "",
                  descriptives_table(describe_all(result.data(measure), names), 2,
                                     UNITS[measure])]
    if beside:
        lines += ["## Beside the analysis", ""]
        for name in beside:
            lines += [_beside(result, name).rstrip("\n"), ""]
    lines += ["## Compared with the paper", "", _comparison(result),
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


def _orders(result: Result) -> str:
    tally: dict[tuple[str, ...], int] = {}
    for p in result.participants:
        tally[p.order] = tally.get(p.order, 0) + 1
    return "; ".join(f"{' → '.join(order)} ×{count}" for order, count in sorted(tally.items()))


def _join(names: Sequence[str]) -> str:
    names = list(names)
    return names[0] if len(names) == 1 else ", ".join(names[:-1]) + " and " + names[-1]


def _paragraph(result: Result, measure: str) -> str:
    title = TITLES[measure][0]
    phrase = COUNTS[measure][1]
    found = result.measures[measure]
    counts = [found.counts[c] for c in PAPER_CONDITIONS[1:]]
    if isinstance(found.analysis, Analysis):
        return measure_paragraph(title, found.analysis, counts, UNITS[measure], "children",
                                 phrase) + "\n"
    said = "; ".join(f"{c.count} of {c.n} children {phrase} in {c.a} than in {c.b}"
                     for c in counts)
    return f"**{title}.** Within participants, {said}.  No RM-ANOVA: {found.note}.\n\n"


def _beside(result: Result, name: str) -> str:
    parts = []
    for measure in ("steps", "ambulatory", "mean_distance", "time_near"):
        entry = result.measures[measure].beside[name]
        d, count, test = entry.descriptives, entry.count, entry.signed_rank
        text = (f"{TITLES[measure][0].lower()} M = {format_number(d.mean)} {UNITS[measure]} "
                f"(SD = {format_number(d.sd)})")
        if count is not None and test is not None:
            text += (f"; {count.count} of {count.n} children {COUNTS[measure][1]} than in "
                     f"control (Wilcoxon signed-rank vs control: T = "
                     f"{format_number(test.statistic, 1)}, {format_p(test.p)})")
        parts.append(text)
    text = "; ".join(parts)
    return f"**{name}.** {text[:1].upper()}{text[1:]}.\n"


COMPARABLE = {"ambulatory": "Ambulatory movement", "mean_distance": "Child–robot distance"}
"""The measures computed as the paper computed them: only these are set beside its results."""
NOT_COMPARABLE = {"steps": ("Ankle movements (ActiGraph)", "steps"),
                  "time_near": ("Parent engagement (rating)", "time near")}


def _comparison(result: Result) -> str:
    analyses = _analyses(result)
    rows = ["Only the two measures computed as the paper computed them are set beside its "
            "results.  Counts: children with a lower distance, or more movement, in M-BT "
            "and in S-BT than in control.", "",
            "| Measure | paper (11 children) | this simulation (synthetic) |",
            "|:---|:---|:---|"]
    for measure, name in COMPARABLE.items():
        paper = PAPER_RESULTS[measure]
        said = (f"F(2, 20) = {paper['F']}, " if paper["F"] else "") + paper["p"] + \
            (f", η² = {paper['eta2']}" if paper["eta2"] else "") + \
            f"; {paper['counts'][0]} and {paper['counts'][1]} of 11" + \
            (f"; Tukey: {paper['tukey']}" if "tukey" in paper else "")
        counts = result.measures[measure].counts
        ours = (format_anova(analyses[measure].anova) if measure in analyses
                else "no RM-ANOVA") + \
            f"; {counts['M-BT'].count} and {counts['S-BT'].count} of {counts['M-BT'].n}"
        if measure in analyses and analyses[measure].anova.significant():
            pairs = analyses[measure].significant_pairs()
            ours += "; Tukey: " + (", ".join(f"{p.a}–{p.b}" for p in pairs) or "none") + \
                " significant"
        rows.append(f"| {name} | {said} | {ours} |")
    rows += ["", "Not compared: " + "; ".join(
        f"the paper's {paper} has no simulated counterpart ({ours} stands in, from the "
        "tracked positions, and is reported above only)"
        for paper, ours in NOT_COMPARABLE.values()) + "."]
    return "\n".join(rows) + "\n"

