"""The composite A* (method ``astar``) and ELPLAN's fallback to it, against brute force.

What must always hold: the lower bound never exceeds the true fewest pushes and calls a
state dead only when no plan exists; A* at weight 1 is optimal in pushes; every plan any
order returns replays in the checker; an exhausted search agrees with brute force.
"""
import dataclasses
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from oracles import WORLDS
from oracles.push import min_pushes, random_world

import rearrange
from rearrange.io.grid_push import load_grid_push
from rearrange.io.xsb import level_to_instance
from rearrange.solver.push.ccs_heuristic import PushLowerBound

ROOT = Path(__file__).resolve().parents[1]
SEEDS = WORLDS
FAST = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
ORDERS = [1.0, 2.0, None, "novelty", "portfolio", "auto"]


def _world(seed, kind):
    if kind == "groups":
        return random_world(seed, size=6, max_bodies=3, groups=True)
    w = random_world(seed, size=5 if kind == "chain" else 6, max_bodies=3, cof=kind == "cof")
    return dataclasses.replace(w, max_chain=2) if kind == "chain" else w


@FAST
@given(SEEDS, st.sampled_from(["plain", "cof", "groups", "chain"]))
def test_lower_bound_is_admissible_and_dead_ends_are_sound(seed, kind):
    w = _world(seed, kind)
    truth = min_pushes(w)
    W = w.shape[1]
    h = PushLowerBound(w)(tuple(a[0] * W + a[1] for a in w.start.anchors),
                          w.robot[0] * W + w.robot[1])
    if h is None:
        assert truth is None
    elif truth is not None:
        assert h <= truth


def assert_astar_is_push_optimal(w):
    """A* at weight 1 against brute force: INFEASIBLE exactly when no plan exists, else an
    OPTIMAL plan with the fewest pushes, replayed by the checker."""
    truth = min_pushes(w)
    res = rearrange.solve(w, "astar")
    if truth is None:
        assert res.status == rearrange.Status.INFEASIBLE
    else:
        assert res.status == rearrange.Status.OPTIMAL, res.plan["evidence"]
        assert res.plan["n_pushes"] == truth
        assert rearrange.check(w, res)


@FAST
@given(SEEDS, st.sampled_from(["plain", "cof", "groups", "chain"]))
def test_astar_at_weight_one_is_push_optimal(seed, kind):
    assert_astar_is_push_optimal(_world(seed, kind))


@FAST
@given(SEEDS, st.sampled_from(ORDERS[1:]), st.sampled_from(["plain", "groups", "chain"]),
       st.booleans())
def test_every_search_order_finds_a_plan_iff_one_exists(seed, weight, kind, macros):
    w = _world(seed, kind)
    truth = min_pushes(w)
    res = rearrange.solve(w, "astar", weight=weight, macros=macros)
    assert bool(res) == (truth is not None)
    if res:
        assert rearrange.check(w, res), res.plan["moves"]
        assert res.status == rearrange.Status.SOLVED
        if isinstance(weight, float) and not macros:  # weighted A*, a consistent bound
            assert res.plan["n_pushes"] <= weight * truth


@pytest.mark.parametrize("weight", ORDERS)
@pytest.mark.parametrize("macros", [False, True])
def test_same_options_same_plan(weight, macros):
    w = random_world(12345, size=7, max_bodies=3)
    a = rearrange.solve(w, "astar", weight=weight, macros=macros)
    b = rearrange.solve(w, "astar", weight=weight, macros=macros)
    assert a.status == b.status and a.plan["moves"] == b.plan["moves"]
    if a:
        assert rearrange.check(w, a)


def test_a_portfolio_of_one_order_is_that_order(monkeypatch):
    """The queues' turns change nothing when there is one queue: the same plan, the same
    states, as the order alone."""
    from rearrange.solver.push import composite

    rows = ["  ####   ", "###  ####", "#     $ #", "# #  #$ #", "# . .#@ #", "#########"]
    w = load_grid_push(level_to_instance(rows, "two", labelled=False), "two")
    alone = rearrange.solve(w, "astar", weight="novelty")
    monkeypatch.setattr(composite, "PORTFOLIO", ("novelty",))
    one = rearrange.solve(w, "astar", weight="portfolio")
    assert alone.plan["moves"] == one.plan["moves"]
    assert alone.stats["expanded"] == one.stats["expanded"] > 10
    assert rearrange.check(w, one)


