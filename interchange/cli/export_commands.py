"""Handler of ``interchange export``: parse, call :mod:`interchange.export`, format
(docs/export.md)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from interchange.cli.options import check_output_path
from interchange.export.formats import format_for, write_model
from interchange.export.source import export_source
from interchange.wire import canonical_json

__all__ = ["cmd_export"]


def cmd_export(args: argparse.Namespace) -> int:
    from interchange.swing.api import load_fitting_document, load_player

    fmt = format_for(args.output, args.to)
    check_output_path(args.output)
    rig = args.rig or ("swing" if args.player else "cantilever")
    doc = load_fitting_document(args.document)
    player = load_player(args.player) if args.player else None
    source = export_source(doc, args.document, rig, args.segments, player, args.player,
                           args.head_mesh, f"{Path(args.output).stem}_meshes")
    summary = write_model(source, fmt, args.output)
    if args.format == "json":
        sys.stdout.write(canonical_json.dumps(summary))
        return 0
    model, *others = summary["files"]
    print(f"{fmt.name}: {model} ({summary['bodies']} bodies, {summary['coordinates']} "
          f"coordinates, {summary['total_mass_kg']:.6g} kg, rig {rig}, "
          f"{summary['segments']} segments)")
    for path in others:
        print(f"  {'sidecar' if path.endswith('.json') else 'mesh'}: {path}")
    for note in fmt.not_held:
        print(f"interchange: note: {note}", file=sys.stderr)
    return 0
