"""The complete horizon-free proof of "too few robots": the walk model with the
completeness threshold of loop-free paths (``encodings.multirobot_induction``), against
brute force (box worlds) and the explicit propagation engine (staircases, disc worlds)."""
import dataclasses
import os
import sys

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import rearrange
from rearrange.budget import Budget
from rearrange.encodings.multirobot_induction import build_loop_free_model
from rearrange.encodings.run import solve_cp_sat
from rearrange.result import Status
from rearrange.solver.multirobot import search as S
from rearrange.solver.multirobot.bruteforce import Oracle
from rearrange.solver.multirobot.planner import exist
from rearrange.solver.multirobot.prepare import setup
from tests.test_multirobot_oracle import _usable, corridor_worlds, integer_worlds

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "benchmarks"))
from multirobot import staircase  # noqa: E402

SETTINGS = dict(deadline=None, suppress_health_check=[HealthCheck.too_slow,
                                                      HealthCheck.filter_too_much])
HERE = os.path.join(os.path.dirname(__file__), "..", "instances", "multirobot")


def _shortest(prep, start, goal, n, start_counts=None):
    """Steps of a shortest walk of the explicit state graph (``None``: no walk)."""
    sources = [(start, c) for c in S.initial_assignments(prep.ftg.nodes[start]["ncomp"], n)]
    if start_counts is not None:
        sources = [(start, tuple(start_counts))]
    found, walk = S.search(prep.ftg, sources, goal, n, Budget(60))
    return len(walk) - 1 if found == "found" else None


@settings(max_examples=25, **SETTINGS)
@given(st.one_of(corridor_worlds(), integer_worlds()), st.integers(1, 3), st.integers(1, 6))
def test_no_loop_free_path_of_k_steps_means_shortest_walks_are_shorter(world, n, k):
    """The threshold's premise, checked on the explicit state graph: whenever either
    model of k steps is infeasible, the shortest walk (breadth-first over every state)
    has fewer than k steps; and a shortest walk of k or more steps makes both feasible."""
    if not _usable(world):
        return
    _, prep, start, goal = setup(world, Budget(60))
    if start == goal:
        return
    ell = _shortest(prep, start, goal, n)
    for backward in (False, True):
        model, _ = build_loop_free_model(prep.ftg, start, goal, n, k, backward=backward)
        feasible = solve_cp_sat(model, Budget(60), seed=0).feasible
        if ell is not None and ell >= k:
            assert feasible
        if not feasible:
            assert ell is None or ell < k


@settings(max_examples=30, **SETTINGS)
@given(st.one_of(corridor_worlds(), integer_worlds()), st.integers(1, 3))
def test_the_model_alone_decides_existence_as_brute_force_does(world, n):
    """Complete: the CP-SAT engine answers every small world (no LIMIT) and its answer
    is brute force's, infeasible ones included."""
    if not _usable(world):
        return
    r = rearrange.solve(world, "p1", robots=n, engine="cpsat", time_limit=60)
    assert r.status in (Status.SOLVED, Status.INFEASIBLE), r.stats
    assert (r.status is Status.SOLVED) == Oracle(world).reachable(n)
    if r.plan is not None:
        assert rearrange.check(world, r)


@settings(max_examples=15, **SETTINGS)
@given(st.one_of(integer_worlds(with_starts=True), corridor_worlds(with_starts=True)))
def test_synthesis_from_given_starts_is_decided_as_brute_force_does(world):
    """P2 (one start state): the start state is the only initial one, and the backward
    paths must not return to it."""
    if not _usable(world) or world.robot_starts is None:  # no room for a robot: no P2
        return
    r = rearrange.solve(world, "ftg", engine="cpsat", time_limit=60)
    assert r.status in (Status.SOLVED, Status.INFEASIBLE), r.stats
    assert (r.status is Status.SOLVED) == Oracle(world).reachable(
        len(world.robot_starts), starts=world.robot_starts)
    if r.plan is not None:
        assert rearrange.check(world, r)


@pytest.mark.parametrize("turns", [2, 3, 4])
def test_staircases_of_several_turns_are_proved_and_agree_with_propagation(turns):
    """One robot a turn is one too few (the invariant cannot show it for two or more
    turns); the threshold proves it at the first horizon, and propagation agrees."""
    w = staircase(turns)
    for n in (turns, turns + 1):
        prop = exist(w, robots=n, engine="propagation")
        r = rearrange.solve(w, "p1", robots=n, engine="cpsat", time_limit=60)
        assert r.status is prop.status
        if n == turns:
            assert r.status is Status.INFEASIBLE
            assert r.stats["cp_induction_proofs"] == 1
        else:
            assert r.status is Status.SOLVED and rearrange.check(w, r)


