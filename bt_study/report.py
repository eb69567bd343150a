"""Results as papers and jamovi print them: test lines, counts and markdown tables.

Conventions (APA style, as jamovi copies them and GoBot §5 reports them): F with both
degrees of freedom and two decimals, `F(2, 20) = 16.50`; p with three decimals and no
leading zero, `p = .032`, and `p < .001` below that; η² with three decimals; Tukey lines with
the mean difference, its standard error, t(df) and p_Tukey.  Every function returns text;
the study runner composes them into report.md.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

from bt_study.stats import (
    Analysis,
    Descriptives,
    PairedCount,
    Relation,
    RMAnova,
    Sphericity,
    TukeyPair,
)

_COUNT_PHRASES = {
    Relation.LESS: "had a lower value",
    Relation.LESS_EQUAL: "had an equal or lower value",
    Relation.GREATER: "had a higher value",
    Relation.GREATER_EQUAL: "had an equal or higher value",
}


def format_number(x: float | None, decimals: int = 2) -> str:
    """Return x with `decimals` places ("-0.00" printed as "0.00"), ∞, or "–" if undefined."""
    if x is None or math.isnan(x):
        return "–"
    if math.isinf(x):
        return "∞" if x > 0 else "-∞"
    text = f"{x:.{decimals}f}"
    return text[1:] if text.startswith("-") and float(text) == 0 else text


def format_p_value(p: float | None) -> str:
    """Return a p-value as a table cell: `.032`, `< .001`, or `–` if undefined."""
    if p is None or math.isnan(p):
        return "–"
    if p < 0.001:
        return "< .001"
    return f"{p:.3f}".removeprefix("0")


def format_p(p: float | None, name: str = "p") -> str:
    """Return `p = .032`, `p < .001`, or `p undefined`."""
    cell = format_p_value(p)
    if cell == "–":
        return f"{name} undefined"
    return f"{name} {cell}" if cell.startswith("<") else f"{name} = {cell}"


def format_anova(anova: RMAnova, partial: bool = False) -> str:
    """Return `F(2, 20) = 16.50, p < .001, η² = 0.466` (and `η²p = 0.623` if asked)."""
    df = f"F({anova.df[0]}, {anova.df[1]})"
    if anova.f is None:
        return f"{df} undefined ({anova.note})"
    text = (f"{df} = {format_number(anova.f)}, {format_p(anova.p)}, "
            f"η² = {format_number(anova.eta2, 3)}")
    if partial:
        text += f", η²p = {format_number(anova.partial_eta2, 3)}"
    return text


def format_sphericity(sphericity: Sphericity, anova: RMAnova | None = None) -> str:
    """Return Mauchly's test and the ε corrections, with corrected p when `anova` is given."""
    if sphericity.w is None and sphericity.gg_epsilon is None:
        return f"Sphericity: {sphericity.note}"
    parts = []
    if sphericity.w is not None:
        parts.append(f"Mauchly's W = {format_number(sphericity.w, 3)}, "
                     f"χ²({sphericity.df}) = {format_number(sphericity.chi2)}, "
                     f"{format_p(sphericity.p)}")
    else:
        parts.append(f"Mauchly's test: {sphericity.note}")
    for name, epsilon, p in (("Greenhouse–Geisser", sphericity.gg_epsilon,
                              anova.p_gg if anova else None),
                             ("Huynh–Feldt", sphericity.hf_epsilon,
                              anova.p_hf if anova else None)):
        if epsilon is None:
            continue
        text = f"{name} ε = {format_number(epsilon, 3)}"
        if anova is not None and anova.f is not None:
            text += f" (corrected {format_p(p)})"
        parts.append(text)
    return "; ".join(parts)


