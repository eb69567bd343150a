"""`bt_synth.export` and `btsynth solve --export`: what other tools read from the files.

pymdptoolbox on the `.npz` picks btsynth's optimal actions; `--semantics reference` gives
the reference's `matrices.npz`; the files are byte-identical from run to run; Storm (when
stormpy is installed) reads the `.drn` and the `.prism` and computes, on a proper model,
btsynth's value at `--discount 1` and reachability probabilities worked out by hand.
"""

from __future__ import annotations

import io
import re
import zipfile
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import scipy.io
import scipy.sparse as sp
from test_reference import CASES, files, oracle

import cli
from bt_synth import export, pipeline
from bt_synth.export import Flavour
from bt_synth.mdp import MDP
from bt_synth.options import REFERENCE, Options, StateSpace
from bt_synth.solve import Solution
from ppddl import decode, parse
from ppddl.ast import Domain, Problem

ROOT = Path(__file__).resolve().parents[3]
GOBOT = ROOT / "domains" / "gobot.ppddl"
PROMPTING = ROOT / "domains" / "nao_prompting.ppddl"
# One prompting sequence in Exploit mode for a child whose estimated level is 2 (Baraka et
# al., section 2.5): four presses at most, a hit ends it.  Proper: every policy ends.
EXPLOIT_F2 = """(define (problem exploit-f2) (:domain nao-prompting)
  (:init (mode exploit) (profile f2) (presses n0)
         (next n0 n1) (next n1 n2) (next n2 n3) (next n3 n4)
         (ascending n0 p1) (ascending n1 p2) (ascending n2 p3) (ascending n3 p4))
  (:goal (hit)) (:goal-reward 0))
"""


def model(domain_file: Path, problem_text: str | None = None,
          options: Options = Options()) -> tuple[MDP, Solution]:
    parsed = parse(decode(domain_file.read_bytes()))
    domain = next(d for d in parsed if isinstance(d, Domain))
    problems = [p for p in parsed if isinstance(p, Problem)]
    if problem_text is not None:
        problems = [p for p in parse(problem_text) if isinstance(p, Problem)]
    result = pipeline.run(domain, problems[0] if problems else None, options,
                          until=pipeline.Stage.SOLVE)
    assert result.mdp is not None and result.solution is not None
    return result.mdp, result.solution


def reference_model(shared: Path, case: str, options: Options) -> tuple[MDP, Solution]:
    domain, problem = files(shared, oracle(shared, case))
    text = problem.read_text()
    if case == "auro_marine":
        # Its :goal ("we do not use") names `has-object` without its argument, which the
        # checks refuse; the reference ignores :goal (DESIGN.md §5), so the test drops it.
        goal = "(:goal (and (has-object)) )"
        assert goal in text
        text = text.replace(goal, "")
    return model(domain, text, options)


def load(data: bytes) -> dict[str, np.ndarray]:
    with np.load(io.BytesIO(data), allow_pickle=False) as archive:
        return {key: archive[key] for key in archive.files}


def rebuilt(m: dict[str, np.ndarray]) -> list[sp.csr_array]:
    """The per-action matrices, as docs/export.md says to rebuild them."""
    if "P" in m:
        return [sp.csr_array(p) for p in m["P"]]
    A, S, _ = m["P_shape"]
    stacked = sp.csr_array((m["P_data"], (m["P_row"], m["P_col"])), shape=(A * S, S))
    return [stacked[a * S:(a + 1) * S] for a in range(A)]


@pytest.fixture(scope="module")
def shared(corpus: Path) -> Path:
    return corpus.parent


# ---------------------------------------------------------------- arrays


@pytest.mark.parametrize("dense", [True, False])
def test_the_arrays_are_the_mdp(dense: bool) -> None:
    mdp, solution = model(GOBOT)
    m = load(export.to_npz(mdp, 0.96, solution=solution, dense=dense))
    assert ("P" in m) is dense and ("P_data" in m) is not dense
    assert dense or np.all(np.diff(m["P_row"]) >= 0)  # in row order
    for mine, theirs in zip(rebuilt(m), mdp.P, strict=True):
        assert (abs(mine - theirs)).max() == 0
    assert m["R"].shape == (8, 9) and np.array_equal(m["R"], mdp.R)
    assert np.array_equal(m["available"], mdp.available)
    assert m["states"].shape == (9, 6)
    for s in range(9):
        assert list(m["atoms"][m["states"][s]]) == mdp.true_atoms(s)
    assert list(m["actions"]) == [a.text for a in mdp.grounding.actions]
    assert int(m["initial"]) == mdp.initial and float(m["discount"]) == 0.96
    assert str(m["semantics"]) == "default" and str(m["flavour"]) == "exact"
    assert str(m["schema"]) == export.SCHEMA
    assert np.array_equal(m["policy"], solution.policy)
    assert np.array_equal(m["optimal"][m["policy"], np.arange(9)], np.ones(9, dtype=bool))


