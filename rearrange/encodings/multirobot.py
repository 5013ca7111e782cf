"""CP-SAT models over the robot-assignment constraints of the FTG (Lindzey et al. 2014,
Sec. 5-6).

Backpropagation (``rearrange.solver.multirobot.planner``) leaves at a node the constraint
C(n) of reaching the goal, as the set of component-occupancy vectors that satisfy it: the
disjunction over outgoing edges of (edge constraints and the child's constraint carried
back through conservation of robots).  Deciding P1 is then a satisfiability question over
the node's variables ``m_k`` (number of robots in component k): a table constraint with
C(n), optionally a fixed team size.  P3 and P4 minimise ``sum_k m_k`` over such a
constraint ("a constrained integer minimization problem with bounded variables", Sec. 6).

>>> model, vm = build_assignment_model(2, [(1, 0), (0, 2), (2, 1)], total=None, minimize=True)
>>> from ortools.sat.python import cp_model
>>> s = cp_model.CpSolver(); _ = s.solve(model); decode_assignment(s, vm)
(1, 0)
"""
from __future__ import annotations


def build_assignment_model(ncomp: int, allowed, total: int | None = None,
                           minimize: bool = False):
    """Variables ``m[k]`` (robots in component k) restricted to the tuples ``allowed``;
    ``total`` fixes their sum; ``minimize`` asks for the fewest robots.  Returns
    (model, varmap)."""
    # here, not at the top: OR-Tools imports pandas, about 0.5 s, and the planner, the
    # decomposition and the drawings import this module without building a model
    from ortools.sat.python import cp_model

    allowed = [tuple(int(v) for v in t) for t in allowed]
    ub = max([max(t) for t in allowed if t] + [total or 0, 1])
    model = cp_model.CpModel()
    m = [model.new_int_var(0, ub, f"m[{k}]") for k in range(ncomp)]
    if ncomp:
        model.add_allowed_assignments(m, allowed)
    elif not allowed:
        model.add_bool_or([])  # no assignment satisfies C(n): infeasible
    if total is not None:
        model.add(sum(m) == total)
    if minimize:
        model.minimize(sum(m))
    return model, {"m": m}


def decode_assignment(solver, varmap) -> tuple:
    return tuple(int(solver.value(v)) for v in varmap["m"])
