"""Robot trajectories for a walk on the PRM FTG of a disc world (Sec. 7.2: transit and
transfer tasks of the MM-PRM reduction).

For each FTG edge of the walk, whose labels say which components supply the two pushers
and where every other robot must end up:

1. every other robot that must move goes, inside its component, to a *safe* spot: a
   region of F_R that neither the object nor the pushers sweep, lying in its component at
   both ends of the push and in the component its assignment sends it to (robots already in
   such a region stay);
2. the pushers go to their stand-off points, step in to contact together, push in tandem
   (object and pushers translate together), and step back;
3. robots move one at a time along paths that avoid the other robots (discs of twice the
   radius around them), so the replay has no robot-robot contact.

When no safe region exists for a long push (a robot must follow the object through a
deforming component), the push is halved and each half executed in turn, as the relation
itself was refined (``geometry.discs.relation``).
"""
from __future__ import annotations

import math

import shapely
from shapely.geometry import LineString, Point

from rearrange.geometry.discs import (ARC, QUAD_SEGS, component_of, parts, relation,
                                      robot_components, spaces, swept_object)
from rearrange.geometry.discs_paths import transit_path
from rearrange.solver.multirobot.ftg_prm import pusher_geometry, pusher_teams

MAX_DEPTH = 6


class ExecutionError(RuntimeError):
    """The walk could not be turned into trajectories; ``edge`` is the FTG edge (u, v)
    whose push failed, when known."""

    edge: tuple | None = None


