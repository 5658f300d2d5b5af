"""A sweep specification read and resolved: the documents it names loaded and hashed, its
parameters checked, its points drawn (a grid, or seeded random samples) — all before anything is
simulated, so a bad spec fails at once with its file and JSON pointer.

The format is ``interchange/sweep-spec/v1`` (``schemas/sweep-spec.v1.schema.json``), in TOML or
JSON; docs/sweep.md describes it with an example.
"""

from __future__ import annotations

import hashlib
import itertools
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from interchange import wire
from interchange.errors import DocumentError, InterchangeError, Violation
from interchange.wire.jsonio import read_json_file, read_toml_file
from interchange.wire.models.fitting_document import FittingDocument
from interchange.wire.models.player import Player
from interchange.wire.validation import schema_violations

__all__ = ["SWEEP_VERSION", "NUMERIC_KINDS", "Parameter", "SweepSpec", "load_sweep_spec",
           "sweep_points"]

SWEEP_VERSION = "interchange/sweep-spec/v1"
#: The parameter kinds that take numbers (the others choose from a list).
NUMERIC_KINDS = ("head_mass_delta_g", "length_delta_mm", "ei_scale")
#: The order the changes are applied in, whatever the order of the spec (as in a session).
APPLY_ORDER = ("shaft", "length_delta_mm", "ei_scale", "head_mass_delta_g", "hosel_setting")


@dataclass(frozen=True)
class Parameter:
    """One varied parameter: its column name, kind, choices, and (ei_scale) its section."""

    name: str
    kind: str
    #: Numbers (numeric kinds), setting tables (hosel_setting) or document names (shaft).
    choices: tuple[Any, ...]
    range: tuple[float, float] | None = None
    from_butt_mm: float = 0.0
    to_butt_mm: float | None = None


@dataclass(frozen=True)
class SweepSpec:
    """A resolved sweep: documents as bytes (what the workers are sent) with their SHA-256."""

    source: str
    raw: bytes
    baseline_bytes: bytes
    player_bytes: bytes
    #: shaft document name → its bytes (the names as the spec gives them).
    shaft_bytes: dict[str, bytes]
    engines: tuple[str, ...]
    outputs: tuple[str, ...]
    segments: int | None
    method: str
    count: int | None
    seed: int
    parameters: tuple[Parameter, ...]

    def inputs_sha256(self) -> dict[str, str]:
        """Every input's SHA-256 (the spec file, the baseline, the player, each shaft)."""
        out = {"spec": _sha(self.raw), "baseline": _sha(self.baseline_bytes),
               "player": _sha(self.player_bytes)}
        out.update({f"shaft:{name}": _sha(data) for name, data in self.shaft_bytes.items()})
        return dict(sorted(out.items()))


