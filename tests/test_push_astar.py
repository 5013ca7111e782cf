"""The push planner's one A* (:class:`~rearrange.solver.push.search.GoalSearch`), which serves
LPLAN's contact enumeration (``next_goal``) and IsPushable and the sweep witness
(``first_goal``): both stopping rules find the fewest pushes that brute force finds."""
from __future__ import annotations

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from rearrange.solver.push.pushing import push_heuristic
from rearrange.solver.push.search import GoalSearch
from rearrange.solver.push.space import PushSpace, frozen_blocked

from oracles import WORLDS
from oracles.push import random_world, single_body_costs


def _search(w, i, h):
    sp = PushSpace(frozen_blocked(w, w.start.anchors, i), w.bodies[i])
    a0, r0 = sp.flat(w.bodies[i].start), sp.flat(w.robot)
    source = (a0, int(sp.labels(a0)[r0]))
    return sp, source, lambda: GoalSearch(sp, source, sp.flat(w.bodies[i].goal), h)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(WORLDS)
def test_both_stopping_rules_find_the_fewest_pushes(seed):
    w = random_world(seed, size=7 + seed.randint(0, 1), max_bodies=2, cof=True)
    for i, body in enumerate(w.bodies):
        static = PushSpace(frozen_blocked(w, [None] * w.n, i), body)
        h = push_heuristic(static, [static.flat(body.goal)])
        sp, source, new = _search(w, i, h)
        ends = single_body_costs(w, i, w.start, body.goal)  # reference semantics
        brute = min((c[0] for c in ends.values()), default=None)
        search = new()
        goals, node = [], search.next_goal()
        while node is not None and len(goals) < 12:
            goals.append((node, search.g[node]))
            node = search.next_goal()
        if brute is None:
            assert new().first_goal() is None and goals == []
            continue
        assert goals and goals[0][1] == brute
        assert [g for _, g in goals] == sorted(g for _, g in goals)  # in push distance order
        assert len({n for n, _ in goals}) == len(goals)
        if source[0] == sp.flat(body.goal):
            continue
        searched = new()
        end = searched.first_goal()
        assert end is not None and searched.g[end] == brute
        # the parent chain is a path of pushes from the source: one push per link
        node, links = end, 0
        while searched.parent[node] is not None:
            prev, p, q = searched.parent[node]
            assert any(s[1] == p and (s[2], s[3]) == node and s[4] == q
                       for s in sp.successors(*prev))
            node, links = prev, links + 1
        assert node == source and links == brute
