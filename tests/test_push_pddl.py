"""PDDL export of grid-push worlds, validated against the reference semantics.

The exported text is parsed back here by a small independent reader, grounded (each
action has one static precondition that binds all its parameters), and searched by a 0-1
BFS (walks cost 0, pushes 1).  Its answer -- reachable or not, and the fewest pushes --
must equal the composite planner's (``basic``: complete, push-optimal), and its plan,
converted by :func:`plan_to_moves`, must replay valid in :func:`rearrange.check`.
When Fast Downward (``up-fast-downward``) is installed, it solves a few tiny exports too.
"""
from __future__ import annotations

import dataclasses
import re
import subprocess
import sys
from collections import deque
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import rearrange
from rearrange.errors import PlanError
from rearrange.io.grid_push import load_grid_push
from rearrange.io.pddl import (build_model, domain_text, fast_downward_driver, plan_to_moves,
                               problem_text)

from oracles import WORLDS
from oracles.push import random_world

FEW = settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def world_from(rows, goal, **extra):
    return load_grid_push({"kind": "grid-push", "map": rows, "goal": goal, **extra}, "test")


# --- a small independent PDDL reader -------------------------------------------------

def sexp(text: str):
    tokens = re.findall(r"\(|\)|[^\s()]+", re.sub(r";[^\n]*", "", text))
    stack = [[]]
    for tok in tokens:
        if tok == "(":
            stack.append([])
        elif tok == ")":
            done = stack.pop()
            stack[-1].append(done)
        else:
            stack[-1].append(tok.lower())
    assert len(stack) == 1 and len(stack[0]) == 1, "unbalanced parentheses"
    return stack[0][0]


def section(expr, key):
    return next(x for x in expr if isinstance(x, list) and x and x[0] == key)


def conj(expr):
    return [x for x in expr[1:]] if expr and expr[0] == "and" else [expr]


def ground(domain: str, problem: str):
    """(init state, goal atoms, ground actions [(name, args, pre, add, dele)])."""
    dom, prob = sexp(domain), sexp(problem)
    actions = []
    for x in dom:
        if isinstance(x, list) and x and x[0] == ":action":
            kv = dict(zip(x[2::2], x[3::2]))
            params = [p for p in kv[":parameters"] if p.startswith("?")]
            actions.append((x[1], params, conj(kv[":precondition"]), conj(kv[":effect"])))
    effect_preds = {(e[1] if e[0] == "not" else e)[0] for *_, eff in actions for e in eff}
    init = {tuple(f) for f in section(prob, ":init")[1:]}
    by_pred = {}
    for f in init:
        by_pred.setdefault(f[0], []).append(f)
    out = []
    for name, params, pre, eff in actions:
        static = [p for p in pre if p[0] not in effect_preds]
        binder = next(p for p in static if set(params) <= set(p[1:]))  # the encoding's promise
        for fact in by_pred.get(binder[0], []):
            sub = dict(zip(binder[1:], fact[1:]))
            g = lambda atom: tuple([atom[0]] + [sub.get(a, a) for a in atom[1:]])  # noqa: E731
            if not all(g(p) in init for p in static):
                continue
            args = [sub[p] for p in params]
            out.append((name, args, frozenset(g(p) for p in pre if p[0] in effect_preds),
                        frozenset(g(e) for e in eff if e[0] != "not"),
                        frozenset(g(e[1]) for e in eff if e[0] == "not")))
    fluent = frozenset(f for f in init if f[0] in effect_preds)
    goal = [tuple(a) for a in conj(section(prob, ":goal")[1])]
    # a goal atom no action changes (a body that cannot move) holds or fails forever
    goal = [g for g in goal if g[0] in effect_preds or g not in init]
    return fluent, goal, out


