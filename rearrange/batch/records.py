"""The results file: one JSON record a line, appended as each instance finishes.

Each record is written with a single ``write`` on a file opened for appending, so a run
stopped at any moment (Ctrl-C, ``kill -9``) leaves whole lines only, and every line
already written stays; the file is also synced to disk at most once a second and when the
run ends, for a machine that goes down.  A line cut off by a machine crash is dropped when
the file is read back for ``--resume``.

The summary groups records by kind and status: count, median and maximum wall time.
"""
from __future__ import annotations

import csv
import io
import json
import os
import statistics
import time
from pathlib import Path

from rearrange.errors import InstanceError

#: statuses of a plan found (a checked plan)
SOLVED = ("solved", "optimal")


class RecordWriter:
    """Append records to a JSON Lines file, one whole line per ``write``."""

    def __init__(self, path, sync_every: float = 1.0):
        self.path = Path(path)
        if self.path.parent and not self.path.parent.exists():
            self.path.parent.mkdir(parents=True, exist_ok=True)
        self.fd: int | None = os.open(self.path, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o666)
        self.sync_every = sync_every
        self.synced = time.monotonic()

    def write(self, record: dict) -> None:
        fd = self.fd
        assert fd is not None, "a closed writer takes no records"
        line = (json.dumps(record, separators=(", ", ": ")) + "\n").encode()
        written = os.write(fd, line)
        while written < len(line):  # a short write (a full disk, a signal): finish it
            written += os.write(fd, line[written:])
        if time.monotonic() - self.synced >= self.sync_every:
            os.fsync(fd)
            self.synced = time.monotonic()

    def close(self) -> None:
        if self.fd is not None:
            os.fsync(self.fd)
            os.close(self.fd)
            self.fd = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def read_records(path, repair: bool = False) -> list[dict]:
    """The records of a results file.  A last line without its newline (a write cut off
    by a machine crash) is ignored, and with ``repair`` removed from the file so that
    appending goes on from a whole line; any other bad line is an :class:`InstanceError`."""
    path = Path(path)
    try:
        raw = path.read_bytes()
    except FileNotFoundError:
        raise InstanceError(str(path), None, "no such file") from None
    keep = raw if raw.endswith(b"\n") or not raw else raw[: raw.rfind(b"\n") + 1]
    if repair and len(keep) != len(raw):
        with open(path, "r+b") as fh:
            fh.truncate(len(keep))
    out = []
    for n, line in enumerate(keep.decode("utf-8").splitlines(), 1):
        if not line.strip():
            continue
        try:
            rec = json.loads(line)
        except json.JSONDecodeError as exc:
            raise InstanceError(str(path), f"line {n}", f"not a JSON record: {exc.msg}") from None
        if not isinstance(rec, dict) or "key" not in rec or "status" not in rec:
            raise InstanceError(str(path), f"line {n}", "not a batch record (no key/status)")
        out.append(rec)
    return out


def summary_rows(records) -> list[dict]:
    """Per kind and status: count, median and maximum wall time (seconds)."""
    groups: dict = {}
    for r in records:
        groups.setdefault((r.get("kind") or "-", r.get("status") or "-"), []).append(r)
    rows = []
    for (kind, status), rs in sorted(groups.items()):
        walls = [r["wall"] for r in rs if isinstance(r.get("wall"), (int, float))]
        rows.append({"kind": kind, "status": status, "count": len(rs),
                     "median_s": round(statistics.median(walls), 3) if walls else None,
                     "max_s": round(max(walls), 3) if walls else None})
    return rows


def summary_text(records) -> str:
    """The summary as an aligned text table, with the totals and the checker's verdicts."""
    rows = summary_rows(records)
    head = ("kind", "status", "count", "median s", "max s")
    body = [(r["kind"], r["status"], str(r["count"]), _num(r["median_s"]), _num(r["max_s"]))
            for r in rows]
    widths = [max(len(x) for x in col) for col in zip(head, *body)] if body else map(len, head)
    widths = list(widths)
    fmt = lambda cells: "  ".join(c.ljust(w) if i < 2 else c.rjust(w)  # noqa: E731
                                  for i, (c, w) in enumerate(zip(cells, widths))).rstrip()
    lines = [fmt(head)] + [fmt(b) for b in body]
    solved = [r for r in records if r.get("status") in SOLVED]
    valid = sum(r.get("check") == "valid" for r in solved)
    lines.append(f"{len(records)} instance(s), {len(solved)} solved, {valid} of the "
                 f"plans valid in the checker")
    bad = [r for r in solved if r.get("check") != "valid"]
    for r in bad[:10]:
        verdict = str(r.get("check"))
        word = "UNDECIDED" if verdict.startswith("undecided") else "INVALID"
        lines.append(f"  {word} {r['id']}: {verdict}")
    return "\n".join(lines) + "\n"


def summary_csv(records) -> str:
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=["kind", "status", "count", "median_s", "max_s"],
                       lineterminator="\n")
    w.writeheader()
    w.writerows(summary_rows(records))
    return buf.getvalue()


def _num(x) -> str:
    return "-" if x is None else f"{x:.3f}"


def latest_by_key(records) -> dict[str, dict]:
    """Each key's last record (a resumed run that retried a task wrote it again)."""
    return {r["key"]: r for r in records}
