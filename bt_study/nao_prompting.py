"""The NAO prompting study, simulated: Baraka et al.'s evaluation (§4) over a population.

`study(prompting_xml, session_xml, world_toml, children=11, seed=S)` draws `children`
children from the world's population (true profiles from its distributions), counterbalances
the first mode of the main phase (Exploit / Explore) and the first screen (left / right)
across them, runs each one's session (the session tree with the compiled prompting tree as
its SubTree) in the NAO prompting mock, and returns:

- `results` (`Results`, typed; `as_json()` is results.json): the settings; per child the
  robot log the paper kept (`Session`, §4.2: every press with its time, level and hit or
  timeout, per trial its phase, task, mode and screen), the assessment's samples, the
  estimated profile by eq. (1) and the true one; the `Summary` has, per mode and task, the
  hit rate, the presses to a hit and the mean explicitness (level) of the presses, and how
  well eq. (1) recovered the true profiles;
- `svg`: a figure of those measures (deterministic bytes);
- `report`: a markdown text that reads like a results section.

One `numpy.random.Generator` seeded with `seed` drives the whole study: the same seed gives
byte-identical results, figure and report.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from bt_runtime.mocks.nao_prompting import NaoPromptingMock, Session, run
from bt_runtime.mocks.nao_session import session_tree
from bt_runtime.mocks.nao_story import Trial
from bt_runtime.mocks.nao_world import TASKS, Profile, World, load_world
from bt_runtime.spec import Tree, from_xml
from bt_study.design import Progress, no_progress
from bt_study.figures import saved
from btsynth.precision import json_text
from ppddl.errors import BtsynthError

MODES = ("assess", "exploit", "explore")
CONDITIONS = (("exploit", "left"), ("explore", "right"), ("explore", "left"),
              ("exploit", "right"))


class StudyError(BtsynthError):
    """A study that cannot be run as asked (no children, profiles that do not fit)."""


@dataclass(frozen=True, slots=True)
class Measures:
    """Prompting sequences of one mode (and task): how many, how often a hit, how many
    presses to it, and how explicit the presses were (None where there is nothing to
    average)."""

    trials: int
    presses: int
    hit_rate: float | None
    presses_to_hit: float | None
    mean_level: float | None
    mean_hit_level: float | None

    @staticmethod
    def of(trials: Sequence[Trial]) -> Measures:
        hits = [t for t in trials if t.outcome == "hit"]
        presses = [p for t in trials for p in t.presses]
        return Measures(len(trials), len(presses),
                        len(hits) / len(trials) if trials else None,
                        _mean([len(t.presses) for t in hits]),
                        _mean([p.level for p in presses]),
                        _mean([p.level for t in hits for p in t.presses
                               if p.outcome == "hit"]))

    def as_json(self) -> dict[str, Any]:
        return {"trials": self.trials, "presses": self.presses, "hit_rate": self.hit_rate,
                "presses_to_hit": self.presses_to_hit, "mean_level": self.mean_level,
                "mean_hit_level": self.mean_hit_level}


@dataclass(frozen=True, slots=True)
class ModeMeasures:
    """One mode's measures over both tasks, and per task."""

    all: Measures
    by_task: Mapping[str, Measures]

    def as_json(self) -> dict[str, Any]:
        return self.all.as_json() | {"by_task": {t: m.as_json()
                                                 for t, m in self.by_task.items()}}


@dataclass(frozen=True, slots=True)
class Accuracy:
    """How well eq. (1) recovered one task's true levels over the children it estimated."""

    children: int
    exact: float | None
    within_one: float | None
    mean_error: float | None

    def as_json(self) -> dict[str, Any]:
        return {"children": self.children, "exact": self.exact,
                "within_one": self.within_one, "mean_error": self.mean_error}


@dataclass(frozen=True, slots=True)
class PressTally:
    """Presses at one level against the child's true level, and the share that got a hit."""

    presses: int
    hit_rate: float | None

    def as_json(self) -> dict[str, Any]:
        return {"presses": self.presses, "hit_rate": self.hit_rate}


