"""The export formats: name, file suffixes, writer, and what each format cannot hold.

:func:`model_files` gives the bytes of every file an export writes (the model file, the head's
meshes, and the springs sidecar for URDF), named relative to the output path;
:func:`write_model` writes them.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from interchange.atomic_io import atomic_write_bytes
from interchange.errors import InterchangeError, UsageError
from interchange.export.mjcf import write_mjcf
from interchange.export.osim import write_osim
from interchange.export.sdf import write_sdf
from interchange.export.source import ExportSource
from interchange.export.urdf import springs_sidecar, write_urdf
from interchange.wire import canonical_json

__all__ = ["ModelFormat", "FORMATS", "format_for", "model_files", "sidecar_path", "write_model"]


@dataclass(frozen=True)
class ModelFormat:
    name: str
    suffixes: tuple[str, ...]
    write: Callable[[ExportSource], bytes]
    #: What the file does not hold, and where it went instead.
    not_held: tuple[str, ...]


FORMATS = {f.name: f for f in (
    ModelFormat("mjcf", (".xml", ".mjcf"), write_mjcf, ()),
    ModelFormat("urdf", (".urdf",), write_urdf,
                ("joint stiffness: URDF has none; the springs (and damping) are in the "
                 "sidecar NAME.springs.json",
                 "gravity: URDF has none; stated in a comment",
                 "frames (head_cg, face_centre, grip_point, …): URDF has none; they are in the "
                 "sidecar")),
    ModelFormat("sdf", (".sdf",), write_sdf,
                ("gravity: a model file has none; stated in a comment",
                 "actuators: SDFormat has no actuator element; the inputs' joints have no "
                 "effort limit (Drake actuates them), the passive joints effort 0")),
    ModelFormat("osim", (".osim",), write_osim,
                ("frame orientations: the frames are Markers, which are points",)),
)}


def format_for(output: str | Path, name: str | None) -> ModelFormat:
    """The format asked for (``--to``), or the one the output's suffix names."""
    if name is not None:
        if name not in FORMATS:
            raise UsageError(f"--to {name}: unknown model format; known: {', '.join(FORMATS)}")
        return FORMATS[name]
    suffix = Path(output).suffix.lower()
    for fmt in FORMATS.values():
        if suffix in fmt.suffixes:
            return fmt
    known = ", ".join(f"{s} ({f.name})" for f in FORMATS.values() for s in f.suffixes)
    raise InterchangeError(f"{output}: unknown model format: cannot tell it from the suffix "
                           f"{suffix!r}; give --to, or use one of {known}")


def sidecar_path(output: str | Path) -> Path:
    path = Path(output)
    return path.with_name(f"{path.stem}.springs.json")


def model_files(source: ExportSource, fmt: ModelFormat, output: str | Path
                ) -> list[tuple[Path, bytes]]:
    """Every file the export writes: (path, bytes), the model file first, then the meshes
    (in their directory beside it) and the URDF sidecar."""
    files = [(Path(output), fmt.write(source))]
    files += [(Path(output).parent / v.relative_path, v.data) for v in source.visuals]
    if fmt.name == "urdf":
        sidecar = springs_sidecar(source, Path(output).name)
        files.append((sidecar_path(output), canonical_json.dump_bytes(sidecar)))
    return files


def write_model(source: ExportSource, fmt: ModelFormat, output: str | Path) -> dict[str, Any]:
    """Write every file of the export, each atomically — the meshes (their directory made) and
    the sidecar first, the model file last, so a model file never names a missing file — and
    return the summary the command prints."""
    files = model_files(source, fmt, output)
    for path, data in files[1:]:
        path.parent.mkdir(exist_ok=True)
        atomic_write_bytes(path, data)
    atomic_write_bytes(files[0][0], files[0][1])
    tree = source.tree
    return {"format": fmt.name, "rig": source.rig, "segments": source.segments,
            "files": [str(path) for path, _ in files], "bodies": len(tree.bodies),
            "coordinates": tree.coordinate_count, "total_mass_kg": tree.total_mass_kg,
            "provenance": source.provenance, "not_held": list(fmt.not_held)}