def test_unavailable_rows_are_empty_or_toolbox_self_loops(shared: Path) -> None:
    mdp, _ = reference_model(shared, "auro_infant", Options())
    exact = load(export.to_npz(mdp, 0.96))
    P = exact["P"]
    taken = exact["available"] & ~exact["terminal"]
    assert (~exact["available"]).any()
    assert np.allclose(P.sum(axis=2)[taken], 1) and not P.sum(axis=2)[~taken].any()
    toolbox = load(export.to_npz(mdp, 0.96, flavour=Flavour.MDPTOOLBOX))
    assert np.allclose(toolbox["P"].sum(axis=2), 1)
    a, s = np.nonzero(~taken)
    assert np.array_equal(toolbox["P"][a, s, s], np.ones(len(a)))
    assert (toolbox["R"][~exact["available"]] < -1000 * np.abs(mdp.R).max()).all()
    assert np.array_equal(toolbox["R"][taken], exact["R"][taken])


def optimal_everywhere(policy: Any, mdp: MDP, solution: Solution) -> None:
    absorbing = mdp.terminal | mdp.dead_end
    wrong = [s for s in range(mdp.n_states)
             if not absorbing[s] and int(policy[s]) not in solution.optimal[s]]
    assert not wrong, f"not optimal in states {wrong}"


def toolbox_check(data: dict[str, np.ndarray], mdp: MDP, solution: Solution) -> None:
    import mdptoolbox.mdp
    vi = mdptoolbox.mdp.ValueIteration(data["P"], data["R"].T, float(data["discount"]),
                                       epsilon=1e-9, max_iter=100_000)
    vi.run()
    optimal_everywhere(vi.policy, mdp, solution)


def test_pymdptoolbox_picks_an_optimal_action_on_gobot() -> None:
    mdp, solution = model(GOBOT)
    toolbox_check(load(export.to_npz(mdp, 0.96, flavour=Flavour.MDPTOOLBOX)), mdp, solution)


@pytest.mark.parametrize("case", CASES)
def test_pymdptoolbox_picks_an_optimal_action_on_the_reference_cases(case: str,
                                                                     shared: Path) -> None:
    mdp, solution = reference_model(shared, case, Options())
    toolbox_check(load(export.to_npz(mdp, 0.96, flavour=Flavour.MDPTOOLBOX)), mdp, solution)


def test_the_mat_file_holds_the_same_arrays(shared: Path) -> None:
    mdp, solution = reference_model(shared, "auro_infant", Options())
    npz = load(export.to_npz(mdp, 0.96, flavour=Flavour.MDPTOOLBOX, solution=solution))
    mat = scipy.io.loadmat(io.BytesIO(export.to_mat(mdp, 0.96, flavour=Flavour.MDPTOOLBOX,
                                                    solution=solution)))
    for key, value in npz.items():
        if value.dtype.kind == "U" and value.ndim:
            assert [str(c[0]) for c in mat[key].ravel()] == list(value), key
        elif value.dtype.kind == "U":
            assert str(mat[key][0]) == str(value), key
        else:
            assert np.array_equal(mat[key].reshape(value.shape), value), key
    assert mat["terminal"].shape == (mdp.n_states, 1)  # vectors as columns
    toolbox_check({**npz, "P": mat["P"], "R": mat["R"]}, mdp, solution)


def test_the_matlab_recipe_rebuilds_the_sparse_matrices() -> None:
    """docs/export.md's MATLAB lines, in numpy: `sparse(i, j, v, m, n)` with 1-based i, j
    is a COO matrix, and `Ps((a-1)*S+1 : a*S, :)` the rows of action a."""
    mdp, _ = model(GOBOT)
    mat = scipy.io.loadmat(io.BytesIO(export.to_mat(mdp, 0.96, dense=False)))
    A, S, _ = mat["P_shape"].ravel()
    i, j = mat["P_row"].ravel() + 1, mat["P_col"].ravel() + 1
    stacked = sp.coo_array((mat["P_data"].ravel(), (i - 1, j - 1)), shape=(A * S, S)).tocsr()
    for a in range(1, A + 1):
        assert abs(stacked[(a - 1) * S:a * S] - mdp.P[a - 1]).max() == 0


