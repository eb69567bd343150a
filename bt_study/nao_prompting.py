"""The NAO prompting study, simulated: Baraka et al.'s evaluation (§4) over a population.

`study(prompting_xml, session_xml, world_toml, children=11, seed=S)` draws `children`
children from the world's population (true profiles from its distributions), counterbalances
the first mode of the main phase (Exploit / Explore) and the first screen (left / right)
across them, runs each one's session (the session tree with the compiled prompting tree as
its SubTree) in the NAO prompting mock, and returns:

- `results`: `{"study": {...}, "children": [...], "summary": {...}}`; per child the robot
  log the paper kept (§4.2: every press with its time, level and hit or timeout, per trial
  its phase, task, mode and screen), the assessment's samples, the estimated profile by
  eq. (1) and the true one; the summary has, per mode and task, the hit rate, the presses
  to a hit and the mean explicitness (level) of the presses, and how well eq. (1)
  recovered the true profiles;
- `svg`: a figure of those measures (deterministic bytes);
- `report`: a markdown text that reads like a results section.

One `numpy.random.Generator` seeded with `seed` drives the whole study: the same seed gives
byte-identical results, figure and report.
"""

from __future__ import annotations

import io
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from bt_runtime.mocks.nao_prompting import NaoPromptingMock, run
from bt_runtime.mocks.nao_session import session_tree
from bt_runtime.mocks.nao_world import TASKS, Profile, World, load_world
from bt_runtime.spec import Tree, from_xml
from bt_study.design import Progress, no_progress
from btsynth.precision import json_text
from ppddl.errors import BtsynthError

MODES = ("assess", "exploit", "explore")
CONDITIONS = (("exploit", "left"), ("explore", "right"), ("explore", "left"),
              ("exploit", "right"))


class StudyError(BtsynthError):
    """A study that cannot be run as asked (no children, profiles that do not fit)."""


@dataclass(frozen=True, slots=True)
class Study:
    results: dict[str, Any]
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
                       profiles=profiles)


def study_trees(prompting: Tree, session: Tree, world: World, *, children: int, seed: int,
                profiles: Sequence[Profile] | None = None, progress: Progress = no_progress,
                sources: dict[str, str] | None = None) -> Study:
    """Run the study with the trees and world given (see the module docstring); `sources`
    (e.g. where the prompting tree came from) goes into results["study"]."""
    results = run_study(session_tree(session, prompting), world, children=children,
                        seed=seed, profiles=profiles, progress=progress)
    if sources:
        results["study"] = {**results["study"], "sources": dict(sources)}
    return Study(results, figure(results), report(results))


def conditions(children: int, rng: np.random.Generator) -> list[tuple[str, str]]:
    """(first mode, first screen) per child: the four combinations in turn, so that each
    occurs equally often (to one), each factor balanced; assigned in a random order."""
    order = [CONDITIONS[i % len(CONDITIONS)] for i in range(children)]
    return [order[i] for i in rng.permutation(children)]


def run_study(tree: Tree, world: World, *, children: int, seed: int,
              profiles: Sequence[Profile] | None = None,
              progress: Progress = no_progress) -> dict[str, Any]:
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
        records.append(mock.result())
        progress(i + 1, children, f"C{i + 1:02d}")
    return {"study": {"children": children, "seed": seed, "hz": world.session["hz"],
                      "world": world.as_json()},
            "children": records, "summary": summarize(records)}


# ---------------------------------------------------------------- measures


