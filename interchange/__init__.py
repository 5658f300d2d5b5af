"""interchange: reproducible golf club fitting simulation across physics engines.

The core package is engine-neutral: wire formats and their typed models (SI units inside),
spatial conventions, the finite-element shaft oracle, the physical-consistency lint and the
command-line interface. Engines live behind the adapters in the top-level ``backends`` package.
"""

from interchange._version import __version__

__all__ = ["__version__"]
