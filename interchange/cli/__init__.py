"""The ``interchange`` command: ``main(argv=None)`` dispatches to the command handlers.

User mistakes (bad documents, bad options) print a message and exit non-zero without a
traceback: 1 for a document or input problem (or a file the system will not let it read or
write), 2 for a usage problem, 130 on Ctrl-C.
"""

from __future__ import annotations

import sys
from collections.abc import Sequence

from interchange.cli.parser import build_parser
from interchange.errors import InterchangeError, UsageError

__all__ = ["main", "build_parser"]


#: Options whose values may begin with '-' (an axis such as -y, or -1,0,0), which argparse
#: would otherwise take for an option: ``--face-normal -y`` is read as ``--face-normal=-y``.
_SIGNED_VALUE_OPTIONS = ("--face-normal", "--up", "--hosel", "--tip-force-n", "--tip-torque-nm")


def _join_signed_values(argv: Sequence[str]) -> list[str]:
    out: list[str] = []
    args = list(argv)
    i = 0
    while i < len(args):
        if (args[i] in _SIGNED_VALUE_OPTIONS and i + 1 < len(args)
                and args[i + 1].startswith("-") and not args[i + 1].startswith("--")):
            out.append(f"{args[i]}={args[i + 1]}")
            i += 2
            continue
        out.append(args[i])
        i += 1
    return out


def main(argv: Sequence[str] | None = None) -> int:
    """Run the CLI; returns the exit status."""
    parser = build_parser()
    args = parser.parse_args(_join_signed_values(sys.argv[1:] if argv is None else argv))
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
    except OSError as exc:  # a file the command writes or reads that the system refuses
        where = f"{exc.filename}: " if exc.filename else ""
        print(f"interchange: error: {where}{exc.strerror or exc}", file=sys.stderr)
        return 1
