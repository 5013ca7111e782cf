"""Result and Status: what every solver returns.

A status says what happened, truthy only on success, in the manner of OMPL's
``PlannerStatus`` and CP-SAT's ``CpSolverStatus``: a search that fails is a status,
never ``None`` and never an exception.
"""
from __future__ import annotations

import enum
from dataclasses import dataclass, field
from typing import Any


class Status(enum.Enum):
    """Outcome of a solver call."""

    SOLVED = "solved"          #: a plan was found
    OPTIMAL = "optimal"        #: a plan was found and proved optimal in the stated cost
    INFEASIBLE = "infeasible"  #: proved that no plan exists (within the method's model)
    LIMIT = "limit"            #: a budget (time, calls) ran out first
    UNKNOWN = "unknown"        #: an incomplete method gave up without a proof

    def __bool__(self) -> bool:
        return self in (Status.SOLVED, Status.OPTIMAL)


@dataclass
class Result:
    """``Result(status, plan, stats)``.

    ``plan`` is system specific (a move string and its metadata for pushing, robot
    trajectories for multirobot, arm trajectories for pebble); ``stats`` holds wall time
    and the counters the papers report.  Only solved results are truthy.

    >>> bool(Result(Status.LIMIT))
    False
    >>> bool(Result(Status.SOLVED, {"moves": "R"}))
    True
    """

    status: Status
    plan: Any = None
    stats: dict[str, Any] = field(default_factory=dict)

    def __bool__(self) -> bool:
        return bool(self.status)


@dataclass
class CheckReport:
    """What the independent checker found: ``valid``, and otherwise the first illegal
    ``step`` (0-based index into the plan) and a ``message``.  A check that ran out of its
    budget is not ``decided``: neither valid nor shown invalid (falsy all the same, since
    the plan was not shown valid); ``limit`` then says which ran out (``"time"`` or
    ``"memory"``)."""

    valid: bool
    step: int | None = None
    message: str = "valid"
    decided: bool = True
    limit: str | None = None

    def __bool__(self) -> bool:
        return self.valid

    def __str__(self) -> str:
        if self.valid:
            return "valid"
        if not self.decided:
            return f"undecided: {self.message}"
        where = f"step {self.step}: " if self.step is not None else ""
        return f"invalid: {where}{self.message}"
