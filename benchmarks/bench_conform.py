"""Benchmark: the conformance runner's overhead over the engines' bare stepping.

In one process (imports done first, so neither side pays for them): (1) the bare stepping of
every bundled scenario on every installed backend — the same settles, sample-by-sample advances
and load updates, with no readings, oracles, comparisons or output (the swing scenarios: the
swings themselves, run as the runner runs them); (2) ``interchange conform``
on the same scenarios and backends, without and with ``--archive``. Prints the wall times and
the ratios conform / bare (target ≤ 1.10 without the archive), each the minimum over
``--repeat`` alternating measurements. Not a test: the figures in
docs/conformance.md come from this script.

    python benchmarks/bench_conform.py [--backends mujoco,drake]
"""

from __future__ import annotations

import argparse
import contextlib
import io
import os
import tempfile
import time

import numpy as np

from interchange.backends.base import available_backends, declared_settings, get_backend
from interchange.cli import main as cli_main
from interchange.club.model import build_club_model
from interchange.club.plant import build_plant, declared_club_settings
from interchange.conformance import runner
from interchange.conformance.runner import _rig, scenario_settings
from interchange.conformance.scenario import default_scenarios


def bare_swing_s(scenario, backend) -> float:
    """The swing scenarios' engine work: the swing to impact (and, for the counterfactual, the
    candidate's swing too), as the runner calls them, without its comparisons or output."""
    from interchange.counterfactual.case import swing_case
    from interchange.counterfactual.forward import forward_counterfactual
    from interchange.swing.rig import swing_club_model, swing_tree
    from interchange.swing.simulate import BALL, SwingOptions, run_swing

    model = swing_club_model(scenario.document, scenario.segments)
    settings = scenario_settings(scenario, declared_settings(
        backend, swing_tree(scenario.player, model)))
    options = SwingOptions(sample_s=scenario.sample_interval_s, impact=BALL)
    start = time.perf_counter()
    if scenario.procedure == "swing":
        run_swing(backend, scenario.player, model, scenario.document.head.nominal_loft_rad,
                  options, settings)
    else:
        case = swing_case(scenario.document, scenario.player, backend.name, scenario.segments,
                          options, settings, model=model)
        forward_counterfactual(case, scenario.candidate, scenario.release)
    return time.perf_counter() - start


def bare_stepping_s(scenario, backend_name: str) -> float:
    """The engine work of one run as the runner does it (statics at the declared step, dynamics
    at the scenario's), without readings; plant construction is not timed."""
    backend = get_backend(backend_name)
    if scenario.procedure in ("swing", "counterfactual"):
        return bare_swing_s(scenario, backend)
    rig = _rig(scenario)
    model = build_club_model(scenario.document, segments=scenario.segments, root_m=rig.root_m)
    declared = declared_club_settings(backend, model, rig)
    settings = scenario_settings(scenario, declared)
    plant = build_plant(backend, model, rig, declared)
    run_plant = plant if settings == declared else build_plant(backend, model, rig, settings)
    start = time.perf_counter()
    if scenario.procedure in ("static", "free_vibration"):
        plant.reset()
        plant.set_tip_load(scenario.tip_force_n, scenario.tip_torque_nm)
        plant.settle()
    if scenario.procedure == "free_vibration":
        angles = plant.joint_angles_rad()
        run_plant.reset()
        run_plant.set_joint_state(angles, np.zeros_like(angles))
        for t in scenario.sample_times_s():
            run_plant.advance_to(float(t))
    if scenario.procedure == "driven":
        run_plant.reset()
        for t in scenario.sample_times_s():
            run_plant.set_grip_load(np.zeros(3), scenario.grip_torque_rate_nm_s * run_plant.time_s)
            run_plant.advance_to(float(t))
    return time.perf_counter() - start


def conform_s(backends: list[str], archive: str | None) -> tuple[float, float]:
    """(wall time of the whole conform command, time it spent stepping the engines)."""
    argv = ["conform", "--backends", ",".join(backends), "--format", "json", "--jobs", "1"]
    if archive:
        argv += ["--archive", archive]
    stepping = []
    real = runner.run_one

    def counted(*a, **kw):
        out = real(*a, **kw)
        stepping.append(out.engine_time_s)
        return out
    runner.run_one = counted
    try:
        start = time.perf_counter()
        with contextlib.redirect_stdout(io.StringIO()):
            status = cli_main(argv)
        elapsed = time.perf_counter() - start
    finally:
        runner.run_one = real
    if status != 0:
        raise SystemExit(f"conform exited {status}")
    return elapsed, sum(stepping)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--backends", default=",".join(available_backends()))
    parser.add_argument("--repeat", type=int, default=3,
                        help="alternate the measurements this many times; report the minima")
    args = parser.parse_args()
    names = args.backends.split(",")
    scenarios = default_scenarios()
    bares, plains, archiveds = [], [], []
    for _ in range(args.repeat):  # alternating, so that machine drift hits both sides alike
        bares.append(sum(bare_stepping_s(s, n) for s in scenarios for n in names))
        plains.append(conform_s(names, None))
        with tempfile.TemporaryDirectory() as tmp:
            archiveds.append(conform_s(names, os.path.join(tmp, "run.mcap")))
    bare = min(bares)
    print(f"{len(scenarios)} scenarios × {len(names)} backends ({', '.join(names)}), "
          f"min of {args.repeat}")
    print(f"bare stepping (separate)   {bare:7.2f} s")
    for label, runs in (("conform", plains), ("conform --archive", archiveds)):
        wall, stepping = min(runs)
        print(f"{label:<26} {wall:7.2f} s   / bare {wall / bare:.3f}   / its own stepping "
              f"({stepping:.2f} s, same run) {wall / stepping:.3f}")


if __name__ == "__main__":
    main()
