"""The GoBot world: caps, the LIDAR stop, walls, sensing as the paper defines it, seeds,
both of the paper's trees, halts, label maps, and the child's blindness to the tree."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from bt_runtime.engine import LoadError
from bt_runtime.labels import rename_leaves
from bt_runtime.mocks.gobot import GobotRun, GobotWorld, simulate_gobot
from bt_runtime.mocks.gobot_config import World, load_world
from bt_runtime.mocks.gobot_log import log_json
from bt_runtime.mocks.gobot_population import Child, sample_child
from bt_runtime.spec import Tree, from_xml
from bt_runtime.world import bind
from bt_runtime.world import simulate as run_in

ROOT = Path(__file__).resolve().parents[3]
WORLD = load_world()
TREES = {name: from_xml((ROOT / path).read_text(), path) for name, path in (
    ("M-BT", "domains/gobot_manual.xml"), ("S-BT", "docs/gobot.xml"),
    ("LIDAR", "domains/gobot_lidar.xml"))}
ZONES = ("(infant-robot-distance direct-social-interaction)",
         "(infant-robot-distance social-interaction)", "(infant-robot-distance solitary-play)")
TOWARD, AWAY, STILL = ("(infant-activity moving-toward)", "(infant-activity moving-away)",
                       "(infant-activity stationary)")
LABELS = {line.split(None, 1)[0]: line.split(None, 1)[1].strip()
          for line in (ROOT / "domains/labels/gobot.txt").read_text().splitlines()
          if line.strip() and not line.startswith(";")}
SETTINGS = settings(max_examples=15, deadline=None,
                    suppress_health_check=[HealthCheck.too_slow])


def tree_of(body: str, models: str) -> Tree:
    return from_xml(f'<root BTCPP_format="4" main_tree_to_execute="T"><BehaviorTree ID="T">'
                    f'{body}</BehaviorTree><TreeNodesModel>{models}</TreeNodesModel></root>')


def one_action(action: str) -> Tree:
    tag = "".join(part.capitalize() for part in action.split("-"))
    return tree_of(f'<{tag} name="({action})"/>', f'<Action ID="{tag}"/>')


def simulate(tree: Tree | None, seed: int, seconds: float = 60.0, world: World = WORLD,
             child: Child | None = None) -> GobotRun:
    rng = np.random.default_rng(seed)
    kid = child or sample_child(world, rng)
    return simulate_gobot(tree, world, kid, rng, seconds=seconds)


def poses(result: GobotRun, body: str) -> list[tuple[float, float]]:
    return [(s.state[body]["x"], s.state[body]["y"]) for s in result.steps]  # type: ignore


trees = st.sampled_from(sorted(TREES) + ["follow", "keep-away", "follow-sounds"])


def pick(name: str) -> Tree:
    return TREES.get(name) or one_action(name)


# ---------------------------------------------------------------- physics


@SETTINGS
@given(seed=st.integers(0, 2**32 - 1), name=trees)
def test_speeds_and_turn_rates_stay_within_the_kobukis_caps(seed: int, name: str) -> None:
    result = simulate(pick(name), seed)
    period, robot = 1 / result.hz, WORLD.robot
    for a, b in zip(result.steps, result.steps[1:]):
        ra, rb = a.state["robot"], b.state["robot"]  # type: ignore[index]
        speed = math.hypot(rb["x"] - ra["x"], rb["y"] - ra["y"]) / period
        turn = abs(math.remainder(rb["theta"] - ra["theta"], 2 * math.pi)) / period
        assert speed <= robot.max_linear + 1e-4
        assert turn <= math.radians(robot.max_angular) + 1e-4
        ca, cb = a.state["child"], b.state["child"]  # type: ignore[index]
        assert math.hypot(cb["x"] - ca["x"], cb["y"] - ca["y"]) / period <= \
            WORLD.population.speed_max + 1e-4


def gaps(world: World, rx: float, ry: float, cx: float, cy: float
         ) -> list[tuple[float, float, float]]:
    """(gap, direction) from the robot's body to walls, toys and the child, computed here
    afresh rather than with the world's own geometry."""
    r, w, h = world.robot.radius, world.space.width, world.space.height
    out = [(rx - r, -1.0, 0.0), (w - rx - r, 1.0, 0.0), (ry - r, 0.0, -1.0),
           (h - ry - r, 0.0, 1.0)]
    for toy in world.space.toys:
        x0, y0, x1, y1 = toy.box
        nx, ny = min(max(rx, x0), x1), min(max(ry, y0), y1)
        d = math.hypot(nx - rx, ny - ry)
        out.append((d - r, (nx - rx) / d, (ny - ry) / d))
    d = math.hypot(cx - rx, cy - ry)
    out.append((d - r - world.population.radius, (cx - rx) / d, (cy - ry) / d))
    return out


