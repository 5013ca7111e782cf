"""Reading JSON with line/column errors, and writing files atomically (nothing half-way)."""
from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path
from types import TracebackType
from typing import Any, Union

from rearrange.errors import InstanceError

#: A file name as the caller has it.
StrPath = Union[str, "os.PathLike[str]"]


def read_json(path: StrPath) -> Any:
    """Parse a JSON file; a syntax error names the file, the line and the column."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InstanceError(str(path), None, "no such file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise InstanceError(str(path), None, f"cannot read: {exc}") from None
    try:
        return json.loads(text)
    except json.JSONDecodeError as exc:
        raise InstanceError(str(path), f"line {exc.lineno} column {exc.colno}",
                            f"invalid JSON: {exc.msg}") from None


def write_text_atomic(path: StrPath, text: str) -> None:
    """Write to a temporary file beside ``path`` and rename it into place."""
    path = Path(path)
    if path.parent and not path.parent.exists():
        path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=str(path.parent), prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            fh.write(text)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)  # mkstemp makes 0600; give the usual file mode
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def write_json_atomic(path: StrPath, data: Any) -> None:
    write_text_atomic(path, json.dumps(data, indent=2) + "\n")


def atomic_output(path: StrPath) -> _AtomicPath:
    """A temporary path beside ``path`` for writers that want a file name (images,
    animations); call ``commit()`` to move it into place, ``discard()`` otherwise."""
    return _AtomicPath(Path(path))


class _AtomicPath:
    def __init__(self, path: Path) -> None:
        self.path = path
        path.parent.mkdir(parents=True, exist_ok=True)
        self.tmp = path.with_name(f".{path.stem}.tmp{path.suffix}")

    def commit(self) -> None:
        os.replace(self.tmp, self.path)

    def discard(self) -> None:
        if self.tmp.exists():
            self.tmp.unlink()

    def __enter__(self) -> Path:
        return self.tmp

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        if exc_type is None and self.tmp.exists():
            self.commit()
        else:
            self.discard()


def check_output_path(path: StrPath) -> None:
    """Refuse, before any work is done, an output path that cannot be written: a
    directory, or a path under an existing file."""
    p = Path(path)
    if p.is_dir():
        raise InstanceError(str(p), None, "output path is a directory")
    for parent in p.parents:
        if parent.exists():
            if not parent.is_dir():
                raise InstanceError(str(p), None, f"cannot write under {parent}: not a "
                                    "directory")
            if not os.access(parent, os.W_OK):
                raise InstanceError(str(p), None, f"cannot write in {parent}")
            break
