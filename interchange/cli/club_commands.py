"""Handlers of ``interchange modal``, ``static`` and ``backends`` (the flexible club model)."""

from __future__ import annotations

import argparse
import math
import sys
from typing import Any

import numpy as np

from interchange import wire
from interchange.cli.options import parse_xyz
from interchange.club.model import DEFAULT_DAMPING_ALPHA_S, MAX_SEGMENTS, build_club_model
from interchange.club.rigs import CantileverRig
from interchange.errors import EngineLimitError, InterchangeError, UsageError
from interchange.wire import canonical_json
from interchange.wire.models.fitting_document import FittingDocument

#: Largest tip load component ``interchange static`` takes: shaft deflection rigs load the tip
#: with newtons to tens of newtons, so 1e4 N and 1e3 N·m leave room for any test and refuse
#: loads that would only overflow the linear oracle (1e300 N did, with a traceback).
MAX_TIP_FORCE_N = 1e4
MAX_TIP_TORQUE_NM = 1e3

__all__ = ["cmd_modal", "cmd_static", "cmd_backends"]


def _document(path: str) -> FittingDocument:
    model = wire.load(path)
    if not isinstance(model, FittingDocument):
        raise InterchangeError(f"{path}: needs a golf-club/fitting-document/v1 document, not "
                               f"{model.wire_version}")
    return model


def _clamp_m(args: argparse.Namespace, doc: FittingDocument) -> float:
    clamp = args.clamp_mm / 1e3
    if not 0.0 <= clamp < doc.shaft.total_length_m:
        raise UsageError(f"--clamp-mm must be in [0, {doc.shaft.total_length_m * 1e3:g}) "
                         f"(got {args.clamp_mm:g})")
    if not 1 <= args.segments <= MAX_SEGMENTS:
        raise UsageError(f"--segments must be in [1, {MAX_SEGMENTS}] (got {args.segments})")
    return clamp


def _plant(args: argparse.Namespace, doc: FittingDocument, clamp: float):
    from interchange.backends.base import get_backend
    from interchange.club.plant import build_plant

    backend = get_backend(args.backend)
    model = build_club_model(doc, segments=args.segments, root_m=clamp)
    try:
        return backend, build_plant(backend, model, CantileverRig(clamp))
    except EngineLimitError as exc:  # --segments beyond what this engine holds: the option
        raise UsageError(str(exc)) from None


def _emit(args: argparse.Namespace, data: dict[str, Any], text: str) -> None:
    if args.format == "json":
        sys.stdout.write(canonical_json.dumps(data))
    else:
        sys.stdout.write(text)


def _modal_json(answer, alpha: float | None) -> dict[str, Any]:
    def block(values):
        return [float(v) for v in values]
    out = {"bending_hz": {"x": block(answer.bending_x_hz), "y": block(answer.bending_y_hz)},
           "torsion_hz": block(answer.torsion_hz),
           "bending_cpm": {"x": [60 * v for v in answer.bending_x_hz],
                           "y": [60 * v for v in answer.bending_y_hz]},
           "torsion_cpm": [60 * v for v in answer.torsion_hz], "source": answer.source}
    if alpha is not None:
        out["damping_ratio"] = {
            "bending_x": [alpha * math.pi * f for f in answer.bending_x_hz],
            "bending_y": [alpha * math.pi * f for f in answer.bending_y_hz],
            "torsion": [alpha * math.pi * f for f in answer.torsion_hz]}
    return out


def cmd_modal(args: argparse.Namespace) -> int:
    from interchange.conformance.procedures import modal_response
    from interchange.oracles.club_answers import fe_modal

    doc = _document(args.document)
    clamp = _clamp_m(args, doc)
    data: dict[str, Any] = {"document": args.document, "clamp_mm": clamp * 1e3}
    oracle = fe_modal(doc, clamp)
    if args.backend is None:
        data.update({"backend": None, **_modal_json(oracle, None)})
    else:
        backend, plant = _plant(args, doc, clamp)
        answer = modal_response(plant, f"{backend.name} {backend.version()} (engine mass "
                                       "matrix, spring stiffness at rest)")
        data.update({"backend": backend.name, "backend_version": backend.version(),
                     "segments": args.segments, "settings": plant.settings.to_json(),
                     "damping_alpha_s": DEFAULT_DAMPING_ALPHA_S,
                     **_modal_json(answer, DEFAULT_DAMPING_ALPHA_S),
                     "oracle": _modal_json(oracle, None)})
    lines = [f"{args.document}: {data['source']}, clamp {clamp * 1e3:g} mm"]
    for plane in ("x", "y"):
        values = ", ".join(f"{f:.4f} Hz ({60 * f:.1f} cpm)" for f in data["bending_hz"][plane])
        label = "toward the face normal" if plane == "x" else "in the toe plane"
        lines.append(f"  bending {plane} ({label}): {values}")
    lines.append("  torsion: " + ", ".join(f"{f:.4f} Hz ({60 * f:.1f} cpm)"
                                           for f in data["torsion_hz"]))
    if args.backend is not None:
        o = data["oracle"]
        lines.append(f"  oracle (FE): bending x {o['bending_hz']['x'][0]:.4f} Hz, bending y "
                     f"{o['bending_hz']['y'][0]:.4f} Hz, torsion {o['torsion_hz'][0]:.4f} Hz")
    _emit(args, data, "\n".join(lines) + "\n")
    return 0


