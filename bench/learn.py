"""Time `fit` and `sensitivity` on the bundled models, and show NAO's Exploit window.

    .venv/bin/python bench/learn.py [--sizes 1000,10000,100000] [--repeat 3]

`sensitivity`: `bt_synth.sensitivity.sensitivity` on domains/gobot.ppddl and
domains/nao_prompting.ppddl at the default discount, without and with `verify` (each end
re-solved by `pipeline.run` just inside and outside), best of `--repeat`; then the whole
command (`btsynth sensitivity … --json`) in a fresh process, start-up included.

`fit`: transitions drawn from each model's own numbers (a uniformly random selectable
(action, state), then an outcome with the written probabilities; seed 1), then
`bt_synth.fit.fit` on them, best of `--repeat` (the drawing is not timed); the root mean
square error of the estimates against the written numbers; and `btsynth fit` on 10,000 of
them as JSON lines in a fresh process.

NAO: the interval of each hit reward of the Exploit rule at γ = 0.96 and γ = 0.999999 (for
the `--discount 1` the model is written for), as the per-level ratio r(f+1)/r(f).

Prints Markdown for bench/RESULTS.md.
"""

from __future__ import annotations

import argparse
import json
import math
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from bt_synth import fit, pipeline, sensitivity  # noqa: E402
from bt_synth.ground import atom_text  # noqa: E402
from bt_synth.model_numbers import Catalogue  # noqa: E402
from bt_synth.options import Options  # noqa: E402
from btsynth.cli.files import Files  # noqa: E402
from ppddl.resolve import Library  # noqa: E402

MODELS = {"GoBot": ROOT / "domains" / "gobot.ppddl",
          "NAO prompting": ROOT / "domains" / "nao_prompting.ppddl"}
BTSYNTH = Path(sys.executable).with_name("btsynth")


def solved(path: Path, options: Options = Options()) -> tuple[pipeline.Solved, dict[str, str]]:
    library = Library(Files())
    resolved = library.model(str(path), None)
    run = pipeline.run(resolved.domain, resolved.problem, options, until=pipeline.Stage.SOLVE)
    return run, {f.path: f.text for f in library.files.values()}


def best(repeat: int, work: object) -> tuple[float, object]:
    times, result = [], None
    for _ in range(repeat):
        started = time.perf_counter()
        result = work()  # type: ignore[operator]
        times.append(time.perf_counter() - started)
    return min(times), result


def command(args: list[str]) -> float:
    started = time.perf_counter()
    subprocess.run([str(BTSYNTH), *args], check=True, capture_output=True)
    return time.perf_counter() - started


