"""Simulated ABA emotion-recognition sessions: a therapist who demonstrates, a child who answers.

The intervention is the ABA paper's (../shared/papers/aba_lfd.txt, §III): per session 9
discrete trials, three emotions of the six shown three times each; a trial is the SD (the
robot shows the emotion by body language, "How do I feel?"), the child's answer, then
social praise for a correct answer or the emotion's prompt ("I feel sad") after silence or
a wrong one, at most `max_prompts` prompts (then the next SD).  The therapist is a
demonstrator, not a tree: it follows those rules with slips at documented rates (a missed
praise, a praise after an error, another emotion's prompt); the child reacts only to what
the therapist does and which emotion the robot shows, with per-emotion response
probabilities.  Every number is in aba_world.toml, with its source or marked assumed.

`session(world, rng, index)` returns the session as demonstration records in the form
`btsynth fit` reads (`true_atoms`, `action`, `next_true_atoms`, atoms and actions spelled
as domains/aba_trial.ppddl grounds them), plus what the paper's tuple has (§IV.B): the
therapist's last behaviour and the child's utterance (`said`: the emotion word, or None
for silence).  All randomness comes from the one `numpy.random.Generator` passed in.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from bt_runtime.parameters import Parameters, Source, defaults_text, load

DEFAULTS_NAME = "aba_world.toml"
CORRECT, INCORRECT, SILENT = "correct", "incorrect", "silent"
START, SD, PRAISE = "start", "sd", "praise"
TRIALS_PER_SESSION = 9  # §III.C; the model's trial counter t0-t9 is written for it


@dataclass(frozen=True, slots=True)
class Answer:
    """The chances of a correct answer and of silence (the rest is a wrong word)."""

    correct: float
    silent: float

    @property
    def incorrect(self) -> float:
        return 1.0 - self.correct - self.silent


@dataclass(frozen=True, slots=True)
class World:
    """The session plan, the child and the therapist of aba_world.toml."""

    emotions: tuple[str, ...]
    emotions_per_session: int
    presentations: int
    max_prompts: int
    sd: Mapping[str, Answer]
    prompt: Mapping[str, Answer]
    wrong_prompt: Answer
    confusion: Mapping[str, Mapping[str, float]]  # target → wrong word → weight
    missed_praise: float
    praise_error: float
    wrong_prompt_rate: float

    @property
    def trials(self) -> int:
        return self.emotions_per_session * self.presentations

    def as_json(self) -> dict[str, Any]:
        def answer(a: Answer) -> dict[str, float]:
            return {"correct": a.correct, "incorrect": round(a.incorrect, 12),
                    "silent": a.silent}
        return {
            "session": {"emotions": list(self.emotions),
                        "emotions_per_session": self.emotions_per_session,
                        "presentations": self.presentations, "max_prompts": self.max_prompts},
            "child": {"sd": {e: answer(self.sd[e]) for e in self.emotions},
                      "prompt": {e: answer(self.prompt[e]) for e in self.emotions},
                      "wrong_prompt": answer(self.wrong_prompt),
                      "confusion": {e: dict(self.confusion[e]) for e in self.emotions}},
            "therapist": {"missed_praise": self.missed_praise,
                          "praise_error": self.praise_error,
                          "wrong_prompt": self.wrong_prompt_rate},
        }


def defaults() -> Source:
    """The documented defaults (package data beside this module)."""
    return Source(defaults_text("bt_runtime.mocks", DEFAULTS_NAME),
                  f"bt_runtime/mocks/{DEFAULTS_NAME}")


def default_world_text() -> str:
    """The documented defaults, as TOML text."""
    return defaults().text


FREE = frozenset({("child", "sd"), ("child", "prompt"), ("child", "confusion")})
"""Tables keyed by emotion: their keys are checked against `session.emotions` instead."""


def load_world(text: str | None = None, path: str = "<world>") -> World:
    """The defaults, with the TOML `text` (any subset of their keys) merged over them."""
    return _build(load(defaults(), None if text is None else Source(text, path), free=FREE))


def _answer(p: Parameters, name: str) -> Answer:
    p.table(name)
    answer = Answer(p.probability(f"{name}.correct"), p.probability(f"{name}.silent"))
    if answer.incorrect < -1e-12:
        raise p.error(name, f"has correct + silent = {answer.correct + answer.silent:g}, "
                            "more than 1")
    return answer


def _build(p: Parameters) -> World:
    emotions = p.value("session.emotions")
    if not isinstance(emotions, list) or len(emotions) < 2 or \
            not all(isinstance(e, str) and e for e in emotions) or \
            len(set(emotions)) != len(emotions):
        raise p.error("session.emotions", "must list two or more different names")
    per = p.integer("session.emotions_per_session", low=1, high=len(emotions))
    presentations = p.integer("session.presentations", low=1, high=100)
    if per * presentations != TRIALS_PER_SESSION:
        raise p.error("session.presentations",
                      f"× session.emotions_per_session is {per * presentations}, not the "
                      f"{TRIALS_PER_SESSION} trials of a session (§III.C) that "
                      "domains/aba_trial.ppddl counts")
    max_prompts = p.integer("session.max_prompts", low=3, high=3)
    tables = {}
    for key in ("sd", "prompt"):
        missing = [e for e in emotions if e not in p.table(f"child.{key}")]
        if missing:
            raise p.error(f"child.{key}", f"has no entry for {', '.join(missing)}")
        tables[key] = {e: _answer(p, f"child.{key}.{e}") for e in emotions}
    confusion: dict[str, dict[str, float]] = {}
    given = p.table("child.confusion")
    for e in emotions:
        weights = {w: 1.0 for w in emotions if w != e}
        for word in given.get(e, {}):
            if word not in weights:
                raise p.error(f"child.confusion.{e}.{word}", "is not another emotion")
            weights[word] = p.number(f"child.confusion.{e}.{word}", low=0.0, high=1e6)
        if sum(weights.values()) <= 0:
            raise p.error(f"child.confusion.{e}", "has every weight 0")
        confusion[e] = weights
    rates = [p.probability(f"therapist.{k}")
             for k in ("missed_praise", "praise_error", "wrong_prompt")]
    if rates[1] + rates[2] > 1:
        raise p.error("therapist.wrong_prompt", "+ therapist.praise_error is more than 1")
    return World(tuple(emotions), per, presentations, max_prompts, tables["sd"],
                 tables["prompt"], _answer(p, "child.wrong_prompt"), confusion, *rates)


# ---------------------------------------------------------------- the session


@dataclass
class _State:
    """Where a session is (mutable: the world state of one simulated session)."""

    target: str
    last: str  # START, SD, PRAISE, or the emotion of the last prompt
    response: str
    said: str | None
    trial: int
    prompts: int

    def atoms(self) -> list[str]:
        last = f"(last {self.last})" if self.last in (START, SD, PRAISE) \
            else f"(prompted {self.last})"
        return sorted([f"(target {self.target})", last, f"(response {self.response})",
                       f"(trial t{self.trial})", f"(prompts k{self.prompts})"])

    def over(self, world: World) -> bool:
        """The session's goal: the last trial praised, or failed after its last prompt."""
        return self.trial == world.trials and (
            self.last == PRAISE or self.prompts == world.max_prompts and
            self.response != CORRECT)


