"""The NAO imitation world: a tree compiled from domains/nao_imitation.ppddl runs NAO's
trials (Zheng et al. 2014, §III.B, Fig. 4) against the kinematic child, with the grader as
the robot's perception.

Continuous state lives here: the child's arms (key poses, minimum jerk), its posture, the
Kinect frames at 30 fps, NAO's arm joints while it mirrors.  The atoms are derived by a
sensing step: the grade band of the last closed grading window (correct = score 10,
partial = above 0, none = 0) and the robot's own protocol bookkeeping (phase, step,
whether Trial1 was correct).  The robot's speech is logged as text.

The child knows nothing of the tree: it sees the robot speak, demonstrate and mirror, and
answers a "You do it!" after a latency, correctly with a chance that grows with its skill,
with mirroring (Trial2A) and with each earlier prompt of the same gesture, otherwise with
one of the gesture's approximations, or not at all.

The world keeps the protocol itself: it performs an action only where the protocol allows
it (a refused action fails and is logged as a violation), and it ends a gesture's trials by
itself, moving to the next gesture `between` seconds after the last reaction.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from bt_runtime.engine import FAILURE, RUNNING, SUCCESS, Leaf, Status
from bt_runtime.mocks.imitation import child as kid
from bt_runtime.mocks.imitation import nao
from bt_runtime.mocks.imitation.grader import FEEDBACK, Grade, Thresholds, grade
from bt_runtime.mocks.imitation.skeleton import Frames
from bt_runtime.mocks.table import atom_key
from bt_runtime.parameters import WorldError
from bt_runtime.world import Registration, World

ACTIONS = ("mirror-intro", "demonstrate", "mirror-and-prompt", "more-time", "wait", "praise",
           "feedback")
PHASES = ("intro", "trial1", "trial2a", "trial2b", "over")
STEPS = ("ready", "prompted", "graded")
BANDS = ("correct", "partial", "none")
TRIAL_OF = {"trial1": "Trial1", "trial2a": "Trial2A", "trial2b": "Trial2B"}


def band_of(score: float) -> str:
    """The sensing step: the grade band of a score (§II.C: correct = 10, else partial)."""
    if score >= 10.0 - 1e-9:
        return "correct"
    return "partial" if score > 0.0 else "none"


@dataclass(frozen=True, slots=True)
class SimChild:
    """One simulated child: its body, profile, skill and seated posture."""

    profile: kid.Profile
    age: float
    body: kid.Body
    skill: float
    home: kid.Posture

    def as_json(self) -> dict[str, object]:
        return {"profile": self.profile.name, "age": round(self.age, 3),
                "stature": round(self.body.stature, 4), "skill": round(self.skill, 4),
                "right_handed": self.body.right_handed}


def draw_child(config: kid.Config, profile: str, rng: np.random.Generator) -> SimChild:
    """A child of `profile` ("td" / "asd"): age, body and skill drawn from the config."""
    p = config.profiles[profile]
    age = float(np.clip(rng.normal(p.age[0], p.age[1]), 2.5, 6.0))
    body = kid.draw_body(config, age, rng)
    skill = float(rng.beta(p.skill[0], p.skill[1]))
    return SimChild(p, age, body, skill, kid.home_posture(config))


def child_from_text(config: kid.Config, text: str, rng: np.random.Generator) -> SimChild:
    """A child from `td`, `asd`, or comma-separated key=value pairs: profile=td|asd,
    age=YEARS (2.5-18), skill=P (the chance of a correct imitation, 0-1), hand=right|left;
    what is not given is drawn from the profile (default asd) as `draw_child` draws it."""
    values: dict[str, str] = {}
    for part in (p.strip() for p in text.split(",") if p.strip()):
        key, sep, value = part.partition("=")
        key, value = key.strip().lower(), value.strip().lower()
        if not sep and key in config.profiles:
            key, value = "profile", key
        elif not sep or key not in ("profile", "age", "skill", "hand"):
            raise WorldError(f"--child takes td, asd or profile=, age=, skill=, hand= "
                                  f"pairs, not '{part}'")
        if key in values:
            raise WorldError(f"--child gives {key} twice ('{text}')")
        values[key] = value
    profile = values.get("profile", "asd")
    if profile not in config.profiles:
        raise WorldError(f"--child: the profiles are {', '.join(sorted(config.profiles))}"
                              f", not '{profile}'")
    child = draw_child(config, profile, rng)
    age, body, skill = child.age, child.body, child.skill
    if "age" in values:
        age = _number(values["age"], "age", 2.5, 18.0)
        body = kid.draw_body(config, age, rng)
    if "skill" in values:
        skill = _number(values["skill"], "skill", 0.0, 1.0)
    if "hand" in values:
        if values["hand"] not in ("right", "left"):
            raise WorldError(f"--child: hand is right or left, not '{values['hand']}'")
        body = replace(body, right_handed=values["hand"] == "right")
    return SimChild(child.profile, age, body, skill, child.home)


def _number(text: str, key: str, low: float, high: float) -> float:
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not low <= value <= high:
        raise WorldError(f"--child: {key} is a number from {low:g} to {high:g}, not "
                              f"'{text}'")
    return value


@dataclass(frozen=True, slots=True)
class Trial:
    gesture: str
    trial: str  # Trial1 / Trial2A / Trial2B
    prompt: str  # the action that prompted it
    mirrored: bool
    extra: float
    start: float  # the prompt began (s)
    you_do_it: float  # "You do it!" said (s)
    end: float  # the grading window closed (s)
    variant: str  # what the child did (simulation truth, not seen by the robot)
    onset: float | None  # the child started moving (s), None if it did not
    score: float
    band: str
    feedback: str

    def as_json(self) -> dict[str, object]:
        return {"gesture": self.gesture, "trial": self.trial, "prompt": self.prompt,
                "mirrored": self.mirrored, "extra": self.extra, "start": round(self.start, 3),
                "you_do_it": round(self.you_do_it, 3), "end": round(self.end, 3),
                "time": round(self.end - self.start, 3), "variant": self.variant,
                "latency": None if self.onset is None else round(self.onset - self.you_do_it, 3),
                "score": round(self.score, 4), "band": self.band, "feedback": self.feedback}


@dataclass
class _Activity:
    action: str
    leaf: int
    start: float
    end: float


@dataclass
class ImitationWorld(World):
    """The world (`bt_runtime.world.World`) of one sub-session: `gestures` in order."""

    config: kid.Config
    child: SimChild
    gestures: tuple[str, ...]
    rng: np.random.Generator
    thresholds: Thresholds = field(default_factory=Thresholds)
    between: float = 0.0
    max_time: float = 600.0
    now: float = 0.0
    index: int = 0
    phase: str = "intro"
    step: str = "ready"
    band: str | None = None
    first_correct: bool = False
    speech: list[tuple[float, str]] = field(default_factory=list)
    events: list[tuple[float, str]] = field(default_factory=list)
    violations: list[tuple[float, str]] = field(default_factory=list)
    trials: list[Trial] = field(default_factory=list)
    reactions: list[tuple[int, str]] = field(default_factory=list)  # (trial index, action)
    mirrored_frames: int = 0
    clamped_joints: int = 0
    outside_range: int = 0
    nao_pose: dict[str, float] = field(default_factory=dict)
    _activity: _Activity | None = None
    _performance: kid.Performance = field(default_factory=kid.rest_performance)
    _perf_start: float = 0.0
    _posture: kid.Posture | None = None
    _shifted: float = 0.0
    _lost_until: float = -1.0
    _window: tuple[float, float] | None = None  # grading window (open, close)
    _frames_t: list[float] = field(default_factory=list)
    _frames_j: list[np.ndarray] = field(default_factory=list)
    _mirroring_until: float = -1.0
    _you_do_it: float = 0.0
    _prompt: tuple[str, float, bool, float] = ("", 0.0, False, 0.0)
    _variant: str = "none"
    _onset: float | None = None
    _prompts: int = 0
    _grade: Grade | None = None
    _over_since: float | None = None
    _frame_index: int = 0

    def __post_init__(self) -> None:
        self._posture = self.child.home

    # ---- the world protocol

    def registration(self) -> Registration:
        """The session's atoms as conditions (phase, step, band, first-correct), its seven
        actions as actions."""
        registration = Registration()
        atoms = [f"(phase {p})" for p in PHASES] + [f"(step {s})" for s in STEPS]
        for atom in atoms + [f"(band {b})" for b in BANDS] + ["(first-correct)"]:
            registration.condition(atom, self._holds)
        for action in ACTIONS:
            registration.action(f"({action})", self._start, self._running, self._halted)
        return registration

    def observe(self) -> tuple[str, ...]:
        atoms = [f"(phase {self.phase})", f"(step {self.step})"]
        if self.band is not None:
            atoms.append(f"(band {self.band})")
        if self.first_correct:
            atoms.append("(first-correct)")
        return tuple(sorted(atoms))

    def advance(self, period: float) -> bool:
        t0, t1 = self.now, self.now + period
        self._sense(t0, t1)
        self.now = t1
        if self._activity is not None and self.now >= self._activity.end - 1e-9:
            pass  # finished on the next tick of its leaf (the engine asks `_running`)
        if self.phase == "over":
            if self._over_since is None:
                self._over_since = self.now
            if self.now - self._over_since >= self.between - 1e-9:
                self._next_gesture()
        return self.index < len(self.gestures) and self.now < self.max_time

    # ---- the log

    def header(self) -> dict[str, object]:
        return {"world": "nao-imitation", "gestures": list(self.gestures),
                "child": self.child.as_json(), "between": self.between,
                "thresholds": {k: getattr(self.thresholds, k) for k in
                               ("ang1", "ang2", "ang3", "up1", "up2", "x_dis")}}

    def state(self) -> dict[str, object]:
        """The continuous state now, for the per-tick log."""
        return {"gesture": self.gestures[self.index] if self.index < len(self.gestures) else None,
                "child": {"movement": self._performance.variant
                          if self._performance.gesture != "rest" else "rest",
                          "gesture": self._performance.gesture},
                "nao": dict(self.nao_pose),
                "robot": None if self._activity is None else self._activity.action}

    def transcript(self) -> str:
        return "\n".join(f"{t:7.1f} s  NAO: {text}" for t, text in sorted(self.speech))

    # ---- leaves

    def _holds(self, leaf: Leaf) -> bool:
        return atom_key(leaf.name or leaf.model_id) in {atom_key(a) for a in self.observe()}

    def _allowed(self, action: str) -> bool:
        p, s = self.phase, self.step
        if action == "mirror-intro":
            return p == "intro"
        if action == "demonstrate":
            return s == "ready" and (p == "trial1" or (p == "trial2a" and self.first_correct))
        if action == "mirror-and-prompt":
            return s == "ready" and p == "trial2a" and not self.first_correct
        if action == "more-time":
            return s == "ready" and p == "trial2b"
        if action == "wait":
            return s == "prompted" and p in TRIAL_OF
        return s == "graded" and p in TRIAL_OF  # praise, feedback

    def _start(self, leaf: Leaf) -> Status:
        action = _key(leaf.name or leaf.model_id)
        if not self._allowed(action):
            self.violations.append((self.now, f"{action} refused in (phase {self.phase}) "
                                              f"(step {self.step})"))
            return FAILURE
        speak = self.config.protocol["speech"]
        demo = self.config.protocol["demonstration"]
        gesture = self.gestures[self.index]
        now = self.now
        if action == "mirror-intro":
            self._say("Let's play! I will copy you!")
            self._mirroring_until = now + self.config.protocol["intro"]
            self._free_play(now, self.config.protocol["intro"])
            end = now + self.config.protocol["intro"]
        elif action in ("demonstrate", "mirror-and-prompt", "more-time"):
            demos = int(self.config.protocol["demonstrations"]) if action == "demonstrate" else 1
            lead = speak if action == "demonstrate" else 0.0
            if action == "demonstrate":
                self._say("Okay! Now you copy me. Look at what I am doing!")
            first = now + lead
            last_end = first + demos * demo
            extra = self.config.protocol["extra"] if action == "more-time" else 0.0
            self._window = (first, last_end + self.config.protocol["after"] + extra)
            self._frames_t, self._frames_j = [], []
            self._you_do_it = last_end
            self._prompt = (action, now, action == "mirror-and-prompt", extra)
            for k in range(demos):
                self.events.append((first + k * demo, f"NAO demonstrates {gesture}"))
            self._shift_posture()
            self._plan_response(gesture, action == "mirror-and-prompt", first, last_end)
            if action == "mirror-and-prompt":  # NAO mirrors the child while it responds
                self._mirroring_until = self._window[1]
            end = last_end + speak
        elif action == "wait":
            end = self._window[1] if self._window is not None else now
        else:  # praise / feedback: the utterance is said when the action starts
            self.reactions.append((len(self.trials) - 1, action))
            if action == "praise":
                self._say("Great job!")
            else:
                # feedback "on the approximation if applicable" (§III.B): none for a 0
                partial = self.band == "partial" and self._grade is not None
                self._say(self._grade.feedback if partial and self._grade is not None
                          and self._grade.feedback else "Let's try again!")
            end = now + speak
        self._activity = _Activity(action, leaf.uid, now, end)
        if action in ("demonstrate", "mirror-and-prompt", "more-time"):
            self.events.append((last_end, "NAO: You do it!"))
            self.speech.append((last_end, "You do it!"))
        return self._running(leaf)

    def _running(self, leaf: Leaf) -> Status:
        act = self._activity
        if act is None or act.leaf != leaf.uid:
            return FAILURE
        if self.now < act.end - 1e-9:
            return RUNNING
        self._activity = None
        self._finish(act.action)
        return SUCCESS

    def _halted(self, leaf: Leaf) -> None:
        if self._activity is not None and self._activity.leaf == leaf.uid:
            self.events.append((self.now, f"{self._activity.action} halted"))
            self._activity = None

    def _finish(self, action: str) -> None:
        if action == "mirror-intro":
            self.phase, self.step, self.band = "trial1", "ready", None
        elif action in ("demonstrate", "mirror-and-prompt", "more-time"):
            self.step = "prompted"
            self._prompts += 1
        elif action == "wait":
            self._close_window()
        else:
            correct = self.band == "correct"
            p = self.phase
            self.band = None
            if p == "trial1":
                self.phase, self.step, self.first_correct = "trial2a", "ready", correct
            elif p == "trial2a" and correct:
                self.phase = "over"
            elif p == "trial2a":
                self.phase, self.step = "trial2b", "ready"
            else:
                self.phase = "over"

    def _say(self, text: str) -> None:
        self.speech.append((self.now, text))

    # ---- the child

    def _shift_posture(self) -> None:
        """A small posture shift between trials (the pilot's instruction; children shift)."""
        old = self._posture or self.child.home
        new = kid.shift_posture(self.config, self.child.home, self.rng)
        self._shifted, self._posture = new.distance(old), new

    def _free_play(self, start: float, length: float) -> None:
        gesture = list(kid.VARIANTS)[int(self.rng.integers(0, len(kid.VARIANTS)))]
        variants = kid.VARIANTS[gesture]
        variant = variants[int(self.rng.integers(0, len(variants)))]
        self._performance = kid.perform(self.config, self.child.body, gesture, variant, self.rng)
        self._perf_start = start + float(self.rng.uniform(1.0, max(1.0, length - 6.0)))

    def _plan_response(self, gesture: str, mirrored: bool, demo_start: float,
                       you_do_it: float) -> None:
        p = self.child.profile
        rng = self.rng
        self._onset = None
        if rng.random() >= p.respond:
            self._variant = "none"
            self._performance = kid.rest_performance()
            return
        chance = self.child.skill + (p.mirroring_gain if mirrored else 0.0) + (
            p.repeat_gain * self._prompts)
        if rng.random() < min(1.0, chance):
            variant = "correct"
        else:
            partial = [v for v in kid.VARIANTS[gesture] if v != "correct"]
            variant = partial[int(rng.integers(0, len(partial)))]
        if rng.random() < p.imitate_during_demo:
            onset = demo_start + float(rng.uniform(0.5, 1.5))
        else:
            onset = you_do_it + float(rng.uniform(*p.latency))
        self._variant = variant
        self._performance = kid.perform(self.config, self.child.body, gesture, variant, rng)
        self._perf_start = onset
        self._onset = onset

    # ---- sensing

    def _sense(self, t0: float, t1: float) -> None:
        """Kinect frames in [t0, t1): buffered while a grading window is open, mirrored
        onto NAO while the robot mirrors."""
        fps = self.config.kinect["fps"]
        first = self._frame_index
        last = math.ceil(t1 * fps - 1e-9)
        if last <= first:
            return
        self._frame_index = last
        t = np.arange(first, last, dtype=np.float64) / fps
        joints = kid.pose_joints(self.child.body, self._posture or self.child.home,
                                 self._performance, t - self._perf_start)
        k = self.config.kinect
        joints = joints + self.rng.normal(0.0, k["noise_sd"], joints.shape)
        keep = np.ones(len(t), dtype=bool)
        rate = k["loss_rate"] + k["loss_rate_per_shift"] * self._shifted
        if self.rng.random() < rate * (t1 - t0):
            self._lost_until = t0 + float(self.rng.exponential(k["loss_mean"]))
        keep &= t >= self._lost_until
        if self.rng.random() < k["glitch_rate"] * (t1 - t0):
            j = int(self.rng.integers(0, 6))
            joints[:, j] += self.rng.normal(0.0, k["glitch_size"], 3)
        t, joints = t[keep], joints[keep]
        if not len(t):
            return
        if self._window is not None:
            inside = (t >= self._window[0]) & (t < self._window[1])
            self._frames_t.extend(t[inside].tolist())
            self._frames_j.extend(joints[inside])
        if t[-1] < self._mirroring_until:
            mirrored = nao.mirror(Frames(t, joints))
            self.mirrored_frames += len(t)
            self.clamped_joints += int(mirrored.clamped.sum())
            self.outside_range += len(nao.outside(mirrored.angles))
            self.nao_pose = mirrored.frame(len(t) - 1)

    def _close_window(self) -> None:
        gesture = self.gestures[self.index]
        if self._frames_t:
            frames = Frames(np.asarray(self._frames_t), np.stack(self._frames_j))
        else:
            frames = Frames(np.zeros(0), np.zeros((0, 6, 3)))
        result = grade(frames, gesture, self.thresholds)
        self._grade = result
        self.band = band_of(result.score)
        self.step = "graded"
        action, start, mirrored, extra = self._prompt
        window = self._window or (self.now, self.now)
        self.trials.append(Trial(gesture, TRIAL_OF[self.phase], action, mirrored, extra, start,
                                 self._you_do_it, window[1], self._variant, self._onset,
                                 result.score, self.band,
                                 result.feedback if self.band != "correct" else ""))
        self.events.append((self.now, f"graded {gesture}: {result.score:.2f} ({self.band})"))
        self._window = None
        self._mirroring_until = -1.0
        self._performance = kid.rest_performance()

    def _next_gesture(self) -> None:
        self.events.append((self.now, f"{self.gestures[self.index]}: trials over"))
        self.index += 1
        self.phase, self.step, self.band, self.first_correct = "intro", "ready", None, False
        self._over_since = None
        self._prompts = 0
        self._grade = None


def _key(name: str) -> str:
    return atom_key(name)[1:-1]


__all__ = ["FEEDBACK", "ImitationWorld", "SimChild", "Trial", "band_of", "child_from_text",
           "draw_child"]
