"""The GoBot world: a TurtleBot2 with bubbles, lights and sounds, a child, toys, walls.

The world the GoBot paper's trees ran in (GoBot paper §3.1-§3.2), as a mock the engine
ticks a tree in (`btsynth simulate gobot TREE`).  Continuous state lives here; each
tick of the engine's clock runs these named steps, in this order:

1. **LIDAR scan** (RPLIDAR-A1, 10 Hz): gaps from the robot's body to walls, toys, the child.
2. **Actuation**: the running actions' drive command → capped at the Kobuki's published
   linear and angular speeds → the LIDAR stop (no drive toward anything closer than
   0.15 m) → unicycle integration (midpoint heading).
3. **The child** perceives the robot (where it is, how it drove, which cues are on) and
   plays (`gobot_child`).
4. **Tracking** (OverTrack-like, 10 Hz): both centroids, with Gaussian noise, to the mm.
5. **Sensing**: the atoms of `domains/gobot.ppddl` from the tracked centroids, exactly as
   the paper defines them: the zone from the centroid distance (DSI < 0.91 m <= SI <=
   1.83 m < SP), the child's activity from its frame-to-frame change (under 0.02 m:
   stationary; else toward the robot when the change has a positive component along the
   line from the child's previous centroid to the robot's, away otherwise).

The LIDAR and the tracker sample at their own rates (10 Hz), at most once per tick, and hold
their last reading in between.  Parameters: `gobot_config` (the world, from
`gobot_world.toml`), `gobot_population` (the children); the child: `gobot_child`.

A run can start where another ended (`carry`, a `Carry`): the robot's pose, the child's
position and its habituation to each cue, so that a study's phases run back to back in one
session as the paper's did (GoBot paper §4.2); without one the robot starts at
`[robot] start` and the child at a free spot in solitary-play distance.

Actions are stateful: RUNNING for their duration, then SUCCESS, so the tree decides again;
a halt stops a cue or a drive at once.  Movement actions drive relative to the tracked
child (follow: toward it, to a standoff; keep-away: away from it, off walls and toys);
bubbles, lights and sounds are cues the child sees.  A drive command lasts one tick (the
base stops without a fresh one); a cue stays on while its action is RUNNING.  Leaves bind
by their `name` (the PPDDL form), else their model ID, through an optional label map
(abbreviation → PPDDL form), so the paper's M-BT and the compiled S-BT both run unchanged.
Not the paper's: `(infant-walking)`, the child's tracked centroid moved more than
`sensing.motion_floor` per frame on average over the last `sensing.walk_window` seconds (a
walking bout), sensed with `sensing.walking = true` or for a tree that reads it
(domains/gobot_variant.ppddl's state); and `(robot-last-action NAME)`, the last of the
paper's actions that ended before this tick (what the robot knows of what it did), with
`sensing.last_action = true` or for a tree that reads it.
The LIDAR baseline (domains/gobot_lidar.xml) uses the world's three extra leaves:
`(obstacle-ahead)` (something within 0.45 m inside ±45° of the heading), `(drive-forward)`
and `(turn-away)` (turn in place, away from the nearest thing ahead).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from bt_runtime.engine import RUNNING, SUCCESS, Leaf, LoadError, Status
from bt_runtime.mocks.gobot_child import ChildModel
from bt_runtime.mocks.gobot_config import STIMULI, World
from bt_runtime.mocks.gobot_population import Child
from bt_runtime.mocks.gobot_space import Draws, Floor, Gap, circle_gap, wrap
from bt_runtime.spec import Tree
from bt_runtime.world import MAX_KEPT_STEPS, Registration, Step, idle, planned_ticks, simulate
from bt_runtime.world import World as WorldProtocol

ZONES = ("(infant-robot-distance direct-social-interaction)",
         "(infant-robot-distance social-interaction)", "(infant-robot-distance solitary-play)")
MOTIONS = ("(infant-activity moving-toward)", "(infant-activity moving-away)",
           "(infant-activity stationary)")
DSI, SI, SP = 0, 1, 2
TOWARD, AWAY, STILL = 0, 1, 2
OBSTACLE_AHEAD = "(obstacle-ahead)"
WALKING = "(infant-walking)"
PAPER_ACTIONS = ("follow", "keep-away", "bubbles", "lights", "sounds", "keep-away-bubbles",
                 "follow-sounds", "bubbles-lights-sounds")  # GoBot paper §3.2
LAST_ACTIONS = tuple(f"(robot-last-action {name})" for name in PAPER_ACTIONS)
CONDITIONS = ZONES + MOTIONS + (OBSTACLE_AHEAD, WALKING) + LAST_ACTIONS
FOLLOW, KEEP_AWAY, FORWARD, TURN = "follow", "keep-away", "forward", "turn"
# PPDDL action → (drive, which cues: bubbles, lights, sounds)
ACTIONS: dict[str, tuple[str | None, tuple[bool, bool, bool]]] = {  # name → Effect
    "follow": (FOLLOW, (False, False, False)),
    "keep-away": (KEEP_AWAY, (False, False, False)),
    "bubbles": (None, (True, False, False)),
    "lights": (None, (False, True, False)),
    "sounds": (None, (False, False, True)),
    "keep-away-bubbles": (KEEP_AWAY, (True, False, False)),
    "follow-sounds": (FOLLOW, (False, False, True)),
    "bubbles-lights-sounds": (None, (True, True, True)),
    "drive-forward": (FORWARD, (False, False, False)),
    "turn-away": (TURN, (False, False, False)),
}
Cues = tuple[bool, bool, bool]
Effect = tuple[str | None, Cues]  # an action's drive and cues


def zone_of(distance: float, dsi: float, sp: float) -> int:
    """DSI < dsi <= SI <= sp < SP (GoBot paper §3.2)."""
    return DSI if distance < dsi else (SP if distance > sp else SI)


def motion_of(before: tuple[float, float], now: tuple[float, float],
              robot: tuple[float, float], floor: float) -> int:
    """The child's activity from its previous and current centroids and the robot's."""
    dx, dy = now[0] - before[0], now[1] - before[1]
    if math.hypot(dx, dy) < floor:
        return STILL
    toward = dx * (robot[0] - before[0]) + dy * (robot[1] - before[1])
    return TOWARD if toward > 0 else AWAY


@dataclass(frozen=True, slots=True)
class Carry:
    """Where a run left the robot (x, y in m, heading in rad) and the child (x, y), and the
    child's habituation to bubbles, lights and sounds (0 = fresh, 1 = fully habituated):
    the state the next phase of the same session starts from."""

    robot: tuple[float, float, float]
    child: tuple[float, float]
    habituation: tuple[float, float, float]

    def as_json(self) -> dict[str, object]:
        return {"robot": [round(v, 6) for v in self.robot],
                "child": [round(v, 6) for v in self.child],
                "habituation": [round(v, 6) for v in self.habituation]}


class GobotWorld(WorldProtocol):
    """The GoBot world (`bt_runtime.world.World`): the room, the robot, the child."""

    def __init__(self, world: World, child: Child, rng: np.random.Generator, *,
                 seconds: float = 300.0, hz: float = 10.0, path: str = "",
                 carry: Carry | None = None, max_steps: int = MAX_KEPT_STEPS) -> None:
        if not seconds > 0 or not hz > 0:
            raise LoadError(f"a run needs a positive duration and rate, not {seconds} s at "
                            f"{hz} Hz", path)
        self.world, self.child, self.path = world, child, path
        try:
            ticks = planned_ticks(seconds, hz, "a GoBot run", max_steps)
        except LoadError as error:
            raise LoadError(error.message, path) from None
        self.hz, self.ticks = hz, ticks
        self.tick = 0
        self.floor = Floor(world)
        self.draws = Draws(rng)
        r = world.robot
        self.x, self.y, self.theta = carry.robot if carry is not None else r.start
        self._radius = r.radius
        self._vmax, self._wmax = r.max_linear, math.radians(r.max_angular)
        self.kid = ChildModel(child, world, self.floor, self.draws, (self.x, self.y),
                              at=carry.child if carry is not None else None,
                              habituation=carry.habituation if carry is not None else None)
        # actuators: leaf uid → [effect, ticks left] while RUNNING; what was ticked this tick
        self._running: dict[int, tuple[Effect, list[int]]] = {}
        self._now: dict[int, Effect] = {}
        self.cues: tuple[bool, bool, bool] = (False, False, False)
        self.drive: str | None = None
        self.v = self.w = 0.0
        self.stopped = False  # the LIDAR stopped a drive this tick
        self._turn_sign = 1.0
        # sensors
        self.scan: list[Gap] = []
        self._next_scan = self._next_frame = 0.0
        self.obstacle_ahead = False
        self.frame = -1
        self.tracked_robot = self.tracked_child = (0.0, 0.0)
        self._before: tuple[float, float] | None = None
        self.zone, self.motion = SP, STILL
        self._reads_lidar = False
        self._senses_walking = world.sensing.walking
        self.walking = False
        self._senses_last = world.sensing.last_action
        self.last_action: str | None = None  # the last paper action that ended
        # the tracked child's centroids of the last walk_window seconds (oldest first)
        self._walk_frames = max(1, round(world.sensing.walk_window * world.tracking.hz))
        self._trail: list[tuple[float, float]] = []
        self._effective = False
        self._atoms: tuple[str, ...] = ()
        self._scan_now()
        self._track_now()
        self._sense()

    # ---------------------------------------------------------------- the world protocol

    def registration(self) -> Registration:
        """The sensed atoms as conditions (the zones, the motions, the LIDAR's obstacle);
        the paper's eight actions and the baseline's two as actions."""
        registration = Registration()
        for form in CONDITIONS:
            registration.condition(form, self._check(form))
        for name in ACTIONS:
            self._bind(registration, name)
        return registration

    def bound(self, names: frozenset[str]) -> None:
        """A tree that reads `(obstacle-ahead)` gets the LIDAR's reading as an atom."""
        if OBSTACLE_AHEAD in names and not self._reads_lidar:
            self._reads_lidar = True
            self._scan_now()
            self._sense()
        if WALKING in names and not self._senses_walking:
            self._senses_walking = True
            self._sense()
        if names & set(LAST_ACTIONS):
            self._senses_last = True

    def observe(self) -> tuple[str, ...]:
        if self._senses_last and self.last_action is not None:
            return tuple(sorted(self._atoms + (f"(robot-last-action {self.last_action})",)))
        return self._atoms

    def carry(self) -> Carry:
        """Where the robot and the child are now, and the child's habituation."""
        h = self.kid.habituation
        return Carry((self.x, self.y, self.theta), (self.kid.x, self.kid.y), (h[0], h[1], h[2]))

    def state(self) -> dict[str, object]:
        """This tick's continuous state (before it moves on) and what acts on it."""
        self._effects()
        kid = self.kid
        return {
            "robot": {"x": round(self.x, 6), "y": round(self.y, 6),
                      "theta": round(self.theta, 6)},
            "child": {"x": round(kid.x, 6), "y": round(kid.y, 6)},
            "tracked": {"frame": self.frame, "robot": list(self.tracked_robot),
                        "child": list(self.tracked_child)},
            "cues": [s for s, on in zip(STIMULI, self.cues) if on],
            "drive": self.drive,
            "child_state": f"{kid.mode}:{kid.goal}",
            "steps_walked": kid.steps,
        }

    def advance(self, period: float) -> bool:
        """One tick: scan, actuate, the child, track, sense."""
        self._effects()
        now = self.tick * period
        if now + 1e-9 >= self._next_scan:
            self._scan_now()
            self._next_scan += 1.0 / self.world.lidar.hz
        x0, y0 = self.x, self.y
        self._actuate(period)
        self.kid.step(period, self.x, self.y, self.x - x0, self.y - y0, self.cues)
        self.tick += 1
        if self.tick * period + 1e-9 >= self._next_frame:
            self._track_now()
            self._sense()
        self._now.clear()
        self._effective = False
        return self.tick < self.ticks

    # ---------------------------------------------------------------- leaves

    def _check(self, form: str) -> Callable[[Leaf], bool]:
        if form in ZONES:
            zone = ZONES.index(form)
            return lambda leaf: self.zone == zone
        if form in MOTIONS:
            motion = MOTIONS.index(form)
            return lambda leaf: self.motion == motion
        if form == WALKING:
            return lambda leaf: self.walking
        if form in LAST_ACTIONS:
            name = PAPER_ACTIONS[LAST_ACTIONS.index(form)]
            return lambda leaf: self.last_action == name
        return lambda leaf: self.obstacle_ahead

    def _bind(self, registration: Registration, name: str) -> None:
        hz = self.hz
        durations = dict(self.world.durations)

        def start(leaf: Leaf) -> Status:
            effect = ACTIONS[name]
            ticks = max(1, round(durations[name] * hz))
            self._now[leaf.uid] = effect
            if ticks == 1:
                self._ended(name)
                return SUCCESS
            self._running[leaf.uid] = (effect, [ticks - 1])
            return RUNNING

        def running(leaf: Leaf) -> Status:
            effect, left = self._running[leaf.uid]
            self._now[leaf.uid] = effect
            left[0] -= 1
            if left[0] <= 0:
                del self._running[leaf.uid]
                self._ended(name)
                return SUCCESS
            return RUNNING

        def halted(leaf: Leaf) -> None:  # the world sees the halt: it stops at once
            was_running = self._running.pop(leaf.uid, None) is not None
            self._now.pop(leaf.uid, None)
            self._effective = False
            if was_running:
                self._ended(name)

        registration.action(f"({name})", start, running, halted)

    def _ended(self, name: str) -> None:
        """An action ended: the paper's become the robot's last action (the LIDAR
        baseline's drive and turn are not in the paper's model)."""
        if name in PAPER_ACTIONS:
            self.last_action = name

    def _effects(self) -> None:
        """The drive and cues of this tick: drives ticked now (the last one wins), cues of
        actions ticked now or still RUNNING."""
        if self._effective:
            return
        drive: str | None = None
        bubbles = lights = sounds = False
        for d, (b, li, s) in self._now.values():
            drive = d or drive
            bubbles, lights, sounds = bubbles or b, lights or li, sounds or s
        for (_, (b, li, s)), _ in self._running.values():
            bubbles, lights, sounds = bubbles or b, lights or li, sounds or s
        self.drive, self.cues = drive, (bubbles, lights, sounds)
        self._effective = True

    # ---------------------------------------------------------------- LIDAR and actuation

    def _scan_now(self) -> None:
        kid = self.kid
        scan = self.floor.gaps(self.x, self.y, self._radius)
        scan.append(circle_gap(self.x, self.y, self._radius, kid.x, kid.y, kid.radius))
        self.scan = scan  # walls, toys, then the child
        if self._reads_lidar:  # only the baseline's condition needs the cone
            lidar = self.world.lidar
            near = min(lidar.ahead_distance, lidar.range)
            cos_half = math.cos(math.radians(lidar.ahead_half_angle))
            hx, hy = math.cos(self.theta), math.sin(self.theta)
            self.obstacle_ahead = any(g < near and ux * hx + uy * hy >= cos_half
                                      for g, ux, uy in scan)

    def _command(self) -> tuple[float, float]:
        """(v, ω) the running drive asks for, from the robot's pose and the tracked child."""
        r = self.world.robot
        if self.drive is None:
            return 0.0, 0.0
        if self.drive == FORWARD:
            return r.wander_speed, 0.0
        if self.drive == TURN:
            nearest = min((g for g in self.scan if g[0] < self.world.lidar.ahead_distance),
                          default=None)
            if nearest is not None:
                cross = math.cos(self.theta) * nearest[2] - math.sin(self.theta) * nearest[1]
                self._turn_sign = -1.0 if cross > 0 else 1.0
            return 0.0, self._turn_sign * math.radians(r.turn_rate)
        cx, cy = self.tracked_child
        dx, dy = cx - self.x, cy - self.y
        d = math.hypot(dx, dy)
        if self.drive == FOLLOW:
            if d <= r.follow_standoff:
                return 0.0, 0.0
            return self._steer(math.atan2(dy, dx), r.follow_speed)
        if d >= r.keep_away_range or d == 0:
            return 0.0, 0.0
        ax, ay = -dx / d, -dy / d
        for g, ux, uy in self.scan[:-1]:  # walls and toys push it off
            if g < r.wall_margin:
                push = 1.5 * (r.wall_margin - g) / r.wall_margin
                ax, ay = ax - ux * push, ay - uy * push
        return self._steer(math.atan2(ay, ax), r.keep_away_speed)

    def _steer(self, heading: float, speed: float) -> tuple[float, float]:
        error = wrap(heading - self.theta)
        return speed * max(0.0, math.cos(error)), self.world.robot.turn_gain * error

    def _actuate(self, dt: float) -> None:
        v, w = self._command()
        v = max(-self._vmax, min(self._vmax, v))
        w = max(-self._wmax, min(self._wmax, w))
        mid = self.theta + w * dt / 2
        hx, hy = math.cos(mid), math.sin(mid)
        self.stopped = False
        if v:
            sign = 1.0 if v > 0 else -1.0
            stop = self.world.lidar.stop_distance
            for g, ux, uy in self.scan:
                if g < stop and sign * (hx * ux + hy * uy) > 0:
                    v, self.stopped = 0.0, True
                    break
        nx, ny = self.x + v * dt * hx, self.y + v * dt * hy
        if v and not self._clear(nx, ny):
            v, nx, ny = 0.0, self.x, self.y  # the bumper: never into anything
        self.x, self.y, self.theta = nx, ny, wrap(self.theta + w * dt)
        self.v, self.w = v, w

    def _clear(self, x: float, y: float) -> bool:
        kid = self.kid
        reach = self._radius + kid.radius
        return self.floor.free(x, y, self._radius) and \
            (x - kid.x) ** 2 + (y - kid.y) ** 2 >= reach * reach

    # ---------------------------------------------------------------- tracking and sensing

    def _track_now(self) -> None:
        sd, draws, kid = self.world.tracking.noise_sd, self.draws, self.kid
        self._next_frame += 1.0 / self.world.tracking.hz
        if self.frame >= 0:
            self._before = self.tracked_child
        self.frame += 1
        # OverTrack reports centroids; ours are to the millimetre.
        self.tracked_robot = (round(self.x + sd * draws.normal(), 3),
                              round(self.y + sd * draws.normal(), 3))
        self.tracked_child = (round(kid.x + sd * draws.normal(), 3),
                              round(kid.y + sd * draws.normal(), 3))
        self._trail = (self._trail + [self.tracked_child])[-(self._walk_frames + 1):]

    def _sense(self) -> None:
        sensing = self.world.sensing
        (rx, ry), (cx, cy) = self.tracked_robot, self.tracked_child
        self.zone = zone_of(math.hypot(cx - rx, cy - ry), sensing.dsi, sensing.sp)
        self.motion = STILL if self._before is None else \
            motion_of(self._before, self.tracked_child, self.tracked_robot, sensing.motion_floor)
        atoms = [MOTIONS[self.motion], ZONES[self.zone]]
        if self._reads_lidar and self.obstacle_ahead:
            atoms.append(OBSTACLE_AHEAD)
        if self._senses_walking:
            (x0, y0), (x1, y1) = self._trail[0], self._trail[-1]
            frames = len(self._trail) - 1
            self.walking = frames > 0 and \
                math.hypot(x1 - x0, y1 - y0) > sensing.motion_floor * frames
            if self.walking:
                atoms.append(WALKING)
        self._atoms = tuple(sorted(atoms))


# ---------------------------------------------------------------- a whole run


@dataclass(frozen=True, slots=True)
class GobotRun:
    """One run of a tree (or of no tree: the inactive robot) in the GoBot world."""

    steps: tuple[Step, ...]
    world: World
    child: Child
    hz: float
    seconds: float
    steps_walked: int  # the child's steps over the whole run
    end: Carry | None = None  # where the run left robot and child (the next phase's start)


def simulate_gobot(tree: Tree | None, world: World, child: Child, rng: np.random.Generator,
                   *, seconds: float = 300.0, hz: float = 10.0, path: str = "",
                   carry: Carry | None = None) -> GobotRun:
    """Run `tree` (None: the robot present and inactive) for `seconds` at `hz`, from
    `carry` (where a previous phase left robot and child) if given."""
    mock = GobotWorld(world, child, rng, seconds=seconds, hz=hz, path=path, carry=carry)
    steps = idle(mock, hz) if tree is None else simulate(tree, mock, hz=hz, path=path)[0]
    return GobotRun(tuple(steps), world, child, hz, seconds, mock.kid.steps, mock.carry())
