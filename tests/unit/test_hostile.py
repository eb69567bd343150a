"""Hostile input (issue 26): one case per class of the issue's hostile-input pass, each
generated here, small and fast, each asserting the exit status (1 for bad input, 2 for a
bad option), the message, that no traceback escapes (`cli.main` lets every exception but
`BtsynthError` through, so a traceback fails the test), and that no file changed that the
command was not told to write (every file under the case's folder is hashed before and
after).  The budgets are the defaults where a case is cheap at them, else the same code
path with a small limit given on the command line (DESIGN.md §8; budgets that count work,
STYLE.md).  Peak memory of the default-limit refusals is measured in bench/RESULTS.md.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import sys
from pathlib import Path

import pytest

import cli
from btsynth.precision import JSONInputError, NonFiniteError, json_text, read_json

ROOT = Path(__file__).resolve().parents[2]
SESSION_TREE = ROOT / "domains" / "nao_prompting_session.xml"
GOBOT_TREE = ROOT / "docs" / "gobot.xml"
GOBOT = ROOT / "domains" / "gobot.ppddl"
IMITATION_TREE = ROOT / "domains" / "nao_imitation.xml"
JOINTS = ("shoulder_left", "elbow_left", "wrist_left", "shoulder_right", "elbow_right",
          "wrist_right")


def unary(n: int, reward: str = "1") -> str:
    """A model of n objects, each of which one action makes true: 2^n states."""
    objects = " ".join(f"o{i}" for i in range(n))
    return ("(define (domain u) (:requirements :typing :rewards)\n"
            " (:types obj) (:predicates (p ?x - obj))\n"
            f" (:action set :parameters (?x - obj) :effect (and (p ?x) (increase (reward) "
            f"{reward}))))\n"
            f"(define (problem u1) (:domain u) (:objects {objects} - obj) (:init))\n")


def ternary(n: int) -> str:
    objects = " ".join(f"o{i}" for i in range(n))
    return ("(define (domain t) (:requirements :typing)\n"
            " (:types obj) (:predicates (q ?x ?y ?z - obj))\n"
            " (:action set :parameters (?x ?y ?z - obj) :effect (q ?x ?y ?z)))\n"
            f"(define (problem t1) (:domain t) (:objects {objects} - obj) (:init))\n")


def snapshot(folder: Path) -> dict[str, str]:
    found = {}
    for path in sorted(folder.rglob("*")):
        if path.is_file() and not path.is_symlink():
            found[str(path)] = hashlib.sha256(path.read_bytes()).hexdigest()
    return found


def run(tmp_path: Path, capsys: pytest.CaptureFixture[str], args: list[str], status: int,
        message: str, outputs: tuple[str, ...] = ()) -> str:
    """Run btsynth in `tmp_path`; check its status and that stderr holds `message`; check
    that only `outputs` (names in `tmp_path`) may have changed or appeared.  Return stderr,
    then stdout."""
    before = snapshot(tmp_path)
    old = os.getcwd()
    os.chdir(tmp_path)
    try:
        try:
            got = cli.main(args)
        except SystemExit as exit_:  # argparse's usage errors
            got = int(exit_.code or 0)
    finally:
        os.chdir(old)
    captured = capsys.readouterr()
    err = captured.err
    assert "Traceback" not in err
    assert got == status, err
    assert message in err, err
    after = snapshot(tmp_path)
    named = {str(tmp_path / o) for o in outputs}
    changed = {p for p in set(before) | set(after) if before.get(p) != after.get(p)}
    assert changed <= named, changed - named
    stray = [p for p in tmp_path.rglob(".*") if p.name.startswith(".")]
    assert not stray, stray  # no temporary left behind
    return err + captured.out


def write(folder: Path, name: str, text: str) -> Path:
    path = folder / name
    path.write_text(text, encoding="utf-8")
    return path


# ---------------------------------------------------------------- budgets


def test_reachable_states_bound_their_transitions(tmp_path: Path, capsys: pytest.CaptureFixture[str]
                                                  ) -> None:
    write(tmp_path, "u.ppddl", unary(60))
    err = run(tmp_path, capsys, ["compile", "u.ppddl", "--states", "reachable",
                                 "--max-transitions", "5000", "-o", "t.xml"], 1,
              "transitions met exploring what :init reaches")
    assert "--max-transitions N raises the limit" in err


def test_action_state_pairs_are_counted_before_the_arrays(tmp_path: Path,
                                                         capsys: pytest.CaptureFixture[str]
                                                         ) -> None:
    write(tmp_path, "u.ppddl", unary(12))
    run(tmp_path, capsys, ["solve", "u.ppddl", "--max-transitions", "10000"], 1,
        "4,096 states × 12 ground actions = 49,152 (action, state) pairs, more than "
        "--max-transitions 10,000 allows")


def test_grounding_has_a_budget(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    write(tmp_path, "t.ppddl", ternary(30))
    err = run(tmp_path, capsys, ["solve", "t.ppddl", "--max-ground", "2000"], 1,
              "grounding: at least 2,001 parameter bindings tried (at action 'set', whose "
              "parameters range over 30 × 30 × 30 objects), more than --max-ground 2,000")
    assert "--max-ground N raises the limit" in err


def test_a_huge_state_count_is_printed(tmp_path: Path, capsys: pytest.CaptureFixture[str]
                                       ) -> None:
    write(tmp_path, "u.ppddl", unary(90))
    run(tmp_path, capsys, ["solve", "u.ppddl"], 1,
        "the valid state space has about 2^90 states, more than --max-states 1,048,576")


def test_count_text_never_prints_a_giant_int() -> None:
    from bt_synth.mdp import count_text
    assert count_text(2**90_000) == "about 2^90,000"
    assert count_text(1_048_576) == "1,048,576"


def test_a_loop_that_never_yields_is_refused(tmp_path: Path, capsys: pytest.CaptureFixture[str]
                                             ) -> None:
    write(tmp_path, "loop.xml", '<root BTCPP_format="4"><BehaviorTree ID="M"><Repeat '
          'num_cycles="-1"><AlwaysSuccess/></Repeat></BehaviorTree></root>')
    write(tmp_path, "s.jsonl", '{"true_atoms": []}\n')
    run(tmp_path, capsys, ["simulate", "table", "loop.xml", "s.jsonl"], 1,
        "one tick of the tree ticked its nodes more than 1,000,000 times")


def test_subtrees_count_toward_the_node_budget(tmp_path: Path,
                                               capsys: pytest.CaptureFixture[str]) -> None:
    trees = "".join(f'<BehaviorTree ID="T{i}"><Sequence><SubTree ID="T{i + 1}"/>'
                    f'<SubTree ID="T{i + 1}"/></Sequence></BehaviorTree>' for i in range(30))
    write(tmp_path, "double.xml", f'<root BTCPP_format="4" main_tree_to_execute="T0">{trees}'
          '<BehaviorTree ID="T30"><AlwaysSuccess/></BehaviorTree></root>')
    write(tmp_path, "s.jsonl", '{"true_atoms": []}\n')
    run(tmp_path, capsys, ["simulate", "table", "double.xml", "s.jsonl"], 1,
        "the tree has more than 100,000 nodes with its SubTrees expanded")


def test_subtrees_count_toward_the_depth_guard(tmp_path: Path,
                                               capsys: pytest.CaptureFixture[str]) -> None:
    trees = "".join(f'<BehaviorTree ID="C{i}"><SubTree ID="C{i + 1}"/></BehaviorTree>'
                    for i in range(5000))
    write(tmp_path, "chain.xml", f'<root BTCPP_format="4" main_tree_to_execute="C0">{trees}'
          '<BehaviorTree ID="C5000"><AlwaysSuccess/></BehaviorTree></root>')
    write(tmp_path, "s.jsonl", '{"true_atoms": []}\n')
    run(tmp_path, capsys, ["simulate", "table", "chain.xml", "s.jsonl"], 1,
        "the tree nests more than 200 levels deep with its SubTrees expanded")


@pytest.mark.parametrize("code, message", [
    ("x := " + "(" * 150 + "1" + ")" * 150, "t.xml:2: error: Script 'Script': the script"),
    ("x := " + "(" * 150 + "1" + ")" * 150, "does not parse: parentheses and conditionals "
     "nest more than 32 levels deep (column 38)"),
    ("x := " + "+".join(["1"] * 1000), "does not parse: maximum operator nesting level "
     "exceeded (column 517)"),
    ("x := " + "-" * 1000 + "1", "maximum operator nesting level exceeded (column 261)"),
])
def test_scripts_past_the_parser_s_limits_are_located_errors(
        code: str, message: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    write(tmp_path, "t.xml", f'<root BTCPP_format="4"><BehaviorTree ID="M">\n'
          f'<Script code="{code}"/></BehaviorTree></root>')
    write(tmp_path, "s.jsonl", '{"true_atoms": []}\n')
    run(tmp_path, capsys, ["simulate", "table", "t.xml", "s.jsonl"], 1, message)


def test_a_long_script_runs_at_the_deepest_tree(tmp_path: Path,
                                                capsys: pytest.CaptureFixture[str]) -> None:
    """The deepest script the parser takes, in the deepest tree the engine builds, its code
    parsed while the tree ticks (it comes from the blackboard): no stack runs out."""
    from xml.sax.saxutils import quoteattr

    from bt_runtime import script
    from bt_runtime.spec import MAX_DEPTH
    levels = script.MAX_NESTING
    code = "x := " + "(v := 1 < 2 + 3 * -" * levels + "1" + ")" * levels
    wrap = MAX_DEPTH - 3
    write(tmp_path, "t.xml", '<root BTCPP_format="4" main_tree_to_execute="M">'
          '<BehaviorTree ID="M">' + "<Inverter>" * wrap + '<SubTree ID="S" c="x := 1"/>' +
          "</Inverter>" * wrap + '</BehaviorTree><BehaviorTree ID="S"><Sequence>'
          f"<Script code={quoteattr(f'c := {chr(39)}{code}{chr(39)}')}/>"
          '<Script code="{c}"/></Sequence></BehaviorTree></root>')
    write(tmp_path, "s.jsonl", '{"true_atoms": []}\n' * 2)
    run(tmp_path, capsys, ["simulate", "table", "t.xml", "s.jsonl"], 0, "")


def test_each_run_limit_is_named_and_moved_by_its_option(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """The runtime's budgets: a small limit refuses what the default runs, and the message
    names the option that lifts it; the same run with the limit raised passes."""
    write(tmp_path, "loop.xml", '<root BTCPP_format="4"><BehaviorTree ID="M"><Repeat '
          'num_cycles="500"><AlwaysSuccess/></Repeat></BehaviorTree></root>')
    write(tmp_path, "s.jsonl", '{"true_atoms": []}\n')
    base = ["simulate", "table", "loop.xml", "s.jsonl"]
    run(tmp_path, capsys, base, 0, "")
    run(tmp_path, capsys, [*base, "--max-ticks-per-tick", "100"], 1,
        "more than 100 times (Repeat again and again")
    assert "(--max-ticks-per-tick lifts the limit)" in run(
        tmp_path, capsys, [*base, "--max-ticks-per-tick", "400"], 1, "more than 400 times")
    run(tmp_path, capsys, [*base, "--max-nodes", "1"], 1,
        "the tree has more than 1 nodes with its SubTrees expanded (each SubTree is a copy "
        "of its tree; --max-nodes lifts the limit)")
    run(tmp_path, capsys, [*base, "--max-nodes", "2"], 0, "")
    gobot = ["simulate", "gobot", str(GOBOT_TREE), "--duration", "60"]
    run(tmp_path, capsys, [*gobot, "--max-steps", "599"], 1,
        "a GoBot run of 60 s at 10 Hz is 600 ticks, more than the 599 a run keeps in memory "
        "(about 1-4 KB each; --max-steps lifts the limit)")
    run(tmp_path, capsys, [*gobot, "--max-steps", "600"], 0, "")
    run(tmp_path, capsys, [*base, "--max-steps", "0"], 2,
        "argument --max-steps: must be positive, not 0")


def test_a_run_that_outgrows_its_steps_names_the_option(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """Where a run's length is not known before it starts (the model world's episodes end
    when the task does), it is stopped when it passes --max-steps."""
    run(tmp_path, capsys, ["simulate", "model", str(GOBOT_TREE), "--domain", str(GOBOT),
                           "--episodes", "3", "--horizon", "50", "--json", "log.json",
                           "--max-steps", "20"], 1,
        "the run passed 20 ticks, the most a run keeps in memory (about 1-4 KB each; "
        "--max-steps lifts the limit)")


def full_tree(depth: int, tag: str) -> str:
    def node(d: int) -> str:
        return '<Condition ID="c" name="(p)"/>' if d == 0 else \
            f"<{tag}>{node(d - 1)}{node(d - 1)}</{tag}>"
    return f'<root BTCPP_format="4"><BehaviorTree ID="M">{node(depth)}</BehaviorTree></root>'


def test_diff_counts_its_work_first(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    write(tmp_path, "a.xml", full_tree(10, "Sequence"))
    write(tmp_path, "b.xml", full_tree(10, "Fallback"))
    err = run(tmp_path, capsys, ["diff", "a.xml", "b.xml", "--json", "d.json"], 1,
              "the tree edit distance: 2,047 × 2,047 nodes take")
    assert "--max-edit-work N raises the limit" in err


def test_a_run_too_long_to_keep_is_refused_before_it_starts(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    run(tmp_path, capsys, ["simulate", "gobot", str(GOBOT_TREE), "--duration", "86400",
                           "--hz", "1000"], 1, "is 86,400,000 ticks, more than the 200,000")


def test_the_table_world_streams_its_log(tmp_path: Path, capsys: pytest.CaptureFixture[str]
                                         ) -> None:
    """The log written as the steps come is the log written whole."""
    from bt_runtime.mocks.table import TableWorld, read_states
    from bt_runtime.spec import from_xml
    from bt_runtime.world import simulate
    states = "".join(json.dumps({"true_atoms": ["(p)"] if i % 3 else []}) + "\n"
                     for i in range(50))
    write(tmp_path, "s.jsonl", states)
    tree = ('<root BTCPP_format="4"><BehaviorTree ID="M"><Fallback><Condition ID="P" '
            'name="(p)"/><Action ID="A" name="(a)"/></Fallback></BehaviorTree></root>')
    write(tmp_path, "t.xml", tree)
    run(tmp_path, capsys, ["simulate", "table", "t.xml", "s.jsonl", "--json", "log.json"], 0,
        "", outputs=("log.json",))
    steps, _ = simulate(from_xml(tree), TableWorld(read_states(states)))
    whole = json_text({"steps": [s.as_json() for s in steps]}) + "\n"
    assert (tmp_path / "log.json").read_text(encoding="utf-8") == whole


# ---------------------------------------------------------------- numbers


@pytest.mark.parametrize("reward", ["1e308", "1e150", "-2e12"])
def test_rewards_beyond_a_float_solve_are_refused_at_check(
        reward: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    write(tmp_path, "r.ppddl", unary(2, reward))
    for command in (["check", "r.ppddl"], ["sensitivity", "r.ppddl"]):
        run(tmp_path, capsys, command, 1, "r.ppddl:3:")
    run(tmp_path, capsys, ["compile", "r.ppddl", "-o", "t.xml"], 1,
        "is beyond ±1e+12, more than a float solve can tell apart")


@pytest.mark.parametrize("args,message", [
    (["simulate", "gobot", "T", "--seed", "-1"], "a seed is a whole number from 0"),
    (["simulate", "gobot", "T", "--duration", "inf"], "must be a finite number, not inf"),
    (["simulate", "gobot", "T", "--hz", "inf"], "must be a finite number, not inf"),
    (["simulate", "gobot", "T", "--hz", "1e6"], "must be at most 1000"),
    (["study", "gobot", "--phase-minutes", "inf", "--out", "o"], "must be a finite number"),
    (["simulate", "model", "T", "--domain", "D", "--horizon", "1e23"],
     "must be a whole number, not 1e23"),
    (["simulate", "model", "T", "--domain", "D", "--horizon", "100000000000"],
     "must be at most 1e+06"),
    (["fit", "D", "L", "-o", "F", "--prior", "1e308"], "must be at most 1e+06"),
    (["fit", "D", "L", "-o", "F", "--prior", "1e-100"], "must be at least 0.001"),
    (["render", "T", "-o", "x.svg", "--max-width", "nan"], "must be a finite number"),
    (["check", "m.ppddl", "--max-file-size", "nan"], "must be a finite number"),
    (["check", "m.ppddl", "--max-file-size", "-5"], "must be 0 (no limit) or more"),
    (["diff", "a.xml", "b.xml", "--max-edit-work", "0"], "must be positive"),
    (["study", "within", "w:W", "--participants", "1000000000000", "--out", "o"],
     "must be at most 100000"),
    (["study", "gobot", "--participants", "100001", "--out", "o"], "must be at most 100000"),
    (["study", "aba", "--style-runs", "1e6", "--out", "o"], "must be a whole number"),
    (["study", "aba", "--sessions", "200000", "--out", "o"], "must be at most 100000"),
    (["study", "gobot-loop", "--explore-phases", "999999", "--out", "o"],
     "must be at most 100000"),
])
def test_numeric_options_have_ranges(args: list[str], message: str, tmp_path: Path,
                                     capsys: pytest.CaptureFixture[str]) -> None:
    run(tmp_path, capsys, args, 2, message)


@pytest.mark.parametrize("world,tree,text,message", [
    ("nao-prompting", SESSION_TREE, "[session]\nhz = 0\n", "w.toml:2: error: 'session.hz' "
     "must be more than 0, not 0"),
    ("nao-imitation", IMITATION_TREE, "[kinect]\nfps = 1e9\n", "w.toml:2: error: "
     "'kinect.fps' must be at most 1000"),
    ("nao-imitation", IMITATION_TREE, "[kinect]\nfps = 0\n", "'kinect.fps' must be more "
     "than 0"),
    ("nao-imitation", IMITATION_TREE, "[kinect]\nfps = inf\n", "'kinect.fps' must be a "
     "finite number"),
    ("nao-imitation", IMITATION_TREE, "[kinect]\nnoise_sd = nan\n", "'kinect.noise_sd' must "
     "be a finite number"),
    ("nao-imitation", IMITATION_TREE, "[kinect]\nloss_rate = -1\n", "'kinect.loss_rate' must "
     "be at least 0"),
    ("nao-imitation", IMITATION_TREE, "[kinect]\nglitch_frames = -3\n",
     "'kinect.glitch_frames' must be at least 0"),
    ("gobot", GOBOT_TREE, "[space]\nmat = inf\n", "w.toml:2: error: 'space.mat' must be a "
     "finite number"),
    ("gobot", GOBOT_TREE, "[space]\nmats_x = 100000\n", "'space.mats_x' must be at most 100"),
    ("gobot", GOBOT_TREE, "[tracking]\nnoise_sd = inf\n", "'tracking.noise_sd' must be a "
     "finite number"),
    ("gobot", GOBOT_TREE, "[tracking]\nnoise_sd = 50.0\n", "'tracking.noise_sd' must lie in "
     "[0, 1] m"),
    ("gobot", GOBOT_TREE, "[population]\nage_mean = nan\n", "'population.age_mean' must be "
     "a finite number"),
    ("gobot", GOBOT_TREE, "[population]\nage_mean = 40.0\n", "'population.age_mean' must "
     "lie in [age_min, age_max]"),
])
def test_world_parameters_have_ranges(world: str, tree: Path, text: str, message: str,
                                      tmp_path: Path, capsys: pytest.CaptureFixture[str]
                                      ) -> None:
    write(tmp_path, "w.toml", text)
    run(tmp_path, capsys, ["simulate", world, str(tree), "--world", "w.toml"], 1, message)


@pytest.mark.parametrize("text", [
    "a = " + "[" * 1000 + "]" * 1000 + "\n",
    "a = " + "{x = " * 1000 + "1" + "}" * 1000 + "\n",
    "[robot." + ".".join(["t"] * 3000) + "]\nx = 1\n",  # a header nests without recursing
])
def test_world_files_nested_too_deeply_are_refused(text: str, tmp_path: Path,
                                                   capsys: pytest.CaptureFixture[str]) -> None:
    write(tmp_path, "w.toml", text)
    run(tmp_path, capsys, ["simulate", "gobot", str(GOBOT_TREE), "--world", "w.toml"], 1,
        "w.toml: error: nested ")


def test_a_free_table_nested_too_deeply_is_refused() -> None:
    """The ABA world's emotion tables take any key, so nothing stops a deep header but the
    depth check of the file."""
    from bt_runtime.mocks import aba
    from bt_runtime.parameters import WorldError
    with pytest.raises(WorldError, match="w.toml: error: nested more than 200 levels deep"):
        aba.load_world("[child.sd." + ".".join(["e"] * 3000) + "]\nx = 1\n", "w.toml")


@pytest.mark.parametrize("spec, message", [
    (":", ":: write package.module:Name (a module, a colon, and the bt_runtime.world.World "
     "subclass it defines)"),
    ("hostile_half:", "hostile_half:: write package.module:Name"),
    (":Half", ":Half: write package.module:Name"),
    ("bt_runtime.world:World", "bt_runtime.world:World: World is the base class itself"),
    ("hostile_half:Half", "hostile_half:Half: Half is abstract (it does not define advance, "
     "registration): name a subclass of bt_runtime.world.World that defines them"),
    ("hostile_syntax:W", "hostile_syntax:W: cannot import hostile_syntax: SyntaxError: "),
    ("hostile_raises:W", "hostile_raises:W: cannot import hostile_raises: RuntimeError: "
     "no robot here"),
    (".relative:W", ".relative:W: cannot import .relative: TypeError: "),
    ("bt_runtime.world:Step", "is not a bt_runtime.world.World subclass"),
])
def test_a_world_of_one_s_own_that_cannot_run_is_named(
        spec: str, message: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
        capsys: pytest.CaptureFixture[str]) -> None:
    write(tmp_path, "hostile_half.py", "from bt_runtime.world import World\n\n\n"
          "class Half(World):\n    def observe(self):\n        return ()\n")
    write(tmp_path, "hostile_syntax.py", "def f(:\n")
    write(tmp_path, "hostile_raises.py", "raise RuntimeError('no robot here')\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.setattr(sys, "dont_write_bytecode", True)  # no __pycache__ in the folder
    run(tmp_path, capsys, ["simulate", spec, str(GOBOT_TREE)], 1, message)


def test_child_traits_have_ranges(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    run(tmp_path, capsys, ["simulate", "gobot", str(GOBOT_TREE), "--child", "age=1e308"], 1,
        "age=1e308 must lie in [0, 18]")


@pytest.mark.parametrize("world,tree,child,message", [
    ("gobot", GOBOT_TREE, "age=3,age=4", "--child: error: age is given twice"),
    ("gobot", GOBOT_TREE, "seed=1 seed=2", "--child: error: seed is given twice"),
    ("nao-prompting", SESSION_TREE, "f_jatt=2,f_name=3,f_jatt=4", "--child gives f_jatt twice"),
    ("nao-imitation", IMITATION_TREE, "td,profile=asd", "--child gives profile twice"),
])
def test_a_child_trait_given_twice_is_an_error(world: str, tree: Path, child: str,
                                               message: str, tmp_path: Path,
                                               capsys: pytest.CaptureFixture[str]) -> None:
    """Which of two values a user meant is not btsynth's to guess (the last one won)."""
    run(tmp_path, capsys, ["simulate", world, str(tree), "--child", child], 1, message)


