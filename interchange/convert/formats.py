"""The conversion formats: name ↔ extension registry, reading, writing and whole conversions.

Each format is a module with ``read(path, run) -> (DeliveryTrajectory, Report)`` and
``write(trajectory, path, run) -> Report``; the :class:`Report` lists what the format could not
carry (``lost``) and what a reader of the file should know (``notes``). Every trajectory read,
from any format, has its generalised coordinates checked against the model they name
(:func:`interchange.trajectories.coordinates.read_coordinates`): a trajectory for another model
is refused whatever it is converted to.
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from interchange.errors import InterchangeError, UsageError
from interchange.trajectories.coordinates import has_coordinates, read_coordinates
from interchange.wire.models.delivery_trajectory import DeliveryTrajectory

__all__ = ["FORMATS", "TrajectoryFormat", "Report", "Conversion", "format_names",
           "format_of_path", "resolve_format", "read_trajectory", "write_trajectory", "convert"]


@dataclass
class Report:
    """What a read or a write could not carry (``lost``) and what it did on purpose (``notes``)."""

    lost: list[str] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)

    def extend(self, other: Report) -> Report:
        self.lost += [x for x in other.lost if x not in self.lost]
        self.notes += [x for x in other.notes if x not in self.notes]
        return self


@dataclass(frozen=True)
class TrajectoryFormat:
    name: str
    extensions: tuple[str, ...]
    module: str
    requires: str | None  # an optional package the format needs
    summary: str

    def implementation(self) -> Any:
        if self.requires is not None:
            try:
                importlib.import_module(self.requires)
            except ImportError:
                raise UsageError(f"the {self.name} format needs the {self.requires} package, "
                                 f"which is not installed (pip install {self.requires})") from None
        return importlib.import_module(f"interchange.convert.{self.module}")


FORMATS: dict[str, TrajectoryFormat] = {f.name: f for f in (
    TrajectoryFormat("json", (".json",), "json_format", None,
                     "swing-sim/delivery-trajectory/v1, canonical JSON"),
    TrajectoryFormat("mcap", (".mcap",), "mcap_format", "mcap",
                     "a one-run MCAP archive in the conformance layout"),
    TrajectoryFormat("csv", (".csv",), "csv_format", None,
                     "one row per sample, a unit in every column name, metadata in # lines"),
    TrajectoryFormat("sto", (".sto",), "sto_format", None,
                     "OpenSim Storage (version 1), readable by OpenSim's TimeSeriesTable"),
    TrajectoryFormat("c3d", (".c3d",), "c3d_format", "ezc3d",
                     "C3D: virtual markers, analog channels and a parameter group (ezc3d)"),
)}


def format_names() -> list[str]:
    return list(FORMATS)


def resolve_format(name: str) -> TrajectoryFormat:
    """The format called ``name`` (usage error listing the formats otherwise)."""
    fmt = FORMATS.get(name.lower())
    if fmt is None:
        raise UsageError(f"unknown trajectory format {name!r}; known: {', '.join(FORMATS)}")
    return fmt


def format_of_path(path: str | Path, named: str | None = None) -> TrajectoryFormat:
    """The format ``named``, else the one ``path``'s extension names (error 1 otherwise: the
    file's name is the input at fault)."""
    if named:
        return resolve_format(named)
    suffix = Path(path).suffix.lower()
    for fmt in FORMATS.values():
        if suffix in fmt.extensions:
            return fmt
    known = ", ".join(f"{e} ({f.name})" for f in FORMATS.values() for e in f.extensions)
    raise InterchangeError(f"{path}: unknown trajectory format: extension {suffix or '(none)'!r} "
                           f"is none of {known} (name it with --from / --to)")


def _check_coordinates(trajectory: DeliveryTrajectory, source: str) -> None:
    if has_coordinates(trajectory):
        read_coordinates(trajectory, source)


def read_trajectory(path: str | Path, fmt: str | None = None, run: str | None = None
                    ) -> tuple[DeliveryTrajectory, Report]:
    """The trajectory in ``path`` (format ``fmt`` or the extension's; ``run`` = SCENARIO/BACKEND
    picks one run of an MCAP archive) and what reading it could not carry."""
    impl = format_of_path(path, fmt).implementation()
    if not Path(path).is_file():
        raise InterchangeError(f"{path}: no such file")
    trajectory, report = impl.read(Path(path), run)
    _check_coordinates(trajectory, str(path))
    return trajectory, report


def write_trajectory(trajectory: DeliveryTrajectory, path: str | Path, fmt: str | None = None,
                     run: str | None = None) -> Report:
    """Write ``trajectory`` to ``path`` atomically (format ``fmt`` or the extension's; ``run``
    names an MCAP archive's run); returns what the format could not carry."""
    impl = format_of_path(path, fmt).implementation()
    _check_coordinates(trajectory, "<trajectory to write>")
    return impl.write(trajectory, Path(path), run)


@dataclass(frozen=True)
class Conversion:
    """One conversion: the files, the formats, the sample count and what was not carried."""

    input: str
    output: str
    source_format: str
    target_format: str
    samples: int
    lost: tuple[str, ...]
    notes: tuple[str, ...]

    @property
    def lossy(self) -> bool:
        return bool(self.lost)

    def to_json(self) -> dict[str, Any]:
        return {"input": self.input, "output": self.output, "from": self.source_format,
                "to": self.target_format, "samples": self.samples, "lossy": self.lossy,
                "lost": list(self.lost), "notes": list(self.notes)}


def convert(input_path: str | Path, output_path: str | Path, source_format: str | None = None,
            target_format: str | None = None, run: str | None = None) -> Conversion:
    """Read ``input_path`` and write ``output_path`` (module docstring); nothing is written when
    the input is refused."""
    source = format_of_path(input_path, source_format)
    target = format_of_path(output_path, target_format)
    source.implementation()
    writer = target.implementation()
    trajectory, report = read_trajectory(input_path, source.name,
                                         run if source.name == "mcap" else None)
    # read_trajectory checked the coordinates already
    report.extend(writer.write(trajectory, Path(output_path),
                               run if target.name == "mcap" else None))
    return Conversion(str(input_path), str(output_path), source.name, target.name,
                      len(trajectory.samples), tuple(report.lost), tuple(report.notes))
