"""What a batch runs: one :class:`Task` per instance, and the expansion of the inputs.

A task names its instance by a file (with a level number for a Sokoban ``.xsb``
collection) or carries the instance's JSON dict itself (the benchmarks generate their
problems in memory), together with the method, the budget, the seed and the solve
options.  Its :attr:`Task.key` identifies "this instance solved this way", which is what
``--resume`` matches records against.
"""
from __future__ import annotations

import hashlib
import json
import os
from dataclasses import dataclass, field
from pathlib import Path

from rearrange.errors import InstanceError

#: file endings a directory is searched for: JSON instance files and Sokoban collections
INSTANCE_SUFFIXES = (".json", ".xsb")


@dataclass(frozen=True)
class Task:
    """One instance to solve.

    ``id``: the name records carry (a path as given, ``path#level`` for a level of a
    collection, or any name for an in-memory instance); ``file`` and ``level`` (1-based)
    locate it on disk; ``data`` is the instance dict when it is not read from a file.
    """

    id: str
    file: str | None = None
    level: int | None = None
    data: dict | None = None
    method: str | None = None
    time_limit: float | None = None
    seed: int = 0
    options: dict = field(default_factory=dict)
    memory_limit_mb: float | None = None

    @property
    def key(self) -> str:
        """A digest of everything that decides the record (instance id, method, budget,
        seed, options and memory limit): equal keys, same work."""
        what = {"id": self.id, "method": self.method, "time_limit": self.time_limit,
                "seed": self.seed, "options": self.options,
                "memory_limit_mb": self.memory_limit_mb}
        if self.data is not None:
            what["data"] = self.data
        text = json.dumps(what, sort_keys=True, default=str)
        return hashlib.sha256(text.encode()).hexdigest()[:16]

    def payload(self) -> dict:
        """The plain dict a worker receives (picklable, no package objects)."""
        return {"id": self.id, "file": self.file, "level": self.level, "data": self.data,
                "method": self.method, "time_limit": self.time_limit, "seed": self.seed,
                "options": dict(self.options), "memory_limit_mb": self.memory_limit_mb,
                "key": self.key}

    def with_(self, **changes) -> "Task":
        from dataclasses import replace

        return replace(self, **changes)


def expand_inputs(inputs, *, recursive: bool = False) -> list[tuple[str, str | None, int | None]]:
    """``[(id, file, level), ...]`` for the command line's inputs, in order: a file as is,
    a directory as its instance files (``.json``, ``.xsb``; sorted by path; into
    subdirectories with ``recursive``), a ``.xsb`` collection as one entry per level.

    A path that does not exist raises :class:`InstanceError`; a collection that cannot be
    read gives one entry that will fail as a record (the batch goes on).
    """
    out = []
    for raw in inputs:
        path = Path(raw)
        if path.is_dir():
            files = _instance_files(path, recursive)
        elif path.exists():
            files = [path]
        else:
            raise InstanceError(str(raw), None, "no such file or directory")
        for f in files:
            out.extend(_expand_file(str(f)))
    return out


def _instance_files(folder: Path, recursive: bool) -> list[Path]:
    if recursive:
        found = []
        for root, dirs, names in os.walk(folder):
            dirs[:] = sorted(d for d in dirs if not d.startswith("."))
            found += [Path(root) / n for n in names if n.endswith(INSTANCE_SUFFIXES)
                      and not n.startswith(".")]
    else:
        found = [p for p in folder.iterdir() if p.is_file()
                 and p.name.endswith(INSTANCE_SUFFIXES) and not p.name.startswith(".")]
    return sorted(found, key=lambda p: p.as_posix())


def _expand_file(file: str) -> list[tuple[str, str | None, int | None]]:
    if not file.endswith(".xsb"):
        return [(file, file, None)]
    from rearrange.io.xsb import read_levels

    try:
        levels = read_levels(file)
    except InstanceError:
        return [(file, file, None)]  # the worker reports the same error as a record
    if not levels:
        return [(file, file, None)]
    return [(f"{file}#{k}", file, k) for k in range(1, len(levels) + 1)]


def tasks_for(inputs, *, recursive: bool = False, method: str | None = None,
              time_limit: float | None = None, seed: int = 0, options: dict | None = None,
              memory_limit_mb: float | None = None) -> list[Task]:
    """One task per expanded input, all solved the same way."""
    return [Task(id=i, file=f, level=lv, method=method, time_limit=time_limit, seed=seed,
                 options=dict(options or {}), memory_limit_mb=memory_limit_mb)
            for i, f, lv in expand_inputs(inputs, recursive=recursive)]


def check_unique(tasks: list[Task]) -> None:
    """Two tasks with one key would share a record: a caller's mistake, said early."""
    seen: dict = {}
    for t in tasks:
        if t.key in seen:
            raise InstanceError(t.id, None, f"given twice (also as {seen[t.key]!r}) with the "
                                "same method and options")
        seen[t.key] = t.id


def plan_file_name(task_id: str) -> str:
    """A file name for a task's plan inside ``--plans DIR``: the id's path with
    separators and ``#`` made safe, and a short digest so distinct ids never collide."""
    stem = task_id.replace("\\", "/").strip("./")
    for suffix in (".json", ".xsb"):
        stem = stem.replace(suffix + "#", "_level").removesuffix(suffix)
    safe = "".join(ch if ch.isalnum() or ch in "-_." else "_" for ch in stem)[-80:]
    digest = hashlib.sha256(task_id.encode()).hexdigest()[:8]
    return f"{safe}.{digest}.plan.json"
