"""The problem types of Ben-Shahar & Rivlin (1998) as instance files: every file in
instances/push/ is solved with the method of the table below, its class (Sec. V) is
asserted, and its plan is replayed by the independent checker, in Python and through the
CLI, and again mirrored, transposed and with its bodies renamed.  Then each file's own
property (the reason it exists) is checked: P1's flatness, the precedence edges of P2/P3,
β of P4/P5 (Table I), the direction of P6's perturbation (Sec. VIII-B), Perturb-
Configuration's second round, the contact-mode trap of Fig. 8, Fig. 13's one backtrack,
the double push, the trap point.

The figures are not in the paper's text, so the layouts were designed to have the
properties the text describes; each file's ``note`` says how.
"""
from __future__ import annotations

import itertools
import json
import subprocess
import sys
from functools import lru_cache
from pathlib import Path

import networkx as nx
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import rearrange
from rearrange.geometry.grid import apply_move, parse_moves
from rearrange.io.grid_push import load_grid_push, to_dict
from rearrange.solver.push.digraph import as_networkx
from rearrange.solver.push.pushing import push_c_path
from rearrange.solver.push.precedence import (goal_precedence_graph,
                                              initial_precedence_graph,
                                              maximal_precedence_graph)

ROOT = Path(__file__).resolve().parents[1]
DIR = ROOT / "instances" / "push"
FILES = sorted(p.name for p in DIR.glob("*.json"))

#: file -> (method, status, class).  A file without an entry fails test_solves_as_expected.
EXPECTED = {
    "p1_flat.json": ("elplan", "solved", "flat"),
    "p2_linear.json": ("elplan", "solved", "linear"),
    "p3_linear.json": ("elplan", "solved", "linear"),
    "p4_eps_linear.json": ("elplan", "solved", "ε-linear"),
    "p5_eps_linear.json": ("elplan", "solved", "ε-linear"),
    "p6_eps_linear.json": ("elplan", "solved", "ε-linear"),
    "eps_linear_two_perturbations.json": ("elplan", "solved", "ε-linear"),
    "fig8_contact_mode.json": ("elplan", "solved", "linear"),
    "fig13_eight_linear.json": ("elplan", "solved", "linear"),
    "chain_double_push.json": ("basic", "optimal", "2-sequential"),
    "infeasible.json": ("elplan", "infeasible", "infeasible"),
    # a pocket that seals the robot off once the body is pushed in: Perturb()'s trap
    # test must take the robot's side into account (docs/push_instances.md)
    "trap_pocket.json": ("elplan", "solved", "ε-linear"),
    # not shown ε-linear: ELPLAN's fallback, the composite search, solves it
    "beyond_eps_linear.json": ("elplan", "solved", "1-sequential"),
}
KNOWN_ISSUES: dict[str, str] = {}


def world_of(name: str):
    return rearrange.load(str(DIR / name))


@lru_cache(maxsize=None)
def solved(name: str, method: str | None = None, **options):
    """One solve per (file, method, options) for the whole module (the planners are
    deterministic, so sharing the result loses nothing)."""
    w = world_of(name)
    return w, rearrange.solve(w, method or EXPECTED[name][0], **options)


def configs_after(world, moves: str):
    """Every configuration of a replayed move string (start first)."""
    out = [world.start]
    for letter in parse_moves(moves):
        out.append(apply_move(world, out[-1], letter))
    return out


# -- every file: solved, classified, checked ------------------------------------------


def _expected_param(name):
    marks = []
    if name in KNOWN_ISSUES:
        marks.append(pytest.mark.xfail(strict=True, raises=AssertionError,
                                       reason=KNOWN_ISSUES[name]))
    return pytest.param(name, marks=marks, id=name)


@pytest.mark.parametrize("name", [_expected_param(n) for n in FILES])
def test_solves_as_expected(name):
    assert name in EXPECTED, f"{name} has no (method, status, class) entry in EXPECTED"
    method, status, cls = EXPECTED[name]
    world, result = solved(name)
    assert world.name and world.note, "every instance file has a name and a note"
    assert result.status.value == status, result.plan.get("evidence")
    assert result.plan["class"] == cls
    if result:
        report = rearrange.check(world, result)
        assert report.valid, report.message
    else:
        assert result.plan["moves"] is None


