"""The horizon-free proof of "too few robots" (an inductive invariant found by CP-SAT)
against the brute-force oracle, and inside the CP-SAT engine."""
import os
import sys

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import rearrange
from rearrange.budget import Budget
from rearrange.encodings.multirobot_invariant import (build_invariant_model, decode_invariant,
                                                  decode_pair)
from rearrange.encodings.run import solve_cp_sat
from rearrange.result import Status
from rearrange.solver.multirobot import search as S
from rearrange.solver.multirobot.bruteforce import Oracle
from rearrange.solver.multirobot.prepare import setup
from rearrange.solver.multirobot.walk import relevant, state_bound, too_few
from tests.test_multirobot_oracle import _usable, corridor_worlds, integer_worlds

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "benchmarks"))
from multirobot import staircase  # noqa: E402

SETTINGS = dict(deadline=None, suppress_health_check=[HealthCheck.too_slow,
                                                      HealthCheck.filter_too_much])


@settings(max_examples=60, **SETTINGS)
@given(st.one_of(corridor_worlds(), integer_worlds()), st.integers(1, 3))
def test_an_invariant_is_found_only_when_brute_force_finds_no_walk(world, n):
    """Soundness: whenever the model proves n robots too few, the exhaustive search over
    (object cell, robot cells) agrees; and the invariant it returns holds every state the
    explicit propagation reaches."""
    if not _usable(world):
        return
    _, prep, start, goal = setup(world, Budget(60))
    proved = too_few(prep, start, goal, n, Budget(60))
    if proved:
        assert not Oracle(world).reachable(n)
    nodes = relevant(prep, start, goal)[0]
    if not proved or goal not in nodes:
        return
    model, vm = build_invariant_model(prep.ftg, start, goal, n, nodes=nodes)
    out = solve_cp_sat(model, Budget(60), seed=0)
    inv = decode_invariant(out.solver, vm)
    keep = set(nodes)
    frontier = [(start, c) for c in S.initial_assignments(prep.ftg.nodes[start]["ncomp"], n)]
    seen = set(frontier)
    while frontier:
        state = frontier.pop()
        node, counts = state
        if node in keep:
            assert node in inv and node != goal
            for comps, (lo, hi) in inv[node].items():
                assert lo <= sum(counts[c] for c in comps) <= hi
        else:
            continue  # no walk reaches the goal from here
        for _, new, _, _ in S.step(prep.ftg, state, n):
            if new not in seen:
                seen.add(new)
                frontier.append(new)


def test_designed_worlds_are_proved_without_reaching_the_horizon_bound():
    """One robot cannot turn the one-corner staircase, nor split between Fig. 4's halves:
    the invariant proves it where the walk model's bound is 33-82 steps."""
    cases = [(staircase(1), 1), (rearrange.load("instances/multirobot/fig4_halves.json"), 1),
             (rearrange.load("instances/multirobot/fig5_4_6_9.json"), 1)]
    for world, n in cases:
        _, prep, start, goal = setup(world, Budget(60))
        assert too_few(prep, start, goal, n, Budget(60))
        assert not too_few(prep, start, goal, n + 1, Budget(60)) or \
            not Oracle(world).reachable(n + 1)
    world = staircase(1)
    assert too_few(*setup(world, Budget(60))[1:], 2, Budget(60)) is False  # 2 suffice
    r = rearrange.solve(world, "p1", robots=1, engine="cpsat", time_limit=60)
    assert r.status is Status.INFEASIBLE and r.stats["cp_invariant_proofs"] == 1
    _, prep, start, goal = setup(world, Budget(60))
    assert r.stats["cp_horizon"] < state_bound(prep, relevant(prep, start, goal)[0], 1) - 1
    m = rearrange.solve(world, "min-robots", engine="cpsat", time_limit=60)
    assert m.status is Status.OPTIMAL and m.plan["min_robots"] == 2
    assert rearrange.check(world, m)


def test_a_longer_staircase_has_no_invariant_but_the_engine_still_decides():
    """The template is not complete: four turns with four robots (five are needed) have no
    invariant; the engine's completeness threshold proves it instead (or, when the
    budget is too short, it ends with LIMIT, never a wrong answer)."""
    world = staircase(4)
    _, prep, start, goal = setup(world, Budget(60))
    assert not too_few(prep, start, goal, 4, Budget(60))
    r = rearrange.solve(world, "p1", robots=4, engine="cpsat", time_limit=3)
    assert r.status in (Status.LIMIT, Status.INFEASIBLE)
    if r.status is Status.INFEASIBLE:
        assert r.stats.get("cp_invariant_proofs", 0) == 0
        assert r.stats["cp_induction_proofs"] == 1


@settings(max_examples=12, **SETTINGS)
@given(st.one_of(corridor_worlds(), integer_worlds()), st.integers(1, 3))
def test_the_pair_chosen_by_the_model_is_one_n_robots_cannot_join(world, n):
    """P4's form of the invariant, the pair chosen by the model among every pair an FTG
    path joins: sound (explicit propagation from every placement at the chosen start
    does not reach the chosen goal), and feasible exactly when the model of one of the
    pairs, asked alone, is."""
    import networkx as nx

    from rearrange.solver.multirobot.prepare import prepared

    if not _usable(world):
        return
    prep = prepared(world, ())
    pairs = [(s, g) for s in sorted(prep.ftg.nodes)
             for g in sorted(nx.descendants(prep.ftg, s))][:24]
    if not pairs:
        return
    model, vm = build_invariant_model(prep.ftg, None, None, n, pairs=pairs)
    out = solve_cp_sat(model, Budget(60), seed=0)
    alone = [p for p in pairs
             if solve_cp_sat(build_invariant_model(prep.ftg, *p, n)[0], Budget(60)).feasible]
    assert out.feasible == bool(alone)
    if out.feasible:
        s, g = decode_pair(out.solver, vm)
        assert (s, g) in alone
        starts = [(s, c) for c in S.initial_assignments(prep.ftg.nodes[s]["ncomp"], n)]
        assert S.search(prep.ftg, starts, g, n, Budget(60))[0] == "none"
