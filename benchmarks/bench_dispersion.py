"""Benchmark: the Monte Carlo of the fitting session, its parts and the command a user runs.

1. In process, 10 000 shots of the bundled driver at a tour delivery with the variability of
   the bundled session's shots: the vectorised impacts, against the scalar impact solver on
   200 of the same shots (the baseline, per shot), and the vectorised flights.
2. Whole commands, each ``--repeat`` times in fresh processes: ``interchange dispersion
   --delivery FILE --shots N`` for N = 1 000 and 10 000, against ``interchange version`` (the
   interpreter and import floor).

Not a test: the table in docs/fitting.md comes from this script.

    python benchmarks/bench_dispersion.py [--repeat 3]
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from interchange import wire
from interchange.ball.aero import aero_model, default_model_name, spin_decay
from interchange.ball.atmosphere import air
from interchange.ball.contact_data import default_contact_data
from interchange.ball.flight import simulate_flights
from interchange.ball.head_state import head_from_delivery
from interchange.ball.impact import solve_impact
from interchange.ball.impact_batch import solve_impacts
from interchange.fitting.dispersion import deviations, sample_heads
from interchange.fitting.shots import WIRE_FACTORS

#: The bundled session's shot scatter (wire units) and a tour delivery.
SIGMA = {"clubhead_speed_mps": 0.9, "attack_angle_deg": 1.2, "club_path_deg": 1.5,
         "face_angle_deg": 1.3, "dynamic_loft_deg": 1.1, "impact_toe_mm": 9.0,
         "impact_high_mm": 6.0}
DELIVERY = {"clubhead_speed_mps": 50.5, "attack_angle_deg": -1.3, "club_path_deg": 0.0,
            "face_angle_deg": 0.0, "dynamic_loft_deg": 12.5, "impact_toe_mm": 0.0,
            "impact_high_mm": 0.0}


def _median(f, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        f()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def _command(args: list[str], repeat: int) -> float:
    return _median(lambda: subprocess.run([sys.executable, "-m", "interchange", *args],
                                          check=True, capture_output=True), repeat)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    doc = wire.load_example("golf-club/fitting-document/v1")
    contact = default_contact_data()
    nominal = np.array(list(DELIVERY.values())) / WIRE_FACTORS
    cov = np.diag((np.array(list(SIGMA.values())) / WIRE_FACTORS) ** 2)
    head = head_from_delivery(doc, nominal[0], nominal[1], nominal[2], nominal[4], nominal[3])
    n = 10_000
    rot, v_cg, omega, toe, high = sample_heads(head, nominal, deviations(cov, n, 1))

    def scalar() -> None:
        for i in range(200):
            one = head.__class__(head.mass_kg, head.inertia_cg_in_head_kg_m2, rot[i],
                                 np.zeros(3), v_cg[i], omega[i], head.face,
                                 head.hosel_from_cg_in_head_m)
            solve_impact(one, float(toe[i]), float(high[i]), contact)
    t_scalar = _median(scalar, args.repeat) / 200
    batch = solve_impacts(head, rot, v_cg, omega, toe, high, contact)
    t_batch = _median(lambda: solve_impacts(head, rot, v_cg, omega, toe, high, contact),
                      args.repeat)
    t_flight = _median(lambda: simulate_flights(batch.ball_velocity_m_s, batch.ball_spin_rad_s,
                                                contact.ball, air(),
                                                aero_model(default_model_name()),
                                                spin_decay()), args.repeat)
    print("| 10 000 shots | wall time | per shot | per shot / scalar impact |")
    print("|---|---|---|---|")
    print(f"| scalar impact solver (200 shots) | {t_scalar * n:.1f} s (extrapolated) | "
          f"{t_scalar * 1e3:.2f} ms | 1 |")
    print(f"| vectorised impacts | {t_batch:.2f} s | {t_batch / n * 1e6:.0f} µs | "
          f"{t_batch / n / t_scalar:.4f} |")
    print(f"| vectorised flights | {t_flight:.2f} s | {t_flight / n * 1e6:.0f} µs | |")
    with tempfile.TemporaryDirectory() as tmp:
        spec = Path(tmp) / "delivery.json"
        spec.write_text(json.dumps({"delivery": DELIVERY, "variability": SIGMA}))
        base = _command(["version"], args.repeat)
        print("\n| command | median wall time | ratio to `interchange version` |")
        print("|---|---|---|")
        print(f"| `interchange version` | {base:.2f} s | 1.00 |")
        for shots in (1000, 10_000):
            t = _command(["dispersion", "--delivery", str(spec), "--shots", str(shots)],
                         args.repeat)
            print(f"| `interchange dispersion --delivery FILE --shots {shots}` | {t:.2f} s | "
                  f"{t / base:.2f} |")


if __name__ == "__main__":
    main()