def summarize(children: list[dict[str, Any]]) -> dict[str, Any]:
    """Per mode (and per task within it): trials, hit rate, presses to a hit, mean level
    of the presses; the accuracy of eq. (1); counts of the counterbalanced conditions."""
    per_mode: dict[str, Any] = {}
    for mode in MODES:
        entry = _measures([t for c in children for t in c["trials"] if t["mode"] == mode])
        entry["by_task"] = {task: _measures([t for c in children for t in c["trials"]
                                             if t["mode"] == mode and t["task"] == task])
                            for task in TASKS}
        per_mode[mode] = entry
    accuracy = {}
    for task in TASKS:
        pairs = [(c["profile"][task], c["true_profile"][task]) for c in children
                 if c["profile"] is not None]
        accuracy[task] = {
            "children": len(pairs),
            "exact": sum(1 for e, t in pairs if e == t) / len(pairs) if pairs else None,
            "within_one": sum(1 for e, t in pairs if abs(e - t) <= 1) / len(pairs)
            if pairs else None,
            "mean_error": sum(e - t for e, t in pairs) / len(pairs) if pairs else None}
    counts: dict[str, int] = {}
    for c in children:
        key = f"{c['first_mode']}/{c['first_screen']}"
        counts[key] = counts.get(key, 0) + 1
    return {"modes": per_mode, "profile_accuracy": accuracy,
            "per_press": per_press(children),
            "completed": sum(1 for c in children if c["completed"]),
            "conditions": dict(sorted(counts.items())),
            "mean_duration_s": _mean([c["duration_s"] for c in children])}


RELATIVE = ("below_2", "below_1", "at", "above")
"""A press's level l against the child's true level f: l <= f-2, f-1, f, l >= f+1."""


def per_press(children: list[dict[str, Any]]) -> dict[str, Any]:
    """Presses and the share that got a hit, by the press's level against the child's true
    level (as the world's `[child.response]` is written), over every mode."""
    tally = {k: [0, 0] for k in RELATIVE}
    for c in children:
        for t in c["trials"]:
            f = c["true_profile"][t["task"]]
            for p in t["presses"]:
                d = p["level"] - f
                key = RELATIVE[min(3, max(0, d + 2))]
                tally[key][0] += 1
                tally[key][1] += p["outcome"] == "hit"
    return {k: {"presses": n, "hit_rate": hits / n if n else None}
            for k, (n, hits) in tally.items()}


def _measures(trials: list[dict[str, Any]]) -> dict[str, Any]:
    hits = [t for t in trials if t["outcome"] == "hit"]
    presses = [p for t in trials for p in t["presses"]]
    return {"trials": len(trials), "presses": len(presses),
            "hit_rate": len(hits) / len(trials) if trials else None,
            "presses_to_hit": _mean([len(t["presses"]) for t in hits]),
            "mean_level": _mean([p["level"] for p in presses]),
            "mean_hit_level": _mean([p["level"] for t in hits for p in t["presses"]
                                     if p["outcome"] == "hit"])}


def _mean(values: Sequence[float]) -> float | None:
    return sum(values) / len(values) if values else None


# ---------------------------------------------------------------- figure and report


