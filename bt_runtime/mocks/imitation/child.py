"""A kinematic child (or adult) in front of a Kinect: arm forward kinematics, minimum-jerk
movements, the four gestures of Zheng et al. 2014 (§II.C) performed from correct to
partial approximations, Kinect-like joint noise, tracking loss and posture shifts.

Every number comes from `world.toml` (beside this module), with its source.  All randomness
comes from the one `numpy.random.Generator` passed in.

Geometry: an arm is two segments from the shoulder, the upper arm (length by stature) along
the unit vector `u` and the forearm along `f`, in the body frame (x to the person's right,
y up, z backward; equal to Kinect camera space when the person faces the sensor squarely).
A key pose is a pair (u, f) per arm; between key poses the directions follow the
minimum-jerk profile s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5 (Flash & Hogan 1985).  The body
frame is turned by the posture (trunk yaw and forward lean) and placed `distance` in front of
the sensor.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from bt_runtime.mocks.imitation.skeleton import Array, Frames
from bt_runtime.parameters import Source, WorldError, defaults_text, load

# ---------------------------------------------------------------- configuration


def defaults() -> Source:
    """The packaged `world.toml`, every number with its source."""
    return Source(defaults_text("bt_runtime.mocks.imitation", "world.toml"),
                  "bt_runtime/mocks/imitation/world.toml")


def default_config_text() -> str:
    """The text of the packaged `world.toml`."""
    return defaults().text


@dataclass(frozen=True, slots=True)
class Profile:
    name: str
    age: tuple[float, float]
    skill: tuple[float, float]
    respond: float
    latency: tuple[float, float]
    mirroring_gain: float
    repeat_gain: float
    imitate_during_demo: float


@dataclass(frozen=True, slots=True)
class Config:
    kinect: dict[str, float]
    body: dict[str, Any]
    posture: dict[str, float]
    movement: dict[str, Any]
    protocol: dict[str, float]
    pilot: dict[str, Any]
    profiles: dict[str, Profile]
    text: str = field(default="", repr=False)

    def stature(self, age: float) -> float:
        """Median stature (m) at `age` (years), linear between the table's ages."""
        table = np.asarray(self.body["stature_by_age"], dtype=np.float64)
        return float(np.interp(age, table[:, 0], table[:, 1]))


def load_config(text: str | None = None, path: str = "world.toml") -> Config:
    """The packaged `world.toml`, with the TOML `text` (any subset of its keys) merged over
    it, checked: every rate and duration positive, every chance a probability."""
    p = load(defaults(), None if text is None else Source(text, path))
    for key in ("fps", "distance"):
        p.positive(f"kinect.{key}")
    p.number("kinect.fps", high=1000.0)  # a Kinect v2 records 30; frames are kept in memory
    for key in ("noise_sd", "loss_rate", "loss_rate_per_shift", "loss_mean", "glitch_rate",
                "glitch_size"):
        p.number(f"kinect.{key}", low=0.0)
    p.integer("kinect.glitch_frames", low=0, high=1000)
    p.number("kinect.shoulder_height", low=-2.0, high=2.0)  # above or below the axis, in view
    for key in ("stature_sd", "upper_arm", "forearm", "shoulder_width"):
        p.number(f"body.{key}", low=0.0, high=1.0)
    rows = p.value("body.stature_by_age")
    ages = [row[0] for row in rows]
    if ages != sorted(set(ages)) or ages[0] < 0 or any(not row[1] > 0 for row in rows):
        raise p.error("body.stature_by_age", "needs increasing ages from 0 and statures "
                                             "above 0 m")
    for key in p.table("posture"):
        p.number(f"posture.{key}", low=0.0)
    for key in ("small_wave_fraction", "right_handed"):
        p.probability(f"movement.{key}")
    p.number("movement.pose_sd", low=0.0)
    for key in ("rise_time", "lower_time", "hold_time", "wave_stroke", "wave_strokes",
                "wave_amplitude"):
        low, high = p.numbers(f"movement.{key}", 2, low=0.0)
        if low > high:
            raise p.error(f"movement.{key}", f"must be a range [low, high], not [{low:g}, "
                                             f"{high:g}]")
    for key in p.table("protocol"):
        p.number(f"protocol.{key}", low=0.0)
    for key in ("adults", "children", "repetitions", "negatives"):
        p.integer(f"pilot.{key}", low=0)
    p.number("pilot.adult_age", above=0.0)
    young, old = p.pair("pilot.child_age", low=0.0)
    if young > old:
        raise p.error("pilot.child_age", f"must be a range [low, high], not [{young:g}, "
                                         f"{old:g}]")
    p.probability("pilot.skill")
    profiles = {}
    for name in p.table("profiles"):
        key = f"profiles.{name}"
        for field_name in ("respond", "mirroring_gain", "repeat_gain", "imitate_during_demo"):
            p.probability(f"{key}.{field_name}")
        profiles[name] = Profile(name, p.pair(f"{key}.age", low=0.0),
                                 p.pair(f"{key}.skill", low=1e-9),
                                 p.probability(f"{key}.respond"),
                                 p.pair(f"{key}.latency", low=0.0),
                                 p.probability(f"{key}.mirroring_gain"),
                                 p.probability(f"{key}.repeat_gain"),
                                 p.probability(f"{key}.imitate_during_demo"))
    data = p.data
    return Config({k: float(v) for k, v in data["kinect"].items()}, dict(data["body"]),
                  {k: float(v) for k, v in data["posture"].items()}, dict(data["movement"]),
                  {k: float(v) for k, v in data["protocol"].items()}, dict(data["pilot"]),
                  profiles, text or defaults().text)