def test_a_spent_budget_gives_limit_on_a_long_staircase():
    """Where the threshold is out of reach in the time given (19 turns), the answer is
    LIMIT, never a wrong one."""
    r = rearrange.solve(staircase(19), "p1", robots=19, engine="cpsat", time_limit=3)
    assert r.status in (Status.LIMIT, Status.INFEASIBLE)


def test_disc_worlds_agree_with_propagation():
    """The disc worlds' tandem pushes: the engine proves the doorway world infeasible for
    teams of 2 and 3 and solves the two-pusher room with 2, as propagation does."""
    from rearrange.solver.multirobot.discs_prepare import with_prm

    for name, n in (("discs_no_solution", 2), ("discs_no_solution", 3),
                    ("discs_two_pushers", 2)):
        w = rearrange.load(os.path.join(HERE, name + ".json"))
        w = with_prm(dataclasses.replace(w, robot_starts=None, robot_count=None))
        prop = exist(w, robots=n, engine="propagation", budget=Budget(120))
        r = exist(w, robots=n, engine="cpsat", budget=Budget(120))
        assert r.status is prop.status, (name, n)
        if r.plan is not None:
            assert rearrange.check(w.world, r)


def _shortest_walk(prep, start, goal, n):
    sources = [(start, c) for c in S.initial_assignments(prep.ftg.nodes[start]["ncomp"], n)]
    found, walk = S.search(prep.ftg, sources, goal, n, Budget(60))
    return [s for s, _, _, _ in walk] if found == "found" else None


@settings(max_examples=25, **SETTINGS)
@given(st.one_of(corridor_worlds(), integer_worlds()), st.integers(1, 3))
def test_visit_caps_and_the_recurrence_bound_hold_for_shortest_walks(world, n):
    """The implied constraints of ``recurrence`` are sound: a shortest walk of the
    explicit state graph (breadth first over every state) is loop-free, so it stays in
    each FTG component at most its cap of steps, visits each node capped at one at most
    once, has at most K steps; and the threshold models with the caps still agree with
    it (a shortest walk of k or more steps makes both feasible)."""
    from rearrange.solver.multirobot.recurrence import visit_caps
    from rearrange.solver.multirobot.walk import relevant, state_bound

    if not _usable(world):
        return
    _, prep, start, goal = setup(world, Budget(60))
    if start == goal:
        return
    nodes, ds, dg = relevant(prep, start, goal)
    if goal not in ds:
        return
    found = visit_caps(prep.ftg, nodes, start, goal, n,
                       lambda c: state_bound(prep, c, n), Budget(120))
    assert found is not None  # small worlds: the share of the budget suffices
    caps, K = found
    walk = _shortest_walk(prep, start, goal, n)
    if walk is None:
        return
    at = [v for v, _ in walk]
    for comp, cap in caps:
        assert sum(v in comp for v in at) <= cap, (comp, cap, walk)
    assert len(walk) - 1 <= K
    ell = len(walk) - 1
    for k in sorted({1, ell, max(1, ell - 1)}):
        for backward in (False, True):
            model, _ = build_loop_free_model(prep.ftg, start, goal, n, k,
                                             backward=backward, visits=caps)
            assert solve_cp_sat(model, Budget(60), seed=0).feasible, (k, backward)


@pytest.mark.slow
def test_a_staircase_of_nineteen_turns_is_proved_by_the_model():
    """19 turns, 19 robots (one too few): the threshold with the visit caps closes at the
    first horizon (k = 83), where without them CP-SAT ran out of a minute; propagation
    agrees."""
    w = staircase(19)
    prop = exist(w, robots=19, engine="propagation")
    r = rearrange.solve(w, "p1", robots=19, engine="cpsat", time_limit=180)
    assert prop.status is r.status is Status.INFEASIBLE
    assert r.stats["cp_induction_proofs"] == 1 and r.stats["cp_induction_k"] == 83


def test_a_call_out_of_deterministic_work_says_so_and_one_within_it_answers():
    """``solve_cp_sat(work=)``: a random 3-SAT model at the threshold (400 variables) runs
    out of a thousandth of a deterministic second and raises ``LimitReached("work")``, not
    the time limit's; a trivial model within the same work answers."""
    import random

    from ortools.sat.python import cp_model

    from rearrange.budget import LimitReached

    rng = random.Random(1)
    model = cp_model.CpModel()
    v = [model.new_bool_var(f"v{i}") for i in range(400)]
    for _ in range(1704):
        model.add_bool_or([v[i] if rng.random() < 0.5 else ~v[i]
                           for i in rng.sample(range(400), 3)])
    with pytest.raises(LimitReached) as exc:
        solve_cp_sat(model, Budget(60), seed=0, work=0.001)
    assert exc.value.what == "work"
    easy = cp_model.CpModel()
    easy.new_bool_var("x")
    assert solve_cp_sat(easy, Budget(60), seed=0, work=0.001).feasible