def test_json_out_never_holds_infinity() -> None:
    with pytest.raises(NonFiniteError, match=r"cannot write inf as JSON \(at steps\[1\]\.x\)"):
        json_text({"steps": [{"x": 1.0}, {"x": math.inf}]})
    with pytest.raises(NonFiniteError):
        json_text([float("nan")])


def frames(dt: float, scale: float) -> str:
    return "".join(json.dumps({"t": i * dt, "joints": {
        j: [scale * 0.1 * (k + 1), scale * 0.05 * k, scale * 2.0]
        for k, j in enumerate(JOINTS)}}) + "\n" for i in range(121))


@pytest.mark.parametrize("dt,scale,message", [
    (1e-12, 1.0, "too short to grade"),
    (1 / 30, 1e300, "the joints must be in metres"),
])
def test_grade_refuses_implausible_recordings(dt: float, scale: float, message: str,
                                              tmp_path: Path,
                                              capsys: pytest.CaptureFixture[str]) -> None:
    write(tmp_path, "f.jsonl", frames(dt, scale))
    run(tmp_path, capsys, ["grade", "f.jsonl", "--gesture", "wave", "--json", "g.json"], 1,
        message)


# ---------------------------------------------------------------- inputs


DEEP = "[" * 100_000 + "]" * 100_000
BIG_INT = '{"true_atoms": [], "x": ' + "9" * 4400 + "}"


