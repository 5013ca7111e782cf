"""Search of the composite configuration space CCS (Sec. II, IV): the basic planner.

Breadth-first in pushes over states ``(anchors of every body, robot region)``: the robot
region is canonicalized to its smallest cell, since the robot walks freely inside it.
Pushes may move a line of up to ``max_chain`` touching bodies (m-sequential plans,
Def. 3).  Complete and optimal in the number of pushes; exponential in the number of
bodies, so it is the planner of last resort, the uninformed baseline of the benchmarks
and the brute-force oracle of the tests.
"""
from __future__ import annotations

from collections import deque

import numpy as np
from scipy import ndimage

from rearrange.geometry.grid import DIRECTIONS, Config, GridWorld, is_goal
from rearrange.result import Status
from rearrange.solver.push.lplan import Segment
from rearrange.solver.push.search import walk_moves
from rearrange.solver.push.space import DIR_ORDER, frozen_blocked

_FOUR = ndimage.generate_binary_structure(2, 1)


def _chain(world: GridWorld, occ: dict, anchors, first: int, d):
    """Bodies moved by pushing ``first`` in direction d, or None if the push is illegal."""
    chain, frontier = [first], [first]
    while frontier:
        nxt = []
        for i in frontier:
            for r, c in world.bodies[i].cells(anchors[i]):
                dest = (r + d[0], c + d[1])
                if not world.is_free_static(dest):
                    return None
                j = occ.get(dest)
                if j is not None and j not in chain:
                    chain.append(j)
                    nxt.append(j)
                    if len(chain) > world.max_chain:
                        return None
        frontier = nxt
    return chain


def composite_search(world: GridWorld, budget, max_states: int = 2_000_000):
    """Returns ``(status, segments, stats)``; status OPTIMAL, INFEASIBLE or LIMIT."""
    H, W = world.shape

    def region(anchors, robot):
        free = ~frozen_blocked(world, anchors, -1)
        lab, _ = ndimage.label(free, structure=_FOUR)
        k = lab[robot]
        return lab, k, int(np.flatnonzero(lab.ravel() == k)[0])

    start = world.start
    lab0, k0, canon0 = region(start.anchors, start.robot)
    key0 = (start.anchors, canon0)
    parent = {key0: None}
    # store, per state, a concrete robot cell (the one the last push left it on)
    robot_at = {key0: start.robot}
    dq = deque([key0])
    expanded = 0
    goal_key = None
    while dq:
        if budget.expired() or len(parent) > max_states:
            return Status.LIMIT, [], {"states": len(parent), "expanded": expanded}
        key = dq.popleft()
        anchors, _ = key
        robot = robot_at[key]
        lab, k, _ = region(anchors, robot)
        if _solved(world, anchors, lab, k):
            goal_key = key
            break
        expanded += 1
        occ = {}
        for i, (b, a) in enumerate(zip(world.bodies, anchors)):
            for cell in b.cells(a):
                occ[cell] = i
        for i, b in enumerate(world.bodies):
            for name in DIR_ORDER:
                d = DIRECTIONS[name]
                for s in b.shape:
                    cell = (anchors[i][0] + s[0], anchors[i][1] + s[1])
                    p = (cell[0] - d[0], cell[1] - d[1])
                    if not (0 <= p[0] < H and 0 <= p[1] < W) or lab[p] != k:
                        continue
                    if not b.allows(p, anchors[i], d):
                        continue
                    chain = _chain(world, occ, anchors, i, d)
                    if chain is None:
                        continue
                    new = list(anchors)
                    for j in chain:
                        new[j] = (new[j][0] + d[0], new[j][1] + d[1])
                    new = tuple(new)
                    _, _, canon = region(new, cell)
                    nkey = (new, canon)
                    if nkey in parent:
                        continue
                    parent[nkey] = (key, p, name)
                    robot_at[nkey] = cell
                    dq.append(nkey)
    stats = {"states": len(parent), "expanded": expanded}
    if goal_key is None:
        return Status.INFEASIBLE, [], stats
    # rebuild: walk to each contact, push
    steps = []
    key = goal_key
    while parent[key] is not None:
        prev, p, name = parent[key]
        steps.append((prev, p, name))
        key = prev
    steps.reverse()
    moves = []
    robot = start.robot
    for (anchors, _), p, name in steps:
        free = ~frozen_blocked(world, anchors, -1).ravel()
        moves.append(walk_moves(free, W, robot[0] * W + robot[1], p[0] * W + p[1]))
        moves.append(name.upper())
        robot = (p[0] + DIRECTIONS[name][0], p[1] + DIRECTIONS[name][1])
    if world.robot_goal is not None and robot != world.robot_goal:
        free = ~frozen_blocked(world, goal_key[0], -1).ravel()
        rg = world.robot_goal
        moves.append(walk_moves(free, W, robot[0] * W + robot[1], rg[0] * W + rg[1]))
    return Status.OPTIMAL, [Segment(None, "".join(moves), len(steps), kind="composite")], stats


def _solved(world: GridWorld, anchors, lab, k) -> bool:
    if world.robot_goal is not None and lab[world.robot_goal] != k:
        return False
    return is_goal(world, Config(world.robot_goal, anchors))
