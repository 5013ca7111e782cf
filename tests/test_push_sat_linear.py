"""The SAT order model of linear plans against brute force over all orders."""
from __future__ import annotations

import dataclasses
import itertools
import math

import networkx as nx
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from pysat.solvers import Solver

import rearrange
from rearrange.budget import Budget
from rearrange.encodings.push_order import (build_order_model, decode_order, forbid,
                                            order_facts, prefix_facts)
from rearrange.geometry.grid import replay
from rearrange.io.grid_push import load_grid_push
from rearrange.solver.push.lplan import SearchStats
from rearrange.solver.push.sat_linear import sat_linear_from

from oracles import WORLDS
from oracles.push import linear_orders, random_world

SEEDS = WORLDS
FAST = settings(max_examples=40, deadline=None,
                suppress_health_check=[HealthCheck.too_slow])


def _holds(fact, order, goals=None):
    kind, a, b = fact
    if kind == "before":
        return order.index(a) < order.index(b)
    return (goals or {}).get(a) == b


def _models(cnf, vm):
    out = []
    with Solver(name="cd19", bootstrap_with=cnf.clauses) as s:
        while s.solve():
            order, goals = decode_order(s.get_model(), vm)
            out.append((tuple(order), tuple(sorted(goals.items()))))
            s.add_clause(forbid(vm, order_facts(order) + [("goal", i, g)
                                                          for i, g in goals.items()]))
    return out


@settings(max_examples=30, deadline=None)
@given(st.integers(1, 5), st.data())
def test_order_model_has_exactly_the_linear_extensions(n, data):
    """Models of the encoding = permutations that respect the edges (brute force)."""
    pairs = [(i, j) for i in range(n) for j in range(n) if i != j]
    edges = data.draw(st.lists(st.sampled_from(pairs), max_size=4)) if pairs else []
    cnf, vm = build_order_model(n, edges)
    got = sorted(o for o, _ in _models(cnf, vm))
    want = sorted(p for p in itertools.permutations(range(n))
                  if all(p.index(i) < p.index(j) for i, j in edges))
    assert got == want


def test_group_goal_choices_are_perfect_matchings():
    opts = {0: [(1, 1), (2, 2)], 1: [(1, 1), (2, 2), (3, 3)], 2: [(2, 2), (3, 3)]}
    cnf, vm = build_order_model(3, [(0, 1), (1, 2)], [(0, 1, 2)], opts)
    got = sorted(g for _, g in _models(cnf, vm))
    want = sorted(tuple(zip((0, 1, 2), p)) for p in itertools.permutations(sorted(
        {g for v in opts.values() for g in v})) if all(p[i] in opts[i] for i in range(3)))
    assert got == want


def test_prefix_facts_pin_exactly_the_orders_with_that_prefix():
    n = 4
    facts = prefix_facts([2, 0], n)
    for p in itertools.permutations(range(n)):
        assert all(_holds(f, list(p)) for f in facts) == (p[:2] == (2, 0))


def _sat(world, precedence=True, trace=None):
    from rearrange.solver.push.precedence import maximal_precedence_graph

    g = maximal_precedence_graph(world) if precedence else nx.DiGraph()
    st_ = SearchStats()
    segs, exhausted = sat_linear_from(world, world.start, g, Budget(None), None, st_,
                                      trace=trace)
    return segs, exhausted, st_


def _one_already_home(w):
    """The world with body 0's goal moved onto its start (when that overlaps no other
    goal): a body that may get home without a push."""
    b0 = w.bodies[0]
    others = {c for b in w.bodies[1:] for c in b.cells(b.goal)}
    if others & set(b0.cells(b0.start)):
        return w
    return dataclasses.replace(w, bodies=(dataclasses.replace(b0, goal=b0.start),)
                               + w.bodies[1:])


@FAST
@given(SEEDS, st.booleans(), st.booleans())
def test_sat_linear_agrees_with_brute_force_and_clauses_are_sound(seed, precedence, home):
    """Linear iff brute force finds a linear order; the order found is one of them; the
    plan replays; and no learned clause forbids an order that works."""
    w = random_world(seed, max_bodies=3, cof=True)
    if home and w.n > 1:
        w = _one_already_home(w)
    orders = linear_orders(w)
    trace = []
    segs, exhausted, _ = _sat(w, precedence, trace)
    assert not exhausted
    assert (segs is not None) == bool(orders), orders
    names = [b.name for b in w.bodies]
    for kind, facts in trace:
        for order in orders:
            idx = [names.index(x) for x in order]
            assert not all(_holds(f, idx) for f in facts), (kind, facts, order)
    if segs is not None:
        order = tuple(s.body for s in segs if s.kind == "push")
        assert order in orders
        assert replay(w, "".join(s.moves for s in segs))


