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
checkout (a clone on ``sys.path``, whether or not it is also installed), a finder resolves
exactly those three names to the checkout's folders, and nothing else of the checkout.
"""

import importlib.abc as _abc
import importlib.util as _util
import sys as _sys
from pathlib import Path as _Path

from interchange._version import __version__

__all__ = ["__version__"]

#: Sub-packages that live in top-level folders of the repository (pyproject's package-dir).
_MAPPED = ("backends", "conformance", "schemas")


class _CheckoutFinder(_abc.MetaPathFinder):
    """Finds exactly ``interchange.backends``, ``interchange.conformance`` and
    ``interchange.schemas`` in a source checkout's top-level folders, and nothing else; consulted
    only after the normal import machinery (an install, or an editable install's own finder)
    found nothing."""

    def __init__(self, root: _Path) -> None:
        self.root = root

    def find_spec(self, fullname, path=None, target=None):
        prefix, _, name = fullname.partition(".")
        if prefix != __name__ or name not in _MAPPED:
            return None
        folder = self.root / name
        return _util.spec_from_file_location(fullname, folder / "__init__.py",
                                             submodule_search_locations=[str(folder)])


def _install_checkout_finder() -> None:
    root = _Path(__file__).resolve().parent.parent
    here = _Path(__file__).resolve().parent
    if (root / "pyproject.toml").is_file() and all(
            (root / name / "__init__.py").is_file() and not (here / name).exists()
            for name in _MAPPED):
        if not any(isinstance(f, _CheckoutFinder) for f in _sys.meta_path):
            _sys.meta_path.append(_CheckoutFinder(root))


_install_checkout_finder()
