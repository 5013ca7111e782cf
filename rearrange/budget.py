"""One termination budget passed all the way down (cf. OMPL's PlannerTerminationCondition).

>>> b = Budget(time_limit=None)
>>> b.expired()
False
"""
from __future__ import annotations

import time


class Budget:
    """Wall-clock budget in seconds (``None``: unlimited), started on construction."""

    def __init__(self, time_limit: float | None = None):
        self.time_limit = time_limit
        self.start = time.perf_counter()
        self.deadline = None if time_limit is None else self.start + float(time_limit)

    def expired(self) -> bool:
        return self.deadline is not None and time.perf_counter() > self.deadline

    def remaining(self) -> float | None:
        if self.deadline is None:
            return None
        return max(0.0, self.deadline - time.perf_counter())

    def elapsed(self) -> float:
        return time.perf_counter() - self.start


def cp_sat_parameters(solver, time_limit: float | None, seed: int | None, workers: int = 1):
    """Hand the budget to a CP-SAT solver: ``max_time_in_seconds``, ``random_seed``,
    ``num_workers`` (one worker by default, so that a seed fixes the answer)."""
    if time_limit is not None:
        solver.parameters.max_time_in_seconds = max(0.01, float(time_limit))
    solver.parameters.random_seed = int(seed or 0)
    solver.parameters.num_workers = int(workers)
    return solver