def lidar_violations(result: GobotRun) -> tuple[int, int]:
    """(ticks that drove toward something closer than the stop distance, ticks that had
    something that close while a drive was asked for)."""
    world, bad, tested = result.world, 0, 0
    for a, b in zip(result.steps, result.steps[1:]):
        ra, rb, c = a.state["robot"], b.state["robot"], a.state["child"]  # type: ignore
        dx, dy = rb["x"] - ra["x"], rb["y"] - ra["y"]
        close = [g for g in gaps(world, ra["x"], ra["y"], c["x"], c["y"])
                 if g[0] < world.lidar.stop_distance]
        if close and a.state["drive"]:  # type: ignore[index]
            tested += 1
        if any(dx * ux + dy * uy > 1e-5 for _, ux, uy in close):
            bad += 1
    return bad, tested


@SETTINGS
@given(seed=st.integers(0, 2**32 - 1), name=trees)
def test_the_lidar_stop_holds_in_every_tick(seed: int, name: str) -> None:
    assert lidar_violations(simulate(pick(name), seed))[0] == 0


def test_the_lidar_stop_is_what_keeps_a_close_follower_off_the_child() -> None:
    # Follow would drive to 0.2 m of the child's centre, well inside the stop band: the
    # LIDAR must stop it at 0.15 m, every time.
    close = load_world("[robot]\nfollow_standoff = 0.2\n")
    tested = 0
    for seed in range(3):
        result = simulate(one_action("follow"), seed, 60.0, close)
        bad, seen = lidar_violations(result)
        assert bad == 0
        tested += seen
    assert tested > 50  # the stop was exercised, not just never needed


@SETTINGS
@given(seed=st.integers(0, 2**32 - 1), name=trees)
def test_nobody_leaves_the_play_space_or_walks_through_anything(seed: int, name: str) -> None:
    result = simulate(pick(name), seed)
    world = result.world
    w, h = world.space.width, world.space.height
    for step in result.steps:
        for body, radius in (("robot", world.robot.radius), ("child", world.population.radius)):
            p = step.state[body]  # type: ignore[index]
            assert radius - 1e-6 <= p["x"] <= w - radius + 1e-6
            assert radius - 1e-6 <= p["y"] <= h - radius + 1e-6
            for toy in world.space.toys:
                x0, y0, x1, y1 = toy.box
                nx, ny = min(max(p["x"], x0), x1), min(max(p["y"], y0), y1)
                assert math.hypot(nx - p["x"], ny - p["y"]) >= radius - 1e-6
        r, c = step.state["robot"], step.state["child"]  # type: ignore[index]
        assert math.hypot(r["x"] - c["x"], r["y"] - c["y"]) >= \
            world.robot.radius + world.population.radius - 1e-6


# ---------------------------------------------------------------- sensing


@SETTINGS
@given(seed=st.integers(0, 2**32 - 1), name=trees)
def test_atoms_recomputed_from_the_logged_centroids_agree(seed: int, name: str) -> None:
    result = simulate(pick(name), seed)
    sensing = result.world.sensing
    before = None
    seen = set()
    for step in result.steps:
        tracked = step.state["tracked"]  # type: ignore[index]
        (rx, ry), (cx, cy) = tracked["robot"], tracked["child"]
        d = math.hypot(cx - rx, cy - ry)
        zone = ZONES[0] if d < sensing.dsi else ZONES[2] if d > sensing.sp else ZONES[1]
        if before is None:
            motion = STILL
        else:
            mx, my = cx - before[0], cy - before[1]
            if math.hypot(mx, my) < sensing.motion_floor:
                motion = STILL
            else:
                motion = TOWARD if mx * (rx - before[0]) + my * (ry - before[1]) > 0 else AWAY
        assert set(step.true_atoms) - {"(obstacle-ahead)"} == {zone, motion}
        seen.add(motion)
        before = (cx, cy)
    assert STILL in seen and len(seen) >= 2


def test_tracking_is_noisy_but_close() -> None:
    result = simulate(None, 3, 60.0)
    errors = [math.hypot(s.state["tracked"]["child"][0] - s.state["child"]["x"],  # type: ignore
                         s.state["tracked"]["child"][1] - s.state["child"]["y"])  # type: ignore
              for s in result.steps]
    assert 0.002 < float(np.mean(errors)) < 0.01  # 5 mm per axis: a Rayleigh mean of 6 mm


