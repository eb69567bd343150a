"""`btsynth fit` and `btsynth sensitivity`: a model's numbers from logs, and which matter.

Both read the model as `solve` does (`commands.model.run_model`) and the text of its
files, so that numbers are shown and rewritten where they are written.  `fit` reads the
logs here: the JSON `btsynth simulate --json` writes (`{"steps": [...]}`), JSON lines
`{"true_atoms": [...], "action": "(a ...)", "next_true_atoms": [...]}`, or a tracker's CSV;
`btsynth learn` (`commands.demonstrations`) reads its demonstrations from the same logs
(`read_demonstrations`).
"""

from __future__ import annotations

import argparse
import json
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from btsynth.cli.arguments import MAX_PRIOR, MIN_PRIOR, model_arguments, positive
from btsynth.cli.commands import Commands
from btsynth.cli.commands.model import run_model
from btsynth.cli.files import PPDDL_SUFFIXES, once_each, read_text, write, write_bytes, write_json
from btsynth.cli.progress import Meter
from btsynth.errors import BtsynthError
from btsynth.precision import JSONInputError, read_json

if TYPE_CHECKING:
    from bt_synth.fit import Transition
    from bt_synth.learn import Demonstration
    from bt_synth.pipeline import Run

def register(commands: Commands) -> None:
    fit_parser = commands.add_parser(
        "fit", help="estimate a model's probabilities from session logs",
        description="Estimate every probabilistic effect of DOMAIN from the transitions in "
                    "LOGS (simulate --json output, JSON lines of true_atoms, action, "
                    "next_true_atoms, or a tracker's CSV: a session column, an action "
                    "column, a 1/0 column per atom, a row per decision): posterior means "
                    "under a Dirichlet prior, by EM where branches reach the same state.  "
                    "Every file, session and episode is a unit of its own: no transition "
                    "joins two.  Writes DOMAIN's file with only those numbers changed.")
    model_arguments(fit_parser, positional=True)
    fit_parser.add_argument("logs", type=Path, nargs="+", metavar="LOGS")
    fit_parser.add_argument("-o", "--output", type=Path, required=True, metavar="FITTED",
                            help="the fitted copy of DOMAIN's file")
    fit_parser.add_argument("--prior", type=positive(float, MAX_PRIOR, MIN_PRIOR),
                            default=1.0, metavar="ALPHA",
                            help="symmetric Dirichlet prior of each probabilistic (default 1: "
                                 "uniform, Laplace's rule; 0.5 is Jeffreys')")
    fit_parser.add_argument("--report", type=Path, metavar="FILE",
                            help="write the counts, estimates and intervals, and per session "
                                 "and episode which numbers it informed (.json, or text)")
    fit_parser.add_argument("--skip-unknown", action="store_true",
                            help="leave out, with a count, the transitions that name an atom "
                                 "or an action the model does not have (default: an error)")
    fit_parser.set_defaults(run=fit)

    sens_parser = commands.add_parser(
        "sensitivity", help="how far each number may move before the optimal policy changes",
        description="For every probability and reward written in the model, the interval in "
                    "which the solved policy stays optimal and the first action change at "
                    "each end, narrowest first; every other number is fixed except the "
                    "siblings of a probability, which are rescaled so that their total "
                    "stays (a lone branch trades with \"no change\").")
    model_arguments(sens_parser, positional=True)
    sens_parser.add_argument("--json", type=Path, metavar="FILE", help="write every interval")
    sens_parser.add_argument("--all", action="store_true", help="print every number")
    sens_parser.add_argument("--no-verify", action="store_true",
                             help="skip re-solving the model just inside and outside each end")
    sens_parser.set_defaults(run=sensitivity)


def _texts(result: Run) -> dict[str, str]:
    paths = {result.model.domain.path}
    if result.model.problem is not None:
        paths.add(result.model.problem.path)
    return {p: read_text(Path(p)) for p in paths if p}


# ---------------------------------------------------------------- fit


def fit(args: argparse.Namespace) -> int:
    from bt_synth import fit as fitting
    from bt_synth.pipeline import Stage
    logs = list(args.logs)
    problem = args.problem
    if problem is not None and problem.suffix.lower() not in PPDDL_SUFFIXES:
        logs.insert(0, problem)
        problem = None
    once_each(logs, "log")
    result, _ = run_model(args, Stage.GROUND, args.domain, problem)
    transitions: list[Transition] = []
    skipped: dict[str, int] = {}
    for log in logs:
        transitions += read_log(read_text(log), str(log), skipped)
    if not transitions:
        raise BtsynthError(f"{', '.join(map(str, logs))}: the logs hold no transition (a "
                           "state, one action, the next state)")
    texts = _texts(result)
    fitted = fitting.fit(result.grounding, transitions, args.prior, texts,
                         skip_unknown=args.skip_unknown)
    sys.stdout.write(f"read {len(transitions)} transitions from {len(logs)} "
                     f"log{'s' if len(logs) > 1 else ''}"
                     + (" (left out: " + ", ".join(f"{n} {k}" for k, n in sorted(skipped.items()))
                        + ")" if skipped else "") + "\n")
    sys.stdout.write(fitting.describe(fitted))
    domain_path = result.model.domain.path
    original = Path(domain_path).read_bytes()
    text = fitting.rewrite(texts[domain_path], domain_path, fitted)
    write_bytes(args.output, encode_like(original, text))
    changed = len(fitting.replacements(fitted, domain_path))
    print(f"wrote {args.output} ({changed} number{'s' if changed != 1 else ''} changed)")
    if args.report is not None:
        if args.report.suffix.lower() == ".json":
            data = fitted.as_json()
            data["left_out"] = skipped
            write_json(args.report, data)
        else:
            write(args.report, fitting.describe(fitted))
    return 0


