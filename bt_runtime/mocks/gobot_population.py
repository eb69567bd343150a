"""The GoBot world's children: one simulated child's traits, drawn from the study's population.

`sample_child(world, rng)` draws one child (GoBot paper §4.1: 11 typically developing
children, 1.6-8.6 years, M = 3.8, SD = 2.0; the other traits from the sources given in
`gobot_world.toml`, [population]).  The draws are always the same ones in the same order,
so pinning one trait leaves the others as they were drawn.  `child_from_text(TEXT, world,
rng)` is `--child TEXT`: `key=value` pairs separated by commas or spaces; `seed=N` draws
the child from its own generator (so the same child meets any run seed), any trait
(`age`, `speed`, `step_length`, `steps_per_hour`, `interest_robot`, `interest_motion`,
`interest_bubbles`, `interest_lights`, `interest_sounds`, `wariness`) is pinned; a pinned
age sets the speed and step length that age has (plus the child's drawn deviation).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, fields

import numpy as np

from bt_runtime.mocks.gobot_config import STIMULI, Population, World
from bt_runtime.parameters import WorldError


@dataclass(frozen=True, slots=True)
class Child:
    """One simulated child: what makes it differ from the others."""

    age: float  # years
    speed: float  # preferred walking speed (m/s)
    step_length: float  # m
    steps_per_hour: float  # free-play walking, as Adolph et al. 2012 count it
    interest_robot: float
    interest_motion: float
    interest_bubbles: float
    interest_lights: float
    interest_sounds: float
    wariness: float  # per second, when the robot drives at it from close by

    def interest(self, stimulus: str) -> float:
        return float(getattr(self, f"interest_{stimulus}"))

    def as_json(self) -> dict[str, float]:
        return {f.name: round(float(getattr(self, f.name)), 6) for f in fields(self)}


CHILD_KEYS = tuple(f.name for f in fields(Child))
CHILD_RANGES = {"age": (0.0, 18.0), "speed": (0.0, 3.0), "step_length": (0.0, 1.5),
                "steps_per_hour": (0.0, 20_000.0), "interest_robot": (0.0, 1.0),
                "interest_motion": (0.0, 1.0), "interest_bubbles": (0.0, 1.0),
                "interest_lights": (0.0, 1.0), "interest_sounds": (0.0, 1.0),
                "wariness": (0.0, 10.0)}
"""The range of each trait `--child` may pin (years, m/s, m, steps per hour, interests as
chances, wariness per second): past them the numbers describe no toddler (issue 26)."""


def interpolate(table: tuple[tuple[float, float], ...], x: float) -> float:
    """Piecewise-linear interpolation in a table of (x, y) rows, flat beyond its ends."""
    if x <= table[0][0]:
        return table[0][1]
    for (x0, y0), (x1, y1) in zip(table, table[1:]):
        if x <= x1:
            return y0 + (y1 - y0) * (x - x0) / (x1 - x0)
    return table[-1][1]


def sample_child(world: World, rng: np.random.Generator,
                 overrides: dict[str, float] | None = None) -> Child:
    """Draw one child; `overrides` pin traits (an age given here drives speed and step)."""
    pop = world.population
    # Always the same draws in the same order, so pinning one trait leaves the others be.
    age_quantile = float(rng.random())
    z = rng.standard_normal(7)  # speed, steps/hour, the five interests
    a, b = pop.wariness
    wariness = float(rng.beta(a, b))
    fixed = dict(overrides or {})
    age = fixed.pop("age", None)
    if age is None:
        age = _truncated_lognormal_age(pop, age_quantile)
    speed = fixed.pop("speed", None)
    if speed is None:
        speed = interpolate(pop.speed_by_age, age) + pop.speed_sd * float(z[0])
        speed = min(pop.speed_max, max(pop.speed_min, speed))
    step = fixed.pop("step_length", None)
    if step is None:
        # Step length scales with the child's speed at a given age (cadence held).
        step = interpolate(pop.step_by_age, age) * speed / interpolate(pop.speed_by_age, age)
    values: dict[str, float] = {
        "age": age, "speed": speed, "step_length": step,
        "steps_per_hour": pop.steps_per_hour * math.exp(pop.steps_per_hour_sigma * z[1])}
    for i, name in enumerate(("robot", "motion") + STIMULI):
        median, sigma = getattr(pop, f"interest_{name}")
        values[f"interest_{name}"] = median * math.exp(sigma * float(z[2 + i]))
    values["wariness"] = wariness
    values.update(fixed)
    return Child(**{k: float(values[k]) for k in CHILD_KEYS})


def _truncated_lognormal_age(pop: Population, u: float) -> float:
    """The age at quantile `u` of a lognormal with the population's mean and SD,
    truncated to [age_min, age_max]."""
    sigma2 = math.log(1 + (pop.age_sd / pop.age_mean) ** 2)
    sigma, mu = math.sqrt(sigma2), math.log(pop.age_mean) - sigma2 / 2

    def cdf(x: float) -> float:
        return 0.5 * math.erfc(-(math.log(x) - mu) / (sigma * math.sqrt(2)))

    lo, hi = cdf(pop.age_min), cdf(pop.age_max)
    target = lo + u * (hi - lo)
    a, b = pop.age_min, pop.age_max
    for _ in range(60):  # bisection: exact enough, and the same on every machine
        m = (a + b) / 2
        if cdf(m) < target:
            a = m
        else:
            b = m
    return (a + b) / 2


def parse_child(text: str) -> tuple[int | None, dict[str, float]]:
    """`"age=3.5,seed=7"` (commas or spaces) → (seed or None, trait overrides)."""
    seed: int | None = None
    overrides: dict[str, float] = {}
    for item in re.split(r"[,\s]+", text.strip()):
        if not item:
            continue
        key, sep, value = item.partition("=")
        key = key.strip().replace("-", "_")
        if sep and (key in overrides or key == "seed" and seed is not None):
            raise WorldError(f"{key} is given twice ('{text.strip()}')", "--child")
        if not sep:
            raise WorldError(f"'{item}' is not key=value (keys: seed, {', '.join(CHILD_KEYS)})",
                             "--child")
        if key == "seed":
            try:
                seed = int(value)
            except ValueError:
                raise WorldError(f"seed={value} is not an integer", "--child") from None
            if seed < 0:
                raise WorldError(f"seed={value}: a seed is a whole number from 0", "--child")
            continue
        if key not in CHILD_KEYS:
            raise WorldError(f"unknown key '{key}' (keys: seed, {', '.join(CHILD_KEYS)})",
                             "--child")
        try:
            number = float(value)
        except ValueError:
            raise WorldError(f"{key}={value} is not a number", "--child") from None
        if not math.isfinite(number) or number < 0 or (key in ("age", "speed", "step_length",
                                                                "steps_per_hour")
                                                       and number == 0):
            raise WorldError(f"{key}={value} must be a positive number", "--child")
        low, high = CHILD_RANGES.get(key, (0.0, math.inf))
        if not low <= number <= high:
            raise WorldError(f"{key}={value} must lie in [{low:g}, {high:g}]", "--child")
        overrides[key] = number
    return seed, overrides


def child_from_text(text: str | None, world: World, rng: np.random.Generator) -> Child:
    """The child `--child TEXT` describes: drawn with its own `seed=N` if it gives one (else
    from `rng`), then with the traits it names pinned."""
    if text is None:
        return sample_child(world, rng)
    seed, overrides = parse_child(text)
    source = np.random.default_rng(seed) if seed is not None else rng
    return sample_child(world, source, overrides)