def bfs_fewest_pushes(domain, problem, max_states=300_000):
    """0-1 BFS over the ground task: (pushes, sas-plan text) of a push-optimal plan."""
    state0, goal, actions = ground(domain, problem)
    by_robot = {}
    for a in actions:
        by_robot.setdefault(a[1][0], []).append(a)  # first parameter: the robot's cell
    robot = lambda s: next(f[1] for f in s if f[0] == "robot-at")  # noqa: E731
    dist, parent = {state0: 0}, {state0: None}
    dq = deque([state0])
    while dq:
        s = dq.popleft()
        if all(g in s for g in goal):
            pushes, lines = dist[s], []
            while parent[s] is not None:
                s, (name, args) = parent[s]
                lines.append(f"({name} {' '.join(args)})")
            return pushes, "\n".join(reversed(lines)) + "\n; cost = 0 (unit cost)\n"
        assert len(dist) < max_states, "oracle budget"
        for name, args, pre, add, dele in by_robot.get(robot(s), []):
            if pre <= s:
                n = (s - dele) | add
                w = 0 if name == "walk" else 1
                if n not in dist or dist[s] + w < dist[n]:
                    dist[n], parent[n] = dist[s] + w, (s, (name, args))
                    (dq.append if w else dq.appendleft)(n)
    return None, None


def texts(world):
    model = build_model(world)
    return model, domain_text(model), problem_text(model, world)


# --- the export itself ----------------------------------------------------------------

MONO = world_from(["#######", "#@ A  #", "#     #", "#######"],
                  ["#######", "#    A#", "#   @ #", "#######"])
DOMINO_COF = world_from(["########", "#@     #", "#  BB  #", "#      #", "########"],
                        ["########", "#      #", "#      #", "#   BB #", "########"],
                        contacts={"B": "cof"})
GROUP = world_from(["########", "#@     #", "#  A B #", "#      #", "########"],
                   ["########", "#      #", "#      #", "#  B A #", "########"],
                   interchangeable=[["A", "B"]])

EMPTY = world_from(["#####", "#@  #", "#####"], ["#####", "#  @#", "#####"])  # no bodies
AT_GOAL = world_from(["#####", "#@A #", "#####"], ["#####", "# A #", "#####"])


def test_export_is_syntactically_sane():
    for world in (MONO, DOMINO_COF, GROUP, EMPTY, AT_GOAL):
        model, dom, prob = texts(world)
        d, p = sexp(dom), sexp(prob)
        assert d[0] == "define" and p[0] == "define"
        declared = {x[0] for x in section(d, ":predicates")[1:]}
        objects = set(section(p, ":objects")[1:]) - {"-", "cell", "token"}
        for fact in section(p, ":init")[1:] + conj(section(p, ":goal")[1]):
            assert fact[0] in declared, fact
            assert set(fact[1:]) <= objects, fact
        for x in d:
            if isinstance(x, list) and x and x[0] == ":action":
                kv = dict(zip(x[2::2], x[3::2]))
                params = {q for q in kv[":parameters"] if q.startswith("?")}
                used = {a for atom in conj(kv[":precondition"]) + conj(kv[":effect"])
                        for a in (atom[1] if atom[0] == "not" else atom)[1:]}
                assert used <= params, x[1]


def test_cof_contacts_become_static_facts():
    """A 2-cell body with its centre between its cells may be pushed along its row only
    from its own row, and up or down from under either cell (|offset| <= 0.5)."""
    model = build_model(DOMINO_COF)
    rows = {(p.rf[0] - p.moved[0][1][0]) for p in model.pushes if p.rf[0] == p.rt[0]}
    assert rows == {0}
    cols = {(p.rf[1] - p.moved[0][1][1]) for p in model.pushes if p.rf[1] == p.rt[1]}
    assert cols == {0, 1}
    assert {len(p.entering) for p in model.pushes} == {1, 2}  # along / across the domino


def test_degenerate_worlds():
    assert agrees_with_basic(EMPTY) == 0
    assert agrees_with_basic(AT_GOAL) == 0


