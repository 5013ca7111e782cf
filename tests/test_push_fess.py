"""The feature-space order (FESS-like) of the composite search.

Worlds are drawn as structure (a walled board, a one-wide corridor, wall cells, the cells
of one-cell bodies and goals, the robot's cell: :func:`test_push_tunnel_learned.tunnel_worlds`).
Checked: the connectivity a child's feature takes from its parent's labels is never below
the true count of free-floor regions, and equal to it where the entered cell cannot split
its region; the search with the order finds a plan exactly when brute force does
(:func:`oracles.push.min_pushes`), every plan replayed, the same plan on a second run.
"""
import numpy as np
from hypothesis import event, given
from oracles.push import min_pushes
from test_push_deadlock import _reachable
from test_push_tunnel_learned import FAST, tunnel_worlds

import rearrange
from rearrange.budget import Budget
from rearrange.geometry.grid import DIRECTIONS
from rearrange.geometry.label import label4
from rearrange.solver.push import composite
from rearrange.solver.push.fess import FeatureOrder, arcs_around
from rearrange.solver.push.planners import solve_astar


def _order(w):
    W = w.shape[1]
    goals = [{g[0] * W + g[1] for g in w.goal_anchors(i)} for i in range(w.n)]
    free0 = ~np.asarray(w.walls, dtype=bool).ravel()
    step = {n: d[0] * W + d[1] for n, d in DIRECTIONS.items()}
    return FeatureOrder(w, goals, free0, [[0]] * w.n, step), free0, step


def _regions(free0, anchors, H, W):
    free = free0.copy()
    free[list(anchors)] = False
    lab, n = label4(free.reshape(H, W))
    return lab.ravel().tolist(), n


@FAST
@given(tunnel_worlds())
def test_the_childs_connectivity_bounds_the_true_count_from_above(w):
    H, W = w.shape
    order, free0, step = _order(w)
    checked = exact = 0
    for c in _reachable(w, limit=400):
        anchors = tuple(a[0] * W + a[1] for a in c.anchors)
        lab, n = _regions(free0, anchors, H, W)
        order.expanding(anchors, lab, n)
        for i, a in enumerate(anchors):
            for name, d in step.items():
                e = a + d
                if not free0[e] or e in anchors:
                    continue
                child = anchors[:i] + (e,) + anchors[i + 1:]
                est = order.features(child, (i,))[1]
                true = _regions(free0, child, H, W)[1]
                assert true <= est, (c, i, name)
                free = free0.copy()
                free[list(child)] = False
                free[a] = True
                if arcs_around(free, e, W) <= 1:
                    assert est == true, (c, i, name)
                    exact += 1
                checked += 1
    event(f"pushes checked: {min(checked, 1)}; exact: {min(exact, 1)}")


@FAST
@given(tunnel_worlds())
def test_the_search_with_the_feature_order_is_complete_and_repeatable(w):
    """A plan (replayed valid) exactly when brute force finds one, else infeasible; the
    same plan twice."""
    truth = min_pushes(w)
    for weight in (("fess",), "fess"):
        res = _solve(w, weight)
        if truth is None:
            assert res.status == rearrange.Status.INFEASIBLE
            continue
        assert res.status == rearrange.Status.SOLVED, res.plan["evidence"]
        assert rearrange.check(w, res)
        assert _solve(w, weight).plan["moves"] == res.plan["moves"]


def _solve(w, weight):
    """``weight``, or with a tuple the orders it names as the portfolio."""
    if isinstance(weight, str):
        return solve_astar(w, budget=Budget(60), weight=weight)
    portfolio = weight
    old = composite.PORTFOLIO, composite.PORTFOLIO_TURNS
    composite.PORTFOLIO = portfolio
    composite.PORTFOLIO_TURNS = tuple(range(len(portfolio)))
    try:
        return solve_astar(w, budget=Budget(60), weight="portfolio")
    finally:
        composite.PORTFOLIO, composite.PORTFOLIO_TURNS = old