def _static_json(displacement_m, rotation_rad, deflection=None) -> dict[str, Any]:
    out = {"tip_displacement_mm": [float(v) * 1e3 + 0.0 for v in displacement_m],
           "tip_rotation_deg": [math.degrees(float(v)) + 0.0 for v in rotation_rad]}
    if deflection is not None:  # (+ 0.0 turns −0.0 into 0.0)
        out["deflection"] = {"lead_lag_mm": deflection.lead_lag_m * 1e3 + 0.0,
                             "droop_mm": deflection.droop_m * 1e3 + 0.0,
                             "twist_deg": math.degrees(deflection.twist_rad) + 0.0}
    return out


def cmd_static(args: argparse.Namespace) -> int:
    from interchange.conformance.procedures import static_response
    from interchange.oracles.club_answers import fe_static

    doc = _document(args.document)
    clamp = _clamp_m(args, doc)
    if not args.tip_force_n and not args.tip_torque_nm:
        raise UsageError("give --tip-force-n FX,FY,FZ and/or --tip-torque-nm TX,TY,TZ")
    force = parse_xyz(args.tip_force_n, "--tip-force-n") if args.tip_force_n else np.zeros(3)
    torque = (parse_xyz(args.tip_torque_nm, "--tip-torque-nm") if args.tip_torque_nm
              else np.zeros(3))
    for option, value, limit, unit in (("--tip-force-n", force, MAX_TIP_FORCE_N, "N"),
                                       ("--tip-torque-nm", torque, MAX_TIP_TORQUE_NM, "N·m")):
        if np.abs(value).max() > limit:
            raise UsageError(f"{option}: a component of {np.abs(value).max():.6g} {unit} is "
                             f"beyond {limit:g} {unit}; far beyond any shaft test, "
                             "where the static answer would mean nothing")
    oracle = fe_static(doc, clamp, force, torque)
    oracle_deflection = oracle.deflection(doc.shaft.total_length_m, doc.metadata.handedness)
    data: dict[str, Any] = {"document": args.document, "clamp_mm": clamp * 1e3,
                            "tip_force_n": force.tolist(), "tip_torque_nm": torque.tolist(),
                            "frame": "butt section: z butt→tip, x toward the face normal, "
                                     "y = z × x"}
    if args.backend is None:
        data.update({"backend": None, "source": oracle.source,
                     **_static_json(oracle.tip_displacement_m, oracle.tip_rotation_rad,
                                    oracle_deflection)})
    else:
        backend, plant = _plant(args, doc, clamp)
        own = getattr(plant.tree_plant.engine, "solve_static", None) is not None
        method = "auto" if own else args.solve  # PyBullet: its own static iteration
        r = static_response(plant, force, torque, method=method)
        how = ("its own static solve" if own else
               "Newton on its forces and kinematics" if method == "newton" else
               "stepped to rest")
        data.update({"backend": backend.name, "backend_version": backend.version(),
                     "segments": args.segments, "settings": plant.settings.to_json(),
                     "solve": how,
                     "source": f"{backend.name} {backend.version()} (equilibrium: {how})",
                     **_static_json(r.tip_displacement_m, r.tip_rotation_rad, r.deflection),
                     "oracle": {"source": oracle.source,
                                **_static_json(oracle.tip_displacement_m,
                                               oracle.tip_rotation_rad, oracle_deflection)}})
    d = data["deflection"]
    lines = [f"{args.document}: {data['source']}, clamp {clamp * 1e3:g} mm",
             "  tip displacement (mm, butt frame): "
             + ", ".join(f"{v:.4f}" for v in data["tip_displacement_mm"]),
             "  tip rotation (deg, butt frame):    "
             + ", ".join(f"{v:.4f}" for v in data["tip_rotation_deg"]),
             f"  lead/lag {d['lead_lag_mm']:.4f} mm, droop {d['droop_mm']:.4f} mm, twist "
             f"{d['twist_deg']:.4f} deg"]
    if args.backend is not None:
        lines.append("  oracle (FE) tip displacement (mm): "
                     + ", ".join(f"{v:.4f}" for v in data["oracle"]["tip_displacement_mm"]))
    _emit(args, data, "\n".join(lines) + "\n")
    return 0


def cmd_backends(args: argparse.Namespace) -> int:
    from interchange.backends.base import backend_status

    rows = backend_status()
    if args.format == "json":
        sys.stdout.write(canonical_json.dumps(rows))
        return 0
    for row in rows:
        if row["installed"]:
            settings = row["settings"]
            free_base = row["free_base_settings"]
            note = (f" (with a free base {free_base['time_step_s']:g} s)"
                    if free_base and free_base != settings else "")
            print(f"{row['name']:<9} yes  {row['version']:<10} "
                  f"{', '.join(row['capabilities'])}; {settings['integrator']} at "
                  f"{settings['time_step_s']:g} s{note}")
        else:
            hint = f"; {row['install']}" if row["install"] else ""
            print(f"{row['name']:<9} no   {'-':<10} {row['reason']}{hint}")
    return 0
