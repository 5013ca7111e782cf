"""The manipulation-model interface: what the roadmap and everything above it need from an
arm in a world (Krontiris et al. 2014, Sec. VI).

The roadmap, the conflict tables, the minimum-conflict paths, the RPGs and the hyper-graph use
only these operations, so a 3-D arm (e.g. a 7-DOF Baxter in a 3-D shelf) can be plugged in by
implementing them; :class:`rearrange.geometry.shelf.ShelfWorld` is the planar implementation.
"""
from __future__ import annotations

from typing import Protocol

import numpy as np


class ManipulationModel(Protocol):
    key: str                      #: identifies the world (the roadmap cache key)
    safe: tuple                   #: q_s, clear of every stable pose
    margin: float                 #: collision margin of the planner's checks
    poses: tuple                  #: the stable poses (any hashable description each)
    start: tuple                  #: indices into ``poses`` of the start arrangement
    goal: tuple                   #: and of the goal arrangement
    k: int                        #: number of objects

    @property
    def pose_array(self) -> np.ndarray:
        """Stable poses, one row each (the roadmap only needs their count and order)."""

    @property
    def pose_overlap(self) -> np.ndarray:
        """``(P, P)`` bool: two poses that cannot be occupied together."""

    def grasps(self, pose) -> list:
        """Transition states of a pose: ``(q_grasp, q_retract)`` pairs."""

    def config_free(self, q: np.ndarray, held: bool) -> np.ndarray:
        """Static validity of configurations ``(..., n)`` (with a held object or not)."""

    def pose_hits(self, q: np.ndarray, held: bool) -> np.ndarray:
        """``(..., P)``: which stable poses' objects the configurations would hit."""

    def steps(self, q0, q1, held: bool) -> int:
        """Samples for checking the straight edge ``q0-q1`` at the model's resolution."""

    def sample_configs(self, rng, count: int, held: bool, budget=None) -> np.ndarray:
        """Free configurations for the PRM* exploration of one subset; ``budget`` (a
        :class:`~rearrange.budget.Budget`) checked while drawing them."""
