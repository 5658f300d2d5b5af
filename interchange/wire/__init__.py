"""The wire formats: one record per format (schema, typed model, semantic rules, lint, example),
loading (parse → validate → typed model) and canonical dumping (docs/wire-formats.md).

The public API is that of :mod:`interchange.wire.formats`, re-exported here:
``wire.load(path)``, ``wire.dump_bytes(model)``, ``wire.FORMATS`` …
"""

from interchange.wire.formats import *  # noqa: F401,F403
from interchange.wire.formats import __all__  # noqa: F401