def test_the_json_reader_is_bounded() -> None:
    with pytest.raises(JSONInputError, match="nested more than 200 levels deep"):
        read_json(DEEP)
    with pytest.raises(JSONInputError, match="longer than 400 characters"):
        read_json(BIG_INT)
    with pytest.raises(JSONInputError, match="NaN is not a JSON number"):
        read_json('{"a": NaN}')
    with pytest.raises(JSONInputError, match="does not fit a float"):
        read_json("[1e400]")
    assert read_json('{"a": [1, 2.5, "]]]]"]}') == {"a": [1, 2.5, "]]]]"]}


@pytest.mark.parametrize("text,message", [
    (DEEP, "s.json:1: error: nested more than 200 levels deep"),
    (BIG_INT, "s.json:1: error: the number 9999"),
])
def test_simulate_states_json_is_bounded(text: str, message: str, tmp_path: Path,
                                         capsys: pytest.CaptureFixture[str]) -> None:
    write(tmp_path, "s.json", text)
    write(tmp_path, "t.xml", '<root BTCPP_format="4"><BehaviorTree ID="M"><AlwaysSuccess/>'
          '</BehaviorTree></root>')
    run(tmp_path, capsys, ["simulate", "table", "t.xml", "s.json"], 1, message)


@pytest.mark.parametrize("text,message", [
    (DEEP, "log.json:1: error: nested more than 200 levels deep"),
    (BIG_INT, "log.json:1: error: the number 9999"),
    ("session,action,(p)\n1,a," + "1" * 140_000 + "\n", "log.json:2: error: not CSV: field "
     "larger than field limit"),
])
def test_fit_logs_are_bounded(text: str, message: str, tmp_path: Path,
                              capsys: pytest.CaptureFixture[str]) -> None:
    write(tmp_path, "log.json", text)
    run(tmp_path, capsys, ["fit", str(GOBOT), "log.json", "-o", "f.ppddl"], 1, message)