def _sha(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def _read(path: Path) -> dict[str, Any]:
    if path.suffix.lower() == ".toml":
        return read_toml_file(path, "sweep spec")
    if path.suffix.lower() == ".json":
        return read_json_file(path)
    raise InterchangeError(f"{path}: a sweep spec is a .toml or .json file")


def _document_bytes(ref: str, base: Path, source: str, pointer: str, kind: type,
                    what: str) -> bytes:
    """A named document's bytes, after checking it is a valid document of ``kind``."""
    if ref.startswith("example:"):
        item = resources.files("interchange.wire.examples").joinpath(ref.split(":", 1)[1])
        if not item.is_file():
            raise DocumentError(source, [Violation(pointer, "no such bundled example", ref)])
        raw = item.read_bytes()
    else:
        path = base / ref
        if not path.is_file():
            raise DocumentError(source, [Violation(pointer, "no such file", str(path))])
        raw = path.read_bytes()
    try:
        model = wire.loads(raw.decode("utf-8"), ref)
    except (InterchangeError, UnicodeDecodeError) as exc:
        raise InterchangeError(f"{source}: {pointer}: {exc}") from None
    if not isinstance(model, kind):
        raise DocumentError(source, [Violation(pointer, f"must be a {what} document", ref)])
    return raw


def _parameter(item: dict[str, Any], at: str, method: str, problems: list[Violation]
               ) -> Parameter:
    kind = item["kind"]
    name = item.get("name", kind)
    numeric = kind in NUMERIC_KINDS
    allowed = ({"values", "range", "from_butt_mm", "to_butt_mm"} if kind == "ei_scale"
               else {"values", "range"} if numeric
               else {"settings"} if kind == "hosel_setting" else {"documents"})
    for key in sorted(set(item) - allowed - {"kind", "name"}):
        problems.append(Violation(f"{at}/{key}", f"does not apply to a {kind} parameter",
                                  item[key]))
    value_range = None
    if numeric:
        if "range" in item:
            low, high = (float(x) for x in item["range"])
            if method != "random":
                problems.append(Violation(f"{at}/range", "a range needs random sampling; a "
                                          "grid takes values", item["range"]))
            elif not low < high:
                problems.append(Violation(f"{at}/range", "must be [low, high] with low < high",
                                          item["range"]))
            value_range = (low, high)
        elif "values" not in item:
            problems.append(Violation(at, "a numeric parameter needs values (or, random, a "
                                      "range)", kind))
        choices = tuple(float(x) for x in item.get("values", ()))
    elif kind == "hosel_setting":
        if "settings" not in item:
            problems.append(Violation(at, "a hosel_setting parameter needs settings", kind))
        choices = tuple(dict(s) for s in item.get("settings", ()))
        ids = [s["setting_id"] for s in choices]
        if len(set(ids)) != len(ids):
            problems.append(Violation(f"{at}/settings", "setting_id must be unique", ids))
    else:
        if "documents" not in item:
            problems.append(Violation(at, "a shaft parameter needs documents", kind))
        choices = tuple(item.get("documents", ()))
    start, end = float(item.get("from_butt_mm", 0.0)), item.get("to_butt_mm")
    if end is not None and not float(end) > start:
        problems.append(Violation(f"{at}/to_butt_mm", "must be beyond from_butt_mm", end))
    return Parameter(name, kind, choices, value_range, start,
                     None if end is None else float(end))


def load_sweep_spec(path: str | Path) -> SweepSpec:
    """Read, check and resolve a sweep spec; problems name the file and their JSON pointers."""
    path = Path(path)
    source = str(path)
    if not path.is_file():
        raise InterchangeError(f"{path}: no such sweep spec")
    data = _read(path)
    problems = schema_violations(data, SWEEP_VERSION)
    if problems:
        raise DocumentError(source, problems)
    sampling = data["sampling"]
    method = sampling["method"]
    if method == "random" and "count" not in sampling:
        problems.append(Violation("/sampling", "random sampling needs a count", sampling))
    if method == "grid":
        for key in ("count", "seed"):
            if key in sampling:
                problems.append(Violation(f"/sampling/{key}", "applies to random sampling only",
                                          sampling[key]))
    parameters = [_parameter(item, f"/parameter/{i}", method, problems)
                  for i, item in enumerate(data["parameter"])]
    from interchange.sweep.table import IDENTITY_COLUMNS, OUTPUT_COLUMNS

    reserved = {c.name for c in IDENTITY_COLUMNS} | {
        c.name for cols in OUTPUT_COLUMNS.values() for c in cols}
    seen: dict[str, int] = {}
    for i, p in enumerate(parameters):
        if p.name in reserved:
            problems.append(Violation(f"/parameter/{i}/name", "is one of the table's own column "
                                      "names; give the parameter another name", p.name))
        if p.name in seen:
            problems.append(Violation(f"/parameter/{i}/name", f"repeats /parameter/{seen[p.name]}"
                                      "'s column name; give each a distinct name", p.name))
        seen.setdefault(p.name, i)
        if p.kind != "ei_scale" and sum(q.kind == p.kind for q in parameters) > 1:
            problems.append(Violation(f"/parameter/{i}/kind", "only ei_scale may be given more "
                                      "than once (one per section)", p.kind))
    if problems:
        raise DocumentError(source, problems)
    base = path.parent
    baseline = _document_bytes(data["baseline"], base, source, "/baseline", FittingDocument,
                               "fitting")
    player = _document_bytes(data.get("player", "example:player.json"), base, source, "/player",
                             Player, "player")
    shafts: dict[str, bytes] = {}
    for i, p in enumerate(parameters):
        if p.kind == "shaft":
            for j, ref in enumerate(p.choices):
                shafts[ref] = _document_bytes(ref, base, source, f"/parameter/{i}/documents/{j}",
                                              FittingDocument, "fitting")
    return SweepSpec(source, path.read_bytes(), baseline, player, shafts,
                     tuple(data["engines"]), tuple(data["outputs"]), data.get("segments"),
                     method, sampling.get("count"), int(sampling.get("seed", 0)),
                     tuple(parameters))


def _label(p: Parameter, choice: Any) -> Any:
    """A point's value of ``p`` as its column holds it (a number, a setting id, a document)."""
    return choice["setting_id"] if p.kind == "hosel_setting" else choice


def sweep_points(spec: SweepSpec) -> list[dict[str, Any]]:
    """The points, in order: each maps a parameter's name to its choice (a number, a hosel
    setting table, or a shaft document's name). Random points come from numpy's PCG64 seeded
    with the spec's seed, one parameter after another within a point, so the same spec gives
    the same points."""
    params = spec.parameters
    if spec.method == "grid":
        return [dict(zip((p.name for p in params), combo, strict=True))
                for combo in itertools.product(*(p.choices for p in params))]
    rng = np.random.Generator(np.random.PCG64(spec.seed))
    points = []
    for _ in range(spec.count or 0):
        point = {}
        for p in params:
            if p.range is not None:
                point[p.name] = float(rng.uniform(*p.range))
            else:
                point[p.name] = p.choices[int(rng.integers(len(p.choices)))]
        points.append(point)
    return points


def point_labels(spec: SweepSpec, point: dict[str, Any]) -> dict[str, Any]:
    """The point's values as its parameter columns hold them."""
    return {p.name: _label(p, point[p.name]) for p in spec.parameters}