@pytest.mark.parametrize("case", CASES)
def test_reference_mode_exports_the_reference_matrices(case: str, shared: Path) -> None:
    mdp, _ = reference_model(shared, case, Options(semantics=REFERENCE))
    theirs = np.load(shared / "reference" / "oracle" / case / "final" / "matrices.npz")
    for flavour in Flavour:  # the reference's rows are all full: nothing to fill
        mine = load(export.to_npz(mdp, 0.96, flavour=flavour))
        assert np.array_equal(mine["P"], theirs["P"])
        assert mine["R"].shape == theirs["R"].shape  # per transition, (A, S, S)
        assert np.allclose(mine["R"], theirs["R"], rtol=0, atol=1e-12)
        assert str(mine["semantics"]) == "reference"


# ---------------------------------------------------------------- determinism


def test_exports_are_byte_identical_from_run_to_run() -> None:
    first, solution = model(GOBOT)
    again, _ = model(GOBOT)  # a second build of the same model
    for suffix in export.SUFFIXES:
        data = export.export(first, 0.96, suffix, solution=solution)
        assert data == export.export(again, 0.96, suffix, solution=solution), suffix
    with zipfile.ZipFile(io.BytesIO(export.to_npz(first, 0.96))) as archive:
        assert {info.date_time for info in archive.infolist()} == {(1980, 1, 1, 0, 0, 0)}
    header = export.to_mat(first, 0.96)[:116]
    assert header.rstrip() == b"MATLAB 5.0 MAT-file, written by btsynth"


def test_solve_writes_each_export_atomically(tmp_path: Path,
                                             capsys: pytest.CaptureFixture[str]) -> None:
    paths = [tmp_path / f"gobot{suffix}" for suffix in export.SUFFIXES]
    args = ["solve", str(GOBOT), "--export-for", "mdptoolbox"]
    for path in paths:
        args += ["--export", str(path)]
    assert cli.main(args) == 0
    out = capsys.readouterr().out
    first = {path: path.read_bytes() for path in paths}
    assert all(f"wrote {path}" in out for path in paths)
    assert cli.main(args) == 0
    capsys.readouterr()
    assert {path: path.read_bytes() for path in paths} == first
    assert str(load(first[paths[0]])["flavour"]) == "mdptoolbox"
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]  # no temporaries


def test_export_after_the_mdp_stage_without_solving(tmp_path: Path,
                                                    capsys: pytest.CaptureFixture[str]
                                                    ) -> None:
    out = tmp_path / "gobot.npz"
    assert cli.main(["solve", str(GOBOT), "--stop-after", "mdp", "--export", str(out)]) == 0
    assert capsys.readouterr().out.startswith("; MDP of domain gobot")
    assert "policy" not in load(out.read_bytes())


@pytest.mark.parametrize("args, message", [
    (["--export", "gobot.csv"], "gobot.csv: export to .npz, .mat, .drn, .prism"),
    (["--export", "gobot.npz", "--stop-after", "ground"], "--export needs the MDP"),
])
def test_export_errors(args: list[str], message: str, tmp_path: Path,
                       monkeypatch: pytest.MonkeyPatch,
                       capsys: pytest.CaptureFixture[str]) -> None:
    monkeypatch.chdir(tmp_path)
    assert cli.main(["solve", str(GOBOT), *args]) == 1
    assert message in capsys.readouterr().err
    assert not list(tmp_path.iterdir())


# ---------------------------------------------------------------- DRN and PRISM


def read_drn(text: str) -> tuple[int, dict[tuple[int, str], tuple[float, dict[int, float]]],
                                 dict[int, set[str]]]:
    """A plain reading of the DRN subset btsynth writes: (states, choices, labels)."""
    header, body = text.split("@model\n")
    states = int(re.search(r"@nr_states\n(\d+)", header).group(1))  # type: ignore[union-attr]
    choices: dict[tuple[int, str], tuple[float, dict[int, float]]] = {}
    labels: dict[int, set[str]] = {}
    state = -1
    action = ""
    for line in body.splitlines():
        if line.startswith("state "):
            _, number, *names = line.split()
            state = int(number)
            labels[state] = set(names)
        elif line.startswith("\taction "):
            _, action, reward = line.split()
            choices[(state, action)] = (float(reward.strip("[]")), {})
        else:
            target, _, p = line.strip().partition(" : ")
            choices[(state, action)][1][int(target)] = float(p)
    return states, choices, labels


