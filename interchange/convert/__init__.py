"""Delivery trajectories in other formats: CSV, OpenSim Storage (.sto), C3D and a one-run MCAP
archive, converted to and from ``swing-sim/delivery-trajectory/v1`` JSON (docs/trajectories.md,
"Conversion").

``convert(input, output)`` reads one format and writes another, choosing each from the file's
extension unless named; what the output cannot carry is returned in ``lost``, never dropped in
silence. :func:`read_trajectory` and :func:`write_trajectory` are the two halves.
"""

from interchange.convert.formats import (
    FORMATS,
    Conversion,
    Report,
    convert,
    format_of_path,
    read_trajectory,
    write_trajectory,
)

__all__ = ["FORMATS", "Conversion", "Report", "convert", "format_of_path", "read_trajectory",
           "write_trajectory"]
