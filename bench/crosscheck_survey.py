"""Which corpus problems have at most 5,000 reachable states?

    .venv/bin/python bench/crosscheck_survey.py [--write]

Grounds every corpus problem that passes `btsynth check` and explores its reachable states
up to 5,000 (two minutes each at most).  Prints one line per problem; `--write` records the
ones within the limit, with their state counts, in tests/unit/bt_synth/crosscheck.tsv, which
the cross-check test then solves three ways.
"""

from __future__ import annotations

import argparse
import signal
import sys
import time
from pathlib import Path
from types import FrameType

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tests" / "unit" / "bt_synth"))

from test_crosscheck import LIMIT, TABLE, corpus_problems, table  # noqa: E402

from bt_synth.errors import StateSpaceError  # noqa: E402
from bt_synth.ground import ground  # noqa: E402
from bt_synth.mdp import build  # noqa: E402
from bt_synth.options import StateSpace  # noqa: E402


class _Timeout(Exception):
    pass


def _alarm(signum: int, frame: FrameType | None) -> None:
    raise _Timeout


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--corpus", type=Path, default=ROOT.parent / "shared" / "corpus")
    parser.add_argument("--seconds", type=int, default=120)
    parser.add_argument("--write", action="store_true")
    args = parser.parse_args()
    signal.signal(signal.SIGALRM, _alarm)
    within, beyond, unknown = [], 0, []
    for name, domain, problem in corpus_problems(args.corpus):
        started = time.perf_counter()
        signal.alarm(args.seconds)
        try:
            mdp = build(ground(domain, problem), StateSpace.REACHABLE, max_states=LIMIT)
            within.append((name, mdp.n_states))
            result = f"{mdp.n_states} states"
        except StateSpaceError:
            beyond += 1
            result = f"more than {LIMIT}"
        except _Timeout:
            unknown.append(name)
            result = f"not grounded and explored in {args.seconds} s"
        finally:
            signal.alarm(0)
        print(f"{time.perf_counter() - started:7.2f} s  {result:>32}  {name}", flush=True)
    print(f"\n{len(within)} problems with at most {LIMIT} reachable states, {beyond} with more, "
          f"{len(unknown)} not explored in time: {', '.join(unknown) or 'none'}")
    if args.write:  # keep the marks of the problems that only the full run checks
        heavy = {name for name, _, marked in table() if marked} if TABLE.exists() else set()
        TABLE.write_text("".join(f"{name}\t{states}" + ("\tfull" if name in heavy else "")
                                 + "\n" for name, states in within))


if __name__ == "__main__":
    main()