def test_labels_are_bounded(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    write(tmp_path, "l.json", "{" + '"a":{' * 100_000 + "}" * 100_001)
    run(tmp_path, capsys, ["render", str(GOBOT_TREE), "--labels", "l.json", "-o", "t.svg"], 1,
        "l.json:1: error: nested more than 200 levels deep")


def test_grade_frames_are_bounded(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    write(tmp_path, "f.jsonl", '{"t": 0, "joints": ' + "[" * 100_000 + "]" * 100_000 + "}\n")
    run(tmp_path, capsys, ["grade", "f.jsonl", "--gesture", "wave"], 1,
        "f.jsonl:1: error: nested more than 200 levels deep")


def test_csv_with_a_huge_field_or_cr_line_endings(tmp_path: Path,
                                                  capsys: pytest.CaptureFixture[str]) -> None:
    write(tmp_path, "t.xml", '<root BTCPP_format="4"><BehaviorTree ID="M"><Condition ID="P" '
          'name="(p)"/></BehaviorTree></root>')
    write(tmp_path, "big.csv", "(p)\n" + "1" * (128 * 1024 + 10) + "\n")
    run(tmp_path, capsys, ["simulate", "table", "t.xml", "big.csv"], 1,
        "big.csv:2: error: not CSV: field larger than field limit")
    (tmp_path / "cr.csv").write_bytes(b"(p),(q)\r1,0\r0,1\r")
    out = run(tmp_path, capsys, ["simulate", "table", "t.xml", "cr.csv"], 0, "")
    assert "2 ticks at 10 Hz" in out
    write(tmp_path, "twice.csv", "(p),(q),( p )\n1,0,0\n")
    run(tmp_path, capsys, ["simulate", "table", "t.xml", "twice.csv"], 1,
        "twice.csv:1: error: two columns name (p)")


def test_a_symlink_loop_as_the_model(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    os.symlink("b.ppddl", tmp_path / "a.ppddl")
    os.symlink("a.ppddl", tmp_path / "b.ppddl")
    for command in (["compile", "a.ppddl", "-o", "t.xml"], ["solve", "a.ppddl"],
                    ["check", "a.ppddl"], ["sensitivity", "a.ppddl"]):
        run(tmp_path, capsys, command, 1, "a.ppddl")


def test_two_trees_with_one_id(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    write(tmp_path, "twice.xml", '<root BTCPP_format="4"><BehaviorTree ID="M"><AlwaysSuccess/>'
          '</BehaviorTree><BehaviorTree ID="M"><AlwaysFailure/></BehaviorTree></root>')
    run(tmp_path, capsys, ["convert", "twice.xml", "t.tree"], 1,
        "twice.xml:1: error: two BehaviorTrees have the ID 'M'")


def test_an_output_that_is_an_input(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    write(tmp_path, "u.ppddl", unary(2))
    os.symlink("u.ppddl", tmp_path / "link.xml")
    for target in ("u.ppddl", "link.xml"):
        run(tmp_path, capsys, ["compile", "u.ppddl", "-o", target], 1,
            "is an input of this run")


# ---------------------------------------------------------------- a study killed mid-write

KILLER = r"""
import os, sys
from pathlib import Path
import btsynth.cli.studies as studies

out, at, text = Path(sys.argv[1]), int(sys.argv[2]), sys.argv[3]
calls = 0


def counted(owner, name):
    real = getattr(owner, name)

    def call(*args, **kwargs):
        global calls
        calls += 1
        if calls == at:
            os._exit(137)  # as kill -9: no finally, no handler, no clean-up
        return real(*args, **kwargs)
    setattr(owner, name, call)


for owner, name in ((Path, "write_bytes"), (Path, "write_text"), (Path, "mkdir"),
                    (os, "chmod"), (os, "rename"), (studies, "_exchange"),
                    (studies.shutil, "rmtree")):
    counted(owner, name)
files = {"results.json": text.encode() * 3, "report.md": text.encode(),
         "figures/figure.svg": b"<svg>" + text.encode() + b"</svg>"}
studies.write_study(out, files)
print(calls)
"""


def study_folder(out: Path) -> dict[str, bytes] | None:
    if not out.exists():
        return None
    return {str(p.relative_to(out)): p.read_bytes() for p in sorted(out.rglob("*"))
            if p.is_file()}


def killed_study(out: Path, at: int, text: str) -> int:
    import subprocess
    import sys
    done = subprocess.run([sys.executable, "-c", KILLER, str(out), str(at), text],
                          capture_output=True, text=True, timeout=60)
    assert done.returncode in (0, 137), done.stderr
    return done.returncode


@pytest.mark.parametrize("earlier", [True, False], ids=["over-an-earlier-study", "new"])
def test_a_study_killed_between_its_writes_leaves_the_old_folder_or_the_new(
        tmp_path: Path, earlier: bool) -> None:
    """Issue 26: the study's one writer killed (as by kill -9: `os._exit`, no clean-up) at
    each of its file-system calls in turn leaves at `--out` the earlier study's folder
    (or none) or the new one, whole, never a mix."""
    out = tmp_path / "study"
    if earlier:
        assert killed_study(out, 0, "old") == 0
    old = study_folder(out)
    assert killed_study(tmp_path / "reference", 0, "new") == 0
    new = study_folder(tmp_path / "reference")
    assert new is not None and old != new and ".btsynth-study" in new
    outcomes = []
    for at in range(1, 100):
        status = killed_study(out, at, "new")
        found = study_folder(out)
        assert found in (old, new), (at, found)
        outcomes.append(found == new)
        if status == 0:
            break
        if found == new:  # put the earlier study back for the next kill
            if earlier:
                assert killed_study(out, 0, "old") == 0
            else:
                import shutil
                shutil.rmtree(out)
    else:
        raise AssertionError("the writer never finished")
    assert at > 5 and not outcomes[0] and outcomes[-1], outcomes  # killed early: the old
    assert sorted(p.name for p in tmp_path.iterdir()) == ["reference", "study"]  # cleaned


# ---------------------------------------------------------------- file sizes


@pytest.mark.parametrize("args", [
    ["render", "{tree}", "-o", "out.svg"],
    ["convert", "{tree}", "out.xml"],
    ["diff", "{tree}", "{tree}"],
    ["render", str(GOBOT_TREE), "--labels", "{labels}", "-o", "out.svg"],
    ["simulate", "gobot", "{tree}", "--duration", "1", "--world", "{world}"],
])
def test_every_file_read_has_the_size_limit(args: list[str], tmp_path: Path,
                                             capsys: pytest.CaptureFixture[str]) -> None:
    """A tree, labels or world over `--max-file-size` is refused before it is read, with
    its path and the option; 0 lifts the limit (PPDDL files have had one since issue 24)."""
    files = {"tree": write(tmp_path, "t.xml", GOBOT_TREE.read_text() + " " * 2000),
             "labels": write(tmp_path, "l.json", "{}" + " " * 2000),
             "world": write(tmp_path, "w.toml", "# a comment\n" + " " * 2000)}
    filled = [a.format(**{k: str(v) for k, v in files.items()}) for a in args]
    given = [str(p) for k, p in files.items() if "{" + k + "}" in " ".join(args)]
    said = run(tmp_path, capsys, [*filled, "--max-file-size", "0.002"], 1,
               ": the file is over the limit of 0.002 MB; --max-file-size MB raises")
    assert said.split(": the file")[0] in given  # the first of them it reads, named
    if args[0] != "diff":  # (a tree's diff with itself exits 0 too, but prints)
        run(tmp_path, capsys, [*filled, "--max-file-size", "0"], 0, "",
            outputs=("out.svg", "out.xml"))


def test_a_pipe_is_read_only_up_to_the_limit(tmp_path: Path,
                                             capsys: pytest.CaptureFixture[str]) -> None:
    import threading
    fifo = tmp_path / "tree.xml"
    os.mkfifo(fifo)
    written: list[int] = []

    def feed() -> None:
        try:
            with open(fifo, "w", encoding="utf-8") as pipe:
                for _ in range(1000):  # 1 MB, more than the reader takes
                    pipe.write(" " * 1000)
                    written.append(1)
        except BrokenPipeError:  # the reader stopped
            pass

    writer = threading.Thread(target=feed, daemon=True)
    writer.start()
    try:
        run(tmp_path, capsys, ["render", str(fifo), "-o", "out.svg", "--max-file-size",
                               "0.01"], 1, "the file is over the limit of 0.01 MB")
    finally:
        writer.join(timeout=10)
    assert len(written) < 1000  # the reader stopped, the writer's pipe broke


def test_every_command_takes_max_file_size() -> None:
    parser = cli.argument_parser()

    def leaves(p: object) -> list[object]:
        import argparse
        subs = [a for a in p._actions if isinstance(a, argparse._SubParsersAction)]  # type: ignore[attr-defined]
        if not subs:
            return [p]
        return [leaf for s in subs for q in dict.fromkeys(s.choices.values())
                for leaf in leaves(q)]

    found = leaves(parser)
    assert len(found) >= 15
    for leaf in found:
        assert "max_file_size" in {a.dest for a in leaf._actions}, leaf.prog  # type: ignore[attr-defined]


# ---------------------------------------------------------------- outputs and their inputs


def test_a_ppddl_device_is_read_only_up_to_the_limit(tmp_path: Path,
                                                      capsys: pytest.CaptureFixture[str]) -> None:
    """/dev/zero has no size to check first: the model reader stops one byte past the
    limit instead of reading until memory runs out."""
    run(tmp_path, capsys, ["check", "/dev/zero", "--max-file-size", "0.01"], 1,
        "/dev/zero: error: cannot read: the file (not a regular file: a device, a pipe?) is "
        "over the limit of 0.01 MB")


def test_two_outputs_on_one_file(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    write(tmp_path, "u.ppddl", unary(2))
    os.symlink("a.xml", tmp_path / "b.json")
    for report in ("a.xml", "b.json"):
        run(tmp_path, capsys, ["compile", "u.ppddl", "-o", "a.xml", "--report", report], 1,
            "is also the output a.xml: give each output its own file")
    run(tmp_path, capsys, ["compile", "u.ppddl", "-o", "-", "--report", "-"], 1,
        "-: only one output can go to standard output")
    run(tmp_path, capsys, ["compile", "u.ppddl", "-o", "a.xml", "--report", "r.json"], 0,
        "", outputs=("a.xml", "r.json"))


def test_a_name_too_long_is_an_error(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    write(tmp_path, "u.ppddl", unary(2))
    long = "a" * 300
    run(tmp_path, capsys, ["compile", "u.ppddl", "-o", f"{long}.xml"], 1,
        f"{long}.xml: cannot use this path: File name too long")
    run(tmp_path, capsys, ["check", f"{long}.ppddl"], 1, "File name too long")
    run(tmp_path, capsys, ["study", "gobot", "--out", long], 1, "File name too long")
    legal = "b" * 251  # with .xml, 255: its temporary file's name is cut to fit
    run(tmp_path, capsys, ["compile", "u.ppddl", "-o", f"{legal}.xml"], 0, "",
        outputs=(f"{legal}.xml",))


def test_an_output_to_stdout_is_alone_there(tmp_path: Path,
                                             capsys: pytest.CaptureFixture[str]) -> None:
    """`-o -` puts the tree alone on stdout (the summary goes to stderr): a redirect gives
    the file `-o FILE` writes, byte for byte."""
    write(tmp_path, "u.ppddl", unary(2))
    run(tmp_path, capsys, ["compile", "u.ppddl", "-o", "t.xml"], 0, "", outputs=("t.xml",))
    old = os.getcwd()
    os.chdir(tmp_path)
    try:
        said = []
        for args in (["compile", "u.ppddl", "-o", "-"], ["solve", "u.ppddl", "--json", "-"]):
            assert cli.main(args) == 0
            said.append(capsys.readouterr())
    finally:
        os.chdir(old)
    assert said[0].out == (tmp_path / "t.xml").read_text(encoding="utf-8")
    assert "tree: " in said[0].err
    assert read_json(said[1].out) and "value" in said[1].err.lower()


def test_a_study_never_replaces_a_folder_that_holds_its_input(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """A study replaces its folder whole, so a folder holding the model or the tree it
    reads is refused before any work, `--force` or not, and is left as it was."""
    victim = tmp_path / "victim"
    victim.mkdir()
    (victim / "model.ppddl").write_bytes(GOBOT.read_bytes())
    (victim / "tree.xml").write_bytes(GOBOT_TREE.read_bytes())
    (victim / "notes.txt").write_text("mine\n", encoding="utf-8")
    base = ["study", "gobot", "--participants", "2", "--phase-minutes", "0.2"]
    for extra in (["--domain", "victim/model.ppddl"], ["--tree", "mine=victim/tree.xml"],
                  ["--tree", "mine=victim/tree.xml", "--force"]):
        run(tmp_path, capsys, [*base, "--out", "victim", *extra], 1,
            "which this study reads; a study replaces its folder as a whole")
    run(tmp_path, capsys, [*base, "--out", ".", "--force", "--domain", "victim/model.ppddl"],
        1, "victim/model.ppddl, which this study reads")


def test_a_study_never_replaces_a_folder_that_holds_a_world_it_imported(
        tmp_path: Path, capsys: pytest.CaptureFixture[str],
        monkeypatch: pytest.MonkeyPatch) -> None:
    """A tree named in `--condition` is checked before the work, a file it includes is
    read during the study: the folder is checked against it again before it is replaced;
    a folder holding the current one (a world's module is imported from there) never is."""
    import sys
    monkeypatch.delitem(sys.modules, "world", raising=False)  # this test's own world.py
    monkeypatch.setattr(sys, "path", list(sys.path))
    example = ROOT / "docs" / "examples" / "turn_taking"
    work = tmp_path / "tt"
    work.mkdir()
    for path in example.iterdir():
        if path.is_file():
            (work / path.name).write_bytes(path.read_bytes())
    args = ["study", "within", "world:TurnTaking", "--phase-seconds", "5", "--control",
            "idle", "--participants", "2"]
    before = snapshot(work)
    old = os.getcwd()
    os.chdir(work)
    try:
        for condition in ("hw=hand_written.xml", "hw=../tt/hand_written.xml"):
            for force in ([], ["--force"]):
                assert cli.main([*args, "--condition", condition, "--out", ".", *force]) == 1
                assert "hand_written.xml, which this study reads" in capsys.readouterr().err
        (tmp_path / "hw.xml").write_bytes((work / "hand_written.xml").read_bytes())
        assert cli.main([*args, "--condition", "hw=../hw.xml", "--out", ".", "--force"]) == 1
        assert "holds the current folder" in capsys.readouterr().err
        assert snapshot(work) == before
        assert cli.main([*args, "--condition", "hw=hand_written.xml", "--out", "r"]) == 0
        capsys.readouterr()
        (work / "r" / "hw.xml").write_bytes((work / "hand_written.xml").read_bytes())
        kept = snapshot(work / "r")
        assert cli.main([*args, "--condition", "hw=r/hw.xml", "--out", "r"]) == 1
        assert "r/hw.xml, which this study reads" in capsys.readouterr().err
        # Read during the run (an <include> of the tree): refused before the swap.
        (work / "inc.xml").write_text(
            '<root BTCPP_format="4" main_tree_to_execute="Main"><include path="r/hw.xml"/>'
            '<BehaviorTree ID="Main"><SubTree ID="TurnTaking"/></BehaviorTree></root>',
            encoding="utf-8")
        assert cli.main([*args, "--condition", "hw=inc.xml", "--out", "r", "--force"]) == 1
        assert "r/hw.xml, which this study reads" in capsys.readouterr().err
        assert snapshot(work / "r") == kept
    finally:
        os.chdir(old)
        sys.modules.pop("world", None)


def test_compile_writes_only_what_its_suffix_names(tmp_path: Path,
                                                  capsys: pytest.CaptureFixture[str]) -> None:
    """XML in a file named .png is no picture: compile refuses a suffix it does not write
    (before any work), and --format names the kind for any name."""
    write(tmp_path, "u.ppddl", unary(2))
    for name in ("t.png", "t.svg", "tree"):
        run(tmp_path, capsys, ["compile", "u.ppddl", "-o", name], 1,
            f"{name}: compile writes a tree as .xml (BT.CPP 4), .tree or .dot")
    run(tmp_path, capsys, ["compile", "u.ppddl", "-o", "tree", "--format", "xml"], 0, "",
        outputs=("tree",))
    assert (tmp_path / "tree").read_text(encoding="utf-8").startswith("<?xml")


def test_fit_refuses_a_log_given_twice(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    log = write(tmp_path, "l.jsonl", '{"true_atoms": [], "action": "(a)", "episode": 0}\n')
    os.symlink(log.name, tmp_path / "same.jsonl")
    write(tmp_path, "u.ppddl", unary(2))
    for again in ("l.jsonl", "same.jsonl", "./l.jsonl"):
        run(tmp_path, capsys, ["fit", "u.ppddl", "l.jsonl", again, "-o", "f.ppddl"], 1,
            "is also the log l.jsonl: given twice, it would count twice")
    write(tmp_path, "d.jsonl", '{"true_atoms": ["(a)"], "action": "(x)"}\n')
    run(tmp_path, capsys, ["learn", "d.jsonl", "./d.jsonl", "-o", "t.xml"], 1,
        "is also the file of demonstrations d.jsonl: given twice, it would count twice")


def test_render_says_when_a_state_names_nothing_in_the_tree(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    run(tmp_path, capsys, ["render", str(GOBOT_TREE), "-o", "g.svg", "--state", "(((("], 1,
        "--state ((((: the parentheses do not pair")
    run(tmp_path, capsys, ["render", str(GOBOT_TREE), "-o", "g.svg", "--state", "(nope)"], 0,
        "note: --state: (nope) names no leaf of this tree", outputs=("g.svg",))
    err = run(tmp_path, capsys, ["render", str(GOBOT_TREE), "-o", "g.svg", "--state",
                                 "(infant-activity moving-away)"], 0, "", outputs=("g.svg",))
    assert "note" not in err


def test_a_study_folder_is_replaced_only_as_it_was_written(
        tmp_path: Path, capsys: pytest.CaptureFixture[str],
        monkeypatch: pytest.MonkeyPatch) -> None:
    """A study's folder may be written again, unless a file in it is not one the manifest
    lists with its SHA-256 (added, edited, a symlink): then only --force replaces it."""
    monkeypatch.chdir(tmp_path)
    base = ["study", "gobot", "--participants", "2", "--phase-minutes", "0.1", "--out", "s"]

    def study(*extra: str) -> tuple[int, str]:
        status = cli.main([*base, *extra])
        err = capsys.readouterr().err
        assert "Traceback" not in err
        return status, err

    assert study()[0] == 0
    folder = tmp_path / "s"
    written = snapshot(folder)
    assert study()[0] == 0  # as written: replaced
    assert snapshot(folder) == written  # the same seed, the same bytes
    for change in ("add", "edit", "link"):
        if change == "add":
            (folder / "sub").mkdir()
            (folder / "sub" / "mine.txt").write_text("notes\n", encoding="utf-8")
        elif change == "edit":
            (folder / "report.md").write_text("my edits\n", encoding="utf-8")
        else:
            os.symlink(tmp_path / "elsewhere", folder / "link")
        kept = snapshot(folder)
        status, err = study()
        assert status == 1
        assert "s: holds files the study there did not write, or has changed since (" in err
        assert {"add": "sub/mine.txt", "edit": "report.md", "link": "link"}[change] in err
        assert snapshot(folder) == kept and (change != "link" or (folder / "link").is_symlink())
        assert study("--force")[0] == 0
        assert snapshot(folder) == written
