"""Real, small conformance runs for the regression tools' tests: MuJoCo on the modal and the
driven-torque scenarios (~1 s), archived, with their timings; variants with a perturbed club
document or a changed step are written as scenario files beside the runs."""

from __future__ import annotations

import json
from importlib import resources
from pathlib import Path

from interchange.conformance.suite import plan_suite, run_planned

#: The scenarios of a small run: one without a time axis, one with a trajectory.
SMALL = ("modes", "driven_torque")


def _bundled(name: str) -> str:
    return resources.files("interchange.conformance").joinpath(
        f"scenarios/{name}.toml").read_text(encoding="utf-8")


def variant_scenarios(folder: Path, head_mass_factor: float = 1.0,
                      fixed_step_s: float | None = None) -> list[str]:
    """The small run's scenarios written to ``folder``, on a copy of the example document with
    the head mass scaled by ``head_mass_factor``, and the driven scenario's step replaced by
    ``fixed_step_s`` when given; returns the files' paths."""
    folder.mkdir(parents=True, exist_ok=True)
    doc = json.loads(resources.files("interchange.wire.examples").joinpath(
        "fitting-document.json").read_text(encoding="utf-8"))
    doc["head"]["mass_grams"] *= head_mass_factor
    (folder / "club.json").write_text(json.dumps(doc, indent=1), encoding="utf-8")
    paths = []
    for name in SMALL:
        text = _bundled(name).replace('document = "example:fitting-document.json"',
                                      'document = "club.json"')
        if fixed_step_s is not None and "fixed_step_s" in text:
            text = "\n".join(f"fixed_step_s = {fixed_step_s!r}"
                             if line.startswith("fixed_step_s") else line
                             for line in text.splitlines()) + "\n"
        (folder / f"{name}.toml").write_text(text, encoding="utf-8")
        paths.append(str(folder / f"{name}.toml"))
    return paths


def small_run(folder: Path, name: str, revision: str, scenarios: list[str] | None = None,
              defects: list[str] | None = None) -> tuple[Path, Path]:
    """One small MuJoCo run archived as ``folder/NAME.mcap`` with ``NAME.timings.json``."""
    archive, timings = folder / f"{name}.mcap", folder / f"{name}.timings.json"
    plan = plan_suite(["mujoco"], scenarios=scenarios or list(SMALL), defects=defects)
    run_planned(plan, archive_path=archive, timings_path=timings, revision=revision)
    return archive, timings
