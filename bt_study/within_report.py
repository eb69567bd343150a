"""The files of a within-subjects study of one's own world: results, figure, report.

Reads the typed `bt_study.within.WithinResult`.  The figure has a panel per measure, a box
per condition (Fig. 9's conventions, `bt_study.figures`), brackets for the post hoc pairs
that are significant after a significant omnibus test; the report says what was run and
what came out, measure by measure, and what the data are (simulated participants of the
world's own model: synthetic, in that world).
"""

from __future__ import annotations

from typing import Any

from bt_study.figures import Bracket, Rendered, box_figure, panel, significant_brackets
from bt_study.report import descriptives_table, format_number, format_p, measure_paragraph
from bt_study.stats import Analysis, Friedman, describe_all
from bt_study.within import MeasureResult, Test, WithinResult
from btsynth.precision import json_text


def files(result: WithinResult[Any], world: str) -> dict[str, bytes]:
    """results.json, figure.svg, figure.png and report.md, by name."""
    drawn = figure(result)
    return {"results.json": (json_text(result.as_json()) + "\n").encode("utf-8"),
            "figure.svg": drawn.svg, "figure.png": drawn.png,
            "report.md": report(result, world).encode("utf-8")}


def _brackets(found: MeasureResult) -> tuple[Bracket, ...]:
    if isinstance(found.analysis, Analysis):
        return significant_brackets(found.analysis)
    if isinstance(found.analysis, Friedman):
        return tuple(Bracket(p.a, p.b, p.p_holm) for p in found.analysis.significant_pairs())
    return ()


def figure(result: WithinResult[Any]) -> Rendered:
    names = result.design.names
    panels = [panel(m.measure.label, m.measure.unit, result.data(name), names, _brackets(m))
              for name, m in result.measures.items()]
    return box_figure(panels, columns=min(4, len(panels)),
                      size=(2.2 + 0.35 * len(names), 3.0))


def report(result: WithinResult[Any], world: str) -> str:
    design = result.design
    n = design.participants
    test = ("a one-way repeated-measures ANOVA with Tukey's HSD on the paired differences "
            "after a significant main effect (Mauchly's test and the Greenhouse–Geisser "
            "correction reported, not applied)" if design.test is Test.PARAMETRIC else
            "Friedman's test with Wilcoxon signed-rank post hocs, Holm-adjusted, after a "
            "significant test")
    lines = [f"# A within-subjects study in {world}: {n} participants, seed {result.seed}", "",
             f"Synthetic data: `btsynth study within {world}` simulated every participant "
             "with the world's own model of a person; nothing here was measured on people.",
             "",
             f"{n} simulated participants each met the conditions {', '.join(design.names)} "
             f"for {format_number(design.phase_seconds, 1)} s each at {design.hz:g} Hz, in "
             f"{design.orders.value} orders, every phase starting fresh.  Analysis: {test}, "
             f"over {', '.join(design.tested)}."]
    if design.beside:
        lines[-1] += (f"  {', '.join(design.beside)}: described and compared with "
                      f"{design.control} beside the analysis (Wilcoxon signed-rank).")
    lines += ["", "## Results", ""]
    for name, found in result.measures.items():
        lines += [_paragraph(found, design.control).rstrip("\n"), "",
                  descriptives_table(describe_all(result.data(name), design.names), 2,
                                     found.measure.unit)]
    return "\n".join(lines).rstrip("\n") + "\n"


def _paragraph(found: MeasureResult, control: str | None) -> str:
    title = found.measure.label
    counts = list(found.counts.values())
    if isinstance(found.analysis, Analysis):
        return measure_paragraph(title, found.analysis, counts, found.measure.unit,
                                 "participants")
    if isinstance(found.analysis, Friedman):
        f = found.analysis
        said = (f"Friedman's test: χ²({f.df}) = {format_number(f.statistic)}, "
                f"{format_p(f.p)}, Kendall's W = {format_number(f.kendall_w)}.")
        pairs = f.significant_pairs()
        if pairs:
            said += " Wilcoxon signed-rank (Holm): " + "; ".join(
                f"{p.a}–{p.b} {format_p(p.p_holm, 'p_Holm')}" for p in pairs) + "."
        return f"**{title}.** {said}\n"
    return f"**{title}.** No test: {found.note}.\n"
