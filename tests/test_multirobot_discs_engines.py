"""The ``engine`` option of the disc worlds' methods (Lindzey et al. 2014, Sec. 7): both
engines, explicit propagation and the CP-SAT walk model, give the same answers on the disc
instances, every plan is replayed by the checker, and ``auto`` is propagation there."""
import dataclasses
import os

import pytest

import rearrange
from rearrange.budget import Budget
from rearrange.options import OptionError
from rearrange.solver.multirobot.planner import pick_engine
from rearrange.systems import multirobot_discs as MD

HERE = os.path.join(os.path.dirname(__file__), "..", "instances", "multirobot")
SMALL = ("discs_two_pushers", "discs_no_solution", "discs_wedge_corner")


def _load(name, free=True):
    w = rearrange.load(os.path.join(HERE, name + ".json"))
    return dataclasses.replace(w, robot_starts=None, robot_count=None) if free else w


def test_the_disc_methods_declare_the_engine_the_box_methods_declare():
    from rearrange.systems import multirobot as MB

    for name in ("ftg", "p1", "min-robots", "msr"):
        disc = {o.name: o for o in MD.METHODS[name].options}["engine"]
        box = {o.name: o for o in MB.METHODS[name].options}["engine"]
        assert disc == box and disc.choices == ("auto", "propagation", "cpsat")


def test_an_unknown_engine_is_refused():
    with pytest.raises(OptionError, match="engine"):
        rearrange.solve(_load("discs_two_pushers"), "p1", team_size=2, engine="simplex")


@pytest.mark.parametrize("name", SMALL)
def test_both_engines_agree_question_by_question(name):
    """P1 for 2 and 3 robots, P2 from the instance's starts, P3: the same answer from
    either engine, and each plan replays."""
    free, given = _load(name), _load(name, free=False)
    asks = [(free, "p1", {"team_size": 2}), (free, "p1", {"team_size": 3}),
            (given, "ftg", {}), (free, "min-robots", {})]
    for w, method, kw in asks:
        answers = []
        for engine in ("propagation", "cpsat"):
            r = rearrange.solve(w, method, engine=engine, time_limit=120, **kw)
            assert r.status.value != "limit", (name, method, engine)
            answers.append((r.status.value if r.status.value != "optimal" else "solved",
                            (r.plan or {}).get("min_robots")))
            if r.plan and "steps" in r.plan:
                assert rearrange.check(w, r), (name, method, engine)
        assert answers[0] == answers[1], (name, method, kw)


def test_auto_is_propagation_on_disc_worlds_for_every_question():
    """The faster engine measured on the disc worlds (docs/multirobot.md): propagation,
    even for a team large enough that box worlds ask the model first."""
    for q in ("p1", "p2", "p3", "p4"):
        assert pick_engine("auto", q, 8, "multirobot-discs") == "propagation"
    assert pick_engine("auto", "p1", 8, "multirobot-boxes") == "portfolio"
    r = rearrange.solve(_load("discs_two_pushers"), "p1", team_size=2, time_limit=60)
    assert r.status.value == "solved" and "engine" not in r.stats
    assert rearrange.check(_load("discs_two_pushers"), r)


@pytest.mark.slow
def test_the_model_proves_two_robots_too_few_in_the_alcove():
    """discs_alcove_three with 2 robots: the CP-SAT engine proves it infeasible (by the
    inductive invariant, which its share of the budget now lets CP-SAT find on a loaded
    machine), as propagation does."""
    w = _load("discs_alcove_three")
    prop = rearrange.solve(w, "p1", team_size=2, engine="propagation", time_limit=120)
    r = rearrange.solve(w, "p1", team_size=2, engine="cpsat", time_limit=240)
    assert prop.status.value == r.status.value == "infeasible"
    assert r.stats.get("cp_invariant_proofs", 0) + r.stats.get("cp_induction_proofs", 0) >= 1


@pytest.mark.parametrize("name", SMALL + ("discs_corridor_pinch",))
def test_both_engines_agree_on_the_minimum_sufficient_robots(name):
    """P4 decided by the CP-SAT models (the invariant choosing a pair that needs more
    robots, the walk model joining every pair) equals the explicit propagation's, and
    the pair the models return needs exactly that many robots: the propagation's reach
    sets join it with msr robots from some placement and with one fewer from none."""
    from rearrange.solver.multirobot.discs_prepare import with_prm
    from rearrange.solver.multirobot.msr import (_per_node, minimum_sufficient_robots,
                                                 reach_sets)
    from rearrange.solver.multirobot.prepare import prepared

    pw = with_prm(_load(name), None, None, 0)
    prop = minimum_sufficient_robots(pw, engine="propagation", budget=120)
    cp = minimum_sufficient_robots(pw, engine="cpsat", budget=120)
    assert prop.status.value == cp.status.value == "optimal"
    msr = cp.plan["msr"]
    assert msr == prop.plan["msr"] >= 2  # tandem pushes: a pair needs two at least
    assert cp.stats["msr_invariants"] >= 1 and cp.stats["msr_walks"] >= 1
    prep = prepared(pw, ())
    s, g = (prep.locate(p) for p in cp.plan["pair"])
    assert _per_node(prep, reach_sets(prep, msr, Budget(None)), msr)[s] >> g & 1
    assert not _per_node(prep, reach_sets(prep, msr - 1, Budget(None)), msr - 1).get(s, 0) >> g & 1


