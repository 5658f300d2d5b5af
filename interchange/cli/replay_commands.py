"""Handler of ``interchange replay``: parse and check the options, call
:func:`interchange.trajectories.replay.replay`, format (docs/trajectories.md, "Replay")."""

from __future__ import annotations

import argparse
import sys
from typing import Any

from interchange.atomic_io import atomic_write_bytes
from interchange.cli.options import check_output_path
from interchange.errors import DocumentError, Violation
from interchange.wire import canonical_json

__all__ = ["cmd_replay"]


def _text(data: dict[str, Any]) -> str:
    src, rep = data["source"], data["replay"]
    last = data["last_interval_fraction"]
    lines = [f"{data['trajectory']}: {src['backend']} trajectory ({data['samples']} samples, "
             f"{data['sample_s'] * 1e3:g} ms apart"
             + (f", the last {last:.3f} of one" if last < 1.0 else "")
             + f") replayed in {rep['backend']} {rep['engine_version']}"]
    if data["planted_defect"]:
        lines.append(f"  planted defect: {data['planted_defect']}")
    lines.append(f"  inverse dynamics over {data['intervals_judged']} intervals against the held "
                 f"inputs (torque scale U = max |u| = {data['torque_scale_nm']:.4g} N·m):")
    lines.append(f"    {'input':18s} {'max |τ−u| N·m':>14s} {'rms N·m':>10s} {'max/U':>10s} "
                 f"{'at t s':>9s}")
    for row in data["inputs"]:
        lines.append(f"    {row['name']:18s} {row['max_abs_nm']:14.3e} {row['rms_nm']:10.3e} "
                     f"{row['max_relative']:10.3e} {row['at_time_s']:9.5f}")
    p = data["passive"]
    if p["coordinates"]:
        lines.append(f"    passive ({p['coordinates']} coordinates): max |τ| {p['max_abs_nm']:.3e} "
                     f"N·m at {p['worst_coordinate']} (max/U {p['max_relative']:.3e}), rms "
                     f"{p['rms_nm']:.3e} N·m")
    h = data["head"]
    lines.append(f"  head CG vs the trajectory's samples: position {h['position_m']['max']:.2e} m, "
                 f"orientation {h['orientation_rad']['max']:.2e} rad, ω "
                 f"{h['angular_velocity_rad_s']['max']:.2e} rad/s, v "
                 f"{h['linear_velocity_m_s']['max']:.2e} m/s")
    lines.append(f"  {'check':30s} {'error':>10s} {'budget':>10s} {'unit':6s} verdict")
    for c in data["checks"]:
        lines.append(f"  {c['quantity']:30s} {c['error']:10.3e} {c['budget']:10.3e} "
                     f"{c['unit']:6s} {'ok' if c['ok'] else 'OVER BUDGET'}")
    n = len(data["checks"])
    if data["exceeded"]:
        lines.append(f"{n} check(s): {len(data['exceeded'])} over budget: "
                     f"{', '.join(data['exceeded'])}")
    else:
        lines.append(f"{n} check(s): all within budget ({data['budgets']})")
    return "\n".join(lines) + "\n"


def cmd_replay(args: argparse.Namespace) -> int:
    from interchange import wire
    from interchange.backends.base import get_backend
    from interchange.trajectories.replay import load_budgets, replay
    from interchange.wire.models.delivery_trajectory import WIRE_VERSION, DeliveryTrajectory

    output = check_output_path(args.output, "-o") if args.output else None
    get_backend(args.backend)  # an unknown or missing engine is a usage error, found first
    budgets = load_budgets(args.budgets)
    traj = wire.load(args.trajectory)
    if not isinstance(traj, DeliveryTrajectory):
        raise DocumentError(args.trajectory, [Violation(
            "/wire_version", f"replay reads a {WIRE_VERSION} document", traj.wire_version)])
    result = replay(traj, args.trajectory, args.backend, budgets, args.plant_defect)
    data = result.to_json()
    if output is not None:
        atomic_write_bytes(output, canonical_json.dumps(data).encode("utf-8"))
    if args.format == "json":
        sys.stdout.write(canonical_json.dumps(data))
    else:
        sys.stdout.write(_text(data))
        if output is not None:
            sys.stdout.write(f"  report: {output}\n")
    return 0 if result.ok else 1