def test_drn_holds_every_choice_with_its_reward() -> None:
    mdp, _ = model(PROMPTING, EXPLOIT_F2, Options(states=StateSpace.REACHABLE))
    text = export.to_drn(mdp)
    assert text.count("@nr_choices\n") == 1
    states, choices, labels = read_drn(text)
    assert states == mdp.n_states
    names = {re.sub(r"[^A-Za-z0-9]+", "_", a.text).strip("_"): k
             for k, a in enumerate(mdp.grounding.actions)}
    for (s, name), (reward, successors) in choices.items():
        if name == "__NOLABEL__":
            assert (mdp.terminal | mdp.dead_end)[s] and successors == {s: 1.0}
            continue
        a = names[name]
        assert reward == mdp.R[a, s]
        row = mdp.P[a].getrow(s)
        assert successors == dict(zip(row.indices.tolist(), row.data.tolist()))
    assert sum(1 for s, _ in choices) == int(mdp.selectable.sum()) + \
        int((mdp.terminal | mdp.dead_end).sum())
    assert mdp.initial is not None
    assert labels[mdp.initial] >= {"init", "mode_exploit", "profile_f2", "presses_n0"}
    assert all(("terminal" in labels[s]) == bool(mdp.terminal[s]) for s in labels)
    assert all(("hit" in labels[s]) == ("(hit)" in mdp.true_atoms(s)) for s in labels)


def test_names_are_identifiers_and_never_clash() -> None:
    taken: set[str] = set()
    names = [export._identifier(t, taken) for t in
             ("(a-b)", "(a b)", "(init)", "(2nd x)", "(terminal)", "()", "(s)")]
    assert names == ["a_b", "a_b_2", "init_", "_2nd_x", "terminal_", "x", "s_"]


@pytest.fixture(scope="module")
def stormpy() -> Any:
    return pytest.importorskip("stormpy")


def storm_value(stormpy: Any, storm_model: Any, formula: str, state: int,
                program: Any = None) -> float:
    prop = stormpy.parse_properties(formula, program)[0] if program is not None else \
        stormpy.parse_properties(formula)[0]
    return float(stormpy.model_checking(storm_model, prop).get_value(state))


def test_storm_reads_the_drn_and_the_prism_file(stormpy: Any, tmp_path: Path) -> None:
    mdp, solution = model(PROMPTING, EXPLOIT_F2,
                          Options(states=StateSpace.REACHABLE, discount=1.0))
    assert mdp.terminal.any() and mdp.dead_end.any() and mdp.initial is not None
    V = solution.optimal_values  # btsynth's expected total reward (--discount 1)
    assert V[mdp.initial] > 0.9
    # By hand: at level 2, p3 and p4 get a hit with probability 0.80, p1 with 0.10 (the
    # domain's table); four presses at most, a hit ends the sequence.
    by_hand = {'Pmax=? [F "hit"]': 1 - 0.2**4, 'Pmin=? [F "hit"]': 1 - 0.9**4,
               'Pmax=? [F<=2 "hit"]': 1 - 0.2**2}
    total = 'Rmax=? [F "terminal" | "dead_end"]'

    from stormpy.developer import DirectEncodingParserOptions  # type: ignore[import-untyped]
    drn = tmp_path / "exploit.drn"
    drn.write_text(export.to_drn(mdp))
    options = DirectEncodingParserOptions()
    options.build_choice_labeling = True
    storm = stormpy.build_model_from_drn(str(drn), options=options)
    assert storm.nr_states == mdp.n_states and list(storm.initial_states) == [mdp.initial]
    assert set(storm.choice_labeling.get_labels()) == \
        {export._Names(mdp).actions[a] for a in np.flatnonzero(mdp.selectable.any(axis=1))}
    for s in range(mdp.n_states):  # the states keep btsynth's numbers
        assert storm_value(stormpy, storm, total, s) == pytest.approx(V[s], abs=1e-9)
    for formula, value in by_hand.items():
        assert storm_value(stormpy, storm, formula, mdp.initial) == pytest.approx(value,
                                                                                  abs=1e-9)

    prism = tmp_path / "exploit.prism"
    prism.write_text(export.to_prism(mdp))
    program = stormpy.parse_prism_program(str(prism))
    built = stormpy.build_model(program, options=stormpy.BuilderOptions(build_full=True))
    assert built.nr_states == mdp.n_states and built.nr_choices == storm.nr_choices
    (initial,) = built.initial_states
    assert storm_value(stormpy, built, total, initial, program) == \
        pytest.approx(V[mdp.initial], abs=1e-9)
    for formula, value in by_hand.items():
        assert storm_value(stormpy, built, formula, initial, program) == \
            pytest.approx(value, abs=1e-9)


