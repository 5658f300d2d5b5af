"""Handlers of ``interchange report``, ``calibrate``, ``dispersion`` and ``shots import``: parse,
call :mod:`interchange.fitting`, format (docs/fitting.md)."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from interchange import wire
from interchange.atomic_io import atomic_write_bytes
from interchange.ball.aero import default_model_name
from interchange.ball.atmosphere import air
from interchange.ball.contact_data import default_contact_data
from interchange.ball.head_state import head_from_delivery
from interchange.cli.options import check_output_path
from interchange.errors import InterchangeError, UsageError
from interchange.fitting.dispersion import deviations, ensemble_statistics, fly_ensemble
from interchange.fitting.report import (
    DEFAULT_SHOTS,
    run_calibration,
    run_report,
    session_settings,
    variability_covariance,
)
from interchange.fitting.session import load_session
from interchange.fitting.shots import WIRE_FACTORS, shot_table
from interchange.fitting.shots_csv import import_shots
from interchange.wire import canonical_json
from interchange.wire.jsonio import read_json_file

__all__ = ["cmd_report", "cmd_calibrate", "cmd_dispersion", "cmd_shots_import"]


def _emit(data) -> None:
    sys.stdout.write(canonical_json.dumps(data))


def cmd_report(args: argparse.Namespace) -> int:
    for out in (args.output, args.html):
        if out:
            check_output_path(out)
    if args.html and not args.html.endswith(".html"):
        raise UsageError(f"--html {args.html}: must end in .html")
    resolved = load_session(args.session)
    run = run_report(resolved)
    data = run.report_bytes()
    if args.output:
        atomic_write_bytes(Path(args.output), data)
    if args.html:
        from interchange.fitting.page import report_page
        atomic_write_bytes(Path(args.html), report_page(run))
    if args.format == "json":
        sys.stdout.write(data.decode("utf-8"))
        return 0
    report = json.loads(data)
    rec = report["optimal_recommendation"]
    print(f"session {report['session_id']}  ({resolved.source})")
    print(f"{'club':28s} {'speed':>7s} {'ball':>7s} {'launch':>7s} {'spin':>7s} {'carry':>7s} "
          f"{'±95%':>6s} {'lateral':>8s} {'±95%':>6s}")
    for c in report["candidate_comparison"]:
        d, b, t = c["delivery_at_impact"], c["ball_launch"], c["trajectory_dispersion_95ci"]
        print(f"{c['club_config_ref']:28s} {d['clubhead_speed_mps']:7.2f} "
              f"{b['ball_speed_mps']:7.2f} {b['launch_angle_deg']:7.2f} "
              f"{b['spin_rate_rpm']:7.0f} {t['mean_carry_m']:7.1f} {t['carry_dispersion_m']:6.1f} "
              f"{t['mean_lateral_m']:8.1f} {t['lateral_dispersion_m']:6.1f}")
    conf = report["extensions"]["interchange"]["confidence"]
    print(f"recommended: {conf['recommended']}: {rec['selected_head']}, {rec['selected_shaft']}, "
          f"{rec['hosel_setting']}")
    print(f"  carry {rec['predicted_carry_gain_m']:+.2f} m, lateral dispersion "
          f"{-rec['predicted_dispersion_reduction_pct']:+.1f} %; {conf['statement']}")
    return 0


def cmd_calibrate(args: argparse.Namespace) -> int:
    resolved = load_session(args.session)
    cal = run_calibration(resolved)
    out = cal.to_json()
    if args.format == "json":
        _emit(out)
        return 0
    print(f"calibration of {resolved.source}: {out['swings']} swings, loss {out['loss_value']:.4g}"
          f" ({out['optimizer']['message']})")
    for p in out["parameters"]:
        se = "∞" if p["standard_error"] is None else f"{p['standard_error']:.3g}"
        flag = "identified" if p["identified"] else "NOT identified"
        print(f"  {p['name']:18s} {p['value']:10.4g} {p['unit']:4s} ± {se:8s} {flag}")
    print("  residual (simulated − measured mean):")
    for q, r in out["residuals"].items():
        print(f"    {q:20s} {r['difference']:+9.4f}   ({r['normalised']:+.2f} of its scale)")
    print(f"  singular values (J × ranges): "
          f"{', '.join(f'{s:.3g}' for s in out['identifiability']['singular_values'])}")
    return 0


def cmd_dispersion(args: argparse.Namespace) -> int:
    if args.shots is not None and not 100 <= args.shots <= 1_000_000:
        raise UsageError(f"--shots {args.shots}: must be in [100, 1000000]")
    if args.seed is not None and not 0 <= args.seed <= 2 ** 32 - 1:
        raise UsageError(f"--seed {args.seed}: must be in [0, 2³² − 1]")
    if (args.session is None) == (args.delivery is None):
        raise UsageError("give a SESSION or --delivery FILE (one of them)")
    contact = default_contact_data()
    if args.session is not None:
        resolved = load_session(args.session)
        settings = session_settings(resolved)
        table = shot_table(resolved.session)
        cov, source = variability_covariance(resolved, table)
        doc, nominal = resolved.baseline.doc, table.mean
        shots = args.shots or settings.shots
        seed = settings.seed if args.seed is None else args.seed
        conditions, model = resolved.air(), settings.aero_model
        what = f"the baseline at the measured mean delivery of {resolved.source}"
    else:
        data = read_json_file(Path(args.delivery))
        if not isinstance(data, dict) or "delivery" not in data or "variability" not in data:
            raise InterchangeError(f"{args.delivery}: needs an object with 'delivery' (the "
                                   f"seven quantities) and 'variability' (their standard "
                                   f"deviations), wire units (docs/fitting.md)")
        names = ("clubhead_speed_mps", "attack_angle_deg", "club_path_deg", "face_angle_deg",
                 "dynamic_loft_deg", "impact_toe_mm", "impact_high_mm")
        try:
            nominal = [float(data["delivery"][n]) for n in names]
            sigma = [float(data["variability"][n]) for n in names]
        except (KeyError, TypeError, ValueError) as exc:
            raise InterchangeError(f"{args.delivery}: /delivery and /variability need numbers "
                                   f"for {', '.join(names)} ({exc})") from None
        nominal = np.array(nominal) / WIRE_FACTORS
        cov = np.diag((np.array(sigma) / WIRE_FACTORS) ** 2)
        doc = wire.load_example("golf-club/fitting-document/v1")
        shots, seed = args.shots or DEFAULT_SHOTS, args.seed if args.seed is not None else 0
        conditions, model, source = air(), default_model_name(), "declared (independent)"
        what = f"the bundled driver at the delivery of {args.delivery}"
    nominal = np.asarray(nominal, float)
    head = head_from_delivery(doc, nominal[0], nominal[1], nominal[2], nominal[4], nominal[3])
    ensemble = fly_ensemble(head, nominal, deviations(cov, shots, seed), conditions, contact,
                            model)
    stats = ensemble_statistics(ensemble)
    out = {"what": what, "shots": shots, "seed": seed, "variability": source,
           "trajectory_dispersion_95ci": stats["report"], "sampling": stats["sampling"],
           "ellipse_95": stats["ellipse_95"], "aero_model": model,
           "head": "from the delivery's numbers (ω = 0, toe line level), docs/ball.md"}
    if args.format == "json":
        _emit(out)
        return 0
    r, s = stats["report"], stats["sampling"]
    print(f"{shots} shots of {what} (seed {seed}, variability: {source})")
    print(f"  carry   {r['mean_carry_m']:7.2f} m ± {r['carry_dispersion_m']:.2f} m (95 % half-width"
          f", sampling error {s['carry_m']['half_width_95_standard_error']:.2f} m)")
    print(f"  lateral {r['mean_lateral_m']:+7.2f} m ± {r['lateral_dispersion_m']:.2f} m "
          f"(sampling error {s['lateral_m']['half_width_95_standard_error']:.2f} m)")
    print(f"  apex {r['peak_height_m']:.1f} m, descent {r['descent_angle_deg']:.1f}°, misses "
          f"{s['misses']}")
    return 0


def cmd_shots_import(args: argparse.Namespace) -> int:
    if args.output:
        check_output_path(args.output)
    imported = import_shots(args.csv, args.units, args.columns)
    payload = {"shots": imported.shots}
    if args.into:
        session = read_json_file(Path(args.into))
        if not isinstance(session, dict):
            raise InterchangeError(f"{args.into}: not a JSON object")
        session["shots"] = imported.shots
        wire.from_json(session, f"{args.into} with the imported shots")
        payload = session
    data = canonical_json.dump_bytes(payload)
    if args.output:
        atomic_write_bytes(Path(args.output), data)
    summary = {"csv": str(args.csv), "shots": len(imported.shots), "columns": imported.columns,
               "ignored_columns": imported.ignored, "output": args.output}
    if args.format == "json":
        _emit(summary if args.output else {**summary, **payload})
        return 0
    if not args.output:
        sys.stdout.write(data.decode("utf-8"))
    print(f"{len(imported.shots)} shots from {args.csv}", file=sys.stderr)
    for header, c in imported.columns.items():
        print(f"  {header!r} → {c['field']} [{c['unit']}]", file=sys.stderr)
    if imported.ignored:
        print(f"  ignored columns: {', '.join(repr(h) for h in imported.ignored)}",
              file=sys.stderr)
    return 0
