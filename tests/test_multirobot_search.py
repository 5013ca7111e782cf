"""Assignment propagation (Sec. 5) and the CP-SAT assignment model, on small cases that can
be checked by hand or by enumeration."""
import itertools

from ortools.sat.python import cp_model

from rearrange.encodings.multirobot import build_assignment_model, decode_assignment
from rearrange.geometry.boxes import BoxWorld
from rearrange.geometry.boxes_decomposition import Decomposition
from rearrange.solver.multirobot.ftg import FTGEdge
from rearrange.solver.multirobot.search import abstract_successors, successors


def test_fig7b_split_keeps_assignments_that_satisfy_the_push():
    # epsilon (one component, 3 robots) -> delta (two components); the robot pushing must
    # end in delta_1, so (0, 3) is eliminated, as in the paper's Fig. 7b example
    edge = FTGEdge(0, 1, (1, 0), pushers=((0, 0),), relation=((0, 0), (0, 1)), length=1)
    assert set(successors(edge, 2, (3,))) == {(3, 0), (2, 1), (1, 2)}
    assert set(abstract_successors(edge, 2, (1,))) == {(1, 0), (1, 1)}


def test_vanishing_component_must_be_empty_and_merge_sums():
    vanish = FTGEdge(0, 1, (1, 0), pushers=((0, 0),), relation=((0, 0),), length=1)
    assert successors(vanish, 1, (2, 1)) == {}
    assert set(successors(vanish, 1, (2, 0))) == {(2,)}
    merge = FTGEdge(0, 1, (1, 0), pushers=((1, 0),), relation=((0, 0), (1, 0)), length=1)
    assert set(successors(merge, 1, (2, 1))) == {(3,)}
    assert successors(merge, 1, (2, 0)) == {}  # nobody in the pushing component


def test_assignment_model_agrees_with_enumeration():
    allowed = [(0, 2, 1), (1, 1, 0), (3, 0, 0), (0, 0, 1)]
    for total in range(5):
        model, vm = build_assignment_model(3, allowed, total=total)
        solver = cp_model.CpSolver()
        status = solver.solve(model)
        expected = [t for t in allowed if sum(t) == total]
        if expected:
            assert decode_assignment(solver, vm) in expected
        else:
            assert status == cp_model.INFEASIBLE
    model, vm = build_assignment_model(3, allowed, minimize=True)
    solver = cp_model.CpSolver()
    solver.solve(model)
    assert sum(decode_assignment(solver, vm)) == min(sum(t) for t in allowed)


def test_component_tracking_follows_robots_that_stay_put():
    """Across every boundary, a robot position free on both sides lies in related
    components: the relation is the geometry's, not an artefact of numbering."""
    w = BoxWorld((0, 0, 12, 8), ((4, 0, 5, 3), (4, 4, 5, 8), (8, 5, 10, 6)), (1, 1),
                 (2, 3), None, (1, 1))
    dec = Decomposition(w.units)
    uw = dec.uw
    probes = [uw.point(p) for p in itertools.product((0, 3, 5.5, 11), (0, 3, 7))]
    checked = 0
    for inc in dec.incidences:
        lo, hi = dec.strata[inc.low], dec.strata[inc.high]
        q_side = (lo.rep[0] + inc.e[0], lo.rep[1] + inc.e[1])
        g_lo, g_hi = dec.grid(lo.rep), dec.grid(q_side)
        for p in probes:
            if uw.robot_free(p, lo.rep) and uw.robot_free(p, q_side):
                pair = (g_lo.component_of(p) - 1, g_hi.component_of(p) - 1)
                assert pair in inc.relation
                checked += 1
    assert checked > 100


def test_tandem_team_needs_two_robots_and_both_end_where_their_contacts_lie():
    # a team of two pushers from component 0, ending in components 0 and 1 of v
    tandem = FTGEdge(0, 1, (1, 0), pushers=(((0, 0), (0, 1)),), relation=((0, 0),),
                     length=1)
    assert successors(tandem, 2, (1,)) == {}  # one robot cannot push in tandem
    assert set(successors(tandem, 2, (2,))) == {(1, 1)}
    assert set(successors(tandem, 2, (3,))) == {(2, 1)}
    assert set(abstract_successors(tandem, 2, (1,))) == {(1, 1)}
    # two teams: one from each component, or both from component 1
    mixed = FTGEdge(0, 1, (1, 0), pushers=(((0, 0), (1, 0)), ((1, 0), (1, 0))),
                    relation=((0, 0), (1, 0)), length=1)
    assert set(successors(mixed, 1, (1, 1))) == {(2,)}
    assert set(successors(mixed, 1, (0, 2))) == {(2,)}
    assert successors(mixed, 1, (2, 0)) == {}
    assert FTGEdge(0, 1, (1, 0), ((0, 0),), (), 1).pushers == (((0, 0),),)


def test_box_preparation_implements_the_protocol_and_labels_node_components():
    from rearrange.solver.multirobot.prepare import PreparedProblem, prepare

    w = BoxWorld((0, 0, 6, 4), ((3, 0, 4, 2),), (1, 1), (0, 0), (5, 3), (1, 1))
    prep = prepare(w)
    assert isinstance(prep, PreparedProblem)
    for node, data in prep.ftg.nodes(data=True):
        assert data["ncomp"] == prep.dec.strata[node].ncomp
    start, goal = prep.nodes
    assert prep.locate(w.object_start) == start and prep.node_point(start) == [0.0, 0.0]
