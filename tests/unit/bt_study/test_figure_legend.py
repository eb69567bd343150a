"""Study figures name every mark they use in a legend (mean star, median circle, box,
whiskers, outliers, and the brackets' stars where there are any)."""

from __future__ import annotations

from bt_study.figures import Bracket, Panel, box_figure


def test_the_box_figure_has_a_legend_for_every_mark() -> None:
    values = (("control", (1.0, 2.0, 3.0, 9.0)), ("robot", (2.0, 3.0, 4.0, 5.0)))
    plain = box_figure([Panel("distance", "m", values)]).svg.decode()
    marked = box_figure([Panel("distance", "m", values,
                               (Bracket("control", "robot", 0.01),))]).svg.decode()
    assert 'id="legend"' in plain
    for text in ("25th–75th percentile", "median", "mean", "whiskers (1.5 IQR)", "outlier"):
        assert f"<!-- {text} -->" in plain  # matplotlib draws text as paths, named
    assert "<!-- pair: * p&lt;.05 ** p&lt;.01 *** p&lt;.001 -->" in marked
    assert "p&lt;.05" not in plain