def action_text(behaviour: str) -> str:
    """A behaviour as the model's ground action: `(sd)`, `(praise)`, `(prompt sad)`."""
    return f"({behaviour})" if behaviour in (SD, PRAISE) else f"(prompt {behaviour})"


def behaviour_label(behaviour: str) -> str:
    """A behaviour as the paper's tables name it: SD, Social Praise, or the emotion's prompt."""
    return {SD: "SD", PRAISE: "Social Praise", START: "start"}.get(
        behaviour, behaviour.capitalize())


def plan(world: World, rng: np.random.Generator) -> list[str]:
    """A session's targets: `emotions_per_session` emotions, each `presentations` times, in a
    random order (§III.C)."""
    chosen = rng.choice(len(world.emotions), size=world.emotions_per_session, replace=False)
    targets = [world.emotions[int(i)] for i in chosen for _ in range(world.presentations)]
    return [targets[int(i)] for i in rng.permutation(len(targets))]


def therapist(world: World, state: _State, rng: np.random.Generator) -> str:
    """The demonstrator's next behaviour: the trial's rules (§III.A), with slips."""
    if state.last in (START, PRAISE):
        return SD
    capped = state.prompts >= world.max_prompts
    if state.response == CORRECT:
        if rng.random() < world.missed_praise and not (capped and state.trial == world.trials):
            return SD if capped else state.target
        return PRAISE
    if capped:
        return SD
    draw = rng.random()
    if draw < world.praise_error:
        return PRAISE
    if draw < world.praise_error + world.wrong_prompt_rate:
        others = [e for e in world.emotions if e != state.target]
        return others[int(rng.integers(len(others)))]
    return state.target


def child(world: World, target: str, behaviour: str, rng: np.random.Generator
          ) -> tuple[str, str | None]:
    """The child's response to `behaviour` in a trial showing `target`: (correct |
    incorrect | silent, the word said or None)."""
    if behaviour == SD:
        answer = world.sd[target]
    elif behaviour == target:
        answer = world.prompt[target]
    else:
        answer = world.wrong_prompt
    draw = rng.random()
    if draw < answer.correct:
        return CORRECT, target
    if draw < answer.correct + answer.silent:
        return SILENT, None
    if behaviour not in (SD, target):
        return INCORRECT, behaviour  # the echo of the wrong prompt's word
    words = world.confusion[target]
    names = list(words)
    weights = np.array([words[w] for w in names], dtype=float)
    return INCORRECT, names[int(rng.choice(len(names), p=weights / weights.sum()))]


def session(world: World, rng: np.random.Generator, index: int = 0) -> list[dict[str, Any]]:
    """One session's demonstration records, in order (see the module docstring)."""
    targets = plan(world, rng)
    state = _State(targets[0], START, SILENT, None, 0, 0)
    records: list[dict[str, Any]] = []
    while not state.over(world):
        behaviour = therapist(world, state, rng)
        before, last, said = state.atoms(), state.last, state.said
        trial_target = state.target
        if behaviour == SD:
            state.trial += 1
            state.prompts = 0
            state.target = targets[state.trial - 1]
            state.last = SD
            state.response, state.said = child(world, state.target, SD, rng)
        elif behaviour == PRAISE:
            state.last, state.response, state.said = PRAISE, SILENT, None
        else:
            state.prompts += 1
            state.last = behaviour
            state.response, state.said = child(world, state.target, behaviour, rng)
        records.append({
            "session": index, "step": len(records), "trial": state.trial,
            "target": trial_target, "last": last, "said": said,
            "true_atoms": before, "action": action_text(behaviour),
            "behaviour": behaviour, "next_true_atoms": state.atoms()})
    return records


def sessions(world: World, count: int, rng: np.random.Generator) -> list[list[dict[str, Any]]]:
    """`count` sessions, one after another from the same generator."""
    return [session(world, rng, i) for i in range(count)]