def test_table_has_no_stale_entries():
    assert set(EXPECTED) == set(FILES)


@pytest.mark.parametrize("name", [n for n in FILES if n not in KNOWN_ISSUES])
def test_cli_solve_then_check(name, tmp_path):
    method, status, _ = EXPECTED[name]
    plan = tmp_path / "plan.json"
    run = [sys.executable, "-m", "rearrange"]
    solve = subprocess.run(run + ["solve", str(DIR / name), "--method", method, "--out",
                                  str(plan)], capture_output=True, text=True, cwd=ROOT)
    assert f"status: {status}" in solve.stdout, solve.stderr
    assert json.loads(plan.read_text())["status"] == status
    if status in ("solved", "optimal"):
        assert solve.returncode == 0
        check = subprocess.run(run + ["check", str(DIR / name), str(plan)],
                               capture_output=True, text=True, cwd=ROOT)
        assert check.returncode == 0, check.stdout + check.stderr
        assert check.stdout.strip() == "valid"
    else:
        assert solve.returncode == 1


def _redraw(data: dict, how: str) -> dict:
    """The same problem drawn mirrored left-right ('lr'), upside down ('ud') or transposed
    ('tr'): walls, bodies, goals, centres of friction and explicit cell lists alike."""
    H, W = len(data["map"]), len(data["map"][0])
    cell = {"lr": lambda r, c: (r, W - 1 - c), "ud": lambda r, c: (H - 1 - r, c),
            "tr": lambda r, c: (c, r)}[how]
    hh, ww = (W, H) if how == "tr" else (H, W)

    def grid(rows):
        out = [[" "] * ww for _ in range(hh)]
        for r, row in enumerate(rows):
            for c, ch in enumerate(row):
                rr, cc = cell(r, c)
                out[rr][cc] = ch
        return ["".join(row) for row in out]

    def point(r, c):  # a centre of friction is a point, not a cell: mirror exactly
        return {"lr": [r, W - 1 - c], "ud": [H - 1 - r, c], "tr": [c, r]}[how]

    out = dict(data, map=grid(data["map"]), goal=grid(data["goal"]))
    for key in ("bodies", "goal_bodies"):
        if key in data:
            out[key] = {k: [list(cell(*x)) for x in v] for k, v in data[key].items()}
    if "cof" in data:
        out["cof"] = {k: point(*v) for k, v in data["cof"].items()}
    return out


@pytest.mark.parametrize("how", ["lr", "ud", "tr"])
@pytest.mark.parametrize("name", [n for n in FILES if n not in KNOWN_ISSUES])
def test_class_does_not_depend_on_the_drawing(name, how):
    """A problem's class is a property of the problem: the mirrored and transposed
    drawings are solved by the same method into the same class, with valid plans."""
    method, status, cls = EXPECTED[name]
    data = json.loads((DIR / name).read_text())
    world = load_grid_push(_redraw(data, how), f"{name} ({how})")
    result = rearrange.solve(world, method)
    assert (result.status.value, result.plan["class"]) == (status, cls)
    if result:
        assert rearrange.check(world, result).valid


def _rename(data: dict, mapping: dict) -> dict:
    """The same problem with its bodies renamed (so listed, and tie-broken, in another order)."""
    def grid(rows):
        return ["".join(mapping.get(ch, ch) for ch in row) for row in rows]

    out = dict(data, map=grid(data["map"]), goal=grid(data["goal"]))
    for key in ("contacts", "cof"):
        if key in data:
            out[key] = {mapping[k]: v for k, v in data[key].items()}
    return out


@pytest.mark.parametrize("name", [n for n in FILES if n not in KNOWN_ISSUES])
@settings(max_examples=3, deadline=None, derandomize=True)
@given(data=st.data())
def test_class_does_not_depend_on_the_names(name, data):
    """Bodies are listed (and ties broken) by name; renaming them must not change what the
    planner establishes."""
    method, status, cls = EXPECTED[name]
    raw = json.loads((DIR / name).read_text())
    names = sorted({ch for row in raw["map"] for ch in row} - set("# @.-_"))
    perm = data.draw(st.permutations(names), label="new names")
    world = load_grid_push(_rename(raw, dict(zip(names, perm))), f"{name} renamed")
    result = rearrange.solve(world, method)
    assert (result.status.value, result.plan["class"]) == (status, cls)
    if result:
        assert rearrange.check(world, result).valid


