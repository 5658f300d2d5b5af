"""The ``interchange`` command: ``main(argv=None)`` dispatches to the command handlers.

User mistakes (bad documents, bad options) print a message and exit non-zero without a
traceback: 1 for a document or input problem, 2 for a usage problem, 130 on Ctrl-C.
"""

from __future__ import annotations

import sys
from typing import Sequence

from interchange.cli.parser import build_parser
from interchange.errors import InterchangeError, UsageError

__all__ = ["main", "build_parser"]


def main(argv: Sequence[str] | None = None) -> int:
    """Run the CLI; returns the exit status."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.handler(args))
    except UsageError as exc:
        print(f"interchange: error: {exc}", file=sys.stderr)
        return 2
    except InterchangeError as exc:
        print(f"interchange: error: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("interchange: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        return 1