@dataclass(frozen=True, slots=True)
class Summary:
    modes: Mapping[str, ModeMeasures]
    profile_accuracy: Mapping[str, Accuracy]
    per_press: Mapping[str, PressTally]  # by RELATIVE
    completed: int
    conditions: Mapping[str, int]  # "first mode/first screen" -> children
    mean_duration_s: float | None

    def as_json(self) -> dict[str, Any]:
        return {"modes": {m: v.as_json() for m, v in self.modes.items()},
                "profile_accuracy": {t: a.as_json() for t, a in self.profile_accuracy.items()},
                "per_press": {k: v.as_json() for k, v in self.per_press.items()},
                "completed": self.completed, "conditions": dict(self.conditions),
                "mean_duration_s": self.mean_duration_s}


@dataclass(frozen=True, slots=True)
class Results:
    """The study: its settings, every child's session, and the summary."""

    children: int
    seed: int
    hz: float
    world: World
    sessions: tuple[Session, ...]
    summary: Summary
    sources: Mapping[str, str] | None = None

    def as_json(self) -> dict[str, Any]:
        study: dict[str, Any] = {"children": self.children, "seed": self.seed,
                                 "hz": self.hz, "world": self.world.as_json()}
        if self.sources:
            study["sources"] = dict(self.sources)
        return {"study": study, "children": [c.as_json() for c in self.sessions],
                "summary": self.summary.as_json()}


@dataclass(frozen=True, slots=True)
class Study:
    results: Results
    svg: bytes
    report: str


def study(prompting_xml: str, session_xml: str, world_toml: str, *, children: int,
          seed: int, profiles: Sequence[Profile] | None = None,
          paths: tuple[str, str, str] = ("<prompting>", "<session>", "<world>")) -> Study:
    """Run the study from the three files' texts (see the module docstring)."""
    prompting = from_xml(prompting_xml, paths[0])
    session = from_xml(session_xml, paths[1])
    world = load_world(world_toml, paths[2])
    return study_trees(prompting, session, world, children=children, seed=seed,
                       profiles=profiles, session_path=paths[1])


def study_trees(prompting: Tree, session: Tree, world: World, *, children: int, seed: int,
                profiles: Sequence[Profile] | None = None, progress: Progress = no_progress,
                sources: dict[str, str] | None = None, session_path: str = "") -> Study:
    """Run the study with the trees and world given (see the module docstring); `sources`
    (e.g. where the prompting tree came from) goes into the results' settings; an error
    about the session tree names `session_path`, its file."""
    results = run_study(session_tree(session, prompting, session_path), world,
                        children=children, seed=seed, profiles=profiles, progress=progress)
    if sources:
        results = replace(results, sources=dict(sources))
    return Study(results, figure(results), report(results))


def conditions(children: int, rng: np.random.Generator) -> list[tuple[str, str]]:
    """(first mode, first screen) per child: the four combinations in turn, so that each
    occurs equally often (to one), each factor balanced; assigned in a random order."""
    order = [CONDITIONS[i % len(CONDITIONS)] for i in range(children)]
    return [order[i] for i in rng.permutation(children)]


def run_study(tree: Tree, world: World, *, children: int, seed: int,
              profiles: Sequence[Profile] | None = None,
              progress: Progress = no_progress) -> Results:
    """Run every child's session in `tree` (a session tree with its prompting SubTree);
    `progress` hears of each child done (`bt_study.design.Progress`)."""
    if children < 1:
        raise StudyError(f"a study needs at least one child, not {children}")
    if profiles is not None and len(profiles) != children:
        raise StudyError(f"{len(profiles)} profiles for {children} children")
    rng = np.random.default_rng(seed)
    assigned = conditions(children, rng)
    records = []
    progress(0, children, "C01")
    for i, (first_mode, first_screen) in enumerate(assigned):
        profile = profiles[i] if profiles is not None else world.draw_profile(rng)
        mock = NaoPromptingMock(world, profile, rng, first_mode=first_mode,
                                first_screen=first_screen, ident=f"C{i + 1:02d}")
        run(tree, mock)
        records.append(mock.record())
        progress(i + 1, children, f"C{i + 1:02d}")
    return Results(children, seed, world.session["hz"], world, tuple(records),
                   summarize(records))


# ---------------------------------------------------------------- measures