def draw(run: pipeline.Built, n: int, rng: np.random.Generator) -> list[fit.Transition]:
    """`n` transitions from the model's own numbers, drawn a distinct (action, state) at a
    time."""
    g, m = run.grounding, run.mdp
    catalogue = Catalogue(g)
    pairs = np.argwhere(m.selectable & ~m.terminal)
    picks = rng.integers(len(pairs), size=n)
    names = [tuple(atom_text(a) for v, a in enumerate(g.atoms) if s >> v & 1) for s in m.states]
    index = {s: i for i, s in enumerate(m.states)}
    result = []
    for k, count in zip(*np.unique(picks, return_counts=True)):
        a, i = (int(x) for x in pairs[k])
        s = m.states[i]
        outcomes = catalogue.outcomes(a, s)
        p = np.array([catalogue.probability(o) for o in outcomes])
        for o in rng.choice(len(outcomes), size=int(count), p=p / p.sum()):
            result.append(fit.Transition(names[i], g.actions[a].text,
                                         names[index[outcomes[o].successor(s)]]))
    order = rng.permutation(len(result))
    return [result[j] for j in order]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--sizes", default="1000,10000,100000")
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    sizes = [int(float(x)) for x in args.sizes.split(",")]
    out = ["### sensitivity", "",
           "| model | states | numbers | ends found | analysis | with verify | `btsynth "
           "sensitivity --no-verify` | `btsynth sensitivity` |", "|---|---|---|---|---|---|---|---|"]
    with tempfile.TemporaryDirectory() as tmp:
        for name, path in MODELS.items():
            run, texts = solved(path)
            plain, result = best(args.repeat, lambda: sensitivity.sensitivity(run, texts))
            checked, verified = best(1, lambda: sensitivity.sensitivity(run, texts, verify=True))
            assert isinstance(result, sensitivity.Sensitivity)
            assert isinstance(verified, sensitivity.Sensitivity)
            ends = sum((i.at_lower is not None) + (i.at_upper is not None)
                       for i in result.intervals)
            agreed = sum(1 for i in verified.intervals if i.verified)
            json_path = str(Path(tmp) / "s.json")
            fast = command(["sensitivity", str(path), "--no-verify", "--json", json_path])
            full = command(["sensitivity", str(path), "--json", json_path])
            out.append(f"| {name} | {run.mdp.n_states} | {len(result.intervals)} | {ends} "
                       f"({agreed}/{len(verified.intervals)} numbers verified) | {plain:.2f} s "
                       f"| {checked:.2f} s | {fast:.2f} s | {full:.2f} s |")
        out += ["", "### fit", "",
                "| model | transitions | fit | EM iterations | RMS error | "
                "`btsynth fit` (10,000 as JSON lines) |", "|---|---|---|---|---|---|"]
        for name, path in MODELS.items():
            run, texts = solved(path)
            for n in sizes:
                transitions = draw(run, n, np.random.default_rng(1))
                seconds, result = best(args.repeat,
                                       lambda: fit.fit(run.grounding, transitions, 1.0, texts))
                assert isinstance(result, fit.Fit) and result.explained == n
                errors = [c.estimate - float(c.number.value) for node in result.nodes
                          for c in node.categories if node.has_data and c.number is not None]
                rms = math.sqrt(float(np.mean(np.square(errors))))
                cli = ""
                if n == 10_000:
                    log = Path(tmp) / "log.jsonl"
                    log.write_text("".join(json.dumps({
                        "true_atoms": list(t.true_atoms), "action": t.action,
                        "next_true_atoms": list(t.next_true_atoms)}) + "\n"
                        for t in transitions), encoding="utf-8")
                    cli = f"{command(['fit', str(path), str(log), '-o', str(Path(tmp) / 'f.ppddl')]):.2f} s"
                out.append(f"| {name} | {n:,} | {seconds:.3f} s | {result.iterations} | "
                           f"{rms:.4f} | {cli} |")
    out += ["", "### NAO prompting: the Exploit rule's reward window", "",
            "| number (line:col) | level, profile | written | γ = 0.96 | as r(f+1)/r(f) | "
            "γ = 0.999999 | as r(f+1)/r(f) |", "|---|---|---|---|---|---|---|"]
    # Each hit reward, the other reward of its profile's ratio, and whether it is the
    # numerator r(f+1) (else the denominator r(f)).
    rows = {(130, 103): ("r(p1) at f1: r(f) of f1", 0.95, False),
            (135, 103): ("r(p2) at f1: r(f+1) of f1", 1.0, True),
            (136, 103): ("r(p2) at f2: r(f) of f2", 0.9025, False),
            (142, 74): ("r(p3) at f1, f2: r(f+1) of f2", 0.95, True),
            (143, 103): ("r(p3) at f3: r(f) of f3", 0.857375, False),
            (148, 74): ("r(p4) at f1-f3: r(f+1) of f3", 0.9025, True)}
    found = {}
    for discount in (0.96, 0.999999):
        run, texts = solved(MODELS["NAO prompting"], Options(discount=discount))
        result = sensitivity.sensitivity(run, texts, only=lambda n: (n.line, n.col) in rows)
        found[discount] = {(i.number.line, i.number.col): i for i in result.intervals}
    for place, (label, other, upper_level) in rows.items():
        cells = [f"{place[0]}:{place[1]}", label, found[0.96][place].number.written]
        for discount in (0.96, 0.999999):
            i = found[discount][place]
            assert i.lower is not None and i.upper is not None
            cells.append(f"{i.lower:.4f}–{i.upper:.4f}")
            # As the ratio of the level above to the level at f.
            if upper_level:
                ratio = (i.lower / other, i.upper / other)
            else:
                ratio = (other / i.upper, other / i.lower)
            cells.append(f"{ratio[0]:.4f}–{ratio[1]:.4f}")
        out.append("| " + " | ".join(cells) + " |")
    print("\n".join(out))


if __name__ == "__main__":
    main()
