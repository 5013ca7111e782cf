"""Tunnel macros of the composite search (one-cell bodies, ``max_chain`` 1), beyond the paper.

The tunnel macro of Sokoban solvers (Junghanns & Schaeffer, *Sokoban: enhancing general
single-agent search methods using domain knowledge*, AIJ 2001, Sec. 5; YASS, Sokolution):
a body pushed into a one-wide tunnel is pushed on, as one step, instead of stopping where
nothing can be gained by stopping.

**Where a push goes on.**  A cell is a *tunnel cell along an axis* when both its neighbours
across that axis are walls (or off the grid): a body there moves only along the axis, and
the robot passes it only along the axis.  Body X was just pushed in direction d from cell
``p`` to cell ``b`` (the robot stands on ``p``).  The push goes on to ``b + d`` when

1. ``p``, ``b`` and ``b + d`` are tunnel cells along d's axis,
2. ``b`` is not a goal X may end on, and
3. ``b + d`` holds no wall and no body;

and so on from ``b + d`` (whose ``p`` is then ``b``, a tunnel cell).  The single push is
replaced by the whole run: the search no longer generates the states in between.

**Why no plan of the fewest pushes is lost.**  Let S be a state, P a plan of the fewest
pushes from S whose first push takes X from ``p`` to ``b`` (state S1), and A the pushes of
P before X moves again (X must move again: ``b`` is not one of its goals).

* *No push of A goes into ``b + d`` or ``p``*: a body Y pushed there stands next to X in
  the tunnel, and then neither can ever move (each would have to move into the other or be
  pushed from the other's cell) -- the state is dead, X off its goals, against P being a
  plan.  No push of A starts from ``b + d`` either (the robot reaches it only over
  ``b + 2d``, the one free neighbour, so a body there would have to be the one it just
  walked over).  So with X one cell further on (state S2: X on ``b + d``, robot on
  ``b``), every push of A is legal: the robot's region in S2 holds its region in S1 less
  ``b + d``, a dead-end cell, plus ``b``.
* *X's next push is along +d*: were it along -d (back to ``p``, from ``b + d``), the
  pushes of A are legal from S itself with X on ``p`` -- ``p`` is a tunnel cell and, as
  above, A neither ends a push on it nor starts one from it -- and they reach the state P
  reaches after pushing X back, two pushes sooner: P would not have the fewest pushes.
* So P's pushes A and X's push along +d commute: A from S2 reaches the state P reaches
  after X's push, with the same number of pushes.  S2 is on a plan of the fewest pushes
  from S, and by induction so is the end of the run.

Hence a search that replaces the single push by the run still reaches, from every solvable
state it expands, a state a step of the fewest pushes nearer the goal: it stays complete
and an exhausted search still proves infeasibility.  The composite search uses it except
under A* at weight 1 (whose frontier order a multi-push step would change).  The brute-force
tests check the claim on small worlds with tunnels.
"""
from __future__ import annotations

import numpy as np

from rearrange.geometry.grid import DIRECTIONS, GridWorld
from rearrange.solver.push.space import DIR_ORDER


class TunnelMacros:
    """The tunnel cells of a world's walls and the runs of pushes through them."""

    def __init__(self, world: GridWorld):
        self.applies = world.max_chain == 1 and all(b.shape == ((0, 0),)
                                                    for b in world.bodies)
        if not self.applies:
            return
        H, W = world.shape
        self.W, self.cells = W, H * W
        walls = np.asarray(world.walls, dtype=bool)
        self.wall = walls.ravel().tolist()
        self.step = {n: DIRECTIONS[n][0] * W + DIRECTIONS[n][1] for n in DIR_ORDER}
        # tunnel[axis][cell]: both neighbours across the axis are walls or off the grid
        # (axis 0: pushes along a row, "l"/"r"; axis 1: along a column, "u"/"d")
        padded = np.pad(walls, 1, constant_values=True)
        across_row = padded[:-2, 1:-1] & padded[2:, 1:-1]  # walls above and below
        across_col = padded[1:-1, :-2] & padded[1:-1, 2:]  # walls left and right
        self.tunnel = {0: (across_row & ~walls).ravel().tolist(),
                       1: (across_col & ~walls).ravel().tolist()}
        self.axis = {"l": 0, "r": 0, "u": 1, "d": 1}
        self.goals = [frozenset(g[0] * W + g[1] for g in world.goal_anchors(i))
                      for i in range(world.n)]
        self.any = any(any(t) for t in self.tunnel.values())

    def run(self, occ, i: int, b: int, name: str) -> list:
        """The cells body i is pushed on to after a push in direction ``name`` took it to
        ``b`` (``occ``: the body occupying each cell before that push, -1 for none); []
        when the push stops at ``b``."""
        tunnel = self.tunnel[self.axis[name]]
        d = self.step[name]
        goals = self.goals[i]
        out: list[int] = []
        if not tunnel[b - d]:
            return out
        along_row = self.axis[name] == 0
        W = self.W
        while tunnel[b] and b not in goals:
            nxt = b + d
            if (not 0 <= nxt < self.cells or (along_row and nxt // W != b // W)
                    or not tunnel[nxt] or occ[nxt] >= 0):
                break
            out.append(nxt)
            b = nxt
        return out
