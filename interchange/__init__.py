"""interchange: reproducible golf club fitting simulation across physics engines.

Sub-packages, by job: :mod:`interchange.wire` (the wire formats), :mod:`interchange.head`
(clubhead mass properties from meshes), :mod:`interchange.club` (the flexible club model and
its rigs), :mod:`interchange.multibody` (the engine-neutral multibody tree every engine builds),
:mod:`interchange.oracles` (finite elements and closed forms), :mod:`interchange.backends` (one
thin adapter per engine) and :mod:`interchange.conformance` (the cross-engine harness), and the
command line in :mod:`interchange.cli`.

``interchange.backends``, ``interchange.conformance`` and ``interchange.schemas`` live in the
repository's top-level ``backends/``, ``conformance/`` and ``schemas/`` folders; an install puts
them inside this package (pyproject's package-dir). When the package is imported from a source
checkout (a clone on ``sys.path``, whether or not it is also installed), the checkout's root is
added to this package's search path so the same names resolve to the same folders.
"""

from pathlib import Path as _Path

from interchange._version import __version__

__all__ = ["__version__"]


def _checkout_root() -> list[str]:
    root = _Path(__file__).resolve().parent.parent
    here = _Path(__file__).resolve().parent
    if (root / "pyproject.toml").is_file() and all(
            (root / name / "__init__.py").is_file() and not (here / name).exists()
            for name in ("backends", "conformance", "schemas")):
        return [str(root)]
    return []


__path__ += [p for p in _checkout_root() if p not in __path__]  # noqa: F821 (package path)