def test_storm_agrees_on_the_discounted_value_of_gobot(stormpy: Any, tmp_path: Path) -> None:
    """A continuing model: Storm's discounted total reward is btsynth's value."""
    mdp, solution = model(GOBOT)
    drn = tmp_path / "gobot.drn"
    drn.write_text(export.to_drn(mdp))
    storm = stormpy.build_model_from_drn(str(drn))
    from stormpy.environments import MinMaxMethod  # type: ignore[import-untyped]
    environment = stormpy.Environment()
    solver = environment.solver().min_max()
    solver.method = MinMaxMethod.POLICY_ITERATION
    solver.precision = stormpy.Rational("1/1000000000000")
    prop = stormpy.parse_properties("Rmax=? [ Cdiscount=0.96 ]")[0]
    result = stormpy.model_checking(storm, prop, environment=environment)
    for s in range(mdp.n_states):
        assert result.get_value(s) == pytest.approx(solution.values[s], abs=1e-9)


def test_the_prism_export_of_a_large_model_comes_with_a_note(tmp_path: Path,
                                                             capsys: pytest.CaptureFixture[str]
                                                             ) -> None:
    bits = 12  # 4,096 valid states, an action per atom that is false: 24,576 commands
    names = " ".join(f"b{i}" for i in range(bits))
    (tmp_path / "bits.ppddl").write_text(
        "(define (domain bits) (:requirements :typing :probabilistic-effects) (:types bit)"
        " (:predicates (on ?b - bit)) (:action set :parameters (?b - bit)"
        " :precondition (not (on ?b)) :effect (probabilistic 0.5 (on ?b))))"
        f"(define (problem p) (:domain bits) (:objects {names} - bit) (:init))")
    for suffix, noted in ((".prism", True), (".drn", False)):
        out = tmp_path / f"bits{suffix}"
        assert cli.main(["solve", str(tmp_path / "bits.ppddl"), "--stop-after", "mdp",
                         "--export", str(out)]) == 0
        err = capsys.readouterr().err
        assert ("has 24,576 commands" in err) is noted and out.exists()


# ---------------------------------------------------------------- the documentation


DOCS = ROOT / "docs" / "export.md"


def test_the_python_examples_of_the_export_page_run(monkeypatch: pytest.MonkeyPatch,
                                                    capsys: pytest.CaptureFixture[str]) -> None:
    """Like the README's: each ```python block runs and prints its `# prints:` comments."""
    monkeypatch.chdir(ROOT)
    blocks = re.findall(r"```python\n(.*?)```", DOCS.read_text(encoding="utf-8"), re.DOTALL)
    assert blocks
    for block in blocks:
        exec(compile(block, str(DOCS), "exec"), {})
        assert capsys.readouterr().out.splitlines() == re.findall(r"# prints: (.*)", block)


def test_the_example_file_is_what_its_command_makes_today(tmp_path: Path,
                                                          capsys: pytest.CaptureFixture[str]
                                                          ) -> None:
    command = re.search(r"`btsynth (solve [^`]*--export docs/gobot_mdptoolbox\.npz[^`]*)`",
                        DOCS.read_text(encoding="utf-8"))
    assert command is not None
    args = command.group(1).replace("docs/gobot_mdptoolbox.npz",
                                    str(tmp_path / "gobot.npz")).split()
    args[1] = str(ROOT / args[1])
    assert cli.main(args) == 0
    capsys.readouterr()
    made, kept = load((tmp_path / "gobot.npz").read_bytes()), load(
        (ROOT / "docs" / "gobot_mdptoolbox.npz").read_bytes())
    assert made.keys() == kept.keys()
    for key in made:  # the arrays, not the bytes: another zlib may deflate differently
        same = np.allclose(made[key], kept[key], rtol=1e-12, atol=1e-12) \
            if np.issubdtype(made[key].dtype, np.floating) else \
            np.array_equal(made[key], kept[key])  # values: the last bits are the BLAS's
        assert same, \
            f"docs/gobot_mdptoolbox.npz is out of date ({key}): rerun `btsynth {command[1]}`"


