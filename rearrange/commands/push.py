"""Commands of the push planner (filled in with the planner)."""
from __future__ import annotations


def register(sub, modules) -> None:
    pass
