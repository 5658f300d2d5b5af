"""The project as a user installs it: a plain (non-editable) ``pip install .`` into a fresh
virtual environment, then the README's commands run from the clone's root, where the source
tree shadows the installed package (slow: it builds a wheel and installs the core
dependencies, no engine)."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import venv
from pathlib import Path

import pytest

#: The whole module is in the full tier, and needs the package index (pip installs the
#: dependencies): skipped offline (docs/testing.md).
pytestmark = [pytest.mark.full, pytest.mark.network, pytest.mark.xdist_group("install")]

ROOT = Path(__file__).resolve().parent.parent
IGNORE = shutil.ignore_patterns(".venv", ".git", "__pycache__", "*.egg-info", "build", "dist",
                                ".pytest_cache", ".hypothesis", "*.mcap")


def _run(args, cwd, env=None):
    return subprocess.run(args, cwd=cwd, capture_output=True, text=True, timeout=900, env=env)


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    base = tmp_path_factory.mktemp("install")
    clone = base / "clone"
    shutil.copytree(ROOT, clone, ignore=IGNORE)
    env_dir = base / "venv"
    venv.EnvBuilder(with_pip=True).create(env_dir)
    python = env_dir / "bin" / "python"
    proc = _run([str(python), "-m", "pip", "install", "--quiet", "."], clone)
    assert proc.returncode == 0, proc.stderr[-2000:]
    return python, clone


def test_the_readme_commands_work_from_the_clone_root(installed):
    python, clone = installed
    cli = str(python.parent / "interchange")
    proc = _run([cli, "examples", "--copy", "examples"], clone)
    assert proc.returncode == 0, proc.stderr
    examples = sorted(str(p.relative_to(clone)) for p in (clone / "examples").glob("*.json"))
    for argv in ([cli, "validate", *examples], [str(python), "-m", "interchange", "validate",
                                               *examples]):
        proc = _run(argv, clone)
        assert proc.returncode == 0 and "Traceback" not in proc.stderr, proc.stderr
    snippet = ("from interchange import wire\n"
               "doc = wire.load('examples/fitting-document.json')\n"
               "print(doc.head.mass_kg, doc.shaft.profile[0].ei_nm2)\n"
               "wire.write(doc, 'out.json')\n")
    proc = _run([str(python), "-c", snippet], clone)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.split() == ["0.1985", "48.5"]
    assert (clone / "out.json").is_file()


def test_the_installed_package_works_from_anywhere(installed, tmp_path):
    python, _ = installed
    cli = str(python.parent / "interchange")
    proc = _run([cli, "examples", "--copy", "ex"], tmp_path)
    assert proc.returncode == 0, proc.stderr
    proc = _run([cli, "validate", "ex/fitting-document.json"], tmp_path)
    assert proc.returncode == 0, proc.stderr
    proc = _run([cli, "version", "--format", "json"], tmp_path)
    assert proc.returncode == 0 and '"mcap"' in proc.stdout and '"trimesh"' in proc.stdout
    # no engine installed: conform says so and how to install one (a usage error, 2)
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    proc = _run([cli, "conform"], tmp_path, env)
    assert proc.returncode == 2 and 'pip install "interchange-golf[mujoco]"' in proc.stderr
    assert sys.executable != str(python)


def test_only_the_interchange_package_is_installed(installed, tmp_path):
    """The adapters and the harness live under the package's namespace: no top-level
    ``backends`` or ``conformance`` in site-packages, and their modules import as
    ``interchange.backends`` / ``interchange.conformance`` from any folder."""
    python, _ = installed
    for name in ("backends", "conformance", "schemas"):
        proc = _run([str(python), "-c", f"import {name}"], tmp_path)
        assert proc.returncode == 1 and "ModuleNotFoundError" in proc.stderr, (name, proc.stderr)
    proc = _run([str(python), "-c",
                 "import interchange.backends.base as b, interchange.conformance.runner as r,"
                 " interchange.schemas as s; print(b.__file__); print(r.__file__)"], tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert all("site-packages/interchange/" in line for line in proc.stdout.split())
    proc = _run([str(python), "-c", "import sysconfig, os; "
                 "print(os.listdir(sysconfig.get_paths()['purelib']))"], tmp_path)
    top = eval(proc.stdout)  # a list literal printed by the venv's own Python
    assert "interchange" in top and not {"backends", "conformance", "schemas"} & set(top)