def summarize(children: Sequence[Session]) -> Summary:
    """Per mode (and per task within it): trials, hit rate, presses to a hit, mean level
    of the presses; the accuracy of eq. (1); counts of the counterbalanced conditions."""
    trials = [t for c in children for t in c.trials]
    modes = {mode: ModeMeasures(
        Measures.of([t for t in trials if t.mode == mode]),
        {task: Measures.of([t for t in trials if t.mode == mode and t.task == task])
         for task in TASKS}) for mode in MODES}
    accuracy = {}
    for task in TASKS:
        pairs = [(c.profile.of(task), c.true_profile.of(task)) for c in children
                 if c.profile is not None]
        n = len(pairs)
        accuracy[task] = Accuracy(
            n, sum(1 for e, t in pairs if e == t) / n if n else None,
            sum(1 for e, t in pairs if abs(e - t) <= 1) / n if n else None,
            sum(e - t for e, t in pairs) / n if n else None)
    counts: dict[str, int] = {}
    for c in children:
        key = f"{c.first_mode}/{c.first_screen}"
        counts[key] = counts.get(key, 0) + 1
    return Summary(modes, accuracy, per_press(children),
                   sum(1 for c in children if c.completed), dict(sorted(counts.items())),
                   _mean([c.duration_s for c in children]))


RELATIVE = ("below_2", "below_1", "at", "above")
"""A press's level l against the child's true level f: l <= f-2, f-1, f, l >= f+1."""


def per_press(children: Sequence[Session]) -> dict[str, PressTally]:
    """Presses and the share that got a hit, by the press's level against the child's true
    level (as the world's `[child.response]` is written), over every mode."""
    tally = {k: [0, 0] for k in RELATIVE}
    for c in children:
        for t in c.trials:
            f = c.true_profile.of(t.task)
            for p in t.presses:
                key = RELATIVE[min(3, max(0, p.level - f + 2))]
                tally[key][0] += 1
                tally[key][1] += p.outcome == "hit"
    return {k: PressTally(n, hits / n if n else None) for k, (n, hits) in tally.items()}


def _mean(values: Sequence[float]) -> float | None:
    return sum(values) / len(values) if values else None


# ---------------------------------------------------------------- figure and report


