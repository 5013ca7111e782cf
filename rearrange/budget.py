"""One termination budget passed all the way down (cf. OMPL's PlannerTerminationCondition).

Every stage of every method receives the same :class:`Budget`.  Running out is signalled
one way inside, by raising :class:`LimitReached` (``budget.check()`` does it), and one way
outside: the registry turns it into ``Status.LIMIT``.  A budget counts from when it was
made; the command line makes it before it reads the instance, so ``--time-limit`` covers
loading, every stage of the search and writing the plan.

>>> b = Budget(time_limit=None)
>>> b.expired()
False
>>> b.remaining() is None
True
>>> Budget(0.0).expired()
True
"""
from __future__ import annotations

import contextlib
import signal
import threading
import time
from collections.abc import Iterator

#: Work sized by the input that is cheap enough to bound by the clock alone is checked
#: every this many units (cells, states, samples); see :meth:`Budget.tick`.
TICK = 1024


class LimitReached(Exception):
    """The budget ran out (``what`` says which: ``"time"``, ``"memory"``, a count)."""

    def __init__(self, what: str = "time", detail: str = "") -> None:
        self.what = what
        self.detail = detail
        super().__init__(f"{what} limit reached" + (f" ({detail})" if detail else ""))

    # crosses process boundaries (parallel precedence tests)
    def __reduce__(self) -> tuple[type[LimitReached], tuple[str, str]]:
        return (LimitReached, (self.what, self.detail))


class Budget:
    """Wall-clock budget in seconds (``None``: unlimited), started on construction.

    ``memory_limit_mb`` is the share of memory the process may use; the command line
    enforces it with the operating system's limit, and a ``MemoryError`` inside a method
    becomes ``Status.LIMIT`` with ``limit: "memory"``.
    """

    def __init__(self, time_limit: float | None = None, *, memory_limit_mb: float | None = None,
                 start: float | None = None) -> None:
        self.time_limit = None if time_limit is None else float(time_limit)
        self.memory_limit_mb = memory_limit_mb
        self.start = time.perf_counter() if start is None else start
        self.deadline = None if time_limit is None else self.start + float(time_limit)
        self._ticks = 0

    @classmethod
    def of(cls, budget: "Budget | float | None") -> "Budget":
        """A budget from a budget, a number of seconds, or ``None`` (unlimited)."""
        return budget if isinstance(budget, Budget) else cls(budget)

    def expired(self) -> bool:
        return self.deadline is not None and time.perf_counter() >= self.deadline

    def remaining(self) -> float | None:
        if self.deadline is None:
            return None
        return max(0.0, self.deadline - time.perf_counter())

    def elapsed(self) -> float:
        return time.perf_counter() - self.start

    def check(self, where: str = "") -> None:
        """Raise :class:`LimitReached` when the time is up."""
        if self.expired():
            raise LimitReached("time", where)

    def tick(self, where: str = "", n: int = 1) -> None:
        """:meth:`check`, but reading the clock only every :data:`TICK` units of work, for
        loops whose single step is cheaper than a clock read."""
        self._ticks += n
        if self._ticks >= TICK:
            self._ticks = 0
            self.check(where)

    def sub(self, seconds: float | None) -> "Budget":
        """A budget of at most ``seconds`` that never outlives this one (a stage's share)."""
        rem = self.remaining()
        if seconds is None:
            lim = rem
        else:
            lim = seconds if rem is None else min(float(seconds), rem)
        return Budget(lim, memory_limit_mb=self.memory_limit_mb)

    def __repr__(self) -> str:
        return f"Budget(time_limit={self.time_limit!r}, remaining={self.remaining()!r})"


@contextlib.contextmanager
def alarm(budget: Budget, where: str) -> Iterator[None]:
    """Hold ``budget`` over code that cannot check it itself (matplotlib drawing a
    picture): when the time is up, a timer signal raises :class:`LimitReached` in the
    main thread at the next Python instruction.  Elsewhere (another thread, a system
    without ``SIGALRM``) it only checks the budget before and after."""
    remaining = budget.remaining()
    if remaining is None:
        yield
        return
    budget.check(where)
    usable = (hasattr(signal, "setitimer")
              and threading.current_thread() is threading.main_thread())
    if not usable:
        yield
        budget.check(where)
        return

    def ring(signum: int, frame: object) -> None:
        raise LimitReached("time", where)

    old = signal.signal(signal.SIGALRM, ring)
    signal.setitimer(signal.ITIMER_REAL, max(remaining, 1e-3))
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)
