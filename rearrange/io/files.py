"""Reading JSON that cannot hurt, and writing files atomically (nothing half-way).

:func:`read_json` turns every way a file can be malformed into one
:class:`~rearrange.errors.InstanceError` naming the file and the line and column, or the
field (a JSON path): bad UTF-8, invalid JSON, nesting deeper than :data:`MAX_DEPTH`
(Python's parser would die with ``RecursionError``), integers longer than Python's
conversion limit (``ValueError``), files larger than :data:`MAX_FILE_BYTES`, ``NaN`` and
``Infinity`` (Python's parser accepts them, and so does ``1e400``, which it reads as
infinity), and lone UTF-16 surrogates (``"\\ud800"``: valid JSON, but no UTF-8 can hold
it, so printing or drawing it fails later).  The limits are documented in
``docs/input_limits.md``.

Writers go through a unique temporary file beside the target and ``os.replace``: a reader
never sees half a file, two writers to one target do not collide, and a symlink planted
beside the target is never followed (``mkstemp`` creates its file with ``O_EXCL``).
"""
from __future__ import annotations

import json
import math
import os
import re
import tempfile
from pathlib import Path
from types import TracebackType
from typing import Any, Callable, Collection, Iterable, Optional, Union

from rearrange.errors import InstanceError

#: A file name as the caller has it.
StrPath = Union[str, "os.PathLike[str]"]
#: What an input problem is raised as: ``error(source, where, problem)`` (an error class).
ErrorFactory = Callable[[Optional[str], Optional[str], str], Exception]

#: Largest file read (bytes): plan files of long pebble trajectories are a few MB.
MAX_FILE_BYTES = 64 * 1024 * 1024
#: Deepest nesting of arrays and objects; every format in this package needs at most 6.
MAX_DEPTH = 32


def read_json(path: StrPath, error: ErrorFactory = InstanceError) -> Any:
    """Parse a JSON file; every problem is one ``error(file, place, problem)``."""
    path = Path(path)
    source = str(path)
    try:
        if path.is_dir():
            raise error(source, None, "is a directory, not a file")
        size = path.stat().st_size
        if size > MAX_FILE_BYTES:
            raise error(source, None, f"file of {size} bytes is larger than the limit of "
                                      f"{MAX_FILE_BYTES} bytes")
        raw = path.read_bytes()
    except FileNotFoundError:
        raise error(source, None, "no such file") from None
    except OSError as exc:
        raise error(source, None, f"cannot read: {exc.strerror or exc}") from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        line, col = _line_col(raw[:exc.start].decode("utf-8", "replace"), None)
        raise error(source, f"line {line} column {col}", "not UTF-8 text") from None
    return parse_json_text(text, source, error)


def parse_json_text(text: str, source: str | None = None,
                    error: ErrorFactory = InstanceError) -> Any:
    """:func:`read_json` on a string already read."""
    try:
        data = json.loads(text)  # NaN, Infinity and 1e400 parse; refused below by field
    except json.JSONDecodeError as exc:
        raise error(source, f"line {exc.lineno} column {exc.colno}",
                    f"invalid JSON: {exc.msg}") from None
    except RecursionError:  # Python's parser recurses once per level
        at = _too_deep(text)
        where = None if at is None else "line {} column {}".format(*_line_col(text, at))
        raise error(source, where, f"nesting deeper than {MAX_DEPTH} levels") from None
    except ValueError as exc:  # Python's limit on the digits of an integer
        where = _find(text, r"\d{4000,}")
        raise error(source, where, f"number too long: {str(exc).split(':')[0]}") from None
    problem = first_bad_value(data)
    if problem is not None:
        raise error(source, problem[0], problem[1])
    return data


def _line_col(text: str, pos: int | None) -> tuple[int, int]:
    pos = len(text) if pos is None else pos
    line = text.count("\n", 0, pos) + 1
    return line, pos - (text.rfind("\n", 0, pos) + 1) + 1


def _find(text: str, pattern: str) -> str | None:
    m = re.search(pattern, text)
    if m is None:
        return None
    line, col = _line_col(text, m.start())
    return f"line {line} column {col}"


_BRACKETS = re.compile(r'"(?:[^"\\]|\\.)*"|[\[\]{}]')


def _too_deep(text: str) -> int | None:
    """The offset where nesting first exceeds :data:`MAX_DEPTH`, or ``None``.  Strings are
    skipped whole by the regular expression, so brackets inside them do not count."""
    depth = 0
    for m in _BRACKETS.finditer(text):
        ch = m.group()
        if ch in "[{":
            depth += 1
            if depth > MAX_DEPTH:
                return m.start()
        elif ch in "]}":
            depth -= 1
    return None


def pointer(path: Iterable[str | int]) -> str:
    """A JSON path as the package writes it: ``('object', 'start', 1)`` ->
    ``field 'object.start[1]'`` (``top level`` for the empty path).

    >>> pointer(["steps", 2, "path", 0])
    "field 'steps[2].path[0]'"
    """
    out = ""
    for p in path:
        if isinstance(p, int):
            out += f"[{p}]"
        else:
            key = printable(str(p), 40)
            out += f".{key}" if out else key
    return f"field {out!r}" if out else "top level"


def printable(text: str, limit: int = 60) -> str:
    """``text`` safe to print on one line: escapes for control characters and lone
    surrogates, cut to ``limit`` characters."""
    text = text.encode("utf-8", "backslashreplace").decode("utf-8")
    text = "".join(ch if ch.isprintable() else ascii(ch)[1:-1] for ch in text)
    return text if len(text) <= limit else text[:limit - 3] + "..."


