"""A small progress bar on stderr, shown only on a terminal (and never with ``quiet``)."""
from __future__ import annotations

import sys
import time


class Progress:
    def __init__(self, total: int, label: str = "", quiet: bool = False, stream=None):
        self.total, self.label, self.done = max(1, total), label, 0
        self.stream = stream or sys.stderr
        self.enabled = not quiet and hasattr(self.stream, "isatty") and self.stream.isatty()
        self.t0 = time.perf_counter()

    def update(self, n: int = 1, detail: str = "") -> None:
        """Advance by ``n``; ``detail`` is shown after the count (e.g. a rate, an ETA)."""
        self.done += n
        if self.enabled:
            frac = min(1.0, self.done / self.total)
            bar = "#" * int(30 * frac)
            el = time.perf_counter() - self.t0
            self.stream.write(f"\r{self.label} [{bar:<30}] {self.done}/{self.total} {el:6.1f}s"
                              + (f" {detail}\x1b[K" if detail else ""))
            self.stream.flush()

    def close(self) -> None:
        if self.enabled:
            self.stream.write("\n")
            self.stream.flush()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