@pytest.mark.parametrize("name", [n for n in FILES if n not in KNOWN_ISSUES
                                  and EXPECTED[n][0] == "elplan" and EXPECTED[n][1] == "solved"])
def test_lplan_alone_solves_exactly_the_linear_ones(name):
    """LPLAN is ELPLAN without Perturb-Configuration: it establishes the same class on the
    flat and linear files and gives up on the others: the ε-linear ones have a cycle in
    the MPG, and on the file beyond ε-linear LPLAN exhausts the permutation net."""
    _, cls = EXPECTED[name][1:]
    w, r = solved(name, "lplan")
    if cls in ("flat", "linear"):
        assert r.plan["class"] == cls and rearrange.check(w, r).valid
    else:
        assert (r.status.value, r.plan["class"]) == ("unknown", "not shown")
        why = "Lemma 2" if cls.startswith("ε") else "exhausted the reduced permutation net"
        assert any(why in e for e in r.plan["evidence"])


# -- P1: flat ---------------------------------------------------------------------------


def test_p1_every_permutation_of_nonpreemptive_pushes_works():
    """Def. 2: any permutation of nonpreemptive pushes solves a flat problem."""
    w = world_of("p1_flat.json")
    assert maximal_precedence_graph(w).number_of_edges() == 0
    W = w.shape[1]
    for perm in itertools.permutations(range(w.n)):
        anchors, robot, moves = list(w.start.anchors), w.robot, ""
        for i in perm:
            path = push_c_path(w, i, (robot, anchors[i]), w.bodies[i].goal, frozen=anchors)
            assert path is not None, [w.bodies[j].name for j in perm]
            anchors[i], robot, moves = w.bodies[i].goal, divmod(path.robot, W), moves + path.moves
        assert rearrange.check(w, {"status": "solved", "moves": moves}).valid


# -- P2, P3: linear ---------------------------------------------------------------------


def test_p2_c_must_not_be_pushed_before_a():
    w, r = solved("p2_linear.json")
    mpg = maximal_precedence_graph(w)
    assert mpg.has_edge("A", "C") and nx.is_directed_acyclic_graph(as_networkx(mpg))
    assert r.plan["order"].index("A") < r.plan["order"].index("C")
    assert r.stats["backtracks"] == 0 and not r.plan["perturbations"]
    # the robot starts next to C: without the precedence graph Plan() tries C first
    _, blind = solved("p2_linear.json", precedence=False)
    assert blind and blind.stats["pushcpath_calls"] > r.stats["pushcpath_calls"]


def test_p3_dead_end_corridor_forces_one_order():
    w, r = solved("p3_linear.json")
    mpg = maximal_precedence_graph(w)
    assert set(mpg.edges()) == {("A", "B"), ("A", "C"), ("B", "C")}
    assert list(nx.topological_sort(as_networkx(mpg))) == ["A", "B", "C"]  # a Hamiltonian path
    assert r.plan["order"] == ["A", "B", "C"] and r.stats["backtracks"] == 0
    # nearest-first alone would be wrong: with a null graph Plan() backtracks
    _, blind = solved("p3_linear.json", precedence=False)
    assert blind and blind.stats["backtracks"] > 0


@pytest.mark.slow
@pytest.mark.parametrize("name", ["p1_flat.json", "p2_linear.json", "p3_linear.json"])
def test_linear_ones_are_solvable_by_the_basic_planner(name):
    """The composite search (complete) agrees that they are solvable; 5-10 s each."""
    w, r = solved(name, "basic")
    assert r.status.value == "optimal" and rearrange.check(w, r).valid


# -- P4, P5, P6: epsilon-linear -----------------------------------------------------------


def _not_linear(w):
    """Lemma 2: a cycle in the MPG proves the problem is not linear."""
    return not nx.is_directed_acyclic_graph(as_networkx(maximal_precedence_graph(w)))


