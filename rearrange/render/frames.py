"""The frames an animation shows: every state of a short plan, an even selection of a long
one.  Every animation writer holds its frames until the file is written, so their number,
not the plan's length, must bound the memory a drawing takes (a valid multirobot plan may
hold a million transit points)."""
from __future__ import annotations

from typing import Sequence, TypeVar

T = TypeVar("T")

#: Frames an animation shows at the most, unless its writer is told otherwise.
MAX_FRAMES = 240


def frame_indices(n: int, max_frames: int = MAX_FRAMES) -> list[int]:
    """Indices of the frames to show out of ``n``: all of them, or ``max_frames`` spread
    evenly, keeping the first and the last.

    >>> frame_indices(5, 3)
    [0, 2, 4]
    """
    if n <= max_frames:
        return list(range(n))
    k = max(2, max_frames)
    return sorted({round(j * (n - 1) / (k - 1)) for j in range(k)})


def thin(items: Sequence[T], max_frames: int = MAX_FRAMES) -> list[T]:
    """The items :func:`frame_indices` keeps."""
    return [items[i] for i in frame_indices(len(items), max_frames)]
