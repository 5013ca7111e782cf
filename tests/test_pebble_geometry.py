"""Arm kinematics and the vectorized collision primitives (against shapely)."""
from __future__ import annotations

import math

import numpy as np
import shapely.geometry as sg
from hypothesis import given, settings
from hypothesis import strategies as st

from rearrange.geometry.arm import PlanarArm
from rearrange.geometry.shelf_geom import (PolygonSet, capsule_disc_hits, point_segment_distance,
                                           segment_distance)

ARM = PlanarArm(base=(0.0, 0.0), base_angle=math.pi / 2, lengths=(0.4, 0.32, 0.1),
                widths=(0.06, 0.05, 0.04), limits=((-2.6, 2.6), (-2.8, 2.8), (-2.6, 2.6)))
ARM4 = PlanarArm(base=(0.0, 0.0), base_angle=math.pi / 2, lengths=(0.3, 0.25, 0.2, 0.1),
                 widths=(0.06, 0.05, 0.04, 0.04), limits=((-2.6, 2.6),) * 4)

coord = st.floats(-1, 1, allow_nan=False)
point = st.tuples(coord, coord)


def _geom(a, b):
    # Ends closer than 1e-12 make a point: treating them so is off by less than the test's
    # tolerance (np.allclose's 1e-8 was not), and shapely's distance to a segment that
    # short is unreliable (it returned inf for one 6e-211 long).
    return sg.Point(a) if math.dist(a, b) < 1e-12 else sg.LineString([a, b])


def _ik_solutions(arm, q, tol):
    """IK of a configuration's own grasp point and approach; every solution reaches both."""
    q = np.asarray(q)
    g = arm.grasp_point(q)
    sols = arm.ik_grasp(g, math.atan2(*arm.approach(q)[::-1]))
    for s in sols:
        assert np.allclose(arm.grasp_point(s), g, atol=tol)
        assert np.allclose(arm.approach(s), arm.approach(q), atol=tol)
    return sols


@settings(max_examples=200, deadline=None)
@given(st.lists(st.floats(-2.5, 2.5), min_size=3, max_size=3))
def test_ik3_round_trip(q):
    """Closed form: the configuration itself is among the solutions."""
    assert any(np.allclose(s, q, atol=1e-6) for s in _ik_solutions(ARM, q, 1e-9))


@settings(max_examples=15, deadline=None)
@given(st.lists(st.floats(-1.5, 1.5), min_size=4, max_size=4))
def test_ik_numeric_reaches_the_grasp(q):
    """Four joints (numerical IK): some solution is found."""
    assert _ik_solutions(ARM4, q, 1e-5)


@settings(max_examples=300, deadline=None)
@given(point, point, point, point)
def test_segment_distance_matches_shapely(a, b, c, d):
    a, b, c, d = map(np.asarray, (a, b, c, d))
    ours = float(segment_distance(a, b, c, d))
    assert math.isclose(ours, _geom(a, b).distance(_geom(c, d)), abs_tol=1e-9)
    assert math.isclose(float(point_segment_distance(a, c, d)),
                        sg.Point(a).distance(_geom(c, d)), abs_tol=1e-9)


@settings(max_examples=200, deadline=None)
@given(st.lists(st.tuples(point, point, st.floats(0.001, 0.3)), min_size=1, max_size=6),
       st.lists(st.tuples(point, st.floats(0.05, 0.5), st.floats(0.05, 0.5)), min_size=1,
                max_size=3),
       st.lists(st.tuples(coord, coord), min_size=3, max_size=3))
def test_capsule_tests_match_shapely(caps, boxes, triangle):
    """Capsule-polygon and capsule-disc tests equal shapely's exact distances (away from the
    boundary by a hair, where both are right)."""
    polys = [np.array([[x, y], [x + w, y], [x + w, y + h], [x, y + h]]) for (x, y), w, h in boxes]
    tri = sg.Polygon(triangle)
    if tri.area > 1e-3:
        polys.append(np.asarray(triangle))
    ps = PolygonSet(polys)
    a = np.array([c[0] for c in caps])
    b = np.array([c[1] for c in caps])
    rad = np.array([c[2] for c in caps])
    ours = ps.capsule_hits(a, b, rad)
    for i in range(len(caps)):
        dist = min(_geom(a[i], b[i]).distance(sg.Polygon(p)) for p in polys)
        if abs(dist - rad[i]) > 1e-7:
            assert bool(ours[i]) == (dist < rad[i])
    centres = np.array([p[0] for p in boxes])
    hits = capsule_disc_hits(a, b, rad, centres, 0.05)
    for i in range(len(caps)):
        for j, c in enumerate(centres):
            dist = _geom(a[i], b[i]).distance(sg.Point(c))
            if abs(dist - rad[i] - 0.05) > 1e-7:
                assert bool(hits[i, j]) == (dist < rad[i] + 0.05)


def test_capsules_are_vectorized():
    """A batch of configurations gives the same capsules as one at a time."""
    rng = np.random.default_rng(0)
    Q = ARM.sample(rng, 7)
    a, b, rad = ARM.capsules(Q)
    for i, q in enumerate(Q):
        a1, b1, _ = ARM.capsules(q)
        assert np.allclose(a[i], a1) and np.allclose(b[i], b1)
    assert len(rad) == ARM.dof + 3
