"""bt_study.report: the lines papers and jamovi print, and a results paragraph."""

from __future__ import annotations

import numpy as np
import pytest

from bt_study.report import (
    descriptives_table,
    format_anova,
    format_count,
    format_number,
    format_p,
    format_sphericity,
    format_tukey,
    measure_paragraph,
    summary_table,
)
from bt_study.stats import Relation, RMAnova, Sphericity, TukeyPair, analyse, count_paired, rm_anova

PHASES = ("control", "M-BT", "S-BT")


def gobot_anova(p: float = 0.00006) -> RMAnova:
    return RMAnova(conditions=PHASES, n=11, df=(2, 20), ss_effect=1.0, ss_subjects=0.54,
                   ss_error=0.606, ss_total=2.146, f=16.5, p=p, eta2=0.466,
                   partial_eta2=0.6226,
                   sphericity=Sphericity(0.81234, 1.8712, 2, 0.3923, 0.8421, 0.9876),
                   p_gg=0.0002, p_hf=0.00008)


def distances(seed: int = 1) -> dict[str, list[float]]:
    rng = np.random.default_rng(seed)
    child = rng.normal(0.0, 0.3, 11)
    return {c: list(m + child + rng.normal(0.0, 0.25, 11)) for c, m in zip(PHASES,
                                                                           (2.2, 1.5, 1.4))}


@pytest.mark.parametrize(("p", "text"), [(0.032, "p = .032"), (0.0004, "p < .001"),
                                         (0.001, "p = .001"), (0.0009999, "p < .001"),
                                         (0.226, "p = .226"), (0.04999, "p = .050"),
                                         (1.0, "p = 1.000"), (None, "p undefined")])
def test_p_values(p: float | None, text: str) -> None:
    assert format_p(p) == text


def test_numbers() -> None:
    assert format_number(16.5) == "16.50"
    assert format_number(-0.001) == "0.00"
    assert format_number(-0.42) == "-0.42"
    assert format_number(None) == "–"
    assert format_number(float("inf")) == "∞"


def test_anova_line_as_the_paper_prints_it() -> None:
    assert format_anova(gobot_anova()) == "F(2, 20) = 16.50, p < .001, η² = 0.466"
    assert format_anova(gobot_anova(0.003), partial=True) == \
        "F(2, 20) = 16.50, p = .003, η² = 0.466, η²p = 0.623"
    flat = rm_anova({c: [1.0] * 5 for c in PHASES})
    assert format_anova(flat) == "F(2, 8) undefined (all values are equal: nothing to test)"


def test_sphericity_line() -> None:
    a = gobot_anova()
    assert format_sphericity(a.sphericity, a) == (
        "Mauchly's W = 0.812, χ²(2) = 1.87, p = .392; "
        "Greenhouse–Geisser ε = 0.842 (corrected p < .001); "
        "Huynh–Feldt ε = 0.988 (corrected p < .001)")
    two = rm_anova({"a": [1.0, 2.0, 4.0], "b": [2.0, 2.5, 3.0]})
    assert format_sphericity(two.sphericity, two).startswith("Mauchly's test: sphericity "
                                                             "holds trivially")


def test_tukey_line() -> None:
    pair = TukeyPair("M-BT", "control", -0.4213, 0.0902, -4.6707, 10, 0.0021)
    assert format_tukey(pair, unit="m") == \
        "M-BT vs control: diff = -0.42 m, SE = 0.09, t(10) = -4.67, p_Tukey = .002"


def test_counts_read_like_the_paper() -> None:
    data = distances()
    c = count_paired(data, "S-BT", "control", Relation.LESS)
    assert format_count(c, "children", "were closer to the robot") == \
        f"{c.count} of 11 children were closer to the robot in S-BT than in control"
    more = count_paired(data, "M-BT", "control", Relation.GREATER_EQUAL)
    assert format_count(more).endswith("participants had an equal or higher value in M-BT "
                                       "than in control")


def test_descriptives_and_tests_tables() -> None:
    a = analyse(distances())
    table = descriptives_table(a.descriptives, unit="m").strip().split("\n")
    assert table[0] == "| Condition (m) | N | Mean | SD | Median | 25th | 75th |"
    assert table[1] == "|:---|---:|---:|---:|---:|---:|---:|"
    assert [row.split(" | ")[0] for row in table[2:]] == [f"| {c}" for c in PHASES]
    assert table[2].split(" | ")[2] == f"{a.descriptives[0].mean:.2f}"
    summary = summary_table({"distance": a}).strip().split("\n")
    assert len(summary) == 3 and summary[2].startswith("| distance | ")
    assert "| 2, 20 |" in summary[2]


def test_paragraph_mentions_tukey_only_after_a_significant_effect() -> None:
    a = analyse(distances())
    counts = [count_paired(distances(), c, "control", Relation.LESS) for c in ("M-BT", "S-BT")]
    text = measure_paragraph("Child–robot distance", a, counts, unit="m", subjects="children",
                             count_phrase="were closer to the robot")
    assert text.startswith("**Child–robot distance.** Within participants, ")
    assert "showed a significant difference across conditions (F(2, 20) = " in text
    assert "Tukey's HSD showed significant differences for control vs M-BT" in text
    assert "Mauchly's W = " in text
    rng = np.random.default_rng(0)
    flat = analyse({c: list(rng.normal(size=11)) for c in PHASES})
    assert not flat.anova.significant()
    other = measure_paragraph("Ambulatory movement", flat)
    assert "showed no significant difference" in other and "Tukey" not in other