def test_the_models_answer_of_the_minimum_sufficient_robots_is_reproducible():
    """Same world and seed, same bound and same pair (the pair-choosing invariant runs on
    CP-SAT's deterministic time, not on the clock)."""
    w = _load("discs_wedge_corner")
    a, b = (rearrange.solve(w, "msr", engine="cpsat", time_limit=120) for _ in range(2))
    assert a.status.value == b.status.value == "optimal"
    assert a.plan["msr"] == b.plan["msr"] and a.plan["pair"] == b.plan["pair"]


@pytest.mark.slow
def test_both_engines_agree_on_the_alcoves_minimum_sufficient_robots():
    """discs_alcove_three (266 nodes, 58,938 pairs an FTG path joins, 520 of them by no
    team): the models decide P4 as propagation does, the pairs no team joins proved so
    by the occupancy invariant (518) and by invariants for enough robots (the rest), and
    the pair they name needs exactly that many robots."""
    from rearrange.solver.multirobot.discs_prepare import with_prm
    from rearrange.solver.multirobot.msr import (_per_node, minimum_sufficient_robots,
                                                 reach_sets)
    from rearrange.solver.multirobot.prepare import prepared

    pw = with_prm(_load("discs_alcove_three"), None, None, 0)
    prop = minimum_sufficient_robots(pw, engine="propagation", budget=120)
    cp = minimum_sufficient_robots(pw, engine="cpsat", budget=600)
    assert prop.status.value == cp.status.value == "optimal"
    msr = cp.plan["msr"]
    assert msr == prop.plan["msr"]
    prep = prepared(pw, ())
    s, g = (prep.locate(p) for p in cp.plan["pair"])
    assert _per_node(prep, reach_sets(prep, msr, Budget(None)), msr)[s] >> g & 1
    assert not _per_node(prep, reach_sets(prep, msr - 1, Budget(None)), msr - 1).get(s, 0) >> g & 1


@pytest.mark.parametrize("name", SMALL + ("discs_corridor_pinch",))
def test_the_occupancy_invariant_never_clears_a_pair_some_team_joins(name):
    """``may_reach`` is sound: every goal the occupancy abstraction (some team) reaches
    from a start keeps that start's bit, and it clears only pairs no team joins."""
    import networkx as nx

    from rearrange.solver.multirobot.discs_prepare import with_prm
    from rearrange.solver.multirobot.msr import _per_node, reach_sets
    from rearrange.solver.multirobot.msr_model import may_reach
    from rearrange.solver.multirobot.prepare import prepared

    prep = prepared(with_prm(_load(name), None, None, 0), ())
    may = may_reach(prep.ftg)
    some = _per_node(prep, reach_sets(prep, None, Budget(None)), None)
    pairs = [(s, g) for s in prep.ftg for g in nx.descendants(prep.ftg, s)]
    assert pairs
    for s, g in pairs:
        if some.get(s, 0) >> g & 1:
            assert may[g] >> s & 1, (s, g)


@pytest.mark.slow
def test_both_engines_agree_on_a_random_roadmaps_minimum_sufficient_robots():
    """A random polygon world of 5 obstacles (811 nodes, 615,000 pairs): the models'
    P4 equals propagation's."""
    import random
    import sys

    sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "benchmarks"))
    from multirobot_discs import polygon_world

    from rearrange.solver.multirobot.discs_prepare import with_prm
    from rearrange.solver.multirobot.msr import minimum_sufficient_robots

    w = dataclasses.replace(polygon_world(random.Random(5), 5), robot_starts=None,
                            robot_count=None)
    pw = with_prm(w, None, None, 0)
    prop = minimum_sufficient_robots(pw, engine="propagation", budget=120)
    cp = minimum_sufficient_robots(pw, engine="cpsat", budget=600)
    assert prop.status.value == cp.status.value == "optimal"
    assert cp.plan["msr"] == prop.plan["msr"]