# ---------------------------------------------------------------- seeds


def test_the_same_seed_gives_a_byte_identical_log() -> None:
    for name in ("M-BT", "S-BT"):
        a = log_json(simulate(TREES[name], 11, 20.0), {"seed": 11})
        b = log_json(simulate(TREES[name], 11, 20.0), {"seed": 11})
        assert a == b
        assert a != log_json(simulate(TREES[name], 12, 20.0), {"seed": 11})


@SETTINGS
@given(a=st.integers(0, 2**32 - 1), b=st.integers(0, 2**32 - 1))
def test_different_seeds_give_different_children(a: int, b: int) -> None:
    if a != b:
        assert sample_child(WORLD, np.random.default_rng(a)) != \
            sample_child(WORLD, np.random.default_rng(b))


# ---------------------------------------------------------------- trees


MBT = {  # GoBot paper Fig. 3 / domains/gobot_manual.xml: (zone, activity) → action
    (ZONES[0], STILL): "(keep-away-bubbles)", (ZONES[0], AWAY): "(sounds)",
    (ZONES[0], TOWARD): "(lights)", (ZONES[1], STILL): "(bubbles)",
    (ZONES[1], AWAY): "(follow-sounds)", (ZONES[1], TOWARD): "(bubbles-lights-sounds)",
    (ZONES[2], STILL): "(follow)", (ZONES[2], AWAY): "(follow-sounds)",
    (ZONES[2], TOWARD): "(bubbles-lights-sounds)",
}


def sbt(zone: str, motion: str) -> str:
    """GoBot paper Fig. 4 / docs/gobot.xml."""
    if motion != AWAY and zone != ZONES[2]:
        return "(keep-away-bubbles)"
    if zone == ZONES[0]:
        return "(sounds)"
    return "(bubbles-lights-sounds)" if motion == TOWARD else "(follow-sounds)"


@pytest.mark.parametrize("name", ["M-BT", "S-BT"])
def test_both_trees_run_unchanged_and_decide_as_drawn(name: str) -> None:
    result = simulate(TREES[name], 5, 120.0)
    decided = set()
    for previous, step in zip((None,) + result.steps, result.steps):
        if previous is None or previous.status.value == "SUCCESS":  # a fresh decision
            zone = next(a for a in step.true_atoms if a in ZONES)
            motion = next(a for a in step.true_atoms if a in (TOWARD, AWAY, STILL))
            want = MBT[zone, motion] if name == "M-BT" else sbt(zone, motion)
            assert step.actions == (want,)
            decided.add(want)
    assert len(decided) >= 3


def test_abbreviated_leaves_bind_through_a_label_map() -> None:
    tree = tree_of('<Fallback><Sequence><SI/><F_S name="F+S"/></Sequence><B/></Fallback>',
                   '<Condition ID="SI"/><Action ID="F_S"/><Action ID="B"/>')
    result = simulate_gobot(rename_leaves(tree, LABELS), WORLD,
                            sample_child(WORLD, np.random.default_rng(1)),
                            np.random.default_rng(1), seconds=20.0)
    ran = {a for s in result.steps for a in s.actions}
    assert ran <= {"(follow-sounds)", "(bubbles)"} and ran
    assert any("sounds" in s.state["cues"] for s in result.steps  # type: ignore[operator]
               if s.actions == ("(follow-sounds)",))
    with pytest.raises(LoadError, match=r"a Condition leaf 'SI' is not registered by this "
                                        r"world: it binds the conditions \(infant-robot"):
        bind(tree, GobotWorld(WORLD, sample_child(WORLD, np.random.default_rng(1)),
                              np.random.default_rng(1)).registration())


def test_a_leaf_of_the_wrong_kind_is_a_located_error() -> None:
    tree = from_xml('<root BTCPP_format="4" main_tree_to_execute="T">\n'
                    '<BehaviorTree ID="T">\n<Bubbles name="(infant-activity stationary)"/>\n'
                    '</BehaviorTree><TreeNodesModel><Action ID="Bubbles"/></TreeNodesModel>'
                    '</root>', "t.xml")
    world = GobotWorld(WORLD, sample_child(WORLD, np.random.default_rng(1)),
                       np.random.default_rng(1), path="t.xml")
    with pytest.raises(LoadError, match=r"^t.xml:3: error: leaf 'Bubbles' \('\(infant-activity "
                                        r"stationary\)'\) is declared an Action in the tree's "
                                        r"TreeNodesModel, but the world binds \(infant-activity "
                                        r"stationary\) as a Condition"):
        bind(tree, world.registration(), "t.xml")