# ---------------------------------------------------------------- the body


@dataclass(frozen=True, slots=True)
class Body:
    stature: float
    upper_arm: float
    forearm: float
    shoulder_width: float
    right_handed: bool


def draw_body(config: Config, age: float, rng: np.random.Generator) -> Body:
    """A person of `age` years: stature around the median, segments by Drillis-Contini."""
    b = config.body
    h = config.stature(age) * float(np.exp(rng.normal(0.0, float(b["stature_sd"]))))
    return Body(h, float(b["upper_arm"]) * h, float(b["forearm"]) * h,
                float(b["shoulder_width"]) * h,
                bool(rng.random() < float(config.movement["right_handed"])))


@dataclass(frozen=True, slots=True)
class Posture:
    """Where the trunk is: shoulder centre (x, y, z) in camera space, yaw and lean (rad)."""

    x: float = 0.0
    y: float = 0.05
    z: float = 1.5
    yaw: float = 0.0
    lean: float = 0.0

    def distance(self, other: Posture) -> float:
        return math.dist((self.x, self.y, self.z), (other.x, other.y, other.z))


def home_posture(config: Config) -> Posture:
    return Posture(0.0, config.kinect["shoulder_height"], config.kinect["distance"])


def shift_posture(config: Config, home: Posture, rng: np.random.Generator) -> Posture:
    """A slight shift of the front-facing posture (the pilot's instruction, §II.C)."""
    p = config.posture
    return Posture(home.x + rng.normal(0, p["shift_sd"]), home.y + rng.normal(0, p["height_sd"]),
                   home.z + rng.normal(0, p["shift_sd"]), rng.normal(0, p["yaw_sd"]),
                   rng.normal(0, p["lean_sd"]))


# ---------------------------------------------------------------- key poses


def direction(theta: float, phi: float) -> Array:
    """Unit vector of a right arm segment: theta from straight down (0) to straight up (pi),
    phi around the vertical from forward (0) to the person's right side (pi/2)."""
    return np.array([math.sin(theta) * math.sin(phi), -math.cos(theta),
                     -math.sin(theta) * math.cos(phi)])


def mirror(v: Array) -> Array:
    """The left arm's vector for a right arm's (x flipped)."""
    return np.array([-v[0], v[1], v[2]])


Pose = tuple[Array, Array]  # (u, f) of a right arm; mirrored for the left


REST: Pose = (direction(0.22, 0.0), direction(1.35, -0.35))  # hands on the lap, seated


def _jitter(pose: Pose, sd: float, rng: np.random.Generator) -> Pose:
    out = []
    for v in pose:
        w = v + rng.normal(0.0, sd, 3)
        out.append(w / np.linalg.norm(w))
    return out[0], out[1]


@dataclass(frozen=True, slots=True)
class Track:
    """Key poses of one arm: times (k,) and poses; minimum jerk between them."""

    times: tuple[float, ...]
    poses: tuple[Pose, ...]


def _still(pose: Pose) -> Track:
    return Track((0.0,), (pose,))


@dataclass(frozen=True, slots=True)
class Performance:
    """A gesture as performed: its variant, the hand(s) used, and both arms' key poses
    (times from the start of the movement)."""

    gesture: str
    variant: str
    left: Track
    right: Track
    duration: float