class Executor:
    """Replays a walk on robot positions, recording every step."""

    def __init__(self, world, ftg, robots):
        self.world = world
        self.ftg = ftg
        self.robots = [tuple(map(float, p)) for p in robots]
        self.steps: list = []
        self.q = None
        self.h = world.robot_radius / 2

    # -- recording ---------------------------------------------------------------------
    def _record(self):
        self.steps.append({"object": list(self.q), "robots": [list(p) for p in self.robots]})

    def _others(self, r, extra=(), skip=None):
        pts = [p for k, p in enumerate(self.robots) if k not in (r, skip)] + list(extra)
        if not pts:
            return None
        return shapely.union_all([Point(p).buffer(2 * self.world.robot_radius * ARC, quad_segs=QUAD_SEGS)
                                  for p in pts])

    def transit(self, r, target, comps, depth=0):
        """Move robot ``r`` to ``target`` inside its component, avoiding other robots; a
        robot standing in the way is first moved aside (packing is not limiting, Sec. 3,
        but robots must still not collide)."""
        a = self.robots[r]
        if math.dist(a, target) < 1e-12:
            return
        k = component_of(comps, a)
        if k is None:
            raise ExecutionError(f"robot {r} at {a} is outside Q_R^free")
        path = self._path(r, target, comps[k], self._others(r))
        if path is None and depth < 2:
            near = sorted((math.dist(a, p), o) for o, p in enumerate(self.robots) if o != r)
            for _, o in near:
                rest = self._others(r, skip=o)
                free_path = self._path(r, target, comps[k], rest)
                if free_path is None:
                    continue
                margin = 2 * self.world.rr + self.world.robot_radius / 2
                corridor = LineString(free_path).buffer(margin) if len(free_path) > 1 \
                    else Point(free_path[0]).buffer(margin)
                ko = component_of(comps, self.robots[o])
                room = comps[ko].difference(corridor)
                if room.is_empty:
                    continue
                spot = self._spot(o, parts(room), {}, [])
                self.transit(o, spot, comps, depth + 1)
                path = self._path(r, target, comps[k], self._others(r))
                if path is None:  # the way found without the blocker is clear now
                    path = free_path if self._clear_path(r, free_path) else None
                break
        if path is None:
            raise ExecutionError(f"robot {r} cannot reach {target}")
        for p in path[1:]:
            self.robots[r] = tuple(p)
            self._record()

    def _clear_path(self, r, path) -> bool:
        line = LineString(path) if len(path) > 1 else Point(path[0])
        d = 2 * self.world.robot_radius * ARC
        return all(line.distance(Point(p)) >= d for k, p in enumerate(self.robots) if k != r)

    def _path(self, r, target, region, others):
        a = self.robots[r]
        if others is not None:
            region = region.difference(others)
        here = Point(a)
        pieces = parts(region)
        part = next((p for p in pieces if p.covers(here)), None)
        if part is not None:
            return transit_path(part, a, target, self.h)
        # The robot stands a hair inside another's buffered disc: the buffers circumscribe
        # the discs (by ARC), while robots may legally stand 2 R_R apart (a pusher's
        # step-back point).  It steps out to the free part nearest it first, if that step
        # keeps the exact distance 2 R_R to every other robot.
        slack = 4 * self.world.robot_radius * (ARC - 1) + self.world.tolerance
        near = min(((p.distance(here), k) for k, p in enumerate(pieces)), default=None)
        if near is None or near[0] > slack:
            return None
        part = pieces[near[1]]
        inner = part.buffer(-10 * self.world.tolerance)  # nearest_points lands on the edge
        out = shapely.ops.nearest_points(inner if not inner.is_empty else part, here)[0]
        out = (out.x, out.y)
        if not part.covers(Point(out)):
            return None
        step = LineString([a, out])
        if any(step.distance(Point(p)) < 2 * self.world.robot_radius - self.world.tolerance
               for k, p in enumerate(self.robots) if k != r):
            return None
        rest = transit_path(part, out, target, self.h)
        return None if rest is None else [a] + rest

    # -- one push ----------------------------------------------------------------------
    def push(self, q1, q2, pushers, normals, targets, depth=0):
        """Push q1 -> q2 with robots ``pushers`` (contact normals ``normals``); every other
        robot r in ``targets`` must end in component ``targets[r]`` of Q_R^free(q2)."""
        w = self.world
        comps1, comps2 = robot_components(w, q1), robot_components(w, q2)
        geo = [pusher_geometry(w, q1, q2, n) for n in normals]
        blocked = [swept_object(w, q1, q2)]
        blocked += [_swept([s1, c1, c2, s2], 2 * w.rr) for c1, c2, s1, s2 in geo]
        safe = parts(spaces(w).robot_free.difference(shapely.union_all(blocked)))
        regions = {}
        for r, t in sorted(targets.items()):
            k = component_of(comps1, self.robots[r])
            fit = [s for s in safe if _inside(s, comps1, k) and _inside(s, comps2, t)]
            if not fit:
                regions = None
                break
            regions[r] = fit
        if regions is None:
            return self._halve(q1, q2, pushers, normals, targets, depth)
        spots = {}
        for r in sorted(regions):
            p = self.robots[r]
            if any(s.buffer(-w.tolerance).covers(Point(p)) for s in regions[r]) and \
                    self._clear(r, p, spots) and \
                    all(math.dist(p, g[2]) >= 2 * w.rr * 1.01 for g in geo):
                spots[r] = p
        deferred = []  # robots whose only room is where a pusher stands now
        for r in sorted(regions):
            if r in spots:
                continue
            try:
                spot = self._spot(r, regions[r], spots, geo)
            except ExecutionError:
                # a pusher may stand in the one region the robot can wait in (a pocket
                # the push closes off): the robot goes there once the pushers have left
                # for their stand-offs
                spot = self._spot(r, regions[r], spots, geo, leaving=pushers)
                deferred.append(r)
            spots[r] = spot
            if r not in deferred:
                self.transit(r, spot, comps1)
        d = 2 * w.robot_radius * ARC
        blocks = lambda a, b: math.dist(geo[b][2], self.robots[pushers[a]]) < d
        options = [pushers]
        if len(set(component_of(comps1, self.robots[r]) for r in pushers)) == 1:
            # same component: either robot may take either contact.  Prefer the one that
            # leaves fewer robots standing on the other's stand-off, and fall back to the
            # other when a narrow passage makes the first impassable
            if blocks(0, 1) + blocks(1, 0) > (
                    math.dist(geo[1][2], self.robots[pushers[1]]) < d) + (
                    math.dist(geo[0][2], self.robots[pushers[0]]) < d):
                pushers = pushers[::-1]
            options = [pushers, pushers[::-1]]
        robots, mark = list(self.robots), len(self.steps)
        for k, option in enumerate(options):
            try:
                self._approach(option, geo, comps1, spots)
                for r in deferred:
                    self.transit(r, spots[r], comps1)
                for r, g in zip(option, geo):  # a pusher moved aside goes back
                    self.transit(r, g[2], comps1)
                pushers = option
                break
            except ExecutionError:
                if k == len(options) - 1:
                    raise
                self.robots, self.steps[mark:] = list(robots), []
        for r, (c1, c2, s1, s2) in zip(pushers, geo):  # step in together
            self.robots[r] = c1
        self._record()
        self.q = tuple(q2)
        for r, (c1, c2, s1, s2) in zip(pushers, geo):
            self.robots[r] = c2
        self._record()
        for r, (c1, c2, s1, s2) in zip(pushers, geo):  # step back together
            self.robots[r] = s2
        self._record()

    def _approach(self, pushers, geo, comps1, spots):
        """Bring robots ``pushers`` to the stand-offs ``geo`` (in that order of the team)."""
        d = 2 * self.world.robot_radius * ARC
        blocks = lambda a, b: math.dist(geo[b][2], self.robots[pushers[a]]) < d
        order = list(zip(pushers, geo))
        if blocks(1, 0):
            order.reverse()  # the second pusher stands where the first must go
        second = order[1][0]
        if math.dist(order[0][1][2], self.robots[second]) < d:
            k = component_of(comps1, self.robots[second])
            aside = self._spot(second, [comps1[k]], spots, geo)
            self.transit(second, aside, comps1)
        for r, (c1, c2, s1, s2) in order:
            self.transit(r, s1, comps1)

    def _clear(self, r, p, spots):
        d = 2 * self.world.rr + 1e-9
        return all(math.dist(p, self.robots[k]) >= d for k in range(len(self.robots))
                   if k != r and k not in spots) and \
            all(math.dist(p, s) >= d for k, s in spots.items() if k != r)

    def _spot(self, r, regions, spots, geo, leaving=()):
        """A point of ``regions`` nearest robot ``r``, clear of every other robot (but
        the robots ``leaving``, which go to their stand-offs first) and every spot."""
        w = self.world
        avoid = [self.robots[k] for k in range(len(self.robots))
                 if k != r and k not in spots and k not in leaving] + list(spots.values())
        avoid += [s1 for _, _, s1, _ in geo]
        here = Point(self.robots[r])
        best = None
        for s in regions:
            room = s.buffer(-max(w.tolerance * 10, 1e-6 * w.robot_radius))
            if avoid:
                room = room.difference(shapely.union_all([
                    Point(p).buffer(2 * w.rr * 1.01, quad_segs=QUAD_SEGS) for p in avoid]))
            if room.is_empty:
                continue
            p = shapely.ops.nearest_points(room, here)[0] if not room.covers(here) else here
            cand = room.representative_point() if not room.covers(p) else p
            d = cand.distance(here)
            if best is None or d < best[0]:
                best = (d, (cand.x, cand.y))
        if best is None:
            raise ExecutionError(f"no room for robot {r} to wait")
        return best[1]

    def _halve(self, q1, q2, pushers, normals, targets, depth):
        w = self.world
        if depth >= MAX_DEPTH:
            raise ExecutionError(f"no safe region for the robots pushing {q1} -> {q2}")
        m = ((q1[0] + q2[0]) / 2, (q1[1] + q2[1]) / 2)
        c1, cm, c2 = robot_components(w, q1), robot_components(w, m), robot_components(w, q2)
        r1, r2 = relation(w, q1, m, c1, cm), relation(w, m, q2, cm, c2)
        mid = {}
        for r, t in targets.items():
            k = component_of(c1, self.robots[r])
            options = sorted(b for a, b in r1 if a == k and (b, t) in r2)
            if not options:
                raise ExecutionError(f"robot {r} cannot follow the relation")
            mid[r] = options[0]
        self.push(q1, m, pushers, normals, mid, depth + 1)
        self.push(m, q2, pushers, normals, targets, depth + 1)