def test_group_goal_and_robot_goal():
    _, _, prob = texts(GROUP)
    goal = conj(section(sexp(prob), ":goal")[1])
    assert sorted(goal) == [["at", "g0", "c3_3"], ["at", "g0", "c3_5"]]
    _, _, prob = texts(MONO)
    assert ["robot-at", "c2_4"] in conj(section(sexp(prob), ":goal")[1])


# --- the export against the reference semantics -----------------------------------------

def agrees_with_basic(world):
    _, dom, prob = texts(world)
    pushes, plan = bfs_fewest_pushes(dom, prob)
    ref = rearrange.solve(world, "basic", time_limit=60)
    assert ref.status in (rearrange.Status.OPTIMAL, rearrange.Status.INFEASIBLE)
    assert (pushes is not None) == bool(ref)
    if pushes is not None:
        assert pushes == ref.plan["n_pushes"]
        moves = plan_to_moves(world, plan)
        assert rearrange.check(world, {"status": "solved", "moves": moves}), moves
    return pushes


@FEW
@given(WORLDS)
def test_ground_task_equals_composite_search(seed):
    """Reachable iff the composite planner finds a plan, with the same fewest pushes:
    dominoes, cof contacts, groups, robot goals and chains of two, on tiny
    random worlds."""
    odd = seed.randint(0, 1)
    world = random_world(seed, size=5 + odd, max_bodies=2 + odd, cof=True,
                         groups=seed.randint(0, 2) == 0)
    agrees_with_basic(dataclasses.replace(world, max_chain=1 + odd))


def test_chain_of_two_and_mixed_group():
    """max_chain 2: the robot can only get A home by pushing B along; a group whose members
    push differently (cof vs any) is exported with per-body tokens and gat facts."""
    chain = world_from(["#######", "#@AB  #", "#######"], ["#######", "#  AB #", "#######"],
                       max_chain=2)
    assert agrees_with_basic(chain) == 1  # one push moves both
    stuck = world_from(["#######", "#@AB  #", "#######"], ["#######", "#  AB #", "#######"])
    assert agrees_with_basic(stuck) is None
    grp = world_from(["########", "#@     #", "#  AA  #", "#      #", "# BB   #", "#      #",
                      "########"],
                     ["########", "#      #", "#      #", "#   BB #", "#   AA #", "#      #",
                      "########"],
                     contacts={"A": "cof"}, cof={"A": [2, 3]}, interchangeable=[["A", "B"]])
    model = build_model(grp)
    assert {t.group for t in model.tokens} == {"g0"}
    assert agrees_with_basic(grp) is not None


def test_longer_chains_are_exported_as_two():
    w = world_from(["########", "#@ABC  #", "########"], ["########", "#  ABC #", "########"],
                   max_chain=3)
    model, dom, prob = texts(w)
    assert model.chain == 2 and model.notes
    assert bfs_fewest_pushes(dom, prob) == (None, None)  # honest: needs a chain of 3


def test_plan_to_moves_rejects_foreign_plans():
    with pytest.raises(PlanError, match="robot is at"):
        plan_to_moves(MONO, "(walk c2_1 c2_2)\n")
    with pytest.raises(PlanError, match="not an action"):
        plan_to_moves(MONO, "(fly c1_1 c1_2)\n")
    assert plan_to_moves(MONO, "; empty\n") == ""


def test_cli_export(tmp_path, monkeypatch):
    import rearrange.cli as cli
    from rearrange.io.grid_push import to_dict
    from rearrange.io.files import write_json_atomic

    monkeypatch.setattr(cli, "COMMAND_MODULES", cli.COMMAND_MODULES +
                        ["rearrange.commands.pddl"] * ("rearrange.commands.pddl"
                                                       not in cli.COMMAND_MODULES))
    write_json_atomic(tmp_path / "w.json", to_dict(DOMINO_COF))
    assert cli.main(["export", "pddl", str(tmp_path / "w.json"), str(tmp_path / "out")]) == 0
    assert sexp((tmp_path / "out" / "domain.pddl").read_text())[0] == "define"
    assert (tmp_path / "out" / "problem.pddl").exists()