def test_p4_beta_as_table_1_and_c_pushed_aside_and_back():
    w, r = solved("p4_eps_linear.json")
    ipg = initial_precedence_graph(w)
    assert {v: ipg.out_degree(v) for v in ipg} == {"A": 0, "B": 0, "C": 3, "D": 0}
    assert _not_linear(w)
    c = w.bodies[w.index["C"]]
    assert c.start == c.goal  # C starts at its own goal, in the doorway
    assert [p["body"] for p in r.plan["perturbations"]] == ["C"]
    assert r.plan["order"][-1] == "C"  # pushed back last
    assert r.plan["segments"][0]["kind"] == "perturb"


def test_p5_all_beta_one_and_one_perturbation_is_enough():
    w, r = solved("p5_eps_linear.json")
    ipg = initial_precedence_graph(w)
    assert {v: ipg.out_degree(v) for v in ipg} == {"A": 1, "B": 1, "C": 1, "D": 1}
    assert _not_linear(w)
    assert len(r.plan["perturbations"]) == 1


def test_two_perturbations_when_the_first_closes_a_goal_edge():
    w, r = solved("eps_linear_two_perturbations.json")
    assert _not_linear(w)
    assert [p["body"] for p in r.plan["perturbations"]] == ["A", "B"]
    # why a second one: where A was put, it cannot get home while D stands at its goal
    first = r.plan["segments"][0]
    assert first["kind"] == "perturb" and first["body"] == "A"
    after = configs_after(w, first["moves"])[-1]
    assert goal_precedence_graph(w, after.anchors).has_edge("A", "D")
    assert r.stats["backtracks"] == 0


def test_p6_c_is_not_perturbed_to_the_right():
    w, r = solved("p6_eps_linear.json")
    assert _not_linear(w)
    (pert,) = [p for p in r.plan["perturbations"] if p["body"] == "C"]
    assert pert["to"][1] <= pert["from"][1], pert  # not to the right
    # ... although the robot starts left of C, where a push to the right is cheapest
    c = w.bodies[w.index["C"]]
    right = (c.start[0], c.start[1] + 1)
    cheap = push_c_path(w, "C", (w.robot, c.start), right)
    assert cheap is not None and cheap.pushes == 1 < pert["pushes"]
    # and that push makes the problem unsolvable: C is then in a trap point
    data = to_dict(w)
    grid = [list(row) for row in data["map"]]
    grid[w.robot[0]][w.robot[1]] = " "
    grid[c.start[0]][c.start[1]] = "@"  # the robot follows the push into J
    grid[right[0]][right[1]] = "C"
    data["map"] = ["".join(row) for row in grid]
    after = load_grid_push(data, "p6 with C pushed right")
    assert rearrange.solve(after).status.value == "infeasible"


# -- Fig. 8: the contact-mode problem -----------------------------------------------------


def careless_lplan(world):
    """LPLAN's permutation search, precedence graph included, but a careless use of the
    underlying planner (Sec. VI-A): each body is pushed by the cheapest PushCPath and the
    robot is left wherever that path ends.  Returns a move string or None."""
    mpg = maximal_precedence_graph(world)
    W = world.shape[1]

    def plan(remaining, anchors, robot):
        if not remaining:
            return ""
        ready = sorted(v for v in remaining if not set(mpg.predecessors(v)) & remaining)
        for name in ready:
            i = world.index[name]
            path = push_c_path(world, i, (robot, anchors[i]), world.bodies[i].goal,
                               frozen=anchors)
            if path is None:
                continue
            new = list(anchors)
            new[i] = world.bodies[i].goal
            rest = plan(remaining - {name}, tuple(new), divmod(path.robot, W))
            if rest is not None:
                return path.moves + rest
        return None

    return plan(frozenset(world.index), world.start.anchors, world.robot)


def test_fig8_first_contact_fails_every_contact_succeeds():
    w, r = solved("fig8_contact_mode.json")
    assert all(b.contact == "cof" for b in w.bodies)
    assert r.plan["order"] == ["W", "X", "Y"]
    assert set(maximal_precedence_graph(w).edges()) == {("W", "X"), ("W", "Y")}
    assert careless_lplan(w) is None
    # LPLAN had to try a second final contact of X, after Y failed from the first one
    assert r.stats["contacts_tried"] > w.n and r.stats["backtracks"] >= 1


