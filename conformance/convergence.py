"""Convergence of each backend's lumped club with the segment count N, against the FE oracle.

``python -m interchange.conformance.convergence [DOC] [--backends mujoco,drake] [--segments
5,10,20,40]``
prints a Markdown table of the relative errors of the static tip deflection (1 N toward the
face normal), the first bending frequency toward the face normal and the first torsion
frequency, for the article's example club in the 127 mm clamp unless DOC is given. The table
in docs/club-model.md comes from this script.
"""

from __future__ import annotations

import argparse
from importlib import resources

from interchange import wire
from interchange.backends.base import available_backends, get_backend
from interchange.club.model import build_club_model
from interchange.club.plant import build_plant
from interchange.club.rigs import FREQUENCY_CLAMP_M, CantileverRig
from interchange.conformance.procedures import modal_response, static_response
from interchange.oracles.club_answers import fe_modal, fe_static

__all__ = ["convergence_rows", "main"]


def convergence_rows(doc, backend_names, segment_counts, clamp_m: float = FREQUENCY_CLAMP_M):
    """(backend, N, static error, bending error, torsion error) rows, relative errors."""
    static_fe = fe_static(doc, clamp_m, (1.0, 0.0, 0.0)).tip_displacement_m[0]
    modal_fe = fe_modal(doc, clamp_m)
    rows = []
    for name in backend_names:
        backend = get_backend(name)
        for n in segment_counts:
            plant = build_plant(backend, build_club_model(doc, segments=n, root_m=clamp_m),
                                CantileverRig(clamp_m))
            static = static_response(plant, (1.0, 0.0, 0.0)).tip_displacement_m[0]
            modal = modal_response(plant, name)
            rows.append((name, n, static / static_fe - 1.0,
                         modal.bending_x_hz[0] / modal_fe.bending_x_hz[0] - 1.0,
                         modal.torsion_hz[0] / modal_fe.torsion_hz[0] - 1.0))
    return rows


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("document", nargs="?")
    parser.add_argument("--backends", default=",".join(available_backends()))
    parser.add_argument("--segments", default="5,10,20,40")
    args = parser.parse_args(argv)
    path = args.document or str(resources.files("interchange.wire.examples")
                                .joinpath("fitting-document.json"))
    doc = wire.load(path)
    rows = convergence_rows(doc, args.backends.split(","),
                            [int(n) for n in args.segments.split(",")])
    print("| backend | N | static tip deflection | first bending (x) | first torsion |")
    print("|---|---|---|---|---|")
    for name, n, static, bending, torsion in rows:
        print(f"| {name} | {n} | {static:+.3%} | {bending:+.3%} | {torsion:+.4%} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