def test_every_queue_gets_every_state(monkeypatch):
    """Each generated state is queued in both orders."""
    from rearrange.solver.push import composite

    rows = ["  ####   ", "###  ####", "#     $ #", "# #  #$ #", "# . .#@ #", "#########"]
    w = load_grid_push(level_to_instance(rows, "two", labelled=False), "two")
    calls = [0, 0]
    real = composite._orders

    def spy(*args):
        def counted(k, o):
            def order(g, a, h, m=()):
                calls[k] += 1
                return o(g, a, h, m)
            return order
        return [counted(k, o) for k, o in enumerate(real(*args))]
    monkeypatch.setattr(composite, "_orders", spy)
    res = rearrange.solve(w, "astar", weight="portfolio")
    assert calls[0] == calls[1] > 10
    assert res and rearrange.check(w, res)


@pytest.mark.parametrize("labelled", [False, True])
def test_auto_is_the_portfolio_for_interchangeable_bodies_only(labelled):
    from rearrange.solver.push.planners import auto_order

    rows = ["  ####   ", "###  ####", "#     $ #", "# #  #$ #", "# . .#@ #", "#########"]
    w = load_grid_push(level_to_instance(rows, "two", labelled=labelled), "two")
    assert auto_order(w) == ("novelty" if labelled else "portfolio")
    res = rearrange.solve(w, "astar", weight="auto")
    same = rearrange.solve(w, "astar", weight=auto_order(w))
    assert res.plan["moves"] == same.plan["moves"] and rearrange.check(w, res)


def _not_eps_linear():
    """B (a domino) must move right into A's column, and A down and left; ELPLAN finds no
    perturbation after which nonpreemptive pushes work (found by search of random worlds,
    4 pushes by brute force)."""
    return load_grid_push({"kind": "grid-push",
                           "map": ["######", "# B  #", "# BA #", "#    #", "#  @##", "######"],
                           "goal": ["######", "#  B #", "#  B #", "#A   #", "#   ##", "######"]},
                          "beyond")


def test_elplan_falls_back_to_the_composite_search():
    w = _not_eps_linear()
    paper = rearrange.solve(w, "elplan", fallback=False)
    assert paper.status == rearrange.Status.UNKNOWN
    assert min_pushes(w) == 4
    res = rearrange.solve(w, "elplan")
    assert res.status == rearrange.Status.SOLVED
    assert res.plan["fallback"] == "astar" and res.plan["method"] == "elplan"
    assert any("composite" in e for e in res.plan["evidence"])
    assert rearrange.check(w, res)
    assert res.stats["astar_expanded"] > 0 and res.plan["n_pushes"] <= 2 * 4


def test_macro_pushes_at_weight_one_are_not_called_optimal():
    w = _not_eps_linear()
    res = rearrange.solve(w, "astar", macros=True)
    assert res.status == rearrange.Status.SOLVED and rearrange.check(w, res)


def test_a_spent_budget_is_a_status():
    w = _not_eps_linear()
    res = rearrange.solve(w, "astar", max_states=1)
    assert res.status == rearrange.Status.LIMIT and res.plan["moves"] is None


def test_classify_shows_a_problem_beyond_eps_linear_sequential():
    from rearrange.solver.push.classify import classify

    out = classify(_not_eps_linear(), time_limit=60)
    assert (out["class"], out["method"], out["linear"]) == ("1-sequential", "astar", False)
    assert any("4-push plan" in e for e in out["evidence"])


def test_a_fallback_that_runs_out_is_a_limit_not_unknown():
    res = rearrange.solve(_not_eps_linear(), "elplan", max_states=1)
    assert res.status == rearrange.Status.LIMIT and res.plan["status"] == "limit"
    assert res.plan["fallback"] == "astar" and res.plan["moves"] is None


def test_a_time_limit_spent_on_the_bound_is_a_limit():
    w = rearrange.load(str(ROOT / "instances" / "push" / "fig13_eight_linear.json"))
    res = rearrange.solve(w, "astar", time_limit=1e-6)
    assert res.status == rearrange.Status.LIMIT
    assert rearrange.plan_to_dict(w, res)["moves"] is None