def _swept(points, radius):
    """The region a disc of ``radius`` sweeps along the polyline ``points``, as a polygon
    that contains it: the union of each segment's own buffer.  Not the polyline's buffer:
    GEOS simplifies a line by up to 1 % of the distance before offsetting it, and at the
    pushers' turn (step in, push, step back a hair) that cut a robot's parking spot 0.2 mm
    into the sweep, so the replay found two robots overlapping."""
    pieces = [LineString([a, b]) if a != b else Point(a) for a, b in zip(points, points[1:])]
    return shapely.union_all([g.buffer(radius, quad_segs=QUAD_SEGS) for g in pieces])


def _inside(s, comps, k):
    return k is not None and component_of(comps, s.representative_point()) == k


def execute(world, ftg, walk, robots) -> tuple[list, list]:
    """(steps, object_path) for ``walk`` from robot positions ``robots``."""
    ex = Executor(world, ftg, robots)
    first = walk[0][0][0]
    ex.q = tuple(ftg.nodes[first]["pos"])
    path = [list(ex.q)]
    marks = []    # (index of the first step of a push, its FTG edge)
    for (node, counts), edge, team, flow in walk:
        if edge is None:
            break
        marks.append((len(ex.steps), (edge.u, edge.v)))
        comps1 = ftg.nodes[edge.u]["comps"]
        where = [component_of(comps1, p) for p in ex.robots]
        have = tuple(where.count(k) for k in range(len(comps1)))
        if have != tuple(counts):
            raise ExecutionError(f"robots {where} do not match assignment {counts}")
        normals = ftg.edges[edge.u, edge.v]["normals"][team]
        q1, q2 = ftg.nodes[edge.u]["pos"], ftg.nodes[edge.v]["pos"]
        pushers, used = [], set()
        for (b, _), n in zip(team, normals):
            s1 = pusher_geometry(world, q1, q2, n)[2]
            cands = [r for r in range(len(ex.robots)) if where[r] == b and r not in used]
            r = min(cands, key=lambda r: (math.dist(ex.robots[r], s1), r))
            pushers.append(r)
            used.add(r)
        pool: dict = {}
        for r in range(len(ex.robots)):
            if r not in used:
                pool.setdefault(where[r], []).append(r)
        targets = {}
        for k, t, n in flow:
            for _ in range(n):
                targets[pool[k].pop(0)] = t
        try:
            ex.push(q1, q2, pushers, normals, targets)
        except ExecutionError as exc:
            exc.edge = (edge.u, edge.v)  # the planner may look for a walk without it
            raise
        path.append(list(q2))
    _replay(world, robots, ex.steps, path, marks)
    return ex.steps, path


def _replay(world, robots, steps, path, marks) -> None:
    """The trajectories through the independent checker before they leave the planner:
    the executor works on buffered polygons, the checker on exact distances, and a plan
    that fails the check is an :class:`ExecutionError` on the push it failed in (so the
    planner looks for a walk without that edge), never a returned plan."""
    import dataclasses

    from rearrange.geometry.discs_check import check_plan

    ends = dataclasses.replace(world, object_start=tuple(path[0]), object_goal=tuple(path[-1]))
    report = check_plan(ends, robots, [(s["object"], s["robots"]) for s in steps])
    if report.valid:
        return
    exc = ExecutionError(f"the trajectories fail the replay at step {report.step}: "
                         f"{report.message}")
    if report.step is not None:
        exc.edge = next((edge for first, edge in reversed(marks) if first <= report.step), None)
    raise exc


__all__ = ["execute", "ExecutionError", "pusher_teams"]
