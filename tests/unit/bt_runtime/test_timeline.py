"""Timelines that fit a page: a window of a run, and long runs in columns of ticks."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

import cli
from bt_runtime.engine import RUNNING, SUCCESS, TickRecord
from bt_runtime.spec import TreeError
from bt_runtime.timeline import MAX_WIDTH, timeline
from bt_runtime.world import Step


def run(seconds: float, hz: float = 10.0) -> list[Step]:
    """A run of a world where (near) flickers every 3 s and an action runs while it holds."""
    steps = []
    for tick in range(int(seconds * hz)):
        time = tick / hz
        near = int(time // 3) % 2 == 0
        status = RUNNING if near else SUCCESS
        steps.append(Step(tick, time, ("(near)",) if near else (), ("(wave)",) if near else (),
                          status, TickRecord(tick, time, status, ())))
    return steps


def width(svg: str) -> float:
    return float(ET.fromstring(svg).get("width", "0"))


def test_a_short_run_keeps_a_column_per_tick() -> None:
    svg = timeline(run(20))
    assert svg.count("<title>tick ") >= 200  # the tree's row: every tick its own cell
    assert "each column" not in svg and width(svg) <= MAX_WIDTH


def test_an_hour_fits_a_page_and_stays_small() -> None:
    svg = timeline(run(3600), "an hour")
    assert width(svg) <= MAX_WIDTH
    assert len(svg) < 400_000  # 36,000 ticks: a rectangle per change, not per tick
    assert "each column: 38 ticks" in svg


def test_a_window_draws_part_of_a_run() -> None:
    svg = timeline(run(3600), start=60, end=90)
    assert "60.0 s" in svg and "3599" not in svg
    assert width(svg) <= MAX_WIDTH
    with pytest.raises(TreeError, match="no tick between 5000 s and 6000 s"):
        timeline(run(10), start=5000, end=6000)


def test_the_nao_prompting_session_timeline_is_under_2_mb(tmp_path: Path) -> None:
    root = Path(__file__).resolve().parents[3]
    out = tmp_path / "session.svg"
    assert cli.main(["simulate", "nao-prompting", str(root / "docs" / "nao_prompting.xml"),
                     "--svg", str(out)]) == 0
    assert out.stat().st_size < 2_000_000
    assert width(out.read_text()) <= MAX_WIDTH
