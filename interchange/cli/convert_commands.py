"""Handler of ``interchange convert``: parse, call :func:`interchange.convert.convert`, format
(docs/trajectories.md, "Conversion")."""

from __future__ import annotations

import argparse
import sys

from interchange.cli.options import check_output_path
from interchange.convert import convert
from interchange.wire import canonical_json

__all__ = ["cmd_convert"]


def cmd_convert(args: argparse.Namespace) -> int:
    check_output_path(args.output)
    result = convert(args.input, args.output, args.source_format, args.target_format, args.run)
    if args.format == "json":
        sys.stdout.write(canonical_json.dumps(result.to_json()))
        return 0
    verdict = "lossy" if result.lossy else "lossless"
    print(f"{result.input} ({result.source_format}) -> {result.output} ({result.target_format}): "
          f"{result.samples} samples, {verdict}")
    for item in result.lost:
        print(f"interchange: warning: lossy conversion: not carried: {item}", file=sys.stderr)
    for item in result.notes:
        print(f"  note: {item}")
    return 0