def encode_like(original: bytes, text: str) -> bytes:
    """`text` encoded as `original` was (`ppddl.text.decode`'s reading), its BOM kept."""
    if original.startswith((b"\xff\xfe", b"\xfe\xff")):
        try:
            original.decode("utf-16")
            little = original.startswith(b"\xff\xfe")
            return original[:2] + text.encode("utf-16-le" if little else "utf-16-be")
        except UnicodeDecodeError:
            pass
    bom = b"\xef\xbb\xbf" if original.startswith(b"\xef\xbb\xbf") else b""
    try:
        original.removeprefix(bom).decode("utf-8")
        return bom + text.encode("utf-8")
    except UnicodeDecodeError:
        return bom + text.encode("latin-1")


def read_log(text: str, path: str, skipped: dict[str, int]) -> list[Transition]:
    """The transitions of one log; steps that make none are counted in `skipped`
    (`bt_synth.fit.from_steps` says how steps make transitions)."""
    from bt_synth.fit import Transition
    log = _parse_log(text, path)
    if log.steps is not None:
        return _steps(log.steps, path, skipped)
    if log.tracker is not None:
        return [Transition(before, f"({action.strip('() ')})", after, f"{path}:{number}",
                           f"{path} session {session}")
                for (number, session, action, before), (_, next_session, _, after)
                in zip(log.tracker, log.tracker[1:]) if session == next_session and action]
    result = []
    for number, row in log.rows:
        if not isinstance(row, dict) or not {"true_atoms", "action", "next_true_atoms"} <= set(row):
            raise BtsynthError(f"{path}:{number}: a transition has true_atoms, action and "
                               "next_true_atoms (or give the JSON of simulate --json)")
        result.append(Transition(_atoms(row["true_atoms"], path, number), str(row["action"]),
                                 _atoms(row["next_true_atoms"], path, number),
                                 f"{path}:{number}", _unit(row, path)))
    return result


def read_demonstrations(text: str, path: str, skipped: dict[str, int]) -> list[Demonstration]:
    """The demonstrations of one log, in any form `read_log` reads: each decision of a
    `simulate --json` run (`bt_synth.fit.decisions`; one that ticked no action
    demonstrates doing nothing, one that ticked several at once is counted in `skipped`),
    each JSON line with `true_atoms` and `action` (null: nothing done; `next_true_atoms`
    is not needed), each row of a tracker's CSV (an empty action cell: nothing done)."""
    from bt_synth.fit import SEVERAL, decisions
    from bt_synth.learn import Demonstration
    log = _parse_log(text, path)
    if log.steps is not None:
        found = []
        for d in decisions(log.steps, path):
            if len(d.actions) > 1:
                skipped[SEVERAL] = skipped.get(SEVERAL, 0) + 1
                continue
            found.append(Demonstration(d.true_atoms, d.actions[0] if d.actions else None,
                                       d.where, d.unit))
        return found
    if log.tracker is not None:
        return [Demonstration(atoms, f"({action.strip('() ')})" if action else None,
                              f"{path}:{number}", f"{path} session {session}")
                for number, session, action, atoms in log.tracker]
    result = []
    for number, row in log.rows:
        if not isinstance(row, dict) or not {"true_atoms", "action"} <= set(row):
            missing = "action" if isinstance(row, dict) and "true_atoms" in row else \
                "true_atoms" if isinstance(row, dict) and "action" in row else \
                "true_atoms and action"
            raise BtsynthError(f"{path}:{number}: error: a demonstration has true_atoms and "
                               f"action (this one has no {missing}; null for no action); or "
                               "give the JSON of simulate --json, or a CSV with an action "
                               "column")
        action = row["action"]
        if action is not None and not isinstance(action, str):
            raise BtsynthError(f"{path}:{number}: error: the action is a string such as "
                               f"\"(praise)\", or null for none, not {json.dumps(action)}")
        result.append(Demonstration(_atoms(row["true_atoms"], path, number), action,
                                    f"{path}:{number}", _unit(row, path)))
    return result


@dataclass(frozen=True)
class _Log:
    """A log as read: a run's steps (`simulate --json`), JSON rows with their line
    numbers, or a tracker's CSV rows (line, session, action, true atoms)."""

    steps: list[Any] | None = None
    rows: tuple[tuple[int, Any], ...] = ()
    tracker: list[tuple[int, str, str, tuple[str, ...]]] | None = None