def test_the_matlab_lines_run_in_octave(tmp_path: Path) -> None:
    """docs/export.md's MATLAB lines (but MDPtoolbox's call) in Octave, on both layouts."""
    import shutil
    import subprocess
    octave = shutil.which("octave-cli")
    if octave is None:
        pytest.skip("octave-cli is not installed")
    mdp, _ = model(GOBOT)
    (tmp_path / "dense.mat").write_bytes(export.to_mat(mdp, 0.96))
    (tmp_path / "sparse.mat").write_bytes(export.to_mat(mdp, 0.96, dense=False))
    script = """
        load dense.mat
        P = permute(P, [2 3 1]);  R = R';
        dense = P;  toolbox_R = R;
        clear P R
        load sparse.mat
        A = double(P_shape(1));  S = double(P_shape(2));
        Ps = sparse(double(P_row) + 1, double(P_col) + 1, P_data, A*S, S);
        P = arrayfun(@(a) Ps((a-1)*S+1 : a*S, :), 1:A, 'UniformOutput', false);
        gap = 0;
        for a = 1:A
          gap = max(gap, max(max(abs(full(P{a}) - dense(:, :, a)))));
        end
        printf('%d %d %d %d %g %s %d\\n', A, S, size(toolbox_R, 1), size(toolbox_R, 2), gap, ...
               actions{1}, ...
               initial);
    """
    run = subprocess.run([octave, "--no-gui", "--quiet", "--eval", script], cwd=tmp_path,
                         capture_output=True, text=True, timeout=120)
    assert run.stdout.split() == ["8", "9", "9", "8", "0", "(follow)", str(mdp.initial)], \
        run.stderr
    dense = np.stack([m.toarray() for m in mdp.P])
    assert dense.any(axis=(1, 2)).all()  # the comparison above is not of empty matrices


def test_without_an_initial_state_every_state_is_initial(stormpy: Any, tmp_path: Path) -> None:
    lamp = tmp_path / "lamp.ppddl"
    lamp.write_text("""(define (domain lamp) (:requirements :probabilistic-effects :rewards)
      (:predicates (on) (broken))
      (:action switch :precondition (not (broken))
        :effect (probabilistic 0.9 (and (on) (increase (reward) 1)) 0.1 (broken))))""")
    mdp, _ = model(lamp)
    assert mdp.initial is None and mdp.dead_end.any()
    assert int(load(export.to_npz(mdp, 0.96))["initial"]) == -1
    drn = tmp_path / "lamp.drn"
    drn.write_text(export.to_drn(mdp))
    storm = stormpy.build_model_from_drn(str(drn))
    assert sorted(storm.initial_states) == list(range(mdp.n_states)) == [0, 1, 2, 3]
    prism = tmp_path / "lamp.prism"
    prism.write_text(export.to_prism(mdp))
    assert "init true endinit" in prism.read_text()
    built = stormpy.build_model(stormpy.parse_prism_program(str(prism)))
    assert len(built.initial_states) == mdp.n_states
    total = 'Rmax=? [F "dead_end"]'  # DRN has no label that no state carries: no terminal
    values = [storm_value(stormpy, storm, total, s) for s in range(mdp.n_states)]
    # switching until broken earns 0.9 per press: 0.9 / 0.1 = 9 where the lamp still works
    assert values == pytest.approx([9 if "(broken)" not in mdp.true_atoms(s) else 0
                                    for s in range(mdp.n_states)], abs=1e-6)


def test_solve_exports_the_expected_total_reward_model(tmp_path: Path,
                                                       capsys: pytest.CaptureFixture[str],
                                                       stormpy: Any) -> None:
    """`btsynth solve --discount 1 --export`: the files carry the objective and its value,
    and Storm's optimal total reward from the initial state is the value printed."""
    fixture = ROOT / "tests" / "fixtures" / "prompting.ppddl"
    npz, drn = tmp_path / "prompting.npz", tmp_path / "prompting.drn"
    assert cli.main(["solve", str(fixture), "--discount", "1", "--export", str(npz),
                     "--export", str(drn)]) == 0
    printed = re.search(r"value of the initial state: (\S+)", capsys.readouterr().out)
    assert printed is not None
    m = load(npz.read_bytes())
    assert float(m["discount"]) == 1.0
    initial = int(m["initial"])
    assert m["value"][initial] == pytest.approx(float(printed[1]), abs=1e-6)
    storm = stormpy.build_model_from_drn(str(drn))
    assert storm_value(stormpy, storm, 'Rmax=? [F "terminal"]', initial) == \
        pytest.approx(m["value"][initial], abs=1e-9)
