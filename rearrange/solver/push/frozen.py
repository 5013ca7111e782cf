"""The lower bound with the frozen bodies as walls (one-cell bodies, beyond the paper).

The freeze test (:mod:`~rearrange.solver.push.deadlock`) proves of a set X of bodies that
no plan from the state moves any of them again; a state survives it only when every body
of X stands on a goal it may end on.  From then on the state is the smaller problem of the
other bodies in a world whose walls include X's cells, with X's goals taken.  Its lower
bound (:class:`~rearrange.solver.push.ccs_heuristic.PushLowerBound` built with ``fixed``:
X's cells) is one of the original state, since every plan of the state is one of the
smaller problem.  It is never below the bound of the open world: walls only remove pushes,
and the cheapest assignment with X's members held on their goals is one of the
assignments the open world minimizes over.

Two gains, both sound:

* **dead ends the open world cannot see**: a body that reaches no free goal once X's cells
  are walls (a goal corner or a corridor shut by bodies frozen on goals: Junghanns &
  Schaeffer 2001 Sec. 4 treat frozen bodies as new walls the same way), or a group with no
  assignment of its free members to the untaken goals;
* **a tighter bound** below every state whose frozen set is X.

Consistency, which A* at weight 1 needs for its plans to have the fewest pushes: along a
push the frozen set only grows from X to X' (a frozen body never moves, and what blocks it
stays), so h_X'(child) >= h_X(child) >= h_X(parent) - 1: the first as X' only adds walls
and taken goals, the second as h_X is the bound of a fixed world, consistent as the open
world's is (the push is one of that world too).  A push that moves a body of X leads to no
plan (the freeze proof), so it is cut.

The smaller problem's dead placements also serve the freeze test (:meth:`FrozenBounds.live`,
``FreezeTest.dead(..., live)``): no plan from the state puts a body where it can no longer
reach a goal X leaves free, which is all "dead placements on both sides" asks.

Bounds are built per set of fixed cells (about a millisecond each on Microban) and kept
in a bounded cache; a rebuilt bound has the same values, so the search is as
deterministic as before.
"""
from __future__ import annotations

from rearrange.geometry.grid import GridWorld
from rearrange.solver.push.ccs_heuristic import PushLowerBound

#: Bounds kept at once (then forgotten all at once, like the assignment memo): each holds
#: its distance tables, some kB on a Microban level.
KEPT = 512


class FrozenBounds:
    """``get(anchors, frozen)``: the lower bound of the state's smaller problem (the open
    world's for an empty frozen set).  ``frozen`` is the freeze test's bit mask."""

    def __init__(self, world: GridWorld, base: PushLowerBound, budget=None):
        self.world, self.base, self.budget = world, base, budget
        self._cache: dict = {}
        self._live: dict = {}  # fixed cells -> the live placements, per body
        self.built = 0

    @staticmethod
    def _key(anchors, frozen: int) -> tuple:
        """The fixed cells of a state: what its smaller problem depends on."""
        return tuple(sorted(a for j, a in enumerate(anchors) if frozen >> j & 1))

    def get(self, anchors, frozen: int) -> PushLowerBound:
        if not frozen:
            return self.base
        key = self._key(anchors, frozen)
        b = self._cache.get(key)
        if b is None:
            if len(self._cache) >= KEPT:
                self._cache.clear()
                self._live.clear()  # forgotten with the bounds they were read from
            b = self._cache[key] = PushLowerBound(self.world, self.budget, fixed=key)
            self.built += 1
        return b

    def live(self, anchors, frozen: int) -> list | None:
        """Per body, the placements from which it still reaches a goal in the world of
        ``get(anchors, frozen)`` (from some robot region; its goals included), for the
        freeze test; None for an empty frozen set (the open world's are the test's own)."""
        if not frozen:
            return None
        key = self._key(anchors, frozen)
        out = self._live.get(key)
        if out is None:
            b = self.get(anchors, frozen)
            out = []
            for i in range(self.world.n):
                cells = set(b.goals[i])
                for t in b.table[i]:
                    cells.update(k[0] if isinstance(k, tuple) else k for k in t)
                out.append(cells)
            self._live[key] = out
        return out