def figure(results: dict[str, Any], format: str = "svg") -> bytes:
    """Per mode and task: hit rate, presses to a hit, mean level; and estimated against
    true levels.  SVG (or PNG) bytes, identical for identical results."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    summary = results["summary"]
    with matplotlib.rc_context({"svg.hashsalt": "btsynth-nao-prompting",
                                "svg.fonttype": "none", "font.size": 9}):
        fig, axes = plt.subplots(1, 4, figsize=(13, 3.2))
        width = 0.38
        for ax, key, title in zip(axes[:3], ("hit_rate", "presses_to_hit", "mean_level"),
                                  ("hit rate", "presses to a hit", "mean press level")):
            for k, task in enumerate(TASKS):
                values = [summary["modes"][m]["by_task"][task][key] for m in MODES]
                ax.bar([i + (k - 0.5) * width for i in range(len(MODES))],
                       [v if v is not None else 0 for v in values], width,
                       label=task.upper(), color=("#4c72b0", "#dd8452")[k])
            ax.set_xticks(range(len(MODES)), [m.capitalize() for m in MODES])
            ax.set_title(title)
        axes[0].set_ylim(0, 1)
        axes[2].set_ylim(0, 4)
        ax = axes[3]
        for k, task in enumerate(TASKS):
            pairs = [(c["true_profile"][task], c["profile"][task])
                     for c in results["children"] if c["profile"] is not None]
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
        out = io.BytesIO()
        if format == "svg":
            fig.savefig(out, format="svg", metadata={"Date": None})
        else:
            fig.savefig(out, format=format, dpi=110, metadata={"Software": None})
        plt.close(fig)
    return out.getvalue()


def report(results: dict[str, Any]) -> str:
    """The study's results as a short markdown section."""
    s, summary = results["study"], results["summary"]
    n, done = s["children"], summary["completed"]
    completed = f"All {n} children completed both phases" if done == n else \
        f"{done} of {n} children completed both phases ({n - done} only the assessment)"
    lines = [f"# NAO prompting study (simulated): {n} children, seed {s['seed']}", "",
             f"{completed}; sessions lasted {summary['mean_duration_s'] / 60:.1f} min on "
             f"average.  First mode and first screen were counterbalanced: "
             + ", ".join(f"{k} {v}" for k, v in summary["conditions"].items()) + ".", "",
             "## Profile estimation (eq. 1, four assessment samples per task)", ""]
    for task in TASKS:
        a = summary["profile_accuracy"][task]
        if a["children"]:
            lines.append(f"- {task.upper()}: exact for {a['exact'] * a['children']:.0f} of "
                         f"{a['children']} children ({a['exact']:.0%}), within one level for "
                         f"{a['within_one']:.0%}; mean error {a['mean_error']:+.2f} levels.")
    lines += ["", "## Prompting, per mode", "",
              "| mode | task | trials | hit rate | presses to a hit | mean level | "
              "mean level of the hit |", "|---|---|---|---|---|---|---|"]
    for mode in MODES:
        for task in TASKS:
            m = summary["modes"][mode]["by_task"][task]
            lines.append(f"| {mode.capitalize()} | {task.upper()} | {m['trials']} | "
                         f"{_fmt(m['hit_rate'], '.0%')} | {_fmt(m['presses_to_hit'], '.2f')} "
                         f"| {_fmt(m['mean_level'], '.2f')} | "
                         f"{_fmt(m['mean_hit_level'], '.2f')} |")
    ex, xp = summary["modes"]["exploit"], summary["modes"]["explore"]
    if ex["trials"] and xp["trials"]:
        lines += ["", f"Exploit got a hit in {ex['hit_rate']:.0%} of its sequences with "
                      f"presses of mean level {ex['mean_level']:.2f}; Explore in "
                      f"{xp['hit_rate']:.0%} at {xp['mean_level']:.2f}.  Exploit starts at "
                      f"the level the child responded to and rises one level after two "
                      f"misses (the least explicit press that works, §2.5); Explore draws "
                      f"every press uniformly."]
    response = s["world"]["child"]["response"]
    press = summary["per_press"]
    lines += ["", "## The child is not the robot's model", "",
              "The compiled tree plans with the hit chances of domains/nao_prompting.ppddl "
              "(by the press's level l against the child's level f); the simulated child "
              "answers with its own, `[child.response]` of the world file, which differ "
              "from them.  Per press, over every mode (a hit also needs the gaze shift "
              "before the 3.5 s timeout and the Wizard's click):", "",
              "| l against f | the child's chance | presses | hit rate |", "|---|---|---|---|"]
    for key, label in zip(RELATIVE, ("l ≤ f−2", "l = f−1", "l = f", "l ≥ f+1")):
        lines.append(f"| {label} | {response[key]:.2f} | {press[key]['presses']} | "
                     f"{_fmt(press[key]['hit_rate'], '.0%')} |")
    lines += ["", "Synthetic data (`btsynth study nao-prompting`): simulated children and a "
              "simulated Wizard, not the paper's 11 children."]
    lines += ["", "![Per mode and task: hit rate, presses to a hit, mean press level; "
              "estimated against true levels](figure.svg)"]
    return "\n".join(lines) + "\n"


def _fmt(value: float | None, spec: str) -> str:
    return "-" if value is None else format(value, spec)


def results_json(results: dict[str, Any]) -> str:
    """The results as the text of `results.json` (stable key order, one indent)."""
    return json_text(results) + "\n"

