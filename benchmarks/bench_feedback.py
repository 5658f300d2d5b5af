"""Benchmark: the commands a user waits for, this checkout against a baseline revision, in one run.

Times whole commands in fresh processes, as a user runs them:

* ``main``: the README's main command, ``interchange conform --backends mujoco,drake --archive``;
* ``all``: the five-engine run, ``interchange conform --backends all --archive``;
* ``report-cold`` / ``report-warm``: ``interchange report`` on the bundled session, first with
  an empty swing cache, then again with the cache the first run filled (a baseline without a
  swing cache runs the same command twice).

The baseline is a git revision of this repository (default ``3ac65da``, the code before the
fast-feedback work): it is checked out into a temporary worktree, installed there with
``pip install --no-deps --target`` and run with this environment's engines, so the two sides
differ only in the project's code. The runs alternate (baseline, this checkout) ``--repeat``
times; the table gives the median wall time of each side and the ratio baseline / now, and
checks that both sides' reports are the same bytes. Not a test: the figures in the README,
docs/testing.md and docs/fitting.md come from this script.

    python benchmarks/bench_feedback.py [--baseline REV] [--repeat 1] [--only main,report-cold]
"""

from __future__ import annotations

import argparse
import os
import shutil
import statistics
import subprocess
import sys
import sysconfig
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
CASES = ("main", "all", "report-cold", "report-warm", "report-nocache")


def _command(case: str, out: Path, baseline: bool) -> list[str]:
    if case == "main":
        return ["conform", "--backends", "mujoco,drake", "--archive", str(out / "run.mcap")]
    if case == "all":
        return ["conform", "--backends", "all", "--archive", str(out / "run.mcap")]
    nocache = ["--no-cache"] if case == "report-nocache" and not baseline else []
    return ["report", "-o", str(out / "report.json"), *nocache]


def _baseline_site(revision: str, scratch: Path) -> Path:
    """The baseline revision installed (code only) into ``scratch/site``."""
    tree = scratch / "tree"
    subprocess.run(["git", "-C", str(REPO), "worktree", "add", "--detach", str(tree), revision],
                   check=True, capture_output=True)
    site = scratch / "site"
    subprocess.run([sys.executable, "-m", "pip", "install", "-q", "--no-deps", "--target",
                    str(site), str(tree)], check=True)
    return site


def _run(case: str, site: Path | None, cache: Path, out: Path) -> float:
    env = dict(os.environ, INTERCHANGE_CACHE=str(cache))
    python = [sys.executable]
    if site is not None:
        # -S: no .pth files, so this checkout's editable install cannot shadow the baseline;
        # the environment's packages (the engines) come after the baseline's code.
        paths = dict.fromkeys([str(site), sysconfig.get_paths()["purelib"],
                               sysconfig.get_paths()["platlib"]])
        env["PYTHONPATH"] = os.pathsep.join(paths)
        python.append("-S")
    code = "import sys; from interchange.cli import main; sys.exit(main(sys.argv[1:]))"
    start = time.perf_counter()
    done = subprocess.run([*python, "-c", code, *_command(case, out, site is not None)],
                          env=env, cwd=out, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                          text=True)
    wall = time.perf_counter() - start
    if done.returncode not in (0, 1):  # 1: a verdict over budget is still a timed run
        raise SystemExit(f"{case} ({'baseline' if site else 'now'}) failed:\n{done.stderr}")
    return wall


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--baseline", default="3ac65da", help="git revision to compare with")
    parser.add_argument("--repeat", type=int, default=1)
    parser.add_argument("--only", default=",".join(CASES), help="comma-separated cases")
    args = parser.parse_args()
    cases = [c for c in args.only.split(",") if c]
    unknown = sorted(set(cases) - set(CASES))
    if unknown:
        parser.error(f"unknown case(s) {', '.join(unknown)}; choose from {', '.join(CASES)}")
    scratch = Path(tempfile.mkdtemp(prefix="bench-feedback-"))
    try:
        site = _baseline_site(args.baseline, scratch)
        times: dict[tuple[str, str], list[float]] = {}
        reports: dict[str, bytes] = {}
        for _ in range(args.repeat):
            for side, where in (("baseline", site), ("now", None)):
                cache = Path(tempfile.mkdtemp(dir=scratch, prefix="cache-"))
                for case in cases:
                    out = Path(tempfile.mkdtemp(dir=scratch, prefix=f"{side}-{case}-"))
                    if (where is not None and case in ("report-warm", "report-nocache")
                            and (side, "report-cold") in times):
                        # the baseline has no swing cache: the same command as report-cold
                        times.setdefault((side, case), []).append(times[(side, "report-cold")][-1])
                        continue
                    times.setdefault((side, case), []).append(_run(case, where, cache, out))
                    if case.startswith("report"):
                        reports[f"{side} {case}"] = (out / "report.json").read_bytes()
                    print(f"  {side:<8} {case:<12} {times[(side, case)][-1]:8.1f} s", flush=True)
        print(f"\nbaseline {args.baseline} against this checkout, median of {args.repeat}, "
              f"{os.cpu_count()} cores:\n")
        print("| command | baseline s | now s | baseline / now |")
        print("|---|---|---|---|")
        for case in cases:
            old = statistics.median(times[("baseline", case)])
            new = statistics.median(times[("now", case)])
            print(f"| {case} | {old:.1f} | {new:.1f} | {old / new:.2f} |")
        if reports:
            same = len(set(reports.values())) == 1
            print(f"\nreports byte-identical across sides and runs: {'yes' if same else 'NO'}")
    finally:
        subprocess.run(["git", "-C", str(REPO), "worktree", "remove", "--force",
                        str(scratch / "tree")], capture_output=True)
        shutil.rmtree(scratch, ignore_errors=True)


if __name__ == "__main__":
    main()
