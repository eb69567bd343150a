"""How the simulated GoBot study's result depends on the world: over seeds, and one parameter
at a time.

    .venv/bin/python bench/gobot_study_sensitivity.py reproduce --seeds 20 [--world FILE]
    .venv/bin/python bench/gobot_study_sensitivity.py sensitivity --seeds 10 [--only NAME ...]

`reproduce` runs the whole study (11 children, control / M-BT / S-BT / LIDAR, 5-minute
phases at 10 Hz, the S-BT compiled from domains/gobot.ppddl) for seeds 0..N-1 in the
documented world and reports how often the paper's findings come out: the RM-ANOVA on the
child-robot distance significant with both BT phases closer than control by Tukey (p < .05;
the paper: F(2, 20) = 16.5, p < .001, eta2 = .466, 9 and 10 of 11 closer), M-BT and S-BT
significantly different (the paper: not), and the LIDAR baseline against control.

`sensitivity` repeats the study (without the LIDAR baseline) with one parameter of the world
set to a low and a high value, every other parameter as documented, the same seeds for
every setting, and prints one row per setting.  The values are round multiples of the
documented ones (or the other plausible choice, e.g. keep-away stopping at the DSI boundary)
— picked to bracket the documented value, not to move the result.  Prints markdown.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from bt_runtime.mocks.gobot_config import default_world_text, load_world  # noqa: E402
from bt_runtime.spec import Tree, from_xml  # noqa: E402
from bt_study.gobot import run_study  # noqa: E402
from bt_study.within import Condition  # noqa: E402
from bt_synth import pipeline  # noqa: E402

ALPHA = 0.05


# ---------------------------------------------------------------- the settings


def _room(mats_x: int, mats_y: int) -> str:
    """A room of mats_x x mats_y mats: the four toys kept in their corners' places relative
    to the walls (each as far from its two walls as in the documented room), the robot in
    the middle."""
    defaults = load_world()
    space = defaults.space
    w, h = space.mat * mats_x, space.mat * mats_y
    toys = []
    for toy in space.toys:
        x0, y0, x1, y1 = toy.box
        if (x0 + x1) / 2 > space.width / 2:  # right half: keep its gap to the right wall
            x0, x1 = w - (space.width - x0), w - (space.width - x1)
        if (y0 + y1) / 2 > space.height / 2:
            y0, y1 = h - (space.height - y0), h - (space.height - y1)
        toys.append(f'[[space.toys]]\nname = "{toy.name}"\n'
                    f"box = [{x0:.3f}, {y0:.3f}, {x1:.3f}, {y1:.3f}]\n")
    return (f"[space]\nmats_x = {mats_x}\nmats_y = {mats_y}\n" + "".join(toys) +
            f"[robot]\nstart = [{w / 2:.3f}, {h / 2:.3f}, 0.0]\n")


def _durations(scale: float) -> str:
    world = load_world()
    return "[durations]\n" + "".join(f"{name} = {seconds * scale:g}\n"
                                     for name, seconds in world.durations)


def _median(key: str, scale: float) -> str:
    median, sigma = getattr(load_world().population, key)
    return f"[population]\n{key} = [{median * scale:g}, {sigma:g}]\n"


def _speeds(scale: float) -> str:
    pop = load_world().population
    rows = ", ".join(f"[{a:g}, {v * scale:g}]" for a, v in pop.speed_by_age)
    return f"[population]\nspeed_by_age = [{rows}]\nspeed_max = {pop.speed_max * scale:g}\n"


def _reach(scale: float) -> str:
    pop = load_world().population
    return "[population]\n" + "".join(
        f"{key} = {getattr(pop, key) * scale:g}\n"
        for key in ("reach_bubbles", "reach_lights", "reach_sounds", "reach_motion"))


@dataclass(frozen=True)
class Setting:
    group: str  # robot | room | child | session
    name: str
    documented: str
    low: tuple[str, str]  # (shown value, TOML override)
    high: tuple[str, str]
    fresh: tuple[bool, bool] = (False, False)


def settings() -> list[Setting]:
    w = load_world()
    r, pop = w.robot, w.population

    def robot(key: str, low: float, high: float) -> Setting:
        return Setting("robot", f"robot.{key}", f"{getattr(r, key):g}",
                       (f"{low:g}", f"[robot]\n{key} = {low}\n"),
                       (f"{high:g}", f"[robot]\n{key} = {high}\n"))

    def child(key: str, low: float, high: float) -> Setting:
        return Setting("child", f"population.{key}", f"{getattr(pop, key):g}",
                       (f"{low:g}", f"[population]\n{key} = {low}\n"),
                       (f"{high:g}", f"[population]\n{key} = {high}\n"))

    def interest(key: str) -> Setting:
        median = getattr(pop, key)[0]
        return Setting("child", f"population.{key} (median)", f"{median:g}",
                       (f"{median / 2:g}", _median(key, 0.5)), (f"{median * 2:g}", _median(key, 2)))

    return [
        robot("keep_away_range", 0.91, 2.5),
        robot("follow_standoff", 0.45, 0.9),
        robot("follow_speed", 0.2, 0.6),
        robot("keep_away_speed", 0.2, 0.6),
        Setting("robot", "durations (all, x)", "1", ("0.5", _durations(0.5)),
                ("2", _durations(2.0))),
        Setting("robot", "robot.start", "middle (2.135, 1.83)",
                ("left wall (0.5, 1.83)", "[robot]\nstart = [0.5, 1.83, 0.0]\n"),
                ("bottom wall (2.135, 0.4)", "[robot]\nstart = [2.135, 0.4, 1.5708]\n")),
        Setting("room", "space (mats)", "7 x 6", ("5 x 4", _room(5, 4)), ("9 x 8", _room(9, 8))),
        Setting("session", "phases", "back to back", ("fresh every phase", ""),
                ("back to back", ""), fresh=(True, False)),
        interest("interest_robot"),
        interest("interest_motion"),
        interest("interest_bubbles"),
        interest("interest_lights"),
        interest("interest_sounds"),
        Setting("child", "population.wariness (Beta)", "[2, 6] (mean .25)",
                ("[1, 9] (mean .1)", "[population]\nwariness = [1.0, 9.0]\n"),
                ("[4, 4] (mean .5)", "[population]\nwariness = [4.0, 4.0]\n")),
        Setting("child", "population.reach_* (x)", "1", ("0.5", _reach(0.5)), ("2", _reach(2.0))),
        Setting("child", "population.speed_by_age (x)", "1", ("0.8", _speeds(0.8)),
                ("1.2", _speeds(1.2))),
        child("steps_per_hour", pop.steps_per_hour / 2, pop.steps_per_hour * 2),
        child("toy_weight", 0.5, 2.0),
        child("floor_weight", 0.3, 1.2),
        child("play_distance", 0.45, 0.9),
        child("bubble_cloud", 0.5, 1.5),
        child("retreat_distance", 0.6, 2.0),
        child("personal_distance", 0.6, 1.2),
        child("habituation", 20.0, 180.0),
    ]


# ---------------------------------------------------------------- one study, summarised


@lru_cache(maxsize=1)
def trees() -> dict[str, Tree]:
    from btsynth.cli.files import Files
    from ppddl.resolve import Library
    model = Library(Files()).model(str(ROOT / "domains/gobot.ppddl"), None)
    return {"M-BT": from_xml((ROOT / "domains/gobot_manual.xml").read_text(),
                             "domains/gobot_manual.xml"),
            "S-BT": _synthesized(model.domain, model.problem),
            "LIDAR": from_xml((ROOT / "domains/gobot_lidar.xml").read_text(),
                              "domains/gobot_lidar.xml")}


def _synthesized(domain: Any, problem: Any) -> Tree:
    synthesis = pipeline.run(domain, problem).synthesis
    return synthesis.tree


def one(job: tuple[str, bool, int, bool, float]) -> dict[str, Any]:
    """Run one study (world override, fresh phases?, seed, with LIDAR?, phase seconds)."""
    override, fresh, seed, lidar, seconds = job
    world = load_world(override or None, "<setting>")
    t = trees()
    conditions = [Condition("control", None, "inactive"), Condition("M-BT", t["M-BT"]),
                  Condition("S-BT", t["S-BT"])]
    if lidar:
        conditions.append(Condition("LIDAR", t["LIDAR"]))
    start = time.process_time()
    results = run_study(conditions, world, participants=11, seconds=seconds, seed=seed,
                        fresh=fresh).as_json()
    out = summarise(results)
    out["cpu"] = time.process_time() - start
    return out


def summarise(results: dict[str, Any]) -> dict[str, Any]:
    test = results["tests"]["mean_distance"]
    pairs = {(p["a"], p["b"]): p for p in test["tukey"]}
    significant = test["p"] is not None and test["p"] < ALPHA

    def closer(bt: str) -> bool:  # Tukey control vs bt: control farther, p < .05
        pair = pairs[("control", bt)]
        return significant and pair["p"] < ALPHA and pair["diff"] > 0

    distance = {c: sum(p["phases"][c]["mean_distance"] for p in results["participants"]) / 11
                for c in results["study"]["conditions"]}
    out: dict[str, Any] = {
        "F": test["F"], "p": test["p"], "eta2": test["eta2"], "anova": significant,
        "both_closer": closer("M-BT") and closer("S-BT"),
        "m_vs_s": significant and pairs[("M-BT", "S-BT")]["p"] < ALPHA,
        "closer_m": results["counts"]["mean_distance"]["M-BT"]["count"],
        "closer_s": results["counts"]["mean_distance"]["S-BT"]["count"],
        "distance": distance,
        "ambulatory_p": results["tests"]["ambulatory"]["p"],
        "time_near_p": results["tests"]["time_near"]["p"],
    }
    if "LIDAR" in results["beside"]:
        vs = results["beside"]["LIDAR"]["mean_distance"]["vs_control"]
        out["lidar_closer"] = vs["count"]["count"]
        out["lidar_p"] = vs["signed_rank"]["p"]
    return out


def runs(jobs: Sequence[tuple[str, bool, int, bool, float]], workers: int
         ) -> list[dict[str, Any]]:
    if workers <= 1:
        return [one(job) for job in jobs]
    with ProcessPoolExecutor(workers) as pool:
        return list(pool.map(one, jobs))


def rate(rows: Sequence[dict[str, Any]], key: str) -> str:
    return f"{sum(bool(r[key]) for r in rows)}/{len(rows)}"


def mean(rows: Sequence[dict[str, Any]], pick: Callable[[dict[str, Any]], float]) -> float:
    return sum(pick(r) for r in rows) / len(rows)


# ---------------------------------------------------------------- the two reports


def reproduce(seeds: int, workers: int, seconds: float, override: str = "") -> None:
    started = time.perf_counter()
    rows = runs([(override, False, s, True, seconds) for s in range(seeds)], workers)
    world = f" in the world with {override.strip()!r}" if override else ""
    print(f"{seeds} studies (seeds 0-{seeds - 1}){world}, 11 children each, control / M-BT / "
          f"S-BT / LIDAR, {seconds:g} s phases at 10 Hz, in "
          f"{time.perf_counter() - started:.0f} s wall clock, "
          f"{sum(r['cpu'] for r in rows):.0f} s CPU\n")
    print("| seed | F(2, 20) | p | η² | M-BT closer | S-BT closer | both closer (Tukey) | "
          "M-BT vs S-BT | mean distance control / M-BT / S-BT / LIDAR (m) | LIDAR closer | "
          "LIDAR vs control p |")
    print("|---:|---:|---:|---:|---:|---:|:---:|:---:|:---|---:|---:|")
    for seed, r in enumerate(rows):
        d = r["distance"]
        print(f"| {seed} | {r['F']:.2f} | {r['p']:.3f} | {r['eta2']:.3f} | {r['closer_m']}/11 | "
              f"{r['closer_s']}/11 | {'yes' if r['both_closer'] else 'no'} | "
              f"{'differ' if r['m_vs_s'] else '-'} | {d['control']:.2f} / {d['M-BT']:.2f} / "
              f"{d['S-BT']:.2f} / {d['LIDAR']:.2f} | {r['lidar_closer']}/11 | "
              f"{r['lidar_p']:.3f} |")
    lidar_sig = sum(r["lidar_p"] < ALPHA and r["distance"]["LIDAR"] < r["distance"]["control"]
                    for r in rows)
    lidar_far = sum(r["lidar_p"] < ALPHA and r["distance"]["LIDAR"] > r["distance"]["control"]
                    for r in rows)
    print(f"\nRM-ANOVA on distance significant: {rate(rows, 'anova')}; both BT phases closer "
          f"than control (Tukey p < .05): {rate(rows, 'both_closer')}; M-BT and S-BT differ "
          f"(Tukey p < .05): {rate(rows, 'm_vs_s')}.  Children closer than in control, mean "
          f"over seeds: M-BT {mean(rows, lambda r: r['closer_m']):.1f} of 11, S-BT "
          f"{mean(rows, lambda r: r['closer_s']):.1f} of 11, LIDAR "
          f"{mean(rows, lambda r: r['lidar_closer']):.1f} of 11.  LIDAR vs control "
          f"(Wilcoxon p < .05): closer {lidar_sig}/{seeds}, farther {lidar_far}/{seeds}.  "
          f"Ambulatory movement p < .05: {sum(r['ambulatory_p'] < ALPHA for r in rows)}/"
          f"{seeds}; time near p < .05: {sum(r['time_near_p'] < ALPHA for r in rows)}/{seeds}.")


def sensitivity(seeds: int, workers: int, seconds: float, only: Sequence[str]) -> None:
    chosen = [s for s in settings() if not only or any(o in s.name for o in only)]
    started = time.perf_counter()
    print(f"{seeds} seeds per setting (0-{seeds - 1}, the same for every setting), 11 children, "
          f"control / M-BT / S-BT, {seconds:g} s phases.  Columns: the RM-ANOVA on distance "
          f"significant with both BT phases closer than control by Tukey; M-BT and S-BT "
          f"significantly different; children closer than in control (mean over seeds); mean "
          f"distance (m).\n")
    print("| parameter | documented | value | both closer | M-BT vs S-BT differ | M-BT closer | "
          "S-BT closer | mean F | distance control / M-BT / S-BT |")
    print("|:---|:---|:---|:---:|:---:|---:|---:|---:|:---|")
    base = runs([("", False, s, False, seconds) for s in range(seeds)], workers)
    _row("(documented world)", "", "", base)
    for setting in chosen:
        for (shown, override), fresh in zip((setting.low, setting.high), setting.fresh):
            if not override and not fresh and setting.group == "session":
                rows = base  # the documented session design
            else:
                rows = runs([(override, fresh, s, False, seconds) for s in range(seeds)],
                            workers)
            _row(setting.name, setting.documented, shown, rows)
            sys.stdout.flush()
    print(f"\n{time.perf_counter() - started:.0f} s wall clock")


def _row(name: str, documented: str, value: str, rows: Sequence[dict[str, Any]]) -> None:
    def d(c: str) -> float:
        return mean(rows, lambda r: r["distance"][c])

    f = mean(rows, lambda r: r["F"] if r["F"] is not None and math.isfinite(r["F"]) else 0.0)
    print(f"| {name} | {documented} | {value} | {rate(rows, 'both_closer')} | "
          f"{rate(rows, 'm_vs_s')} | {mean(rows, lambda r: r['closer_m']):.1f} | "
          f"{mean(rows, lambda r: r['closer_s']):.1f} | {f:.2f} | "
          f"{d('control'):.2f} / {d('M-BT'):.2f} / {d('S-BT'):.2f} |", flush=True)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("mode", choices=("reproduce", "sensitivity"))
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--workers", type=int, default=1)
    parser.add_argument("--seconds", type=float, default=300.0)
    parser.add_argument("--only", nargs="*", default=[])
    parser.add_argument("--world", type=Path, help="reproduce: TOML over the documented world")
    args = parser.parse_args()
    assert default_world_text()  # the documented world is there
    if args.mode == "reproduce":
        reproduce(args.seeds, args.workers, args.seconds,
                  args.world.read_text() if args.world else "")
    else:
        sensitivity(args.seeds, args.workers, args.seconds, args.only)


if __name__ == "__main__":
    main()
