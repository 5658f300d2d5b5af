"""Real, small conformance runs for the regression tools' tests: MuJoCo on the modal and the
driven-torque scenarios (~1 s), archived, with their timings; variants with a perturbed club
document or a changed step are written as scenario files beside the runs; and the same run
recorded at another revision (:func:`at_revision`), which is what a rerun of the same code on
the same inputs gives, without running it again."""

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


def at_revision(archive: Path, timings: Path, folder: Path, name: str,
                revision: str) -> tuple[Path, Path]:
    """The run archived at ``archive`` as if it had been recorded at git ``revision``: the same
    blocks (runs and verdicts, to the byte) under another ``interchange`` metadata record,
    written as ``folder/NAME.mcap`` with its timings (which name the new archive's SHA-256)."""
    import json

    from interchange.conformance.archive import _write_archive
    from interchange.conformance.mcap_stream import Block, BlockMessage, scan
    from interchange.conformance.timings import file_sha256

    kinds = {"swing-sim/delivery-trajectory/v1": "trajectory",
             "interchange/conformance-result/v1": "result",
             "interchange/conformance-comparison/v1": "comparison",
             "foxglove.FrameTransforms": "tf"}
    with archive.open("rb") as handle:
        scanned = scan(handle)
    head = []
    for m in scanned.metadata:
        values = dict(m.metadata)
        if m.name == "interchange":
            values["git_revision"] = revision
        if m.name != "status":
            head.append(("metadata", m.name, values))
    head += [("attachment", a.name, a.data) for a in scanned.attachments]
    status = next(dict(m.metadata) for m in scanned.metadata if m.name == "status")
    blocks = []
    for marker, messages in scanned.blocks:
        block = Block(marker["kind"], marker["run"], json.loads(marker["position"]))
        block.messages = [BlockMessage(c.topic, kinds[s.name], tuple(sorted(c.metadata.items())),
                                       msg.log_time, msg.data) for s, c, msg in messages]
        blocks.append(block)
    out = folder / f"{name}.mcap"
    _write_archive(out, head, blocks, status)
    data = json.loads(timings.read_text(encoding="utf-8"))
    data["archive_sha256"] = file_sha256(out)
    out_timings = folder / f"{name}.timings.json"
    out_timings.write_text(json.dumps(data, sort_keys=True), encoding="utf-8")
    return out, out_timings
