"""Benchmark: wall-clock seconds per simulated second of each backend at its declared settings.

The example club (127 mm clamp, N segments) rings down freely for ``--duration`` simulated
seconds after release from a 1 N tip deflection; the release (static settle) is not timed.
Speeds are printed absolute and as a ratio to the first backend listed (the baseline, run in
the same script). Not a test: the figures in docs/club-model.md come from this script.

    python benchmarks/bench_backends.py [--backends mujoco,drake] [--segments 20] [--duration 1]
"""

from __future__ import annotations

import argparse
import time
from importlib import resources

import numpy as np

from interchange import wire
from interchange.backends.base import available_backends, get_backend
from interchange.club.model import build_club_model
from interchange.club.plant import build_plant
from interchange.club.rigs import FreeVibrationRig
from interchange.conformance.procedures import static_response


def seconds_per_simulated_second(name: str, doc, segments: int, duration_s: float) -> float:
    backend = get_backend(name)
    plant = build_plant(backend, build_club_model(doc, segments=segments, root_m=0.127),
                          FreeVibrationRig(0.127))
    static_response(plant, (1.0, 0.0, 0.0))
    plant.set_tip_load(np.zeros(3), np.zeros(3))
    start_sim, start = plant.time_s, time.perf_counter()
    plant.advance_to(start_sim + duration_s)
    return (time.perf_counter() - start) / (plant.time_s - start_sim)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--backends", default=",".join(available_backends()))
    parser.add_argument("--segments", type=int, default=20)
    parser.add_argument("--duration", type=float, default=1.0)
    args = parser.parse_args()
    example = resources.files("interchange.wire.examples").joinpath("fitting-document.json")
    doc = wire.load(str(example))
    names = args.backends.split(",")
    speeds = {n: seconds_per_simulated_second(n, doc, args.segments, args.duration)
              for n in names}
    baseline = speeds[names[0]]
    print(f"example club, N = {args.segments}, {args.duration:g} s simulated free vibration")
    for name in names:
        s = get_backend(name).default_settings
        print(f"{name:<8} {s.integrator:<16} dt {s.time_step_s:g} s: {speeds[name]:7.3f} s wall "
              f"per s simulated ({speeds[name] / baseline:5.2f}× {names[0]})")


if __name__ == "__main__":
    main()
