"""Decomposition of box worlds on hand-checked worlds (Lindzey et al. 2014, Sec. 7.1)."""
import pytest

from rearrange.geometry.boxes import BoxWorld, object_free_space, robot_free_space
from rearrange.geometry.boxes_decomposition import Decomposition
from rearrange.solver.multirobot.eg import equivalence_graph, format_constraint


def world(ws, obs=(), m=(1, 1), r=(1, 1), start=(0, 0), goal=None):
    return BoxWorld(workspace=ws, obstacles=tuple(obs), object_size=m, object_start=start,
                    object_goal=goal, robot_size=r)


def n_at(dec, p):
    return dec.strata[dec.locate(dec.uw.point(p))].ncomp


def test_corridor_one_high_strata_components_and_ecs():
    # Q_M^free is the segment y = 0, x in [0, 2]; critical x: 0, 1, 2 (hand-derived).
    dec = Decomposition(world((0, 0, 3, 1)).units)
    assert len(dec.tiles) == 0
    assert len(dec.strata) == 5
    xs = [0, 0.5, 1, 1.5, 2]
    # x = 1 leaves a robot-sized slot on each side (two zero-width components)
    assert [n_at(dec, (x, 0)) for x in xs] == [1, 1, 2, 1, 1]
    assert len(dec.ecs) == 3
    eg = equivalence_graph(dec)
    assert eg.number_of_edges() == 2
    forms = sorted(c["form"] for _, _, d in eg.edges(data=True) for cs in d["constraints"]
                   for c in cs)
    # at x = 1 a component appears on the side the object moves away from
    assert forms.count("vanish") == 2 and forms.count("identity") == 2


def test_open_square_all_one_component():
    dec = Decomposition(world((0, 0, 3, 3)).units)
    assert len(dec.tiles) == 4
    assert len(dec.strata) == 25
    assert {s.ncomp for s in dec.strata} == {1}
    assert len(dec.ecs) == 1


def test_doorway_components():
    w = world((0, 0, 12, 8), [(4, 0, 5, 3), (4, 4, 5, 8)], start=(2, 3))
    dec = Decomposition(w.units)
    assert n_at(dec, (2, 3)) == 1      # the doorway is open behind the object
    assert n_at(dec, (2.5, 3)) == 2    # the object closes the doorway
    assert n_at(dec, (4, 3)) == 2      # the object fills the doorway
    assert n_at(dec, (1, 1)) == 1
    eg = equivalence_graph(dec)
    text = sorted(format_constraint(c) for _, _, d in eg.edges(data=True)
                  for cs in d["constraints"] for c in cs)
    assert any("+" in t and t.startswith("m_A1 =") for t in text)  # a split


def test_tracking_across_a_boundary_maps_sides():
    # an object in the doorway moving right: the left component stays the left one
    w = world((0, 0, 12, 8), [(4, 0, 5, 3), (4, 4, 5, 8)], start=(2, 3))
    dec = Decomposition(w.units)
    for inc in dec.incidences:
        lo, hi = dec.strata[inc.low], dec.strata[inc.high]
        if lo.ncomp == hi.ncomp == 2 and inc.bijective:
            assert len(inc.relation) == 2


def _touching_groups(polys):
    import networkx as nx

    g = nx.Graph()
    g.add_nodes_from(range(len(polys)))
    g.add_edges_from((a, b) for a in range(len(polys)) for b in range(a)
                     if polys[a].intersects(polys[b]))
    return nx.number_connected_components(g)


@pytest.mark.parametrize("obs,generic", [([], True),
                                         ([(2.3, 2.1, 3.1, 5.7), (6.2, 1.3, 7.1, 4.4)], True),
                                         ([(4, 0, 5, 3), (4, 4, 5, 8)], False),
                                         ([(2, 2, 3, 6), (6, 1, 7, 4), (8, 5, 10, 6)], False)])
def test_shapely_agrees_with_exact_components(obs, generic):
    """Shapely's Q_R^free(q_M) polygons, joined where they touch, are the exact components
    of positive area; exact-fit corridors (zero width) can only join more of them."""
    w = world((0, 0, 12, 8), obs)
    dec = Decomposition(w.units)
    for s in dec.tiles:
        q = dec.uw.world(s.rep)
        grid = dec.grid(s.rep)
        lab = grid.labels(0)
        with_area = {int(lab[i, j]) for i in range(1, lab.shape[0], 2)
                     for j in range(1, lab.shape[1], 2) if lab[i, j]}
        polys = list(robot_free_space(w, q).geoms)
        if generic:
            assert _touching_groups(polys) == len(with_area) == s.ncomp
        else:
            assert _touching_groups(polys) >= len(with_area)
    assert object_free_space(w).area > 0


def test_tolerance_snaps_nearly_equal_coordinates():
    w1 = world((0, 0, 3, 1))
    w2 = world((0, 0, 3 + 1e-9, 1))
    assert len(Decomposition(w1.units).strata) == len(Decomposition(w2.units).strata)


def test_bump_world_hand_derived():
    """Workspace 4 x 3, unit object and robot, an obstacle [2, 0, 3, 1] on the floor.
    By hand: critical x {0, 1, 2, 3}, critical y {0, 1, 2}; the object's C-obstacle
    (1, 3) x (-1, 1) blocks 6 of the 35 strata; 4 tiles with N = 1, 2, 2, 2 at the
    centroids below: with the object at (0.5, 1.5) a robot is shut in the pocket under
    it; at (1.5, 1.5) the object walls the left side off from the right; at (2.5, 1.5)
    the slot right of the obstacle (exactly one robot wide, x = 3) is cut off below the
    object: a zero-width component that a polygon library would drop.  The three N = 2
    tiles are one EC: across x = 1 and x = 2 the left and right components persist."""
    dec = Decomposition(world((0, 0, 4, 3), [(2, 0, 3, 1)]).units)
    u = dec.uw.u
    assert dec.qx == [u(v) for v in (0, 1, 2, 3)] and dec.qy == [u(v) for v in (0, 1, 2)]
    assert len(dec.strata) == 29 and len(dec.tiles) == 4
    expected = {(0.5, 0.5): 1, (0.5, 1.5): 2, (1.5, 1.5): 2, (2.5, 1.5): 2}
    assert {tuple(dec.uw.world(t.rep)): t.ncomp for t in dec.tiles} == expected
    ec = {p: dec.strata[dec.locate(dec.uw.point(p))].ec for p in expected}
    assert ec[(0.5, 1.5)] == ec[(1.5, 1.5)] == ec[(2.5, 1.5)] != ec[(0.5, 0.5)]
    # shapely sees only the component of positive area
    assert len(robot_free_space(world((0, 0, 4, 3), [(2, 0, 3, 1)]), (2.5, 1.5)).geoms) == 1