def _parse_log(text: str, path: str) -> _Log:
    stripped = text.strip()
    if not stripped:
        return _Log()
    try:
        whole = read_json(stripped)
    except JSONInputError as error:
        if not error.message.startswith("not JSON"):
            raise BtsynthError(f"{path}:{error.line or 1}: error: {error.message}") from None
        whole = None  # JSON lines, or CSV
    if isinstance(whole, dict) and isinstance(whole.get("steps"), list):
        return _Log(steps=whole["steps"])
    if isinstance(whole, list):
        rows: list[tuple[int, Any]] = list(enumerate(whole, start=1))
    elif not stripped.startswith(("{", "[")):
        return _Log(tracker=_tracker_csv(text, path))
    else:
        rows = []
        for number, line in enumerate(text.splitlines(), start=1):
            if line.strip():
                try:
                    rows.append((number, read_json(line)))
                except JSONInputError as error:
                    raise BtsynthError(f"{path}:{number}: {error.message}") from None
    if rows and all(isinstance(r, dict) and "actions" in r for _, r in rows):
        return _Log(steps=[r for _, r in rows])
    return _Log(rows=tuple(rows))


def _unit(row: dict[str, Any], path: str) -> str:
    unit = " ".join(f"{k} {row[k]}" for k in ("session", "episode") if k in row)
    return f"{path} {unit}".strip()


def _tracker_csv(text: str, path: str) -> list[tuple[int, str, str, tuple[str, ...]]]:
    """A tracker's CSV: a header with `session`, `action` and one column per atom (1/0),
    a row per decision in time order, as (line, session, action, true atoms).  For `fit`,
    row i and row i+1 of one session are a transition with row i's action (a session's
    last row ends it)."""
    from bt_runtime.mocks.table import StatesError, csv_rows
    try:
        found = csv_rows(text, path)
    except StatesError as error:
        raise BtsynthError(str(error)) from None
    rows = [(n, r) for n, r in enumerate(found, 1) if any(c.strip() for c in r)]
    if not rows:
        return []
    (_, header), body = rows[0], rows[1:]
    names = [c.strip() for c in header]
    lowered = [n.casefold() for n in names]
    if "session" not in lowered or "action" not in lowered:
        raise BtsynthError(f"{path}:1: a CSV log needs a session and an action column "
                           "(and a 1/0 column per atom)")
    s_col, a_col = lowered.index("session"), lowered.index("action")
    atoms = [(i, "(" + " ".join(n.strip("() ").split()) + ")") for i, n in enumerate(names)
             if i not in (s_col, a_col)]
    parsed = []
    for number, row in body:
        if len(row) != len(names):
            raise BtsynthError(f"{path}:{number}: {len(row)} cells, but the header has "
                               f"{len(names)} columns")
        true = []
        for i, atom in atoms:
            cell = row[i].strip().casefold()
            if cell in ("1", "true", "yes"):
                true.append(atom)
            elif cell not in ("0", "false", "no", ""):
                raise BtsynthError(f"{path}:{number}: cell '{row[i].strip()}' for {atom} is "
                                   "not 1/0")
        parsed.append((number, row[s_col].strip(), row[a_col].strip(), tuple(sorted(true))))
    return parsed


def _atoms(value: object, path: str, where: int | str) -> tuple[str, ...]:
    if not isinstance(value, list) or not all(isinstance(a, str) for a in value):
        raise BtsynthError(f"{path}:{where}: true atoms are a list of strings such as "
                           "\"(hit)\"")
    return tuple(value)


# ---------------------------------------------------------------- sensitivity


def sensitivity(args: argparse.Namespace) -> int:
    from bt_synth import sensitivity as analysis
    from bt_synth.pipeline import Stage
    result, _ = run_model(args, Stage.SOLVE, args.domain, args.problem)
    meter = Meter()
    found = analysis.sensitivity(result, _texts(result), verify=not args.no_verify,
                                 progress=meter.progress)
    meter.done()
    from bt_synth.options import discount_text
    sys.stdout.write(f"discount {discount_text(found.discount)}: the interval of each number "
                     f"in which the solved policy stays optimal, {analysis.HELD}\n")
    sys.stdout.write(analysis.describe(found, None if args.all else 20))
    failed = [i.number.where for i in found.intervals if i.verified is False]
    if failed:
        print(f"warning: re-solving did not confirm {len(failed)} end"
              f"{'s' if len(failed) > 1 else ''} (first: {failed[0]})", file=sys.stderr)
    if args.json is not None:
        write_json(args.json, found.as_json())
    return 0


def _steps(steps: list[Any], path: str, skipped: dict[str, int]) -> list[Transition]:
    from bt_synth.fit import from_steps
    found, left_out = from_steps(steps, path)
    for kind, count in left_out.items():
        skipped[kind] = skipped.get(kind, 0) + count
    return found