def first_bad_value(data: Any) -> tuple[str, str] | None:
    """``(place, problem)`` for the first non-finite number or string that is not valid
    Unicode (a lone surrogate) anywhere in ``data``, or ``None``.  Iterative, so that any
    depth is safe; a Python dict handed to :func:`rearrange.check` gets the same test as
    a file."""
    stack: list[tuple[tuple[str | int, ...], Any]] = [((), data)]
    while stack:
        path, v = stack.pop()
        if isinstance(v, float):
            if not math.isfinite(v):
                return pointer(path), f"{v!r} is not a finite number"
        elif isinstance(v, str):
            if not _valid_unicode(v):
                return pointer(path), "text holds a lone UTF-16 surrogate (not Unicode)"
        elif isinstance(v, dict):
            if len(path) > MAX_DEPTH:
                return pointer(path), f"nesting deeper than {MAX_DEPTH} levels"
            for k, x in v.items():
                if not isinstance(k, str) or not _valid_unicode(k):
                    return pointer(path), "a field name holds a lone UTF-16 surrogate"
                stack.append((path + (k,), x))
            stack[len(stack) - len(v):] = stack[len(stack) - len(v):][::-1]  # first on top
        elif isinstance(v, (list, tuple)):
            if len(path) > MAX_DEPTH:
                return pointer(path), f"nesting deeper than {MAX_DEPTH} levels"
            stack.extend((path + (i,), v[i]) for i in range(len(v) - 1, -1, -1))
    return None


def _valid_unicode(s: str) -> bool:
    try:
        s.encode("utf-8")
    except UnicodeEncodeError:
        return False
    return True


# ------------------------------------------------------------------------------ writing

def check_output_path(path: StrPath, suffixes: Collection[str] | None = None,
                      what: str = "output") -> Path:
    """Refuse, before any work, an output path that cannot be written: a directory, a
    file under a path that is a file, an unwritable folder, or (``suffixes`` given) an
    unknown suffix.  One :class:`InstanceError` naming the path."""
    path = Path(path)
    source = str(path)
    if suffixes is not None and path.suffix.lower() not in suffixes:
        raise InstanceError(source, None, f"unknown {what} type "
                            f"{path.suffix.lower() or '(no suffix)'!r} "
                            f"(known: {', '.join(suffixes)})")
    if str(path).endswith(os.sep) or path.is_dir():
        raise InstanceError(source, None, f"is a directory; the {what} must be a file name")
    parent = path.parent
    while not parent.exists():
        if parent.parent == parent:
            break
        parent = parent.parent
    if parent.exists() and not parent.is_dir():
        raise InstanceError(source, None, f"{parent} is a file, not a directory")
    if parent.exists() and not os.access(parent, os.W_OK | os.X_OK):
        raise InstanceError(source, None, f"cannot write in {parent}")
    if path.is_symlink() or (path.exists() and not path.is_file()):
        raise InstanceError(source, None, "exists and is not a regular file")
    return path


def _mkparent(path: Path) -> None:
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
    except (FileExistsError, NotADirectoryError):
        raise InstanceError(str(path), None, "a parent of this path is a file") from None
    except OSError as exc:
        raise InstanceError(str(path), None, f"cannot create its folder: "
                                             f"{exc.strerror or exc}") from None


def _umask_mode(tmp: str) -> None:
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(tmp, 0o666 & ~umask)  # mkstemp makes 0600; give the usual file mode


def write_text_atomic(path: StrPath, text: str) -> None:
    """Write to a unique temporary file beside ``path`` and rename it into place."""
    path = Path(path)
    if path.is_dir():
        raise InstanceError(str(path), None, "is a directory; expected a file name")
    _mkparent(path)
    fd, tmp = tempfile.mkstemp(dir=str(path.parent), prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            fh.write(text)
        _umask_mode(tmp)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def write_json_atomic(path: StrPath, data: Any) -> None:
    write_text_atomic(path, json.dumps(data, indent=2, allow_nan=False) + "\n")


def atomic_output(path: StrPath) -> _AtomicPath:
    """A unique temporary path beside ``path`` for writers that want a file name
    (images, animations), used as a context manager: on success the file is renamed
    into place, on an exception it is removed.  The name keeps ``path``'s suffix, since
    writers pick the format by it."""
    return _AtomicPath(Path(path))


class _AtomicPath:
    def __init__(self, path: Path) -> None:
        self.path = path
        if path.is_dir():
            raise InstanceError(str(path), None, "is a directory; expected a file name")
        _mkparent(path)
        fd, tmp = tempfile.mkstemp(dir=str(path.parent), prefix=f".{path.stem}.",
                                   suffix=f".tmp{path.suffix}")
        os.close(fd)  # the writer opens it by name; O_EXCL made it ours, not a symlink's
        self.tmp = Path(tmp)

    def commit(self) -> None:
        _umask_mode(str(self.tmp))
        os.replace(self.tmp, self.path)

    def discard(self) -> None:
        if self.tmp.exists():
            self.tmp.unlink()

    def __enter__(self) -> Path:
        return self.tmp

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        if exc_type is None and self.tmp.exists() and self.tmp.stat().st_size > 0:
            self.commit()
        else:
            self.discard()



def check_top_level(data: dict, source: str | None, kind: str, known: Iterable[str],
                    required: Iterable[str]) -> None:
    """The top level of an instance dict: its ``kind``, no unknown field, the required
    ones present (what the schema says, for callers that parse a dict directly)."""
    if data.get("kind") != kind:
        raise InstanceError(source, "field 'kind'", f"expected {kind!r}")
    extra = sorted(set(data) - set(known))
    if extra:
        raise InstanceError(source, f"field {extra[0]!r}", "unknown field")
    for f in required:
        if f not in data:
            raise InstanceError(source, "top level", f"missing field {f!r}")
