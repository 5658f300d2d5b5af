"""Canonical JSON: the same value always serialises to the same bytes, in any process.

Rules (documented in docs/wire-formats.md):

* keys in the order the typed model emits them (the wire format's field order), never sorted
  by the encoder and never dependent on hash seeds;
* numbers in the shortest form that round-trips (ECMAScript / RFC 8785 number formatting:
  integral values without a fraction, exponents only below 1e-6 or from 1e21 up);
  NaN and ±Infinity are refused;
* two-space indentation, arrays of scalars on one line, UTF-8 without escaping non-ASCII,
  ``\\n`` line ends and one final newline.
"""

from __future__ import annotations

import json
import math
from decimal import Decimal
from typing import Any

__all__ = ["dumps", "dump_bytes", "format_number"]


def format_number(value: float | int) -> str:
    """Shortest round-trip text of a finite number in ECMAScript (RFC 8785) style."""
    if isinstance(value, bool):
        raise TypeError("booleans are not numbers here")
    if isinstance(value, int):
        return str(value)
    if not math.isfinite(value):
        raise ValueError(f"non-finite number {value!r} cannot be written as JSON")
    if value == 0.0:
        return "0"
    sign, digits, exponent = Decimal(repr(value)).as_tuple()
    digits_text = "".join(map(str, digits)).rstrip("0") or "0"
    trailing = len(digits) - len(digits_text)
    exponent += trailing  # value = digits_text * 10**exponent
    n = len(digits_text) + exponent  # position of the decimal point, ECMAScript's "n"
    k = len(digits_text)
    if k <= n <= 21:
        text = digits_text + "0" * (n - k)
    elif 0 < n <= 21:
        text = digits_text[:n] + "." + digits_text[n:]
    elif -6 < n <= 0:
        text = "0." + "0" * (-n) + digits_text
    else:
        e = n - 1
        mantissa = digits_text[0] + ("." + digits_text[1:] if k > 1 else "")
        text = f"{mantissa}e{'+' if e >= 0 else '-'}{abs(e)}"
    return ("-" if sign else "") + text


def _is_scalar(value: Any) -> bool:
    return value is None or isinstance(value, (bool, int, float, str))


def _encode(value: Any, indent: int, out: list[str]) -> None:
    if value is None:
        out.append("null")
    elif value is True:
        out.append("true")
    elif value is False:
        out.append("false")
    elif isinstance(value, (int, float)):
        out.append(format_number(value))
    elif isinstance(value, str):
        out.append(json.dumps(value, ensure_ascii=False))
    elif isinstance(value, dict):
        if not value:
            out.append("{}")
            return
        pad = "  " * (indent + 1)
        out.append("{\n")
        for i, (key, item) in enumerate(value.items()):
            if not isinstance(key, str):
                raise TypeError(f"JSON object keys must be strings, got {key!r}")
            out.append(f"{pad}{json.dumps(key, ensure_ascii=False)}: ")
            _encode(item, indent + 1, out)
            out.append(",\n" if i < len(value) - 1 else "\n")
        out.append("  " * indent + "}")
    elif isinstance(value, (list, tuple)):
        if not value:
            out.append("[]")
        elif all(_is_scalar(v) for v in value):
            parts: list[str] = []
            for v in value:
                _encode(v, indent, parts)
                parts.append(", ")
            out.append("[" + "".join(parts[:-1]) + "]")
        else:
            pad = "  " * (indent + 1)
            out.append("[\n")
            for i, item in enumerate(value):
                out.append(pad)
                _encode(item, indent + 1, out)
                out.append(",\n" if i < len(value) - 1 else "\n")
            out.append("  " * indent + "]")
    else:
        raise TypeError(f"cannot encode {type(value).__name__} as JSON")


def dumps(value: Any) -> str:
    """Canonical JSON text of ``value`` (dicts, lists/tuples, str, int, float, bool, None)."""
    out: list[str] = []
    _encode(value, 0, out)
    out.append("\n")
    return "".join(out)


def dump_bytes(value: Any) -> bytes:
    """Canonical JSON as UTF-8 bytes."""
    return dumps(value).encode("utf-8")