def format_tukey(pair: TukeyPair, unit: str = "", decimals: int = 2) -> str:
    """Return `M-BT vs control: diff = -0.42 m, SE = 0.09, t(10) = -4.67, p_Tukey = .002`."""
    suffix = f" {unit}" if unit else ""
    return (f"{pair.a} vs {pair.b}: diff = {format_number(pair.diff, decimals)}{suffix}, "
            f"SE = {format_number(pair.se, decimals)}, t({pair.df}) = {format_number(pair.t)}, "
            f"{format_p(pair.p, 'p_Tukey')}")


def format_count(count: PairedCount, subjects: str = "participants",
                 phrase: str | None = None) -> str:
    """Return `10 of 11 children were closer to the robot in S-BT than in control`."""
    said = phrase if phrase is not None else _COUNT_PHRASES[count.relation]
    return f"{count.count} of {count.n} {subjects} {said} in {count.a} than in {count.b}"




def _table(header: Sequence[str], align: Sequence[str], rows: Sequence[Sequence[str]]) -> str:
    lines = ["| " + " | ".join(header) + " |",
             "|" + "|".join(":---" if a == "l" else "---:" for a in align) + "|"]
    lines += ["| " + " | ".join(row) + " |" for row in rows]
    return "\n".join(lines) + "\n"


def descriptives_table(descriptives: Sequence[Descriptives], decimals: int = 2,
                       unit: str = "") -> str:
    """Return a markdown table: condition, N, mean, SD, median, 25th and 75th percentiles."""
    label = f"Condition ({unit})" if unit else "Condition"
    rows = [[d.condition, str(d.n)] + [format_number(x, decimals)
                                        for x in (d.mean, d.sd, d.median, d.q1, d.q3)]
            for d in descriptives]
    return _table([label, "N", "Mean", "SD", "Median", "25th", "75th"],
                  "lrrrrrr", rows)




def summary_table(analyses: Mapping[str, Analysis]) -> str:
    """Return one row per measure: F, df, p, η², partial η², Mauchly p, GG ε and GG p."""
    bare = format_p_value
    rows = []
    for measure, analysis in analyses.items():
        a = analysis.anova
        rows.append([measure, format_number(a.f), f"{a.df[0]}, {a.df[1]}", bare(a.p),
                     format_number(a.eta2, 3), format_number(a.partial_eta2, 3),
                     bare(a.sphericity.p) if a.sphericity.w is not None else "–",
                     format_number(a.sphericity.gg_epsilon, 3), bare(a.p_gg)])
    return _table(["Measure", "F", "df", "p", "η²", "partial η²", "Mauchly p", "GG ε",
                   "p (GG)"], "lrrrrrrrr", rows)


def measure_paragraph(title: str, analysis: Analysis, counts: Sequence[PairedCount] = (),
                      unit: str = "", subjects: str = "participants",
                      count_phrase: str | None = None, alpha: float = 0.05) -> str:
    """Return a results paragraph for one measure, in the order GoBot §5 reports them.

    Counts first, then the RM-ANOVA, then (after a significant main effect only) Tukey's
    HSD, then the sphericity check.
    """
    sentences = []
    if counts:
        said = [format_count(c, subjects, count_phrase) for c in counts]
        sentences.append("Within participants, " + "; ".join(said) + ".")
    a = analysis.anova
    if a.f is None:
        sentences.append(f"The RM-ANOVA is undefined: {a.note}.")
    elif a.significant(alpha):
        sentences.append(f"An RM-ANOVA showed a significant difference across conditions "
                         f"({format_anova(a, partial=True)}).")
        significant = analysis.significant_pairs(alpha)
        others = [p for p in analysis.tukey if p not in significant]
        if significant:
            sentences.append("Tukey's HSD showed significant differences for "
                             + "; ".join(format_tukey(p, unit) for p in significant) + ".")
        if others:
            sentences.append("No significant difference for "
                             + "; ".join(format_tukey(p, unit) for p in others) + ".")
    else:
        sentences.append(f"An RM-ANOVA showed no significant difference across conditions "
                         f"({format_anova(a, partial=True)}).")
    sentences.append(format_sphericity(a.sphericity, a) + ".")
    return f"**{title}.** " + " ".join(sentences) + "\n"
