"""The GoBot world's parameters and its population of children, as data.

`load_world(text)` merges a partial TOML override over the defaults (`gobot_world.toml`
beside this module, where every value is documented with its source) and checks it: an
unknown key, a value of the wrong type or a list of the wrong length is an error that names
the file, the line and the key.  The children are in `gobot_population`.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields
from typing import Any

from bt_runtime.parameters import Parameters, Source, WorldError, defaults_text, load

DEFAULTS_NAME = "gobot_world.toml"
STIMULI = ("bubbles", "lights", "sounds")


# ---------------------------------------------------------------- the parameters


@dataclass(frozen=True, slots=True)
class Toy:
    name: str
    box: tuple[float, float, float, float]  # x0, y0, x1, y1 (m)


@dataclass(frozen=True, slots=True)
class Space:
    mat: float
    mats_x: int
    mats_y: int
    toys: tuple[Toy, ...]

    @property
    def width(self) -> float:
        return self.mat * self.mats_x

    @property
    def height(self) -> float:
        return self.mat * self.mats_y


@dataclass(frozen=True, slots=True)
class Robot:
    max_linear: float
    max_angular: float  # degrees per second, as the Kobuki's specification states it
    radius: float
    start: tuple[float, float, float]  # x, y (m), heading (rad)
    follow_speed: float
    keep_away_speed: float
    follow_standoff: float
    keep_away_range: float
    wall_margin: float
    turn_gain: float
    wander_speed: float
    turn_rate: float  # degrees per second


@dataclass(frozen=True, slots=True)
class Lidar:
    hz: float
    stop_distance: float
    range: float
    ahead_distance: float
    ahead_half_angle: float  # degrees


@dataclass(frozen=True, slots=True)
class Tracking:
    hz: float
    noise_sd: float


@dataclass(frozen=True, slots=True)
class Sensing:
    dsi: float
    sp: float
    motion_floor: float
    walking: bool
    walk_window: float
    last_action: bool


@dataclass(frozen=True, slots=True)
class Measures:
    min_change: float
    max_change: float


@dataclass(frozen=True, slots=True)
class Population:
    age_mean: float
    age_sd: float
    age_min: float
    age_max: float
    radius: float
    speed_by_age: tuple[tuple[float, float], ...]
    speed_sd: float
    speed_min: float
    speed_max: float
    step_by_age: tuple[tuple[float, float], ...]
    bout_speed_spread: float
    steps_per_hour: float
    steps_per_hour_sigma: float
    bout_three_or_fewer: float
    toy_weight: float
    floor_weight: float
    play_distance: float
    bubble_cloud: float
    retreat_distance: float
    interest_robot: tuple[float, float]
    interest_motion: tuple[float, float]
    interest_bubbles: tuple[float, float]
    interest_lights: tuple[float, float]
    interest_sounds: tuple[float, float]
    reach_bubbles: float
    reach_lights: float
    reach_sounds: float
    reach_motion: float
    wariness: tuple[float, float]
    personal_distance: float
    habituation: float
    recovery: float


@dataclass(frozen=True, slots=True)
class World:
    """Everything about the GoBot world except the child."""

    space: Space
    robot: Robot
    lidar: Lidar
    tracking: Tracking
    sensing: Sensing
    measures: Measures
    durations: tuple[tuple[str, float], ...]  # (PPDDL action name, seconds)
    population: Population

    def duration(self, action: str) -> float:
        return dict(self.durations)[action]

    def as_json(self) -> dict[str, object]:
        """The parameters as JSON-ready data (the log's header)."""
        data = asdict(self)
        data["durations"] = dict(self.durations)
        if not self.sensing.walking:  # not sensed: the paper's world, as it always read
            for key in ("walking", "walk_window"):
                del data["sensing"][key]
        if not self.sensing.last_action:
            del data["sensing"]["last_action"]
        return _lists(data)  # type: ignore[return-value]


def _lists(value: object) -> object:
    if isinstance(value, dict):
        return {k: _lists(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_lists(v) for v in value]
    return value


# ---------------------------------------------------------------- reading and checking


def defaults() -> Source:
    """The documented defaults, as TOML text (package data beside this module)."""
    return Source(defaults_text("bt_runtime.mocks", DEFAULTS_NAME),
                  f"bt_runtime/mocks/{DEFAULTS_NAME}")


def default_world_text() -> str:
    """The documented defaults, as TOML text."""
    return defaults().text


def load_world(text: str | None = None, path: str = "<world>") -> World:
    """The defaults, with the TOML `text` (any subset of their keys) merged over them."""
    params = load(defaults(), None if text is None else Source(text, path))
    world = _build(dict(params.data))
    _check_sense(world, params)
    return world


def _build(data: dict[str, Any]) -> World:
    def make(cls: type, table: dict[str, Any]) -> Any:
        values = {}
        for f in fields(cls):
            value = table[f.name]
            if isinstance(value, list):
                value = tuple(tuple(v) if isinstance(v, list) else v for v in value)
            elif f.type == "float":
                value = float(value)
            values[f.name] = value
        return cls(**values)

    space = dict(data["space"])
    space["toys"] = [Toy(t["name"], tuple(float(v) for v in t["box"]))  # type: ignore[arg-type]
                     for t in space["toys"]]
    population = dict(data["population"])
    for key in ("speed_by_age", "step_by_age"):
        population[key] = [[float(a), float(b)] for a, b in population[key]]
    robot = dict(data["robot"])
    robot["start"] = [float(v) for v in robot["start"]]
    return World(make(Space, space), make(Robot, robot), make(Lidar, data["lidar"]),
                 make(Tracking, data["tracking"]), make(Sensing, data["sensing"]),
                 make(Measures, data["measures"]),
                 tuple((k, float(v)) for k, v in data["durations"].items()),
                 make(Population, population))


def _check_sense(world: World, params: Parameters) -> None:
    """Values that parse but make no world: name the key that is wrong."""
    def fail(table: str, key: str, message: str) -> WorldError:
        return params.error(f"{table}.{key}", message)

    def positive(table: str, obj: object, *keys: str) -> None:
        for key in keys:
            if not getattr(obj, key) > 0:
                raise fail(table, key, f"must be positive, not {getattr(obj, key)}")

    def at_least_0(table: str, obj: object, *keys: str) -> None:
        for key in keys:
            if not getattr(obj, key) >= 0:
                raise fail(table, key, f"must be at least 0, not {getattr(obj, key)}")

    space, robot, pop, lidar = world.space, world.robot, world.population, world.lidar
    # Lengths, rates, durations and spreads: a negative one makes no room, robot or child.
    positive("space", space, "mat", "mats_x", "mats_y")
    positive("robot", robot, "max_linear", "max_angular", "radius", "turn_gain",
             "follow_standoff", "keep_away_range", "turn_rate")
    at_least_0("robot", robot, "wall_margin")
    positive("lidar", lidar, "hz", "range")
    at_least_0("lidar", lidar, "stop_distance", "ahead_distance")
    if not 0 < lidar.ahead_half_angle <= 180:
        raise fail("lidar", "ahead_half_angle", "must lie in (0, 180] degrees, not "
                   f"{lidar.ahead_half_angle}")
    positive("tracking", world.tracking, "hz")
    positive("sensing", world.sensing, "walk_window")
    at_least_0("sensing", world.sensing, "motion_floor")
    positive("population", pop, "radius", "speed_min", "age_sd", "steps_per_hour",
             "habituation", "recovery", "play_distance", "retreat_distance",
             "reach_bubbles", "reach_lights", "reach_sounds", "reach_motion")
    at_least_0("population", pop, "speed_sd", "steps_per_hour_sigma", "toy_weight",
               "floor_weight", "bubble_cloud", "personal_distance")
    if not 0 <= pop.bout_speed_spread <= 1:
        raise fail("population", "bout_speed_spread", "must lie in [0, 1] (a bout is the "
                   f"preferred speed times U(1 - spread, 1)), not {pop.bout_speed_spread}")
    for key in ("interest_robot", "interest_motion", "interest_bubbles", "interest_lights",
                "interest_sounds"):
        median, sigma = getattr(pop, key)
        if not (median > 0 and sigma >= 0):
            raise fail("population", key, "must be a lognormal's [median > 0, sigma >= 0], "
                       f"not {[median, sigma]}")
    if not -2 * math.pi <= robot.start[2] <= 2 * math.pi:
        raise fail("robot", "start", f"heading must lie in [-2 pi, 2 pi] rad, not "
                   f"{robot.start[2]}")
    for key in ("follow_speed", "keep_away_speed", "wander_speed"):
        if not 0 <= getattr(robot, key) <= robot.max_linear:
            raise fail("robot", key, f"must lie in [0, max_linear = {robot.max_linear}]")
    if not robot.turn_rate <= robot.max_angular:
        raise fail("robot", "turn_rate", f"exceeds max_angular = {robot.max_angular}")
    if not 0 < world.sensing.dsi < world.sensing.sp:
        raise fail("sensing", "dsi", f"must be positive and below sp = {world.sensing.sp}")
    if not 0 <= world.measures.min_change < world.measures.max_change:
        raise fail("measures", "min_change", "must lie in [0, max_change)")
    if not 0 <= world.tracking.noise_sd <= 1.0:
        raise fail("tracking", "noise_sd", f"must lie in [0, 1] m, not {world.tracking.noise_sd}")
    if not space.mat <= 10.0:
        raise fail("space", "mat", f"must be at most 10 m, not {space.mat}")
    for key in ("mats_x", "mats_y"):
        if not getattr(space, key) <= 100:
            raise fail("space", key, f"must be at most 100, not {getattr(space, key)}")
    for key in ("hz",):
        for table, obj in (("lidar", world.lidar), ("tracking", world.tracking)):
            if not getattr(obj, key) <= 1000:
                raise fail(table, key, f"must be at most 1000, not {getattr(obj, key)}")
    if not 0 < pop.age_min <= pop.age_mean <= pop.age_max <= 18:
        raise fail("population", "age_mean", "must lie in [age_min, age_max], within "
                   f"(0, 18] years, not {pop.age_mean}")
    if not 0 < pop.bout_three_or_fewer < 1:
        raise fail("population", "bout_three_or_fewer", "must lie strictly between 0 and 1")
    if not pop.age_min <= pop.age_max or not pop.speed_min <= pop.speed_max:
        raise fail("population", "age_min", "min must not exceed max")
    if not min(pop.wariness) > 0:
        raise fail("population", "wariness", "needs two positive Beta parameters")
    for key in ("speed_by_age", "step_by_age"):
        ages = [a for a, _ in getattr(pop, key)]
        if ages != sorted(set(ages)) or ages[0] < 0 or \
                any(v <= 0 for _, v in getattr(pop, key)):
            raise fail("population", key, "needs increasing ages from 0 and positive values")
    for name, seconds in world.durations:
        if not seconds > 0:
            raise fail("durations", name, f"must be positive, not {seconds}")
    x, y, _ = robot.start
    r = robot.radius
    if not (r <= x <= space.width - r and r <= y <= space.height - r):
        raise fail("robot", "start", f"puts the robot outside the {space.width:.2f} m x "
                                     f"{space.height:.2f} m floor")
    for toy in space.toys:
        x0, y0, x1, y1 = toy.box
        if not (0 <= x0 < x1 <= space.width and 0 <= y0 < y1 <= space.height):
            raise fail("space.toys", "box", f"of toy '{toy.name}', {list(toy.box)}, is not a "
                                            "box on the floor")
        gap_x = max(x0 - x, 0.0, x - x1)
        gap_y = max(y0 - y, 0.0, y - y1)
        if math.hypot(gap_x, gap_y) < r:
            raise fail("robot", "start", f"puts the robot inside toy '{toy.name}'")
