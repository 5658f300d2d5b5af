"""Benchmark: how each engine's cost grows with the segment count N and with the simulated span.

For each backend (declared settings), in one process:

* **statics**: the example club clamped at 127 mm under a 10 N tip force and 0.5 N·m torque, at
  N = 5 … 80: the wall time of the static solve (Newton, backends/statics.py) and, where it is
  affordable (``--stepping-up-to``), of stepping with damping to rest, the method before;
* **dynamics**: free vibration after release from that shape, wall seconds per simulated second
  over ``--span`` simulated seconds, at the same N;
* **duration**: at N = 20, free vibration over 0.125, 0.25, 0.5 and 1 s: the wall time against
  the span (linear when the cost per step is constant).

Prints one table per part; each backend's N = 20 figure is also given as a ratio to MuJoCo's in
the same run. PyBullet stops at N = 39 (its 128-degree-of-freedom command arrays). Not a test:
the tables in docs/club-model.md come from this script.

    python benchmarks/bench_scaling.py [--backends mujoco,dart] [--segments 5,10,20,40,80]
"""

from __future__ import annotations

import argparse
import time
from importlib import resources

import numpy as np

from interchange import wire
from interchange.backends.base import available_backends, get_backend
from interchange.club.model import build_club_model
from interchange.club.plant import build_plant, declared_club_settings
from interchange.club.rigs import FreeVibrationRig

FORCE_N, TORQUE_NM = np.array([10.0, 0.0, 0.0]), np.array([0.0, 0.0, 0.5])


def _plant(name: str, doc, segments: int):
    backend = get_backend(name)
    rig = FreeVibrationRig(0.127)
    model = build_club_model(doc, segments=segments, root_m=rig.root_m)
    return build_plant(backend, model, rig, declared_club_settings(backend, model, rig))


def static_s(name: str, doc, segments: int, method: str) -> float:
    plant = _plant(name, doc, segments)
    plant.reset()
    plant.set_tip_load(FORCE_N, TORQUE_NM)
    start = time.perf_counter()
    plant.tree_plant.settle(1e-12, 60.0, method=method)
    return time.perf_counter() - start


def vibration_s(name: str, doc, segments: int, span_s: float) -> float:
    """Wall seconds for ``span_s`` of free vibration, sampled every 1 ms as conform does."""
    plant = _plant(name, doc, segments)
    plant.reset()
    plant.set_tip_load(FORCE_N, TORQUE_NM)
    plant.settle(method="auto" if name == "pybullet" else "newton")
    plant.set_tip_load(np.zeros(3), np.zeros(3))
    start = time.perf_counter()
    for k in range(1, int(round(span_s / 1e-3)) + 1):
        plant.advance_to(k * 1e-3)
    return time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--backends", default=",".join(available_backends()))
    parser.add_argument("--segments", default="5,10,20,40,80")
    parser.add_argument("--span", type=float, default=0.1,
                        help="simulated seconds per dynamics measurement")
    parser.add_argument("--stepping-up-to", type=int, default=40,
                        help="largest N at which the stepped statics are also timed")
    parser.add_argument("--stepping-backends", default="mujoco,dart",
                        help="backends whose stepped statics are timed (OpenSim's takes minutes)")
    args = parser.parse_args()
    doc = wire.load(str(resources.files("interchange.wire.examples").joinpath(
        "fitting-document.json")))
    names = args.backends.split(",")
    ns = [int(n) for n in args.segments.split(",")]
    print("statics: wall s, Newton (stepping); PyBullet: its own static iteration")
    print(f"{'backend':<9}" + "".join(f"{f'N={n}':>22}" for n in ns))
    for name in names:
        cells = []
        for n in ns:
            if name == "pybullet" and n > 39:
                cells.append(f"{'-':>22}")
                continue
            newton = static_s(name, doc, n, "auto" if name == "pybullet" else "newton")
            step = (f" ({static_s(name, doc, n, 'stepping'):.3f})"
                    if n <= args.stepping_up_to and name in args.stepping_backends.split(",")
                    else "")
            cells.append(f"{f'{newton:.3f}{step}':>22}")
        print(f"{name:<9}" + "".join(cells), flush=True)
    print(f"\nfree vibration: wall s per simulated s ({args.span:g} s span, 1 ms samples)")
    print(f"{'backend':<9}" + "".join(f"{f'N={n}':>10}" for n in ns))
    at20 = {}
    for name in names:
        cells = []
        for n in ns:
            if name == "pybullet" and n > 39:
                cells.append(f"{'-':>10}")
                continue
            rate = vibration_s(name, doc, n, args.span) / args.span
            if n == 20:
                at20[name] = rate
            cells.append(f"{rate:>10.3f}")
        print(f"{name:<9}" + "".join(cells), flush=True)
    if "mujoco" in at20:
        print("N = 20 against MuJoCo: " + ", ".join(
            f"{n} {r / at20['mujoco']:.2f}×" for n, r in at20.items()))
    spans = (0.125, 0.25, 0.5, 1.0)
    print("\nfree vibration at N = 20: wall s for the span")
    print(f"{'backend':<9}" + "".join(f"{f'{s:g} s':>10}" for s in spans))
    for name in names:
        print(f"{name:<9}" + "".join(f"{vibration_s(name, doc, 20, s):>10.3f}" for s in spans),
              flush=True)


if __name__ == "__main__":
    main()
