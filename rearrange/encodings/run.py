"""The one place where CP-SAT and SAT solvers are run.

Every constraint model of the package is built by a pure ``build_*`` function in this
subpackage and solved here, so that the budget, the seed and the worker count reach the
solver one way, and the solver's status is mapped to the package's answer one way:

========================  ==========================================================
solver says               :func:`solve_cp_sat` returns
========================  ==========================================================
OPTIMAL                   ``"optimal"`` (feasible, and optimal if there is an objective)
FEASIBLE                  ``"feasible"`` (a solution, optimality not proved)
INFEASIBLE                ``"infeasible"`` (proved)
UNKNOWN                   raises :class:`~rearrange.budget.LimitReached` (time ran out)
MODEL_INVALID             raises ``ValueError``: a model the package built wrongly is a bug,
                          never an answer
========================  ==========================================================

CP-SAT runs on one worker by default, so that a seed fixes the answer (the portfolio of
several workers races and its winner depends on timing).

>>> from ortools.sat.python import cp_model
>>> m = cp_model.CpModel(); x = m.new_int_var(0, 3, "x"); _ = m.add(x >= 2); m.minimize(x)
>>> out = solve_cp_sat(m, Budget(5), seed=0)
>>> out.status, out.value(x)
('optimal', 2)
"""
from __future__ import annotations

import threading
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Iterable, Sequence

from rearrange.budget import Budget, LimitReached

if TYPE_CHECKING:
    from ortools.sat.python.cp_model import CpModel, CpSolver
    from pysat.formula import WCNF

#: The least time a solver is handed, so that a nearly spent budget still gets a verdict
#: on trivial models instead of an immediate UNKNOWN.
MIN_SOLVER_SECONDS = 0.01


@dataclass
class CpOutcome:
    """What CP-SAT answered: ``status`` and the solver, to read values from."""

    status: str
    solver: CpSolver

    def value(self, var: Any) -> int:
        return self.solver.value(var)

    @property
    def feasible(self) -> bool:
        return self.status in ("optimal", "feasible")


def solve_cp_sat(model: CpModel, budget: Budget | None = None, *, seed: int = 0, workers: int = 1,
                 on_limit: str = "raise", work: float | None = None,
                 params: dict | None = None) -> CpOutcome:
    """Solve a CP-SAT model within the budget (see the module docstring for the statuses).

    ``on_limit="return"`` returns ``CpOutcome("limit", solver)`` instead of raising, for
    callers that keep a feasible answer found so far (``"feasible"`` is returned whenever
    CP-SAT has one).  ``work``: CP-SAT's deterministic time limit (its own unit, about a
    second of one worker), for a call whose giving up must not depend on the machine's
    load; running out of it raises ``LimitReached("work")``.  ``params``: further CP-SAT
    parameters by name (search tuning for a family of models, never their meaning)."""
    from ortools.sat.python import cp_model

    budget = Budget.of(budget)
    budget.check("before a CP-SAT call")
    solver = cp_model.CpSolver()
    rem = budget.remaining()
    if rem is not None:
        solver.parameters.max_time_in_seconds = max(MIN_SOLVER_SECONDS, rem)
    if work is not None:
        solver.parameters.max_deterministic_time = float(work)
    solver.parameters.random_seed = int(seed)
    solver.parameters.num_workers = int(workers)
    for name, value in (params or {}).items():
        setattr(solver.parameters, name, value)
    code = solver.solve(model)
    if code == cp_model.OPTIMAL:
        return CpOutcome("optimal", solver)
    if code == cp_model.FEASIBLE:
        return CpOutcome("feasible", solver)
    if code == cp_model.INFEASIBLE:
        return CpOutcome("infeasible", solver)
    if code == cp_model.MODEL_INVALID:
        raise ValueError(f"CP-SAT says the model is invalid: {model.validate()}")
    if on_limit == "return":
        return CpOutcome("limit", solver)
    if work is not None and solver.deterministic_time >= work and not budget.expired():
        raise LimitReached("work", f"CP-SAT call, {work:g} deterministic seconds")
    raise LimitReached("time", "CP-SAT call")


#: The SAT solver: Glucose 4, since a call must be interruptible when the budget runs out
#: (PySAT's CaDiCaL and Lingeling cannot be interrupted).
SAT_SOLVER = "g4"


class SatRun:
    """A PySAT solver whose every call honours the budget: a timer interrupts the call
    when the budget's time is up, and :class:`LimitReached` is raised.

    >>> with SatRun([[1, 2], [-1]], Budget(5)) as s:
    ...     s.solve(), s.model()
    (True, [-1, 2])
    """

    def __init__(self, clauses: Iterable[Sequence[int]] = (), budget: Budget | None = None,
                 name: str = SAT_SOLVER) -> None:
        from pysat.solvers import Solver

        self.budget = Budget.of(budget)
        self.sat = Solver(name=name, bootstrap_with=[list(c) for c in clauses])
        self.interruptible = not name.startswith(("cd", "lgl"))
        self.calls = 0

    def add_clause(self, clause: Sequence[int]) -> None:
        self.sat.add_clause(list(clause))

    def solve(self, assumptions: Sequence[int] = ()) -> bool:
        """True (SAT) or False (UNSAT); :class:`LimitReached` when the budget ran out."""
        self.budget.check("before a SAT call")
        self.calls += 1
        rem = self.budget.remaining()
        if rem is None or not self.interruptible:
            # CaDiCaL cannot be interrupted: the budget is checked between calls only
            return bool(self.sat.solve(assumptions=list(assumptions)))
        timer = threading.Timer(rem, self.sat.interrupt)
        timer.start()
        try:
            ok = self.sat.solve_limited(assumptions=list(assumptions), expect_interrupt=True)
        finally:
            timer.cancel()
            self.sat.clear_interrupt()
        if ok is None:
            raise LimitReached("time", "SAT call")
        return bool(ok)

    def set_phases(self, literals: Sequence[int]) -> None:
        self.sat.set_phases(list(literals))

    def model(self) -> list[int]:
        return list(self.sat.get_model() or [])

    def accum_stats(self) -> dict[str, Any]:
        return dict(self.sat.accum_stats() or {})

    def close(self) -> None:
        self.sat.delete()

    def __enter__(self) -> "SatRun":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def solve_maxsat(wcnf: WCNF, budget: Budget | None = None) -> list[int] | None:
    """An optimum model of a weighted MaxSAT formula (RC2), or None when the hard clauses
    are unsatisfiable; the budget is checked before the call (RC2 cannot be interrupted,
    so callers keep each call small and check between calls)."""
    from pysat.examples.rc2 import RC2

    Budget.of(budget).check("before a MaxSAT call")
    with RC2(wcnf) as rc2:
        model = rc2.compute()
    return None if model is None else list(model)