# The variants of each gesture, from correct to approximations, as a child makes them (what
# a grader makes of each is not the generator's business: the tests know it).
VARIANTS: dict[str, tuple[str, ...]] = {
    "wave": ("correct", "raise-hold", "small-wave", "two-hands", "low-wave", "none"),
    "raise-one": ("correct", "two-hands", "bent", "half", "none"),
    "raise-two": ("correct", "one-hand", "bent", "half", "none"),
    "reach-out": ("correct", "one-arm", "bent", "forward", "none"),
}
# Movements that are none of the four gestures, as people make them between trials and in
# front of a camera: the negatives of the grader's pilot (a false positive is one of them
# recognized as a gesture).  Poses from everyday movement, not from the grader's thresholds.
OTHER_MOVEMENTS = ("fidget", "clap", "scratch-head", "cross-arms", "point", "hand-to-mouth",
                   "stretch")


def _u(rng: np.random.Generator, span: Any) -> float:
    lo, hi = span
    return float(rng.uniform(float(lo), float(hi)))


def perform(config: Config, body: Body, gesture: str, variant: str,
            rng: np.random.Generator) -> Performance:
    """Key poses of `variant` of `gesture` for `body` (random spread from the config)."""
    m = config.movement
    sd = float(m["pose_sd"])
    rise, lower, hold = _u(rng, m["rise_time"]), _u(rng, m["lower_time"]), _u(rng, m["hold_time"])
    right_hand = body.right_handed
    rest = _jitter(REST, sd / 2, rng)

    def hold_track(pose: Pose) -> Track:
        return Track((0.0, rise, rise + hold, rise + hold + lower), (rest, pose, pose, rest))

    def wave_track(elevation: float, amplitude: float) -> Track:
        centre_u = direction(elevation + rng.normal(0, sd), 0.45 + rng.normal(0, sd))
        du = 0.15
        theta_u = elevation
        x_u = body.upper_arm * math.sin(theta_u) * (math.sin(0.45 + du) - math.sin(0.45 - du))
        sin_a = min(0.95, max(0.05, (amplitude - x_u) / (2 * body.forearm)))
        alpha = math.asin(sin_a)
        out_u = direction(theta_u, 0.45 + du)
        in_u = direction(theta_u, 0.45 - du)
        up_out = np.array([math.sin(alpha), math.cos(alpha), -0.15])
        up_in = np.array([-math.sin(alpha), math.cos(alpha), -0.15])
        up_out, up_in = up_out / np.linalg.norm(up_out), up_in / np.linalg.norm(up_in)
        centre = (centre_u, np.array([0.0, 0.99, -0.14]) / np.linalg.norm([0.0, 0.99, -0.14]))
        times, poses = [0.0, rise], [rest, centre]
        t = rise
        strokes = int(rng.integers(int(m["wave_strokes"][0]),
                                   int(m["wave_strokes"][1]) + 1))
        for k in range(strokes):
            t += _u(rng, m["wave_stroke"])
            times.append(t)
            poses.append((out_u, up_out) if k % 2 == 0 else (in_u, up_in))
        t += _u(rng, m["wave_stroke"])
        times.append(t)
        poses.append(centre)
        times.append(t + lower)
        poses.append(rest)
        return Track(tuple(times), tuple(poses))

    raise_pose = _jitter((direction(math.pi - 0.10, 0.15), direction(math.pi - 0.06, 0.15)),
                         sd / 2, rng)
    bent_up = _jitter((direction(1.95, 0.45), direction(2.75, 0.0)), sd / 2, rng)
    half_up = _jitter((direction(0.95, 0.25), direction(2.55, 0.0)), sd / 2, rng)
    reach = _jitter((direction(math.pi / 2 + 0.05, math.pi / 2 - 0.15),
                     direction(math.pi / 2 + 0.05, math.pi / 2 - 0.12)), sd / 3, rng)
    reach_bent = _jitter((direction(math.pi / 2, math.pi / 2 - 0.1),
                          direction(math.pi / 2 + 0.3, -0.6)), sd / 3, rng)
    forward = _jitter((direction(math.pi / 2, 0.12), direction(math.pi / 2, 0.1)), sd / 3, rng)
    # A wave's width scales with the arm that makes it: the range is an adult's.
    adult = float(config.body["forearm"]) * config.stature(18.0)
    amplitude = _u(rng, m["wave_amplitude"]) * body.forearm / adult
    still = _still(rest)
    one, other = still, still
    if variant == "none":
        fidget = _jitter(rest, sd, rng)
        one = Track((0.0, rise, rise + hold, rise + hold + lower), (rest, fidget, fidget, rest))
    elif gesture == "wave":
        if variant == "correct":
            one = wave_track(1.95, amplitude)
        elif variant == "raise-hold":
            one = hold_track(bent_up)
        elif variant == "small-wave":
            one = wave_track(1.95, amplitude * float(m["small_wave_fraction"]))
        elif variant == "two-hands":  # both arms together, mirror images
            one = wave_track(1.95, amplitude)
            other = one
        elif variant == "low-wave":
            one = wave_track(1.05, amplitude)
    elif gesture in ("raise-one", "raise-two"):
        both = (gesture == "raise-two") != (variant in ("two-hands", "one-hand"))
        pose = {"correct": raise_pose, "two-hands": raise_pose, "one-hand": raise_pose,
                "bent": bent_up, "half": half_up}[variant]
        one = hold_track(pose)
        if both:
            other = hold_track(_jitter(pose, sd / 3, rng))
    elif gesture == "reach-out":
        pose = {"correct": reach, "one-arm": reach, "bent": reach_bent,
                "forward": forward}[variant]
        one = hold_track(pose)
        if variant != "one-arm":
            other = hold_track(_jitter(pose, sd / 4, rng))
    if variant not in VARIANTS.get(gesture, ()):
        raise WorldError(f"unknown variant {variant!r} of {gesture!r}")
    left, right = (other, one) if right_hand else (one, other)
    duration = max(left.times[-1], right.times[-1])
    return Performance(gesture, variant, left, right, duration)


