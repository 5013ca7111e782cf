"""The CP-SAT walk model (symbolic robot counts) against the explicit propagation and the
brute-force oracle: one FTG edge's transitions exactly, and P1/P3 on random box worlds."""
import networkx as nx
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import rearrange

from rearrange.budget import Budget
from rearrange.encodings.multirobot_walk import build_walk_model, decode_walk
from rearrange.encodings.run import solve_cp_sat
from rearrange.result import Status
from rearrange.solver.multirobot.bruteforce import Oracle
from rearrange.solver.multirobot.ftg import FTGEdge
from rearrange.solver.multirobot.optimize import min_robots
from rearrange.solver.multirobot.planner import exist
from rearrange.solver.multirobot.search import successors
from tests.test_multirobot_oracle import _usable, corridor_worlds, integer_worlds

SETTINGS = dict(deadline=None, suppress_health_check=[HealthCheck.too_slow,
                                                      HealthCheck.filter_too_much])


@st.composite
def edges(draw):
    """One FTG edge: components on both sides, a relation, pusher teams of one or two."""
    nu, nv = draw(st.integers(1, 3)), draw(st.integers(1, 3))
    pairs = [(a, b) for a in range(nu) for b in range(nv)]
    relation = draw(st.lists(st.sampled_from(pairs), unique=True, max_size=len(pairs)))
    teams = draw(st.lists(st.lists(st.sampled_from(pairs), min_size=1, max_size=2),
                          min_size=1, max_size=3))
    counts = tuple(draw(st.integers(0, 3)) for _ in range(nu))
    return FTGEdge(0, 1, (1, 0), tuple(tuple(t) for t in teams), tuple(sorted(relation)),
                   1), nu, nv, counts


def _one_edge_ftg(edge, nu, nv):
    g = nx.DiGraph()
    g.add_node(0, ncomp=nu)
    g.add_node(1, ncomp=nv)
    g.add_edge(0, 1, edge=edge)
    return g


@settings(max_examples=60, **SETTINGS)
@given(edges())
def test_one_step_of_the_model_is_exactly_the_enumerated_successors(case):
    edge, nu, nv, counts = case
    expected = set(successors(edge, nv, counts))
    g = _one_edge_ftg(edge, nu, nv)
    found = set()
    n = sum(counts)
    while True:  # enumerate the model's successors by excluding each one found
        model, vm = build_walk_model(g, 0, 1, 1, team=n, start_counts=counts)
        if found:
            model.add_forbidden_assignments([vm.m[1, k] for k in range(nv)], sorted(found))
        out = solve_cp_sat(model, Budget(10))
        if not out.feasible:
            break
        found.add(decode_walk(out.solver, vm)["steps"][-1][1])
    assert found == expected


METHOD = {"exist": "p1", "min_robots": "min-robots", "synthesize": "ftg",
          "minimum_sufficient_robots": "msr"}


def _cp(fn, world, limit=8, **kw):
    """The CP-SAT engine's answer, or None when it cannot prove it in the budget."""

    r = rearrange.solve(world, METHOD[fn.__name__], engine="cpsat", time_limit=limit, **kw)
    return None if r.status is Status.LIMIT else r


@settings(max_examples=25, **SETTINGS)
@given(st.one_of(integer_worlds(), corridor_worlds()), st.integers(1, 3))
def test_existence_by_the_model_agrees_with_propagation_and_brute_force(world, n):
    if not _usable(world):
        return
    expected = Oracle(world).reachable(n)
    assert bool(exist(world, robots=n, engine="propagation")) == expected
    r = _cp(exist, world, robots=n)
    if expected:
        assert r is not None and r.status is Status.SOLVED  # walks are found fast
        assert r.plan["robot_count"] == n
        assert rearrange.check(world, r)
    elif r is not None:
        assert r.status is Status.INFEASIBLE


@settings(max_examples=20, **SETTINGS)
@given(st.one_of(integer_worlds(), corridor_worlds()))
def test_min_robots_by_the_model_agrees_with_propagation(world):
    if not _usable(world):
        return
    prop = min_robots(world, engine="propagation")
    r = _cp(min_robots, world)
    if r is None:
        return
    assert r.status is prop.status
    if prop.status is Status.OPTIMAL:
        assert r.plan["min_robots"] == prop.plan["min_robots"]
        assert rearrange.check(world, r)


def test_model_decides_a_world_needing_two_robots_and_proves_one_too_few():

    world = rearrange.load("instances/multirobot/fig4_halves.json")
    r = _cp(min_robots, world, limit=30)
    assert r.status is Status.OPTIMAL and r.plan["min_robots"] == 2
    assert rearrange.check(world, r)
    assert _cp(exist, world, limit=30, robots=1).status is Status.INFEASIBLE


def test_a_spent_budget_gives_limit_not_a_wrong_answer():

    world = rearrange.load("instances/multirobot/fig5_4_6_9.json")
    assert exist(world, robots=2, engine="propagation").status is Status.INFEASIBLE
    r = rearrange.solve(world, "p1", robots=2, engine="cpsat", time_limit=1)
    assert r.status in (Status.LIMIT, Status.INFEASIBLE)


@settings(max_examples=15, **SETTINGS)
@given(st.one_of(integer_worlds(with_starts=True), corridor_worlds(with_starts=True)))
def test_synthesis_by_the_model_agrees_with_brute_force(world):
    from rearrange.solver.multirobot.planner import synthesize

    if not _usable(world) or world.robot_starts is None:
        return
    expected = Oracle(world).reachable(len(world.robot_starts), world.robot_starts)
    r = _cp(synthesize, world)
    if expected:
        assert r is not None and r.status is Status.SOLVED
        assert rearrange.check(world, r)
    elif r is not None:
        assert r.status is Status.INFEASIBLE


@settings(max_examples=8, **SETTINGS)
@given(st.one_of(integer_worlds(), corridor_worlds()))
def test_msr_by_the_model_agrees_with_propagation_on_lattice_points(world):
    from rearrange.solver.multirobot.bruteforce import Oracle as O
    from rearrange.solver.multirobot.msr import minimum_sufficient_robots

    spots = sorted(O(world).objects)
    if len(spots) > 6:
        return
    prop = minimum_sufficient_robots(world, points=spots, engine="propagation")
    r = _cp(minimum_sufficient_robots, world, points=spots)
    if r is not None:
        assert r.plan["msr"] == prop.plan["msr"]
