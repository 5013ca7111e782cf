"""One error tree: ``RearrangeError`` <- ``InstanceError`` (a bad file), ``PlanError``.

The CLI turns these into one line on stderr and exit code 2.  A search that fails is a
:class:`~rearrange.result.Status`, not an exception.
"""
from __future__ import annotations


class RearrangeError(Exception):
    """Base of every error this package raises on purpose."""


class InstanceError(RearrangeError):
    """A bad instance file: names the file, the place (line/column or field) and the problem.

    >>> str(InstanceError("bad.json", "map row 3", "two robots"))
    'bad.json: map row 3: two robots'
    """

    def __init__(self, source: str | None, where: str | None, problem: str) -> None:
        self.source, self.where, self.problem = source, where, problem
        parts = [p for p in (source, where, problem) if p]
        super().__init__(": ".join(parts))


class PlanError(RearrangeError):
    """A bad plan file, or a plan that does not belong to the instance it is paired with."""

    def __init__(self, source: str | None, where: str | None, problem: str) -> None:
        self.source, self.where, self.problem = source, where, problem
        parts = [p for p in (source, where, problem) if p]
        super().__init__(": ".join(parts))
