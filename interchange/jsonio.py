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

__all__ = ["read_toml_file", "parse_json", "read_json_file", "pointer_join", "iter_nonfinite"]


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
    bad = list(iter_nonfinite(value))
    if bad:
        raise DocumentError(source, [Violation(p, "number must be finite (overflows float64)",
                                               float("inf")) for p in bad])
    return value


def read_toml_file(path: str | Path, what: str = "file") -> dict[str, Any]:
    """Read a UTF-8 TOML file; errors name the file (and say what it was meant to be)."""
    import tomllib

    path = Path(path)
    try:
        return tomllib.loads(path.read_text(encoding="utf-8"))
    except OSError as exc:
        raise InterchangeError(f"{path}: cannot read {what}: {exc.strerror or exc}") from None
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise InterchangeError(f"{path}: malformed TOML: {exc}") from None


def read_json_file(path: str | Path) -> Any:
    """Read and strictly parse a UTF-8 JSON file; errors name the file."""
    path = Path(path)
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