def perform_other(config: Config, body: Body, movement: str,
                  rng: np.random.Generator) -> Performance:
    """Key poses of a movement that is none of the gestures (`OTHER_MOVEMENTS`)."""
    if movement not in OTHER_MOVEMENTS:
        raise WorldError(f"unknown movement {movement!r} (one of {', '.join(OTHER_MOVEMENTS)})")
    m = config.movement
    sd = float(m["pose_sd"])
    rise, lower, hold = _u(rng, m["rise_time"]), _u(rng, m["lower_time"]), _u(rng, m["hold_time"])
    rest = _jitter(REST, sd / 2, rng)
    still = _still(rest)

    def held(pose: Pose) -> Track:
        p = _jitter(pose, sd / 2, rng)
        return Track((0.0, rise, rise + hold, rise + hold + lower), (rest, p, p, rest))

    one, other = still, still
    if movement == "fidget":  # small shifts of both hands around the lap
        times, poses = [0.0], [rest]
        for _ in range(int(rng.integers(2, 5))):
            times.append(times[-1] + _u(rng, m["wave_stroke"]) * 2)
            poses.append(_jitter(REST, sd * 2, rng))
        one = Track(tuple(times), tuple(poses))
        other = Track(tuple(times), tuple(_jitter(p, sd, rng) for p in poses))
    elif movement == "clap":  # both hands meet in front of the chest, a few times
        apart = (direction(0.9, 0.35), direction(1.45, -0.4))
        together = (direction(0.9, 0.2), direction(1.5, -1.2))
        times, poses = [0.0, rise], [rest, apart]
        for k in range(int(rng.integers(3, 7))):
            times.append(times[-1] + _u(rng, m["wave_stroke"]))
            poses.append(together if k % 2 == 0 else apart)
        times.append(times[-1] + lower)
        poses.append(rest)
        one = Track(tuple(times), tuple(poses))
        other = Track(tuple(times), tuple(_jitter(p, sd / 3, rng) for p in poses))
    elif movement == "scratch-head":  # one hand up to the side of the head
        one = held((direction(2.0, 1.1), direction(2.6, -2.4)))
    elif movement == "cross-arms":  # forearms folded across the belly
        one = held((direction(0.35, 0.15), direction(1.55, -1.45)))
        other = held((direction(0.35, 0.15), direction(1.5, -1.35)))
    elif movement == "point":  # one arm toward something ahead, a little up
        one = held((direction(1.75, 0.15), direction(1.8, 0.1)))
    elif movement == "hand-to-mouth":  # elbow down, hand up to the face
        one = held((direction(0.45, 0.2), direction(2.4, -0.55)))
    else:  # stretch: both arms up and back, elbows bent, the hardest look-alike
        one = held((direction(2.5, 0.9), direction(2.9, 0.4)))
        other = held((direction(2.5, 0.9), direction(2.9, 0.4)))
    left, right = (other, one) if body.right_handed else (one, other)
    return Performance("other", movement, left, right, max(left.times[-1], right.times[-1]))


def rest_performance() -> Performance:
    return Performance("rest", "none", _still(REST), _still(REST), 0.0)