def _group_truth(world):
    """Brute force with groups: some goal assignment and some order work."""
    members = world.groups[0]
    goals = [world.bodies[i].goal for i in members]
    for perm in itertools.permutations(goals):
        bodies = list(world.bodies)
        for i, g in zip(members, perm):
            bodies[i] = dataclasses.replace(bodies[i], goal=g)
        if linear_orders(dataclasses.replace(world, bodies=tuple(bodies), groups=())):
            return True
    return False


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(SEEDS)
def test_sat_linear_with_interchangeable_groups(seed):
    w = random_world(seed, size=5, max_bodies=3, groups=True, dominoes=False)
    if not w.groups:
        return
    truth = _group_truth(w)
    res = rearrange.solve(w, "sat-linear", precedence=False)
    if res.plan["class"] == "infeasible":
        assert not truth
        return
    assert bool(res) == truth, res.plan["evidence"]
    if res:
        assert replay(w, res.plan["moves"])


def test_edgeless_gaps_are_solved_with_learned_clauses():
    """Two gaps between meadows, both filled at the goal: a body that crosses must go
    before the second gap is filled (nothing in the precedence graph says so)."""
    w = load_grid_push({"kind": "grid-push", "map": [
        "#########",
        "#@  #   #",
        "# AB    #",
        "#   #   #",
        "# C     #",
        "#   #   #",
        "#########"], "goal": [
        "#########",
        "#   #   #",
        "#   A   #",
        "#   #   #",
        "#   B  C#",
        "#   #   #",
        "#########"]})
    trace = []
    segs, exhausted, st_ = _sat(w, trace=trace)
    assert segs is not None and not exhausted
    assert st_.extra["clauses_learned"] > 0  # the nearest-first proposal A, B, C fails
    moves = "".join(s.moves for s in segs)
    assert replay(w, moves)
    order = [s.body for s in segs if s.kind == "push"]
    assert order.index("C") < max(order.index("A"), order.index("B"))
    again, _, _ = _sat(w)
    assert "".join(s.moves for s in again) == moves  # deterministic
    orders = linear_orders(w)
    assert len(orders) < math.factorial(3)  # not flat: some orders fail
    for kind, facts in trace:
        for o in orders:
            idx = [w.index[x] for x in o]
            assert not all(_holds(f, idx) for f in facts)


def test_cli_sat_linear_plan_replays(tmp_path):
    import json
    import subprocess
    import sys

    out = tmp_path / "plan.json"
    inst = "instances/push/fig13_eight_linear.json"
    r = subprocess.run([sys.executable, "-m", "rearrange", "solve", inst, "--method",
                        "sat-linear", "--out", str(out)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert "solver_calls" in r.stdout
    plan = json.loads(out.read_text())
    assert plan["status"] == "solved" and plan["class"] == "linear"
    r = subprocess.run([sys.executable, "-m", "rearrange", "check", inst, str(out)],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr


def test_benchmark_smoke(capsys):
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
    import linear_models

    assert linear_models.main(["--quick"]) == 0
    out = capsys.readouterr().out
    assert "| meadows | 8 |" in out and "SAT model" in out


@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(SEEDS)
def test_sat_linear_is_deterministic(seed):
    w = random_world(seed, max_bodies=3)
    a = rearrange.solve(w, "sat-linear", precedence=False)
    b = rearrange.solve(w, "sat-linear", precedence=False)
    assert (a.status, a.plan["moves"], a.stats["clauses_learned"]) == \
        (b.status, b.plan["moves"], b.stats["clauses_learned"])


def test_budget_gives_limit_not_a_crash():
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
    from linear_models import meadow_family

    w = meadow_family([16], 1)[0]
    res = rearrange.solve(w, "sat-linear", time_limit=1e-4)
    assert res.status == rearrange.Status.LIMIT
    st_ = SearchStats()
    segs, exhausted = sat_linear_from(w, w.start, nx.DiGraph(), Budget(None), None, st_,
                                      max_solver_calls=1)
    assert exhausted or segs is not None