def figure(results: Results, format: str = "svg") -> bytes:
    """Per mode and task: hit rate, presses to a hit, mean level; and estimated against
    true levels.  SVG (or PNG) bytes, identical for identical results."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    summary = results.summary
    with matplotlib.rc_context({"svg.hashsalt": "btsynth-nao-prompting",
                                "svg.fonttype": "none", "font.size": 9}):
        fig, axes = plt.subplots(1, 4, figsize=(13, 3.2))
        width = 0.38
        for ax, key, title in zip(axes[:3], ("hit_rate", "presses_to_hit", "mean_level"),
                                  ("hit rate", "presses to a hit", "mean press level")):
            for k, task in enumerate(TASKS):
                values = [getattr(summary.modes[m].by_task[task], key) for m in MODES]
                ax.bar([i + (k - 0.5) * width for i in range(len(MODES))],
                       [v if v is not None else 0 for v in values], width,
                       label=task.upper(), color=("#4c72b0", "#dd8452")[k])
            ax.set_xticks(range(len(MODES)), [m.capitalize() for m in MODES])
            ax.set_title(title)
        axes[0].set_ylim(0, 1)
        axes[2].set_ylim(0, 4)
        ax = axes[3]
        for k, task in enumerate(TASKS):
            pairs = [(c.true_profile.of(task), c.profile.of(task))
                     for c in results.sessions if c.profile is not None]
            tally: dict[tuple[int, int], int] = {}
            for pair in pairs:
                tally[pair] = tally.get(pair, 0) + 1
            for (true, est), n in sorted(tally.items()):
                ax.scatter(true + (k - 0.5) * 0.25, est, s=18 + 14 * n,
                           color=("#4c72b0", "#dd8452")[k], alpha=0.8,
                           label=task.upper() if (true, est) == min(tally) else None)
        ax.plot([0.5, 5.5], [0.5, 5.5], color="#999999", linewidth=0.8)
        ax.set_xlim(0.5, 5.5)
        ax.set_ylim(0.5, 5.5)
        ax.set_xlabel("true level f")
        ax.set_ylabel("estimated level (eq. 1)")
        ax.set_title("profile estimation")
        ax.legend(frameon=False, loc="upper left")
        fig.tight_layout()
        return saved(fig, format)


def report(results: Results) -> str:
    """The study's results as a short markdown section."""
    summary = results.summary
    n, done = results.children, summary.completed
    completed = f"All {n} children completed both phases" if done == n else \
        f"{done} of {n} children completed both phases ({n - done} only the assessment)"
    minutes = (summary.mean_duration_s or 0.0) / 60
    lines = [f"# NAO prompting study (simulated): {n} children, seed {results.seed}", "",
             f"{completed}; sessions lasted {minutes:.1f} min on "
             f"average.  First mode and first screen were counterbalanced: "
             + ", ".join(f"{k} {v}" for k, v in summary.conditions.items()) + ".", "",
             "## Profile estimation (eq. 1, four assessment samples per task)", ""]
    for task in TASKS:
        a = summary.profile_accuracy[task]
        if a.children and a.exact is not None and a.within_one is not None \
                and a.mean_error is not None:
            lines.append(f"- {task.upper()}: exact for {a.exact * a.children:.0f} of "
                         f"{a.children} children ({a.exact:.0%}), within one level for "
                         f"{a.within_one:.0%}; mean error {a.mean_error:+.2f} levels.")
    lines += ["", "## Prompting, per mode", "",
              "| mode | task | trials | hit rate | presses to a hit | mean level | "
              "mean level of the hit |", "|---|---|---|---|---|---|---|"]
    for mode in MODES:
        for task in TASKS:
            m = summary.modes[mode].by_task[task]
            lines.append(f"| {mode.capitalize()} | {task.upper()} | {m.trials} | "
                         f"{_fmt(m.hit_rate, '.0%')} | {_fmt(m.presses_to_hit, '.2f')} "
                         f"| {_fmt(m.mean_level, '.2f')} | "
                         f"{_fmt(m.mean_hit_level, '.2f')} |")
    ex, xp = summary.modes["exploit"].all, summary.modes["explore"].all
    if ex.trials and xp.trials:
        lines += ["", f"Exploit got a hit in {_fmt(ex.hit_rate, '.0%')} of its sequences with "
                      f"presses of mean level {_fmt(ex.mean_level, '.2f')}; Explore in "
                      f"{_fmt(xp.hit_rate, '.0%')} at {_fmt(xp.mean_level, '.2f')}.  "
                      f"Exploit starts at "
                      f"the level the child responded to and rises one level after two "
                      f"misses (the least explicit press that works, §2.5); Explore draws "
                      f"every press uniformly."]
    response = results.world.child.response
    press = summary.per_press
    lines += ["", "## The child is not the robot's model", "",
              "The compiled tree plans with the hit chances of domains/nao_prompting.ppddl "
              "(by the press's level l against the child's level f); the simulated child "
              "answers with its own, `[child.response]` of the world file, which differ "
              "from them.  Per press, over every mode (a hit also needs the gaze shift "
              "before the 3.5 s timeout and the Wizard's click):", "",
              "| l against f | the child's chance | presses | hit rate |", "|---|---|---|---|"]
    for key, label in zip(RELATIVE, ("l ≤ f−2", "l = f−1", "l = f", "l ≥ f+1")):
        lines.append(f"| {label} | {getattr(response, key):.2f} | {press[key].presses} | "
                     f"{_fmt(press[key].hit_rate, '.0%')} |")
    lines += ["", "Synthetic data (`btsynth study nao-prompting`): simulated children and a "
              "simulated Wizard, not the paper's 11 children."]
    lines += ["", "![Per mode and task: hit rate, presses to a hit, mean press level; "
              "estimated against true levels](figure.svg)"]
    return "\n".join(lines) + "\n"


def _fmt(value: float | None, spec: str) -> str:
    return "-" if value is None else format(value, spec)


def results_json(results: Results) -> str:
    """The results as the text of `results.json` (stable key order, one indent)."""
    return json_text(results.as_json()) + "\n"