def test_a_halted_cue_stops_at_once() -> None:
    # Bubbles only while the child stands still: the reactive sequence halts them the
    # tick it moves, and the world must see the halt that same tick.
    tree = tree_of('<ReactiveSequence><Still name="(infant-activity stationary)"/>'
                   '<Bubbles name="(bubbles)"/></ReactiveSequence>',
                   '<Condition ID="Still"/><Action ID="Bubbles"/>')
    halts = 0
    for seed in range(3):
        result = simulate(tree, seed, 60.0)
        for previous, step in zip(result.steps, result.steps[1:]):
            was_on = "bubbles" in previous.state["cues"]  # type: ignore[operator]
            if was_on and STILL not in step.true_atoms:
                assert step.state["cues"] == []  # type: ignore[index]
                assert any(status is None for _, status in step.record.events)
                halts += 1
    assert halts > 3


def test_an_action_runs_its_duration_then_succeeds() -> None:
    child = sample_child(WORLD, np.random.default_rng(2))
    world = GobotWorld(WORLD, child, np.random.default_rng(2), seconds=10.0)
    steps, _ = run_in(one_action("bubbles"), world)
    statuses = [str(s.status) for s in steps[:41]]
    assert statuses == ["RUNNING"] * 39 + ["SUCCESS", "RUNNING"]  # 4 s at 10 Hz
    assert all(s.state["cues"] == ["bubbles"] for s in steps)  # type: ignore[index]


def test_the_inactive_robot_does_nothing_and_the_child_cannot_tell_a_null_tree() -> None:
    idle = simulate(None, 9, 30.0)
    robot = poses(idle, "robot")
    assert len(set(robot)) == 1
    assert all(s.state["cues"] == [] and s.actions == () for s in idle.steps)  # type: ignore
    # A tree that does nothing is, to the child, the same as no tree.
    null = simulate(tree_of("<AlwaysSuccess/>", ""), 9, 30.0)
    assert poses(null, "child") == poses(idle, "child")


def test_the_child_reacts_to_what_the_robot_does_not_to_the_tree() -> None:
    # The S-BT and the same policy written another way (other model
    # IDs and names through a label map) drive the robot alike, so the child moves alike.
    other = tree_of(
        '<Fallback><Sequence><Inverter><MA name="MA"/></Inverter><Inverter><SP name="SP"/>'
        '</Inverter><KAB name="KA+B"/></Sequence><Sequence><DSI name="DSI"/><Snd name="Sounds"/>'
        '</Sequence><Sequence><MT name="MT"/><BLS name="B+L+S"/></Sequence><FS name="F+S"/>'
        '</Fallback>', "".join(f'<Condition ID="{c}"/>' for c in ("MA", "SP", "DSI", "MT"))
        + "".join(f'<Action ID="{a}"/>' for a in ("KAB", "Snd", "BLS", "FS")))
    rng_a, rng_b = np.random.default_rng(4), np.random.default_rng(4)
    child = sample_child(WORLD, np.random.default_rng(40))
    a = simulate_gobot(TREES["S-BT"], WORLD, child, rng_a, seconds=60.0)
    b = simulate_gobot(rename_leaves(other, LABELS), WORLD, child, rng_b, seconds=60.0)
    assert poses(a, "child") == poses(b, "child")
    assert [s.state["cues"] for s in a.steps] == [s.state["cues"] for s in b.steps]  # type: ignore


def test_the_log_reads_back_as_json_with_its_header() -> None:
    result = simulate(TREES["M-BT"], 1, 5.0)
    data = json.loads(log_json(result, {"seed": 1, "tree": "domains/gobot_manual.xml"}))
    assert data["header"]["seed"] == 1 and data["header"]["ticks"] == 50
    assert data["header"]["params"]["robot"]["max_linear"] == 0.7
    assert set(data["header"]["child"]) >= {"age", "speed", "interest_bubbles"}
    first = data["steps"][0]
    assert set(first) >= {"tick", "time", "true_atoms", "actions", "status", "robot", "child"}
    assert set(first["robot"]) == {"x", "y", "theta"} and set(first["child"]) == {"x", "y"}
    assert [s["time"] for s in data["steps"][:3]] == [0.0, 0.1, 0.2]