# --- Fast Downward on tiny exports --------------------------------------------------------

@pytest.mark.skipif(fast_downward_driver() is None, reason="up-fast-downward not installed")
@pytest.mark.parametrize("world", [MONO, DOMINO_COF, GROUP, EMPTY],
                         ids=["mono", "cof", "group", "no-bodies"])
def test_fast_downward_plans_replay(world, tmp_path):
    from rearrange.io.pddl import write_pddl

    write_pddl(world, tmp_path)
    proc = subprocess.run([sys.executable, fast_downward_driver(), "--alias", "lama-first",
                           "domain.pddl", "problem.pddl"], cwd=tmp_path, capture_output=True,
                          text=True, timeout=120)
    assert proc.returncode == 0, proc.stdout[-2000:]
    moves = plan_to_moves(world, (tmp_path / "sas_plan").read_text())
    assert rearrange.check(world, {"status": "solved", "moves": moves}), moves


def test_benchmark_table_counts_only_replayed_plans(tmp_path):
    """The comparison's summary: solved means replayed valid; ratios per instance solved by
    both (the scripts themselves are too slow for the default suite)."""
    sys.path.insert(0, str(Path(__file__).parent.parent / "benchmarks"))
    from vs_classical import parse_sizes, write_results

    assert parse_sizes("3-5,20") == [3, 4, 5, 20]
    rows = [dict(n=3, instance="a", planner="ours", status="solved", valid=True, time=1.0,
                 moves=10, pushes=4),
            dict(n=3, instance="a", planner="fd", status="solved", valid=True, time=4.0,
                 moves=20, pushes=6),
            dict(n=3, instance="b", planner="ours", status="solved", valid=False, time=1.0,
                 moves=10, pushes=4),
            dict(n=3, instance="b", planner="fd", status="infeasible", time=2.0)]
    table = write_results(rows, ["ours", "fd"], "cmd", tmp_path / "r", [])
    assert "| 3 | 2 | 1 | 1 (+1 infeasible) | 1.00 | 4.00 | 0.25 | 10/4 | 20/6 |" in table
    assert "INVALID" in (tmp_path / "r.md").read_text()
    assert (tmp_path / "r.csv").read_text().count("\n") == 5


def push_optimal_worlds(k=3):
    """The first k tiny random worlds (by seed) whose optimum takes at least 2 pushes."""
    out, seed = [], 0
    while len(out) < k:
        w = random_world(seed, size=6, max_bodies=2, cof=True, groups=seed % 2 == 0)
        ref = rearrange.solve(w, "basic", time_limit=60)
        if ref and ref.plan["n_pushes"] >= 2:
            out.append((w, ref.plan["n_pushes"]))
        seed += 1
    return out


@pytest.mark.skipif(fast_downward_driver() is None, reason="up-fast-downward not installed")
def test_fast_downward_optimal_in_pushes_equals_basic(tmp_path):
    """With ``cost="pushes"`` an optimal configuration (A* with LM-cut) finds as few pushes
    as the composite planner proves optimal, and its plan replays valid."""
    from rearrange.io.pddl import write_pddl

    for k, (world, best) in enumerate(push_optimal_worlds()):
        run = tmp_path / str(k)
        write_pddl(world, run, cost="pushes")
        proc = subprocess.run([sys.executable, fast_downward_driver(), "--alias",
                               "seq-opt-lmcut", "domain.pddl", "problem.pddl"], cwd=run,
                              capture_output=True, text=True, timeout=120)
        assert proc.returncode == 0, proc.stdout[-2000:]
        text = (run / "sas_plan").read_text()
        assert f"; cost = {best} (general cost)" in text
        moves = plan_to_moves(world, text)
        assert sum(ch.isupper() for ch in moves) == best
        assert rearrange.check(world, {"status": "solved", "moves": moves}), moves