def test_fig8_the_first_robot_region_after_x_is_the_wrong_one():
    w, r = solved("fig8_contact_mode.json")
    segs = {s["body"]: s for s in r.plan["segments"]}
    after_w = configs_after(w, segs["W"]["moves"])[-1]
    ix, iy = w.index["X"], w.index["Y"]
    x, y = w.bodies[ix], w.bodies[iy]
    W = w.shape[1]
    # the first contact: the cheapest push of X, and where it leaves the robot
    first = push_c_path(w, "X", (after_w.robot, x.start), x.goal, frozen=after_w.anchors)
    home = list(after_w.anchors)
    home[ix] = x.goal
    stuck = push_c_path(w, "Y", (divmod(first.robot, W), y.start), y.goal, frozen=home)
    assert stuck is None
    # LPLAN's push of X costs more pushes and leaves the robot where Y can be pushed
    after_x = configs_after(w, segs["W"]["moves"] + segs["X"]["moves"])[-1]
    assert after_x.anchors[ix] == x.goal and segs["X"]["pushes"] > first.pushes
    assert push_c_path(w, "Y", (after_x.robot, y.start), y.goal, frozen=home) is not None


# -- Fig. 13, the double push, the trap point ---------------------------------------------


def test_fig13_eight_multicell_cof_bodies_no_perturbation():
    w, r = solved("fig13_eight_linear.json")
    assert w.n == 8 and all(b.contact == "cof" for b in w.bodies)
    sizes = sorted(len(b.shape) for b in w.bodies)
    assert sizes[0] >= 2 and 4 in sizes and 3 in sizes  # dominoes, L-shapes/bars, squares
    assert nx.is_directed_acyclic_graph(as_networkx(maximal_precedence_graph(w)))
    assert r.plan["perturbations"] == [] and r.plan["order"][0] == "U"
    # the paper's run: "Plan() was called nine times ... it backtracked only once"; here
    # the backtrack is E's first final contact, which leaves the robot right of the
    # passage E plugs, while F waits in the left room
    assert (r.stats["plan_calls"], r.stats["backtracks"]) == (9, 1)
    assert r.plan["order"][-2:] == ["E", "F"]
    segs = {g["body"]: g for g in r.plan["segments"]}
    before_e = "".join(g["moves"] for g in r.plan["segments"][:r.plan["order"].index("E")])
    robot = configs_after(w, before_e + segs["E"]["moves"])[-1].robot
    e = w.bodies[w.index["E"]]
    assert robot[1] < e.goal[1]  # left of E: the second contact


def test_chain_double_push_needs_two_bodies_in_one_push():
    w, r = solved("chain_double_push.json", "elplan")
    steps = itertools.pairwise(configs_after(w, r.plan["moves"]))
    moved_two = [k for k, (a, b) in enumerate(steps)
                 if sum(p != q for p, q in zip(a.anchors, b.anchors)) == 2]
    assert moved_two, "the optimal plan pushes the touching pair together"
    assert not solved("chain_double_push.json", "lplan")[1]  # 1-sequential planners cannot
    assert not rearrange.solve(w, "elplan", fallback=False)
    # ELPLAN's fallback, the composite search, pushes the pair together
    assert (r.status.value, r.plan["class"]) == ("solved", "2-sequential")
    assert rearrange.check(w, r)
    data = to_dict(w)
    data["max_chain"] = 1
    one = load_grid_push(data, "chain_double_push with max_chain 1")
    assert rearrange.solve(one, "basic").status.value == "infeasible"


def test_infeasible_proved_by_both_planners():
    _, r = solved("infeasible.json")
    assert "cannot be pushed to its goal" in r.plan["evidence"][0]
    _, b = solved("infeasible.json", "basic")
    assert b.status.value == "infeasible"


def test_issue_trap_pocket_is_feasible():
    """The reproduction instance is solvable (so ELPLAN's failure on it is the planner's)."""
    w, r = solved("trap_pocket.json", "basic")
    assert r.status.value == "optimal" and rearrange.check(w, r).valid
