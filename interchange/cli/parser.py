"""The argument parser of the ``interchange`` command (built separately from ``main``)."""

from __future__ import annotations

import argparse

from interchange._version import __version__
from interchange.cli import commands

__all__ = ["build_parser"]


def _add_format(p: argparse.ArgumentParser) -> None:
    p.add_argument("--format", choices=("text", "json"), default="text",
                   help="output format (default: text)")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="interchange",
        description="Golf club fitting simulation across physics engines: wire formats, "
                    "validation and physical-consistency lint.")
    parser.add_argument("-V", "--version", action="version", version=f"interchange {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    p = sub.add_parser("validate", help="validate documents and lint their physics",
                       description="Validate each FILE against its wire format (schema and "
                                   "cross-field rules) and report physical-consistency "
                                   "findings. Exit 0 when every file is valid (warnings "
                                   "allowed), 1 when any has errors.")
    p.add_argument("files", nargs="+", metavar="FILE")
    _add_format(p)
    p.set_defaults(handler=commands.cmd_validate)

    p = sub.add_parser("canonicalize", help="write a document's canonical form",
                       description="Validate IN and write its canonical JSON (same document, "
                                   "same bytes) to OUT atomically, or to standard output.")
    p.add_argument("input", metavar="IN")
    p.add_argument("-o", "--output", metavar="OUT")
    p.set_defaults(handler=commands.cmd_canonicalize)

    p = sub.add_parser("schema", help="print a wire format's JSON Schema",
                       description="Print the JSON Schema of NAME: a wire version "
                                   "(golf-club/fitting-document/v1) or short name "
                                   "(fitting-document). 'list' lists them.")
    p.add_argument("name", metavar="NAME")
    p.set_defaults(handler=commands.cmd_schema)

    p = sub.add_parser("examples", help="list or copy the bundled example documents")
    p.add_argument("--copy", metavar="DIR", help="copy the examples into DIR (created if needed)")
    p.add_argument("--force", action="store_true", help="overwrite files that exist in DIR")
    _add_format(p)
    p.set_defaults(handler=commands.cmd_examples)

    p = sub.add_parser("version", help="print versions of interchange and its dependencies")
    _add_format(p)
    p.set_defaults(handler=commands.cmd_version)
    return parser
