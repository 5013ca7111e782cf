"""The order of nonpreemptive pushes as a SAT model (Ben-Shahar & Rivlin, Sec. VI).

Variables (PySAT integers, every one keyed in the varmap):

* ``("before", i, j)`` for i < j: body i is pushed home before body j; ``before(j, i)`` is
  the negated literal, so the pair is always ordered;
* ``("goal", i, g)`` for a body of an interchangeable group: body i ends on goal anchor g.

Clauses: transitivity of ``before`` (so every model is a linear order), the precedence
graph's edges as unit clauses, and for each group an exactly-one goal per body and an
at-most-one body per goal (a perfect matching).  A clause learned by the push planner is a
list of *facts* ``("before", i, j)`` / ``("goal", i, g)`` that may not all hold together:
:func:`forbid` turns it into a clause.  Nothing here knows about pushing.

>>> from pysat.solvers import Solver
>>> cnf, vm = build_order_model(3, edges=[(2, 0)])
>>> with Solver(name="cd19", bootstrap_with=cnf.clauses) as s:
...     s.add_clause(forbid(vm, [("before", 2, 1)]))  # learned: 2 may not precede 1
...     s.solve(), decode_order(s.get_model(), vm)
(True, ([1, 2, 0], {}))
"""
from __future__ import annotations

import itertools
from dataclasses import dataclass, field

from pysat.card import CardEnc, EncType
from pysat.formula import CNF, IDPool


@dataclass
class OrderVars:
    """The varmap: names of the bodies and the keyed pool of literals."""

    n: int
    pool: IDPool = field(default_factory=IDPool)
    goals: dict = field(default_factory=dict)  # body -> tuple of goal anchors (groups only)

    def before(self, i: int, j: int) -> int:
        """Literal 'body i is pushed before body j'."""
        if i < j:
            return self.pool.id(("before", i, j))
        return -self.pool.id(("before", j, i))

    def goal(self, i: int, g) -> int:
        return self.pool.id(("goal", i, tuple(g)))

    def literal(self, fact) -> int:
        kind, a, b = fact
        return self.before(a, b) if kind == "before" else self.goal(a, b)


def build_order_model(n: int, edges=(), groups=(), goal_options=None):
    """The order model: (CNF, OrderVars).

    ``edges``: pairs (i, j), i must precede j.  ``groups``: tuples of body indices that
    share goals; ``goal_options[i]``: the goal anchors body i may take (default: all of
    its group's goals).
    """
    vm = OrderVars(n)
    cnf = CNF()
    for i in range(n):  # create the pair variables first: a stable numbering
        for j in range(i + 1, n):
            vm.before(i, j)
    for i, j, k in itertools.combinations(range(n), 3):
        # a triangle of a tournament is transitive iff it is not one of its two cycles,
        # i -> j -> k -> i or i -> k -> j -> i
        cnf.append([-vm.before(i, j), -vm.before(j, k), vm.before(i, k)])
        cnf.append([vm.before(i, j), vm.before(j, k), -vm.before(i, k)])
    for i, j in edges:
        cnf.append([vm.before(i, j)])
    for members in groups:
        goal_sets = {i: tuple(goal_options[i]) if goal_options else None for i in members}
        all_goals = sorted({g for gs in goal_sets.values() if gs for g in gs})
        for i in members:
            opts = goal_sets[i] if goal_sets[i] is not None else all_goals
            vm.goals[i] = tuple(opts)
            lits = [vm.goal(i, g) for g in opts]
            if not lits:
                cnf.append([])  # a body with no goal: no model
                continue
            enc = CardEnc.equals(lits=lits, bound=1, vpool=vm.pool, encoding=EncType.pairwise)
            cnf.extend(enc.clauses)
            for g in all_goals:  # options outside the body's list are false
                if g not in opts:
                    cnf.append([-vm.goal(i, g)])
        for g in all_goals:
            lits = [vm.goal(i, g) for i in members if g in vm.goals[i]]
            if len(lits) > 1:
                enc = CardEnc.atmost(lits=lits, bound=1, vpool=vm.pool,
                                     encoding=EncType.pairwise)
                cnf.extend(enc.clauses)
    return cnf, vm


def forbid(vm: OrderVars, facts) -> list[int]:
    """The clause 'not all of these facts hold' (facts as in the module docstring)."""
    return sorted({-vm.literal(f) for f in facts}, key=lambda x: (abs(x), x))


def decode_order(model, vm: OrderVars):
    """(order, goals) of a model: bodies sorted by how many bodies precede them (a
    transitive tournament has distinct counts), goals {body: anchor} for group bodies."""
    true = {lit for lit in model if lit > 0}

    def holds(lit):
        return lit in true if lit > 0 else -lit not in true

    preceded = [sum(holds(vm.before(j, i)) for j in range(vm.n) if j != i) for i in range(vm.n)]
    order = sorted(range(vm.n), key=lambda i: (preceded[i], i))
    goals = {}
    for i, opts in vm.goals.items():
        for g in opts:
            if holds(vm.goal(i, g)):
                goals[i] = g
    return order, goals


def order_facts(order) -> list:
    """Facts that pin the relative order of the given bodies (a chain)."""
    return [("before", a, b) for a, b in zip(order, order[1:])]


def prefix_facts(prefix, n: int) -> list:
    """Facts true exactly of the orders that begin with the sequence ``prefix``."""
    facts = order_facts(prefix)
    if prefix:
        last = prefix[-1]
        facts += [("before", last, x) for x in range(n) if x not in set(prefix)]
    return facts
