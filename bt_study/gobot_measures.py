"""The GoBot study's measures of one phase, computed as the paper computes them.

GoBot paper §4.4, "Overhead tracking data": from the overhead tracker's centroids, per
phase, the *mean child-robot Euclidean distance* and the child's *ambulatory movement*,
"summing the change in the bounding box centroids of the child between subsequent frames,
after excluding position changes smaller than 0.06 ft (0.02 m, likely to be noise), and
larger than 0.5 ft (0.15 m ...)".  Also the *steps* the child took (the paper counts ankle
movements from an ActiGraph, §4.4; the simulated child counts its steps) and the *time
near* the robot: seconds at social-interaction distance or closer (<= 1.83 m, §3.2).
`run_phase` runs one phase (a tree, or None for the inactive robot) and measures it.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from bt_runtime.mocks.gobot import Carry, GobotRun, simulate_gobot
from bt_runtime.mocks.gobot_config import World
from bt_runtime.mocks.gobot_population import Child
from bt_runtime.spec import Tree

Point = tuple[float, float]


@dataclass(frozen=True, slots=True)
class PhaseMeasures:
    mean_distance: float  # m
    ambulatory: float  # m
    steps: int
    time_near: float  # s

    def as_json(self) -> dict[str, float | int]:
        return {"mean_distance": round(self.mean_distance, 6),
                "ambulatory": round(self.ambulatory, 6), "steps": self.steps,
                "time_near": round(self.time_near, 6)}


@dataclass(frozen=True, slots=True)
class Phase:
    run: GobotRun
    measures: PhaseMeasures


def ambulatory(child: Sequence[Point], low: float = 0.02, high: float = 0.15) -> float:
    """The sum of frame-to-frame centroid changes within [low, high] metres."""
    total = 0.0
    for (x0, y0), (x1, y1) in zip(child, child[1:]):
        change = math.hypot(x1 - x0, y1 - y0)
        if low <= change <= high:
            total += change
    return total


def phase_measures(child: Sequence[Point], robot: Sequence[Point], steps: int,
                   frame_period: float, *, low: float = 0.02, high: float = 0.15,
                   near: float = 1.83) -> PhaseMeasures:
    """The measures from the tracker's frames (child and robot centroids, one per frame)."""
    if len(child) != len(robot) or not child:
        raise ValueError("one child and one robot centroid per frame, at least one frame")
    c, r = np.asarray(child, dtype=float), np.asarray(robot, dtype=float)
    distance = np.hypot(c[:, 0] - r[:, 0], c[:, 1] - r[:, 1])
    return PhaseMeasures(float(distance.mean()), ambulatory(child, low, high), steps,
                         float(np.count_nonzero(distance <= near)) * frame_period)


def frames(run: GobotRun) -> tuple[list[Point], list[Point]]:
    """The tracker's frames of a run, each once: (child centroids, robot centroids)."""
    child: list[Point] = []
    robot: list[Point] = []
    last = -1
    for step in run.steps:
        tracked = (step.state or {}).get("tracked")
        if isinstance(tracked, dict) and tracked["frame"] != last:
            last = tracked["frame"]
            cx, cy = tracked["child"]
            rx, ry = tracked["robot"]
            child.append((float(cx), float(cy)))
            robot.append((float(rx), float(ry)))
    return child, robot


def measure(run: GobotRun) -> PhaseMeasures:
    """The paper's measures of a run."""
    child, robot = frames(run)
    world = run.world
    return phase_measures(child, robot, run.steps_walked, 1.0 / world.tracking.hz,
                          low=world.measures.min_change, high=world.measures.max_change,
                          near=world.sensing.sp)


def run_phase(tree: Tree | None, world: World, child: Child, rng: np.random.Generator,
              seconds: float = 300.0, hz: float = 10.0, *,
              path: str = "",
              carry: Carry | None = None) -> Phase:
    """Run one phase (`tree` None: the robot present and inactive) and measure it; from
    where the previous phase of the session left robot and child, if `carry` says."""
    run = simulate_gobot(tree, world, child, rng, seconds=seconds, hz=hz, path=path,
                         carry=carry)
    return Phase(run, measure(run))
