"""Handlers of ``interchange inertia`` (mesh or manifest → mass properties) and ``driver-head``."""

from __future__ import annotations

import argparse
import sys
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

from interchange import wire
from interchange.cli.options import parse_xyz
from interchange.errors import UsageError
from interchange.head.assembly import HeadResult, evaluate, head_rotation_from_mesh
from interchange.head.document import head_fields, update_document
from interchange.head.driver import DriverHeadParams, write_driver_head
from interchange.head.manifest import (
    LENGTH_UNITS,
    HeadFrameSpec,
    Manifest,
    axes_from_option,
    load_manifest,
    single_mesh_manifest,
)
from interchange.head.materials import MATERIALS, check_density, check_head_mass
from interchange.head.mesh_io import MESH_SUFFIXES
from interchange.wire import canonical_json
from interchange.wire.models.fitting_document import FittingDocument

__all__ = ["cmd_inertia", "cmd_driver_head", "result_to_json"]

MANIFEST_SUFFIXES = (".json", ".toml")



def _cli_frame(args: argparse.Namespace, metres: float) -> dict[str, Any]:
    """Frame settings given on the command line, in SI."""
    given: dict[str, Any] = {}
    try:
        if args.face_normal is not None:
            given["face_normal"] = axes_from_option(args.face_normal, "--face-normal")
        if args.up is not None:
            given["up"] = axes_from_option(args.up, "--up")
    except ValueError as exc:
        raise UsageError(str(exc)) from None
    if args.hosel is not None:
        given["hosel_point_m"] = parse_xyz(args.hosel, "--hosel") * metres
    if args.hand is not None:
        given["hand"] = args.hand
    return given


_FRAME_KEYS = {"face_normal": "face_normal", "up": "up", "hosel_point_m": "hosel_point",
               "hand": "hand"}


def _merge_frame(manifest: Manifest, given: dict[str, Any]) -> Manifest:
    frame = manifest.frame
    for key, value in given.items():
        if _FRAME_KEYS[key] in manifest.declared:
            current = getattr(frame, key)
            same = (current == value) if isinstance(value, str) else np.allclose(current, value)
            if not same:
                raise UsageError(f"{manifest.source}: the manifest states {_FRAME_KEYS[key]}; "
                                 f"the command line gives another (drop one)")
        frame = replace(frame, **{key: value})
    if "face_normal" in given or "up" in given:
        if abs(float(frame.face_normal @ frame.up)) > 1e-6:
            raise UsageError("--face-normal and --up must be perpendicular")
    return replace(manifest, frame=frame, declared=manifest.declared
                   | {_FRAME_KEYS[k] for k in given})


def _manifest_from_args(args: argparse.Namespace) -> Manifest:
    path = Path(args.input)
    suffix = path.suffix.lower()
    if suffix in MANIFEST_SUFFIXES:
        if args.density is not None or args.material is not None:
            raise UsageError("--density/--material apply to a single mesh; a manifest gives "
                             "each part's material")
        manifest = load_manifest(path)
        if args.units is not None and args.units != manifest.units:
            raise UsageError(f"{path}: the manifest states units {manifest.units!r}; "
                             f"--units {args.units} disagrees")
    elif suffix in MESH_SUFFIXES:
        if args.units is None:
            raise UsageError(f"{path}: mesh files carry no length unit; state it with "
                             "--units mm|m|in")
        if args.density is not None and args.material is not None:
            raise UsageError("give --density or --material, not both")
        density = args.density
        if args.material is not None:
            density = MATERIALS[args.material].density_kg_m3
        if density is None and args.target_mass_g is None:
            raise UsageError("give the density (--density KG_M3 or --material NAME), or "
                             "--target-mass-g to solve for it")
        if density is not None and args.target_mass_g is not None:
            raise UsageError("--target-mass-g solves for the density; drop --density/--material")
        problem = check_density(density, "--density") if density is not None else None
        if problem:
            raise UsageError(problem)
        manifest = single_mesh_manifest(path, args.units, density, HeadFrameSpec())
    else:
        raise UsageError(f"{path}: expected a mesh ({', '.join(MESH_SUFFIXES)}) or a manifest "
                         f"({', '.join(MANIFEST_SUFFIXES)})")
    given = _cli_frame(args, LENGTH_UNITS[manifest.units])
    if args.update and "hand" not in given and "hand" not in manifest.declared:
        model = wire.load(args.update)
        if isinstance(model, FittingDocument):
            given["hand"] = model.metadata.handedness
    return _merge_frame(manifest, given)


def _props_json(p) -> dict[str, Any]:
    return {"mass_kg": p.mass_kg, "volume_m3": p.volume_m3, "cg_m": p.cg_m.tolist(),
            "inertia_cg_kg_m2": p.inertia_cg_kg_m2.tolist()}


