"""Handler of ``interchange export``: parse, call :mod:`interchange.export`, format
(docs/export.md)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from interchange.atomic_io import atomic_write_bytes
from interchange.cli.options import check_output_path
from interchange.export.formats import format_for, model_files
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
    files = model_files(source, fmt, args.output)
    for path, data in files[1:]:  # the meshes and the sidecar first, the model file last
        path.parent.mkdir(exist_ok=True)
        atomic_write_bytes(path, data)
    atomic_write_bytes(files[0][0], files[0][1])
    tree = source.tree
    summary = {"format": fmt.name, "rig": rig, "segments": source.segments,
               "files": [str(path) for path, _ in files], "bodies": len(tree.bodies),
               "coordinates": tree.coordinate_count, "total_mass_kg": tree.total_mass_kg,
               "provenance": source.provenance, "not_held": list(fmt.not_held)}
    if args.format == "json":
        sys.stdout.write(canonical_json.dumps(summary))
        return 0
    print(f"{fmt.name}: {files[0][0]} ({len(tree.bodies)} bodies, {tree.coordinate_count} "
          f"coordinates, {tree.total_mass_kg * 1e3:.3f} g, rig {rig}, {source.segments} "
          "segments)")
    for path, _ in files[1:]:
        print(f"  {'sidecar' if path.suffix == '.json' else 'mesh'}: {path}")
    for note in fmt.not_held:
        print(f"interchange: note: {note}", file=sys.stderr)
    return 0
