"""The NAO prompting world: a NAO robot, two screens, a child and a hidden Wizard.

Baraka et al. (../shared/papers/nao_prompting.txt) tell a story with a NAO robot that
prompts an autistic child: JATT moves the child's gaze from the robot to a target screen,
NAME back to the robot, each with four presses of rising explicitness (Table 1).  This mock
binds the leaves of two trees at once:

- the compiled prompting tree (`domains/nao_prompting.ppddl`): its conditions are the atoms
  of the current prompting sequence — `(task t)`, `(mode m)`, `(profile fK)` (the estimate
  for the current task), `(presses nK)` (presses finished), `(hit)`, `(drawn pL)` — and its
  actions are the presses `(press pL)` (level L of the running sequence's task; a tree of a
  model with the task in its state may name it, `(press t pL)`, and is refused a press of
  the other task), stateful actions RUNNING while the press lasts:
  until the Wizard's hit (SUCCESS) or until the session's Timeout halts them (a miss), and
  `(draw)`, Explore's uniform draw of the next level;
- the session tree (`domains/nao_prompting_session.xml`, Fig. 3's timeline): introducing
  the robot and the characters, choosing the screen, starting a task in a mode, telling the
  story, the 12 s snippet, the black screens and the next image, recording the levels,
  estimating the profile by eq. (1), the cartoon theme, the goodbye.

Whatever the trees do, the mock ends a prompting sequence itself on a hit or after the
fourth press without one, and refuses presses after that.  The robot's log is what the
paper kept (§4.2): every press with its time, task, mode, level, screen, and hit or
timeout; TTS lines, screens, gaze shifts and Wizard clicks go to an event log.
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from bt_runtime.engine import FAILURE, RUNNING, SUCCESS, Leaf, Status
from bt_runtime.mocks.nao_session import SCREENS, assessment_screens, main_screens
from bt_runtime.mocks.nao_story import EPS, MODES, Press, Storytelling, Trial, log_time
from bt_runtime.mocks.nao_world import TASKS, Child, Profile, Shift, Wizard, World
from bt_runtime.mocks.table import leaf_key
from bt_runtime.spec import Tree, TreeError
from bt_runtime.world import LIMITS, Limits, Registration, Step, simulate
from bt_runtime.world import World as WorldProtocol

SESSION_ACTIONS = ("IntroduceRobot", "IntroduceCharacter", "TellStory", "ChooseScreen",
                   "StartTask", "PlaySnippet", "BlackScreens", "ShowNextImage",
                   "RecordLevels", "EstimateProfile", "PlayTheme", "EndSession")
PRESS = re.compile(r"^\W*press(?:\W+(jatt|name))?\W+p([1-4])\W*$", re.IGNORECASE)
ROUNDS = 8  # prompting rounds in one tick without a press before a sequence is aborted


@dataclass(frozen=True, slots=True)
class Session:
    """One child's session as the robot's log keeps it (§4.2): who, in which counterbalanced
    order, the assessment's samples and eq. (1)'s estimate (None when the child left after
    the assessment), and every prompting sequence."""

    ident: str
    true_profile: Profile
    first_mode: str
    first_screen: str
    samples: Mapping[str, tuple[int, ...]]
    profile: Profile | None
    completed: bool
    duration_s: float
    trials: tuple[Trial, ...]

    def as_json(self) -> dict[str, Any]:
        return {"id": self.ident, "true_profile": self.true_profile.as_json(),
                "first_mode": self.first_mode, "first_screen": self.first_screen,
                "samples": {t: list(v) for t, v in self.samples.items()},
                "profile": self.profile.as_json() if self.profile else None,
                "completed": self.completed, "duration_s": self.duration_s,
                "trials": [t.as_json() for t in self.trials]}


class NaoPromptingMock(Storytelling, WorldProtocol):
    """The world of one session with one child (see the module docstring)."""

    def __init__(self, world: World, profile: Profile, rng: np.random.Generator, *,
                 first_mode: str, first_screen: str, ident: str = "child") -> None:
        if first_mode not in ("exploit", "explore"):
            raise TreeError(f"the first mode of the main phase is exploit or explore, not "
                            f"{first_mode!r}")
        if first_screen not in SCREENS:
            raise TreeError(f"the first screen is left or right, not {first_screen!r}")
        self.world, self.profile, self.rng, self.ident = world, profile, rng, ident
        self.first_mode, self.first_screen = first_mode, first_screen
        self.child = Child(profile, world.child, rng)
        self.wizard = Wizard(world.wizard, rng)
        self.screens_plan = {"assessment": list(assessment_screens(first_screen)),
                             "main": list(main_screens(rng))}
        self.ticks, self.time, self.period = 0, 0.0, 1.0 / world.session["hz"]
        self.trials: list[Trial] = []
        self.current: Trial | None = None
        self.screen: str | None = None  # the screen chosen for the next JATT
        self.samples: dict[str, list[int]] = {t: [] for t in TASKS}
        self.estimate: Profile | None = None
        self.screens = {"left": "still", "right": "still"}
        self.robot: dict[str, Any] = {"head": "child", "pointing": None, "leds": None,
                                      "arm": None, "speaking": None}
        self.events: list[dict[str, Any]] = []
        self.counters = {"character": 0, "part": 0}
        self.busy: dict[int, float] = {}  # leaf uid -> when its activity ends
        self.over, self.completed, self.dropped = False, False, False
        self._rounds = (-1, 0)  # (tick, prompting rounds in it without a press)

    # ------------------------------------------------------------ the world protocol

    def registration(self) -> Registration:
        """The session's actions and its two conditions by model ID; the prompting
        sequence's atoms as conditions; the presses and Explore's draw as actions."""
        registration = Registration()
        for ident, (kind, call) in self.session_leaves().items():
            if kind == "stateful":
                registration.action(ident, call, self._until_done, self._stop)
            else:
                registration.sync_action(ident, call)
        registration.condition("PromptingOver", lambda leaf: self._prompting_over())
        registration.condition("LastTaskHit", lambda leaf: self._last_hit())
        levels = [f"p{level}" for level in range(1, 5)]
        atoms = [f"(task {t})" for t in TASKS] + [f"(mode {m})" for m in MODES]
        atoms += [f"(presses n{k})" for k in range(5)] + ["(hit)"]
        atoms += [f"(profile f{k})" for k in range(1, 6)] + [f"(drawn {p})" for p in levels]
        for atom in atoms:
            registration.condition(atom, self._holds)
        for task in ("", *(f"{t} " for t in TASKS)):
            for level in levels:
                registration.action(f"(press {task}{level})", self._press, self._pressing,
                                    self._missed)
        return registration.sync_action("(draw)", self._draw)

    def observe(self) -> tuple[str, ...]:
        return tuple(sorted(self.atoms()))

    def advance(self, period: float) -> bool:
        start = self.time
        self.ticks += 1
        self.time = self.ticks * self.period
        # A press's own video acts through the child's response to the press; what draws a
        # wandering gaze is the story's video (the snippet, the theme).
        videos = frozenset(s for s, what in self.screens.items() if what in ("snippet", "theme"))
        for shift in self.child.step(start, self.time, videos):
            self._saw(shift)
        for click, trial in self.wizard.clicks(self.time):
            self._click(click, trial)
        if self.time >= self.world.session["max_session_s"] - EPS and not self.over:
            self.over = True
            self._event("note", text="the session ran out of time; the run stops here")
        return not self.over

    def atoms(self) -> set[str]:
        """The atoms of the current prompting sequence, in PPDDL form."""
        trial = self.current
        if trial is None:
            return set()
        atoms = {f"(task {trial.task})", f"(mode {trial.mode})",
                 f"(presses n{min(trial.finished, 4)})"}
        if self.estimate is not None:
            atoms.add(f"(profile f{self.estimate.of(trial.task)})")
        if trial.hit:
            atoms.add("(hit)")
        if trial.drawn is not None:
            atoms.add(f"(drawn p{trial.drawn})")
        return atoms

    def state(self) -> dict[str, Any]:
        """The continuous state, for a per-tick log: gaze, screens, the robot."""
        trial = self.current
        return {"gaze": self.child.gaze, "screens": dict(self.screens),
                "robot": dict(self.robot),
                "press": None if trial is None or trial.running is None else
                {"task": trial.task, "level": trial.running.level}}

    # ------------------------------------------------------------ results

    def record(self) -> Session:
        """This child's session, as the robot's log keeps it."""
        return Session(self.ident, self.profile, self.first_mode, self.first_screen,
                       {t: tuple(v) for t, v in self.samples.items()}, self.estimate,
                       self.completed, log_time(self.time), tuple(self.trials))

    def result(self) -> dict[str, Any]:
        """This child's record, as the study's results.json holds it."""
        return self.record().as_json()

    def note(self, text: str) -> None:
        """Something the log should say about the run."""
        self._event("note", text=text)

    def log(self) -> dict[str, Any]:
        """The robot's log and the event log, with the world's parameters as a header."""
        return {"world": self.world.as_json(), **self.result(), "events": self.events}

    # ------------------------------------------------------------ the prompting leaves

    def _holds(self, leaf: Leaf) -> bool:
        return leaf_key(leaf.name, leaf.model_id) in {leaf_key(a, "") for a in self.atoms()}

    def _prompting_over(self) -> bool:
        trial = self.current
        if trial is None or trial.over:
            return True
        # A prompting tree that finishes without pressing would loop within one tick:
        # after a few rounds without a press, the sequence ends here (aborted).
        if trial.running is None:
            rounds = self._rounds[1] + 1 if self._rounds[0] == self.ticks else 1
            self._rounds = (self.ticks, rounds)
            if rounds > ROUNDS:
                self._event("note", text="the prompting tree did not press: sequence aborted")
                trial.aborted = True
                self._end_trial(trial)
                return True
        return False

    def _last_hit(self) -> bool:
        return bool(self.trials) and self.trials[-1].hit

    def _draw(self, leaf: Leaf) -> Status:
        trial = self.current
        if trial is None or trial.over or trial.mode != "explore":
            self._event("refused", what="draw", why="no Explore sequence is running")
            return FAILURE
        trial.drawn = int(self.rng.integers(1, 5))
        self._event("draw", level=trial.drawn)
        return SUCCESS

    def _press(self, leaf: Leaf) -> Status:
        match = PRESS.match(leaf.name or "") or PRESS.match(leaf.model_id.replace("_", " "))
        assert match is not None  # bound only to leaves that match
        trial = self.current
        task = match.group(1).lower() if match.group(1) else \
            trial.task if trial is not None else "the running task"
        level = int(match.group(2))
        why = None if trial is not None and not trial.over and trial.task == task else \
            "no sequence is running" if trial is None else \
            "the sequence is over" if trial.over else f"the task is {trial.task}"
        if why is not None:
            if trial is not None:
                trial.refused += 1
            self._event("refused", what=f"press {task} p{level}", why=why)
            return FAILURE
        assert trial is not None
        press = Press(level, self.time, trial.drawn if trial.mode == "explore" else None)
        trial.presses.append(press)
        self._perform(trial, level)
        target = trial.screen if task == "jatt" else "robot"
        responds = self.child.perceive_press(task, level, str(target), self.time)
        self._event("press", task=task, mode=trial.mode, level=level, screen=trial.screen,
                    responds=responds)
        return RUNNING

    def _pressing(self, leaf: Leaf) -> Status:
        trial = self.current
        if trial is None or trial.running is None:
            return SUCCESS if trial is not None and trial.hit else FAILURE
        return RUNNING

    def _missed(self, leaf: Leaf) -> None:
        trial = self.current
        if trial is None or trial.running is None:
            return  # the press already ended with a hit
        press = trial.running
        press.end, press.outcome = self.time, "timeout"
        trial.drawn = None
        self._relax(trial)
        self._event("timeout", task=trial.task, level=press.level)
        if trial.finished >= 4:
            self._end_trial(trial)

    def _perform(self, trial: Trial, level: int) -> None:
        """What the robot does for a press (Table 1), logged as it would be seen."""
        name, text = self.world.robot["name"], self.world.lines
        if trial.task == "jatt":
            side = str(trial.screen)
            self.robot["head"] = f"screen-{side}"
            line = (text["jatt_p1"] if level == 1 else text["jatt_p2"]).format(name=name)
            self.robot["pointing"] = side if level >= 2 else None
            other = "right" if side == "left" else "left"
            self.screens[other] = "still"
            self._set_screen(side, "video" if level == 4 else
                             "video-muted" if level == 3 else "still")
        else:
            self.robot["head"] = "child"
            line = (text["name_p1"] if level == 1 else text["name_p2"]).format(name=name)
            self.robot["leds"] = "blink" if level >= 3 else None
            self.robot["arm"] = "wave" if level == 4 else None
        self._say(line)

    def _relax(self, trial: Trial) -> None:
        """A press ended: the robot stops its elements at once."""
        self.robot.update(head="child", pointing=None, leds=None, arm=None, speaking=None)
        if trial.task == "jatt" and trial.screen is not None:
            if self.screens[trial.screen] in ("video", "video-muted"):
                self._set_screen(trial.screen, "still")

    def _saw(self, shift: Shift) -> None:
        self._event("gaze", source=shift.source, target=shift.target, cause=shift.cause)
        trial = self.current
        if trial is not None and not trial.over and trial.presses:
            target = trial.screen if trial.task == "jatt" else "robot"
            self.wizard.see(shift, target, trial.ident)

    def _click(self, when: float, ident: int) -> None:
        trial = self.current
        if trial is None or trial.ident != ident or trial.over or trial.running is None:
            self._event("click", at=log_time(when), counted=False)
            return
        press = trial.running
        press.end, press.outcome = self.time, "hit"
        trial.hit = True
        self._relax(trial)
        self._event("click", at=log_time(when), counted=True, task=trial.task, level=press.level)
        self._end_trial(trial)

    def _end_trial(self, trial: Trial) -> None:
        trial.over, trial.drawn = True, None
        self._event("sequence", task=trial.task, mode=trial.mode,
                    outcome="hit" if trial.hit else "timeout", presses=len(trial.presses))

# ---------------------------------------------------------------- running a session


def run(tree: Tree, mock: NaoPromptingMock, *, record: bool = False,
        path: str = "", limits: Limits = LIMITS) -> list[Step]:
    """Tick the session `tree` (see `nao_session.session_tree`) in `mock` until the session
    is over, the child has left, or the tree has finished (then halt it).  With `record`,
    return a step per tick (atoms, actions, status, trace and the mock's state); without,
    run lean and return no steps."""
    steps, engine = simulate(tree, mock, hz=mock.world.session["hz"], until_done=True,
                             record=record, path=path, limits=limits)
    if engine.last is not RUNNING and not mock.over:
        mock.note(f"the session tree returned {engine.last} before the session was over")
    return steps


def simulation_json(mock: NaoPromptingMock, steps: list[Step]) -> dict[str, Any]:
    """The JSON log of one simulated session (DESIGN.md §9): the world's parameters, the
    child's record (the robot log), the events, and a record per tick with the mock's
    state (gaze, screens, robot)."""
    return {**mock.log(), "steps": [{**step.as_json(), "time": log_time(step.time)}
                                    for step in steps]}


# ---------------------------------------------------------------- one child, from files


def parse_child(text: str) -> Profile:
    """`f_jatt=2,f_name=3` → Profile(2, 3) (levels 1-5; both tasks required)."""
    values: dict[str, int] = {}
    for part in (p.strip() for p in text.split(",") if p.strip()):
        key, sep, value = part.partition("=")
        key = key.strip().lower()
        if not sep or key not in ("f_jatt", "f_name") or not value.strip().isdigit() \
                or not 1 <= int(value) <= 5:
            raise TreeError(f"--child takes f_jatt=L,f_name=L with levels 1-5, not "
                            f"'{part}'")
        if key in values:
            raise TreeError(f"--child gives {key} twice ('{text}')")
        values[key] = int(value)
    if set(values) != {"f_jatt", "f_name"}:
        raise TreeError(f"--child needs both f_jatt and f_name, not '{text}'")
    return Profile(values["f_jatt"], values["f_name"])


def simulate_session(prompting: Tree, session: Tree, world: World, *, profile: Profile | None,
                     seed: int, first_mode: str | None = None, first_screen: str | None = None,
                     record: bool = True, path: str = "") -> dict[str, Any]:
    """One child's session: the session tree with `prompting` as its SubTree, in `world`.
    The first mode and screen are drawn from the seed unless given, then the child's
    profile from the world's population unless given.  Returns the JSON log
    (`simulation_json`; with `record=False`, without the per-tick steps)."""
    mock, steps = run_session(prompting, session, world, profile=profile, seed=seed,
                              first_mode=first_mode, first_screen=first_screen, record=record,
                              path=path)
    return simulation_json(mock, steps) if record else mock.log()


def run_session(prompting: Tree, session: Tree, world: World, *, profile: Profile | None,
                seed: int, first_mode: str | None = None, first_screen: str | None = None,
                record: bool = True, path: str = "", limits: Limits = LIMITS
                ) -> tuple[NaoPromptingMock, list[Step]]:
    """`simulate_session`'s run: the mock after the session, and the steps (with
    `record`), within `limits`."""
    from bt_runtime.mocks.nao_session import session_tree

    tree = session_tree(session, prompting, path)
    rng = np.random.default_rng(seed)
    mode = first_mode or ("exploit", "explore")[int(rng.integers(2))]
    screen = first_screen or SCREENS[int(rng.integers(2))]
    child = profile if profile is not None else world.draw_profile(rng)
    mock = NaoPromptingMock(world, child, rng, first_mode=mode, first_screen=screen)
    return mock, run(tree, mock, record=record, path=path, limits=limits)


def describe(log: dict[str, Any]) -> list[str]:
    """The robot log as lines of text: one per prompting sequence."""
    lines = [f"true profile JATT {log['true_profile']['jatt']}, NAME "
             f"{log['true_profile']['name']}; first mode {log['first_mode']}, first screen "
             f"{log['first_screen']}"]
    for trial in log["trials"]:
        presses = " ".join(f"p{p['level']}{'*' if p['outcome'] == 'hit' else ''}"
                           for p in trial["presses"])
        where = f" {trial['screen']}" if trial["screen"] else ""
        start = trial["presses"][0]["time"] if trial["presses"] else 0.0
        lines.append(f"{start:8.1f} s  {trial['phase']:<10} {trial['task'].upper():<4} "
                     f"{trial['mode']:<7}{where:<6}  {presses:<14} {trial['outcome']}")
    profile = log["profile"]
    if profile:
        lines.append(f"samples JATT {log['samples']['jatt']}, NAME {log['samples']['name']}"
                     f" -> estimated profile JATT {profile['jatt']}, NAME {profile['name']}")
    lines.append(f"{'completed' if log['completed'] else 'not completed'} after "
                 f"{log['duration_s']:.1f} s")
    return lines