def result_to_json(result: HeadResult) -> dict[str, Any]:
    """The JSON object ``interchange inertia --format json`` prints (SI, full precision)."""
    totals = result.totals
    r = head_rotation_from_mesh(result.frame)
    frame: dict[str, Any] = {
        "hand": result.frame.hand,
        "face_normal_in_mesh": r[0].tolist(), "up_in_mesh": r[2].tolist(),
        "rotation_head_from_mesh": r.tolist(),
        "inertia_cg_in_head_kg_m2": (r @ totals.inertia_cg_kg_m2 @ r.T).tolist(),
        "hosel_point_m": None, "cg_from_hosel_in_head_m": None,
    }
    if result.frame.hosel_point_m is not None:
        frame["hosel_point_m"] = result.frame.hosel_point_m.tolist()
        frame["cg_from_hosel_in_head_m"] = (r @ (totals.cg_m - result.frame.hosel_point_m)).tolist()
    parts = []
    for part in result.parts:
        item = {"name": part.spec.name, "kind": part.spec.kind,
                "mesh": None if part.spec.mesh_path is None else str(part.spec.mesh_path),
                "material": part.spec.material, "density_kg_m3": part.density_kg_m3,
                "faces": part.faces, "flipped": part.flipped}
        item.update(_props_json(part.properties))
        parts.append(item)
    out = {"source": result.source, "units": result.units}
    out.update(_props_json(totals))
    out.update({"displaced_volume_m3": result.displaced_volume_m3, "watertight": True,
                "parts": parts, "solved": result.solved, "head_frame": frame,
                "head": head_fields(result), "warnings": list(result.warnings)})
    return out


def _text(result: HeadResult, data: dict[str, Any]) -> str:
    t = result.totals
    lines = [f"{result.source}: {len(result.parts)} part(s), watertight, units {result.units}",
             f"  mass          {t.mass_kg * 1e3:.4f} g",
             f"  head volume   {result.displaced_volume_m3 * 1e6:.4f} cc "
             f"(material {t.volume_m3 * 1e6:.4f} cc)",
             "  CG (mesh)     " + ", ".join(f"{c * 1e3:.4f}" for c in t.cg_m) + " mm"]
    lines.append("  inertia about the CG, mesh axes (g·cm²):")
    for row in t.inertia_cg_kg_m2 * 1e7:
        lines.append("    " + "  ".join(f"{x:12.3f}" for x in row))
    if result.solved:
        s = result.solved
        lines.append(f"  solved        part {s['part']!r}: {s['quantity']} = {s['value']:.6g}")
    if len(result.parts) > 1:
        lines.append("  parts:")
        for p in result.parts:
            grams = p.properties.mass_kg * 1e3
            lines.append(f"    {p.spec.name:<12} {p.spec.kind:<7} {grams:10.4f} g"
                         + ("" if p.density_kg_m3 is None else f"  {p.density_kg_m3:g} kg/m³"))
    head = data["head"]
    lines.append(f"  fitting-document head ({result.frame.hand}-handed):")
    lines.append(f"    mass_grams {head['mass_grams']}, volume_cc {head['volume_cc']}")
    if "cg_offset_hosel_mm" in head:
        c = head["cg_offset_hosel_mm"]
        lines.append(f"    cg_offset_hosel_mm x_face_normal {c['x_face_normal']}, y_heel_toe "
                     f"{c['y_heel_toe']}, z_sole_crown {c['z_sole_crown']}")
    else:
        lines.append("    cg_offset_hosel_mm: needs --hosel X,Y,Z (mesh coordinates)")
    i = head["inertia_tensor_cg_g_cm2"]
    lines.append("    inertia_tensor_cg_g_cm2 " + ", ".join(f"{k} {v}" for k, v in i.items()))
    return "\n".join(lines) + "\n"


def cmd_inertia(args: argparse.Namespace) -> int:
    manifest = _manifest_from_args(args)
    target = None
    if args.target_mass_g is not None:
        target = args.target_mass_g / 1e3
        problem = check_head_mass(target, "--target-mass-g")
        if problem:
            raise UsageError(problem)
    result = evaluate(manifest, target_mass_kg=target, flip=args.flip)
    for warning in result.warnings:
        print(f"interchange: warning: {warning}", file=sys.stderr)
    data = result_to_json(result)
    if args.update:
        update_document(args.update, result)
        data["updated"] = args.update
    if args.format == "json":
        sys.stdout.write(canonical_json.dumps(data))
    else:
        sys.stdout.write(_text(result, data))
        if args.update:
            print(f"  updated the head block of {args.update}")
    return 0


def cmd_driver_head(args: argparse.Namespace) -> int:
    target = Path(args.directory)
    if target.exists() and not target.is_dir():
        raise UsageError(f"{target}: exists and is not a directory")
    names = ("body.obj", "crown.obj", "weight.obj", "envelope.obj", "manifest.json")
    clashes = [n for n in names if (target / n).exists()]
    if clashes and not args.force:
        raise UsageError(f"{target}: would overwrite {', '.join(clashes)} (use --force)")
    try:
        path = write_driver_head(target, DriverHeadParams(hand=args.hand))
    except ValueError as exc:
        raise UsageError(str(exc)) from None
    print(path)
    return 0
