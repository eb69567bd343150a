"""The GoBot run's picture: the play space from above, both paths, and the timeline."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from bt_runtime.mocks.gobot import simulate_gobot
from bt_runtime.mocks.gobot_config import load_world
from bt_runtime.mocks.gobot_log import PALETTE, log_json, run_svg
from bt_runtime.mocks.gobot_population import sample_child
from bt_runtime.mocks.table import read_states
from bt_runtime.spec import from_xml

ROOT = Path(__file__).resolve().parents[3]
WORLD = load_world()
SVG = "{http://www.w3.org/2000/svg}"


def mbt_run(seed: int = 2, seconds: float = 30.0):  # type: ignore[no-untyped-def]
    tree = from_xml((ROOT / "domains/gobot_manual.xml").read_text())
    rng = np.random.default_rng(seed)
    return simulate_gobot(tree, WORLD, sample_child(WORLD, rng), rng, seconds=seconds)


def test_the_picture_shows_floor_toys_both_paths_and_the_timeline() -> None:
    run = mbt_run()
    text = run_svg(run, "M-BT", {"B": "(bubbles)"})
    root = ET.fromstring(text)
    lines = root.findall(f".//{SVG}polyline")
    assert any('stroke-dasharray' in line.attrib for line in lines)  # the child
    assert any('stroke-dasharray' not in line.attrib for line in lines)  # the robot
    ran = {a for s in run.steps for a in s.actions}
    colours = {line.attrib["stroke"] for line in lines}
    assert colours <= {PALETTE[a] for a in ran} | {"#9e9e9e"} and len(colours) >= 2
    texts = [t.text for t in root.iter(f"{SVG}text")]
    assert "M-BT" in texts and "robot" in texts and "child" in texts
    assert all(toy.name in texts for toy in WORLD.space.toys)
    assert "tree" in texts  # the timeline's status row, nested below the floor
    assert root.findall(f"{SVG}svg")
    if "(bubbles)" in ran:
        assert "B" in texts  # the legend uses the paper's abbreviation


def test_the_picture_and_the_log_are_byte_identical_for_the_same_seed() -> None:
    assert run_svg(mbt_run(7)) == run_svg(mbt_run(7))
    assert log_json(mbt_run(7)) == log_json(mbt_run(7))


def test_the_table_mock_replays_the_log() -> None:
    run = mbt_run(seconds=3.0)
    states = read_states(log_json(run))
    assert states == [s.true_atoms for s in run.steps]
