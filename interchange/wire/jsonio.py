"""Strict JSON reading: line/column on syntax errors, no NaN/Infinity, no duplicate keys.

Python's ``json`` module accepts ``NaN``, ``Infinity`` and duplicate keys and turns ``1e999``
into ``inf``; none of those is JSON a simulation should trust, so each is refused here with the
file and the position (or JSON pointer) of the offence.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

from interchange.errors import DocumentError, InterchangeError, JsonSyntaxError, Violation

__all__ = ["read_toml_file", "parse_json", "read_json_file", "pointer_join", "iter_nonfinite",
           "MAX_NESTING", "MAX_DOCUMENT_BYTES", "check_file_size"]

#: Deepest nesting of arrays and objects accepted. The formats need 5 levels (a trajectory
#: sample's twist vector); 64 leaves room for vendor extensions and keeps every recursive walk
#: (validation, canonical form) far from Python's recursion limit.
MAX_NESTING = 64
#: Largest document or data file read (bytes). A 10 000-sample delivery trajectory is ~4 MB and
#: a conformance budgets file ~30 kB; 256 MiB refuses runaway or hostile files before they are
#: read into memory.
MAX_DOCUMENT_BYTES = 256 * 1024 * 1024


def check_file_size(path: Path, limit: int, what: str) -> int:
    """The file's size, or a refusal when it is larger than ``limit`` bytes (before reading)."""
    try:
        size = path.stat().st_size
    except OSError as exc:
        raise InterchangeError(f"{path}: cannot read {what}: {exc.strerror or exc}") from None
    if size > limit:
        raise InterchangeError(f"{path}: {size / 2**20:.1f} MiB is larger than the "
                               f"{limit / 2**20:.0f} MiB interchange reads as a {what}")
    return size


def _deeper_than(value: Any, limit: int) -> str | None:
    """The pointer of the first container nested deeper than ``limit`` (iterative), or None."""
    stack: list[tuple[Any, str, int]] = [(value, "", 1)]
    while stack:
        node, pointer, depth = stack.pop()
        if isinstance(node, (dict, list)):
            if depth > limit:
                return pointer
            items = node.items() if isinstance(node, dict) else enumerate(node)
            stack.extend((item, pointer_join(pointer, key), depth + 1) for key, item in items)
    return None


class _DuplicateKey(ValueError):
    pass


def _pairs_no_duplicates(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    result: dict[str, Any] = {}
    for key, value in pairs:
        if key in result:
            raise _DuplicateKey(key)
        result[key] = value
    return result


def _refuse_constant(name: str) -> Any:
    raise ValueError(f"{name} is not a JSON number")


def pointer_join(base: str, token: str | int) -> str:
    """Append one reference token to a JSON pointer (RFC 6901 escaping)."""
    text = str(token).replace("~", "~0").replace("/", "~1")
    return f"{base}/{text}"


def iter_nonfinite(value: Any, pointer: str = ""):
    """Yield the pointers of every non-finite float inside ``value``."""
    if isinstance(value, float) and not math.isfinite(value):
        yield pointer
    elif isinstance(value, dict):
        for key, item in value.items():
            yield from iter_nonfinite(item, pointer_join(pointer, key))
    elif isinstance(value, list):
        for index, item in enumerate(value):
            yield from iter_nonfinite(item, pointer_join(pointer, index))


def _position(text: str, index: int) -> tuple[int, int]:
    line = text.count("\n", 0, index) + 1
    column = index - (text.rfind("\n", 0, index) + 1) + 1
    return line, column


def parse_json(text: str, source: str = "<string>") -> Any:
    """Parse strict JSON; raise :class:`JsonSyntaxError` or :class:`DocumentError`."""
    try:
        value = json.loads(text, object_pairs_hook=_pairs_no_duplicates,
                           parse_constant=_refuse_constant)
    except json.JSONDecodeError as exc:
        raise JsonSyntaxError(source, exc.lineno, exc.colno, exc.msg) from None
    except RecursionError:
        raise JsonSyntaxError(source, 1, 1, f"arrays or objects nested deeper than "
                              f"{MAX_NESTING} levels") from None
    except _DuplicateKey as exc:
        key = exc.args[0]
        index = text.find(json.dumps(key))
        line, column = _position(text, max(index, 0))
        raise JsonSyntaxError(source, line, column, f"duplicate key {key!r}") from None
    except ValueError as exc:  # NaN / Infinity tokens
        token = str(exc).split(" ", 1)[0]
        index = text.find(token)
        line, column = _position(text, max(index, 0))
        raise JsonSyntaxError(source, line, column, str(exc)) from None
    deep = _deeper_than(value, MAX_NESTING)
    if deep is not None:
        raise DocumentError(source, [Violation(deep, f"arrays and objects may nest at most "
                                               f"{MAX_NESTING} levels deep", MAX_NESTING + 1)])
    bad = list(iter_nonfinite(value))
    if bad:
        raise DocumentError(source, [Violation(p, "number must be finite (overflows float64)",
                                               float("inf")) for p in bad])
    return value


def read_toml_file(path: str | Path, what: str = "file") -> dict[str, Any]:
    """Read a UTF-8 TOML file; errors name the file (and say what it was meant to be). TOML's
    ``nan`` and ``inf`` are refused, with their JSON pointers, as JSON's are: a budget of nan
    compares false with everything, so no check written as ``x > budget`` would ever fire."""
    import tomllib

    path = Path(path)
    check_file_size(path, MAX_DOCUMENT_BYTES, what)
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except OSError as exc:
        raise InterchangeError(f"{path}: cannot read {what}: {exc.strerror or exc}") from None
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise InterchangeError(f"{path}: malformed TOML: {exc}") from None
    except RecursionError:
        raise InterchangeError(f"{path}: malformed TOML: nested too deeply") from None
    bad = list(iter_nonfinite(data))
    if bad:
        raise DocumentError(str(path), [Violation(p or "/", "must be a finite number (nan and "
                                                  "inf are not values)", _at(data, p))
                                        for p in bad])
    return data


def _at(data: Any, pointer: str) -> Any:
    for token in pointer.split("/")[1:]:
        token = token.replace("~1", "/").replace("~0", "~")
        data = data[int(token)] if isinstance(data, list) else data[token]
    return data


def read_json_file(path: str | Path) -> Any:
    """Read and strictly parse a UTF-8 JSON file; errors name the file."""
    path = Path(path)
    check_file_size(path, MAX_DOCUMENT_BYTES, "document")
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise InterchangeError(f"{path}: cannot read file: {exc.strerror or exc}") from None
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        prefix = raw[: exc.start].decode("utf-8", "replace")
        raise JsonSyntaxError(str(path), *_position(prefix, len(prefix)),
                              f"file is not valid UTF-8 (byte {exc.start})") from None
    return parse_json(text, str(path))