def test_a_body_the_robot_cannot_get_behind_is_a_proof_of_infeasibility():
    """B can only move left if the robot gets to its right, and the pocket above does not
    lead there: each body alone is pushable (IsPushable ignores the robot's start), but
    not from the robot's side."""
    w = load_grid_push({"kind": "grid-push",
                        "map": ["#########", "###   ###", "#@ A B  #", "#########"],
                        "goal": ["#########", "###   ###", "#  B A  #", "#########"]}, "swap")
    assert min_pushes(w) is None
    for method in ("astar", "elplan"):
        res = rearrange.solve(w, method)
        assert res.status == rearrange.Status.INFEASIBLE
        assert "body B cannot be pushed to a goal even alone" in res.plan["evidence"][-1]


def test_the_bound_shares_a_chain_push_among_its_bodies():
    """One push moves the touching pair A B together: 2 pushes in all, while the bodies'
    terms add up to 4; the bound must not exceed 2."""
    w = rearrange.load(str(ROOT / "instances" / "push" / "chain_double_push.json"))
    W = w.shape[1]
    h = PushLowerBound(w)(tuple(a[0] * W + a[1] for a in w.start.anchors),
                          w.robot[0] * W + w.robot[1])
    assert h <= min_pushes(w) == 2
    res = rearrange.solve(w, "astar")
    assert res.status == rearrange.Status.OPTIMAL and res.plan["n_pushes"] == 2
    assert rearrange.check(w, res)


@pytest.mark.parametrize("method", ["astar", "elplan"])
def test_a_bad_weight_is_refused_before_any_search(method):
    with pytest.raises(rearrange.OptionError, match="'weight': must be at least 1"):
        rearrange.solve(_not_eps_linear(), method, weight=0.5)


def test_with_a_fallback_elplan_has_the_whole_budget_and_a_cap_on_its_work(monkeypatch):
    from rearrange.solver.push import planners

    seen = {}
    real = planners._elplan

    def spy(world, budget, *args):
        seen["left"], seen["cap"] = budget.remaining(), args[-1]
        return real(world, budget, *args)

    monkeypatch.setattr(planners, "_elplan", spy)
    w = _not_eps_linear()
    res = rearrange.solve(w, "elplan", time_limit=100)
    assert seen["left"] > 90 and seen["cap"] == planners.elplan_work(w.n)
    assert res.status == rearrange.Status.SOLVED and rearrange.check(w, res)
    rearrange.solve(w, "elplan", time_limit=100, fallback=False)
    assert seen["cap"] is None  # the paper's ELPLAN: its n^3 Plan() calls only


FIG13 = ROOT / "instances" / "push" / "fig13_eight_linear.json"


def test_elplan_stops_at_its_work_cap_and_the_fallback_answers(monkeypatch):
    from rearrange.solver.push import planners

    w = rearrange.load(str(FIG13))
    paper = rearrange.solve(w, "elplan")
    assert paper.plan["class"] == "linear" and paper.stats["pushcpath_calls"] > 2
    monkeypatch.setattr(planners, "elplan_work", lambda n: 2)
    res = rearrange.solve(w, "elplan")
    assert res.stats["pushcpath_calls"] == 2
    assert res.plan["fallback"] == "astar" and res.status == rearrange.Status.SOLVED
    assert any("PushCPath() calls" in e for e in res.plan["evidence"])
    assert rearrange.check(w, res)
    again = rearrange.solve(w, "elplan", fallback=False)  # no cap without a fallback
    assert again.plan["class"] == "linear" and again.plan["moves"] == paper.plan["moves"]


def test_a_slow_elplan_stage_changes_no_plan(monkeypatch):
    """A loaded machine, imitated by a stage that sleeps past half the time limit: the
    stage that answers, and so the plan, is the same as on an idle machine (the time limit
    is only a hard stop)."""
    import time as _time

    from rearrange.solver.push import planners

    w = rearrange.load(str(FIG13))
    idle = rearrange.solve(w, "elplan", time_limit=30)
    real = planners.static_infeasibility

    def slow(world, budget=None):
        _time.sleep(0.6 * 5)
        return real(world, budget)

    monkeypatch.setattr(planners, "static_infeasibility", slow)
    loaded = rearrange.solve(w, "elplan", time_limit=5)
    assert loaded.status == idle.status == rearrange.Status.SOLVED
    assert "fallback" not in loaded.plan and loaded.plan["moves"] == idle.plan["moves"]
    assert rearrange.check(w, loaded)
