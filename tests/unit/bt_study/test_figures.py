"""bt_study.figures: Fig. 9's conventions on the drawn artists, and byte-stable SVG and PNG."""

from __future__ import annotations

import os
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

from bt_study.errors import StudyError
from bt_study.figures import (
    Bracket,
    Panel,
    box_figure,
    box_plot,
    panel,
    significant_brackets,
    stars,
)
from bt_study.stats import analyse

PHASES = ("control", "M-BT", "S-BT")
ROOT = Path(__file__).resolve().parents[3]


def distances(seed: int = 1) -> dict[str, list[float]]:
    rng = np.random.default_rng(seed)
    child = rng.normal(0.0, 0.3, 11)
    out = {c: list(m + child + rng.normal(0.0, 0.25, 11))
           for c, m in zip(PHASES, (2.2, 1.5, 1.4))}
    out["control"][4] = 4.8  # an outlier beyond 1.5 IQR
    return out


def fig9_panels() -> list[Panel]:
    rng = np.random.default_rng(2)
    walk = {c: list(rng.normal(30.0, 8.0, 11)) for c in PHASES}
    d = distances()
    return [panel("Child-robot distance", "distance (m)", d,
                  brackets=significant_brackets(analyse(d))),
            panel("Ambulatory movement", "movement (m)", walk,
                  brackets=significant_brackets(analyse(walk)))]


def lines(ax: object, gid: str) -> list[object]:
    return [line for line in ax.lines if (line.get_gid() or "").startswith(gid)]  # type: ignore[attr-defined]


def test_boxes_follow_fig9() -> None:
    data = distances()
    fig = box_plot([panel("distance", "m", data, brackets=[Bracket("control", "S-BT", 0.0004),
                                                            Bracket("control", "M-BT", 0.02)])])
    ax = fig.axes[0]
    for i, c in enumerate(PHASES, start=1):
        x = np.array(data[c])
        q1, median, q3 = np.percentile(x, [25, 50, 75])
        iqr = q3 - q1
        box = lines(ax, f"panel1-box-{i}")[0]
        assert min(box.get_ydata()) == pytest.approx(q1)
        assert max(box.get_ydata()) == pytest.approx(q3)
        assert lines(ax, f"panel1-median-{i}")[0].get_ydata()[0] == pytest.approx(median)
        mean = lines(ax, f"panel1-mean-{i}")[0]
        assert mean.get_ydata()[0] == pytest.approx(x.mean())
        assert mean.get_marker() == (6, 2, 0)  # an asterisk
        inside = x[(x >= q1 - 1.5 * iqr) & (x <= q3 + 1.5 * iqr)]
        ends = sorted(line.get_ydata()[1] for line in lines(ax, f"panel1-whisker-{i}"))
        assert ends == pytest.approx([inside.min(), inside.max()])
        flier = lines(ax, f"panel1-flier-{i}")[0]
        assert flier.get_marker() == "+"
        assert sorted(flier.get_ydata()) == pytest.approx(sorted(set(x) - set(inside)))
    circles = lines(ax, "panel1-median-markers")[0]
    assert circles.get_marker() == "o"
    assert list(circles.get_ydata()) == pytest.approx([np.median(data[c]) for c in PHASES])
    assert len(lines(ax, "panel1-flier-1")[0].get_ydata()) >= 1  # the planted outlier
    assert len(lines(ax, "panel1-bracket-")) == 2
    assert sorted(t.get_text() for t in ax.texts) == ["*", "***"]
    top = max(max(line.get_ydata()) for line in lines(ax, "panel1-bracket-"))
    assert ax.get_ylim()[1] > top > max(max(v) for v in data.values())


def test_brackets_only_after_a_significant_anova() -> None:
    significant = analyse(distances())
    assert significant.anova.significant()
    marked = significant_brackets(significant)
    assert {(b.a, b.b) for b in marked} >= {("control", "M-BT"), ("control", "S-BT")}
    assert all(b.p < 0.05 for b in marked)
    rng = np.random.default_rng(0)
    noise = analyse({c: list(rng.normal(size=11)) for c in PHASES})
    assert not noise.anova.significant()
    assert significant_brackets(noise) == ()


def test_stars() -> None:
    assert [stars(p) for p in (0.0001, 0.001, 0.005, 0.049, 0.05, 0.5)] == \
        ["***", "**", "**", "*", "", ""]


def test_several_panels_in_one_figure_and_both_formats() -> None:
    rendered = box_figure(fig9_panels() * 2, columns=2, size=(3.0, 2.5), dpi=100)
    assert rendered.png.startswith(b"\x89PNG\r\n\x1a\n")
    width, height = (int.from_bytes(rendered.png[16:20], "big"),
                     int.from_bytes(rendered.png[20:24], "big"))
    assert (width, height) == (600, 500)
    root = ET.fromstring(rendered.svg)
    assert root.tag.endswith("svg")
    ids = {e.get("id") for e in root.iter()}
    assert {"panel1-box-1", "panel2-mean-3", "panel4-flier-1", "panel3-median-markers"} <= ids
    named = [i for i in (e.get("id") for e in root.iter()) if i and i.startswith("panel")]
    assert len(named) == len(set(named))
    assert b"Matplotlib v" not in rendered.svg and b"<dc:date>" not in rendered.svg
    assert len(box_plot(fig9_panels() * 2, columns=3).axes) == 4


def test_same_input_same_bytes() -> None:
    a, b = box_figure(fig9_panels()), box_figure(fig9_panels())
    assert a.svg == b.svg and a.png == b.png
    other = fig9_panels()
    other[1] = panel("Ambulatory movement", "movement (m)", distances(3))
    c = box_figure(other)
    assert c.svg != a.svg and c.png != a.png


SCRIPT = """
import hashlib
from bt_study.figures import Bracket, box_figure, panel
data = {"control": [2.1, 2.5, 1.9, 4.8, 2.2], "M-BT": [1.4, 1.6, 1.2, 1.5, 1.9],
        "S-BT": [1.3, 1.5, 1.6, 1.1, 1.2]}
r = box_figure([panel("distance", "m", data, brackets=[Bracket("control", "S-BT", 0.004)])])
print(hashlib.sha256(r.svg).hexdigest(), hashlib.sha256(r.png).hexdigest())
"""


def test_same_bytes_in_fresh_processes_with_other_hash_seeds() -> None:
    digests = set()
    for seed in ("1", "12345"):
        env = dict(os.environ, PYTHONHASHSEED=seed, MPLBACKEND="svg")
        out = subprocess.run([sys.executable, "-c", SCRIPT], capture_output=True, text=True,
                             env=env, cwd=ROOT, check=True)
        digests.add(out.stdout.strip())
    assert len(digests) == 1




@pytest.mark.parametrize(("panels", "message"), [
    ([], "at least one panel"),
    ([Panel("x", "y", ())], "no conditions"),
    ([Panel("x", "y", (("a", ()),))], "no values for a"),
    ([Panel("x", "y", (("a", (1.0, float("nan"))),))], "not finite"),
    ([Panel("x", "y", (("a", (1.0,)),), (Bracket("a", "b", 0.01),))], "bracket a–b"),
])
def test_bad_panels_are_clear_errors(panels: list[Panel], message: str) -> None:
    with pytest.raises(StudyError, match=message):
        box_figure(panels)


def test_panel_needs_its_conditions() -> None:
    with pytest.raises(StudyError, match="no data for S-BT"):
        panel("x", "y", {"control": [1.0]}, conditions=("control", "S-BT"))