# ---------------------------------------------------------------- rendering


def _min_jerk(tau: Array) -> Array:
    tau = np.clip(tau, 0.0, 1.0)
    out: Array = tau ** 3 * (10.0 - 15.0 * tau + 6.0 * tau * tau)
    return out


def _directions(track: Track, t: Array) -> tuple[Array, Array]:
    """(n, 3) u and f of a track at times t (seconds from the movement's start)."""
    times = np.asarray(track.times)
    us = np.stack([p[0] for p in track.poses])
    fs = np.stack([p[1] for p in track.poses])
    if len(times) == 1:
        return np.repeat(us[:1], len(t), 0), np.repeat(fs[:1], len(t), 0)
    k = np.clip(np.searchsorted(times, t, side="right") - 1, 0, len(times) - 2)
    span = np.maximum(times[k + 1] - times[k], 1e-9)
    s = _min_jerk((t - times[k]) / span)[:, None]
    u = (1 - s) * us[k] + s * us[k + 1]
    f = (1 - s) * fs[k] + s * fs[k + 1]
    return (u / np.linalg.norm(u, axis=1, keepdims=True),
            f / np.linalg.norm(f, axis=1, keepdims=True))


def _rotation(posture: Posture) -> Array:
    cy, sy = math.cos(posture.yaw), math.sin(posture.yaw)
    yaw = np.array([[cy, 0.0, sy], [0.0, 1.0, 0.0], [-sy, 0.0, cy]])
    cl, sl = math.cos(posture.lean), math.sin(posture.lean)
    lean = np.array([[1.0, 0.0, 0.0], [0.0, cl, -sl], [0.0, sl, cl]])  # top toward -z
    out: Array = yaw @ lean
    return out


def pose_joints(body: Body, posture: Posture, performance: Performance, t: Array) -> Array:
    """Noise-free (n, 6, 3) joints at times t (s from the movement's start)."""
    rot = _rotation(posture)
    centre = np.array([posture.x, posture.y, posture.z])
    out = np.empty((len(t), 6, 3))
    for base, track, sign in ((0, performance.left, -1.0), (3, performance.right, 1.0)):
        u, f = _directions(track, t)
        flip = np.array([sign, 1.0, 1.0])
        u, f = u * flip, f * flip
        shoulder = np.array([sign * body.shoulder_width / 2, 0.0, 0.0])
        elbow = shoulder + body.upper_arm * u
        wrist = elbow + body.forearm * f
        out[:, base + 0] = centre + shoulder @ rot.T
        out[:, base + 1] = centre + elbow @ rot.T
        out[:, base + 2] = centre + wrist @ rot.T
    return out


def kinect(config: Config, t: Array, joints: Array, rng: np.random.Generator,
           shifted: float = 0.0) -> Frames:
    """What the Kinect reports: joints with noise and glitches; frames lost while tracking
    is lost (more often right after a posture shift of `shifted` metres)."""
    k = config.kinect
    n = len(t)
    noisy = joints + rng.normal(0.0, k["noise_sd"], joints.shape)
    keep = np.ones(n, dtype=bool)
    duration = float(t[-1] - t[0]) if n else 0.0
    rate = k["loss_rate"] + k["loss_rate_per_shift"] * shifted
    episodes = int(rng.poisson(rate * duration)) if n else 0
    for _ in range(episodes):
        start = t[0] + rng.uniform(0.0, duration)
        length = rng.exponential(k["loss_mean"])
        keep &= ~((t >= start) & (t < start + length))
    glitches = int(rng.poisson(k["glitch_rate"] * duration)) if n else 0
    for _ in range(glitches):
        i = int(rng.integers(0, n))
        j = int(rng.integers(0, 6))
        offset = rng.normal(0.0, k["glitch_size"], 3)
        noisy[i:i + int(k["glitch_frames"]), j] += offset
    return Frames(t[keep], noisy[keep])


def render(config: Config, body: Body, posture: Posture, performance: Performance,
           start: float, t0: float, t1: float, rng: np.random.Generator,
           shifted: float = 0.0) -> Frames:
    """Kinect frames from t0 to t1 (s) of `performance` begun at `start`."""
    fps = config.kinect["fps"]
    first = math.ceil(t0 * fps - 1e-9)
    last = math.ceil(t1 * fps - 1e-9)
    t = np.arange(first, last, dtype=np.float64) / fps
    joints = pose_joints(body, posture, performance, t - start)
    return kinect(config, t, joints, rng, shifted)
